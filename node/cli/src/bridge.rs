//! `vtol bridge NAME --plan FILE`: one bridge of an ESSENCE session in this process (what
//! `vtol run` starts; the same as the `vtol-bridge` binary).

use anyhow::{anyhow, Result};
use vtol_bridges::launch::{run_process, BridgeArgs};

#[derive(clap::Args, Debug)]
pub struct Args {
    /// pilot, fcs, allocation, actuators or recorder.
    pub bridge: String,
    #[command(flatten)]
    pub args: BridgeArgs,
}

pub fn run(a: &Args) -> Result<()> {
    let report = run_process(&a.bridge, &a.args).map_err(|e| anyhow!("{} bridge: {e}", a.bridge))?;
    println!("{report}");
    Ok(())
}
