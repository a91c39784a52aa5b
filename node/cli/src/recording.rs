//! `vtol recording info FILE` and `vtol recording repair FILE [-o OUT]`: what is in an MCAP
//! recording of a session, and the rewrite of a truncated one (a recorder killed mid-chunk)
//! into a complete, indexed file. The reading itself is `vtol_bridges::recorder::file`.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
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

fn default_output(input: &Path) -> PathBuf {
    let stem = input.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "recording".into());
    input.with_file_name(format!("{stem}.repaired.mcap"))
}

fn repair(input: &Path, output: Option<&Path>) -> Result<()> {
    let out = output.map(Path::to_path_buf).unwrap_or_else(|| default_output(input));
    if out == input || (out.exists() && std::fs::canonicalize(&out).ok() == std::fs::canonicalize(input).ok()) {
        bail!("the output {} is the input: give another -o", out.display());
    }
    let buf = load(input)?;
    let report = file::repair(&buf, &out).with_context(|| format!("repairing {}", input.display()))?;
    println!("{}: {report}; wrote {}", input.display(), out.display());
    Ok(())
}
