//! `vtol replay FILE`: republishes a recording on the bus (placeholder, filled in next).

use std::path::PathBuf;

use anyhow::{bail, Result};

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The MCAP recording.
    pub file: PathBuf,
}

pub fn run(args: &Args) -> Result<()> {
    bail!("{}: replay is not implemented yet", args.file.display())
}
