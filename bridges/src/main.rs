//! `vtol-bridge NAME --plan FILE` (or `--session-file FILE`): one bridge of an ESSENCE session as a process
//! (the same as `vtol bridge NAME`).

use std::process::ExitCode;

use clap::Parser;
use vtol_bridges::launch::{run_process, BridgeArgs};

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
    match run_process(&cli.bridge, &cli.args) {
        Ok(report) => {
            println!("{report}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {} bridge: {e}", cli.bridge);
            ExitCode::FAILURE
        }
    }
}
