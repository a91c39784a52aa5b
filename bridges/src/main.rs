//! `vtol-bridge NAME --plan FILE`: one bridge of an ESSENCE session as a process, from the
//! plan its launcher wrote (the same as `vtol bridge NAME --plan FILE`).

use std::process::ExitCode;

use clap::Parser;
use vtol_bridges::launch::{run_process, BridgeArgs, BridgePlan};

/// Runs one bridge (pilot, fcs, allocation, actuators, recorder, cockpit or viewer) of a session.
#[derive(Parser, Debug)]
#[command(name = "vtol-bridge", version, about)]
struct Cli {
    /// pilot, fcs, allocation, actuators, recorder, cockpit or viewer.
    bridge: String,
    #[command(flatten)]
    args: BridgeArgs,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let run = || {
        let mut plan = BridgePlan::read(&cli.bridge, &cli.args.plan)?;
        if let Some(p) = &cli.args.process {
            plan.rename(p);
        }
        run_process(&plan)
    };
    match run() {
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
