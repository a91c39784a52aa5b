//! `vtol bridge NAME --session-file FILE ...`: one bridge of an ESSENCE session in this
//! process (what `vtol run` starts; the same as the `vtol-bridge` binary).

use anyhow::{anyhow, Result};
use vtol_bridges::launch::{published_line, run_bridge, signal_flag, BridgeArgs};

#[derive(clap::Args, Debug)]
pub struct Args {
    /// pilot, fcs, allocation, actuators or recorder.
    pub bridge: String,
    #[command(flatten)]
    pub args: BridgeArgs,
}

pub fn run(a: &Args) -> Result<()> {
    let stop = signal_flag()?;
    let (session, ctx) = a.args.load(&a.bridge)?;
    let report = run_bridge(&a.bridge, &session, &ctx, &stop).map_err(|e| anyhow!("{} bridge: {e}", a.bridge))?;
    println!("{report}");
    println!("{}", published_line(&a.bridge));
    Ok(())
}
