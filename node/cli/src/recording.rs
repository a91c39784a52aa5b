//! `vtol recording info FILE` and `vtol recording repair FILE [-o OUT]`: what is in an MCAP
//! recording of a session, and the rewrite of a truncated one (a recorder killed mid-chunk)
//! into a complete, indexed file. The reading itself is `vtol_bridges::recorder::file`.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use vtol_bridges::recorder::file;

#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(subcommand)]
    pub command: RecordingCommand,
}

#[derive(clap::Subcommand, Debug)]
pub enum RecordingCommand {
    /// Channels, message counts, simulated and wall-clock duration, session metadata, the
    /// recorder's counts, and whether the file is complete (summary and footer).
    Info {
        /// The MCAP file.
        file: PathBuf,
        /// Print the summary as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Rewrite a truncated or damaged recording as a complete, indexed one (every message up
    /// to the first damaged record).
    Repair {
        /// The MCAP file.
        file: PathBuf,
        /// Output file (default: FILE with `.repaired.mcap` in place of `.mcap`).
        #[arg(short, long)]
        output: Option<PathBuf>,
    },
}

pub fn run(args: &Args) -> Result<()> {
    match &args.command {
        RecordingCommand::Info { file, json } => info(file, *json),
        RecordingCommand::Repair { file, output } => repair(file, output.as_deref()),
    }
}

fn load(path: &Path) -> Result<Vec<u8>> {
    file::read_file(path).map_err(anyhow::Error::from)
}

fn info(path: &Path, json: bool) -> Result<()> {
    let buf = load(path)?;
    let s = file::summarize(&buf).with_context(|| format!("{}", path.display()))?;
    if json {
        println!("{}", serde_json::to_string_pretty(&s)?);
    } else {
        print!("{}", s.text(path));
    }
    Ok(())
}

fn repair(input: &Path, output: Option<&Path>) -> Result<()> {
    let (out, report) = file::repair_file(input, output).with_context(|| format!("repairing {}", input.display()))?;
    println!("{}: {report}; wrote {}", input.display(), out.display());
    Ok(())
}
