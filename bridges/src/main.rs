//! `vtol-bridge NAME --session-file FILE`: one bridge of an ESSENCE session as a process
//! (the same as `vtol bridge NAME`).

use std::process::ExitCode;

use clap::Parser;
use vtol_bridges::launch::{published_line, run_bridge, signal_flag, BridgeArgs};

/// Runs one bridge (pilot, fcs, allocation or actuators) of a session.
#[derive(Parser, Debug)]
#[command(name = "vtol-bridge", version, about)]
struct Cli {
    /// pilot, fcs, allocation or actuators.
    bridge: String,
    #[command(flatten)]
    args: BridgeArgs,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = signal_flag().and_then(|stop| {
        let (session, ctx) = cli.args.load(&cli.bridge)?;
        run_bridge(&cli.bridge, &session, &ctx, &stop)
    });
    match result {
        Ok(report) => {
            println!("{report}");
            println!("{}", published_line(&cli.bridge));
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {} bridge: {e}", cli.bridge);
            ExitCode::FAILURE
        }
    }
}
