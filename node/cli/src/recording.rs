//! `vtol recording info FILE` and `vtol recording repair FILE [-o OUT]`: what is in an MCAP
//! recording of a session, and the rewrite of a truncated one (a recorder killed mid-chunk)
//! into a complete, indexed file. The reading itself is `vtol_bridges::recorder::file`.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use vtol_bridges::recorder::file::{self, RecordingSummary};
use vtol_bridges::recorder::{COUNTS_METADATA, SESSION_METADATA};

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
        print!("{}", format_summary(path, &s));
    }
    Ok(())
}

fn format_summary(path: &Path, s: &RecordingSummary) -> String {
    use std::fmt::Write;
    let mut o = String::new();
    let _ = writeln!(o, "{}: {} bytes, {} messages on {} channels", path.display(), s.file_bytes, s.messages, s.channels.len());
    match (&s.complete, &s.scan.stopped_by) {
        (true, _) => {
            let _ = writeln!(o, "complete: yes (summary section and footer: indexed readers open it)");
        }
        (false, Some(why)) => {
            let _ = writeln!(o, "complete: no, truncated or damaged ({why}); `vtol recording repair` rewrites it");
        }
        (false, None) => {
            let _ = writeln!(o, "complete: no (no summary); `vtol recording repair` rewrites it");
        }
    }
    let _ = writeln!(o, "duration: {:.3} s simulated, {:.3} s wall clock", s.sim_duration_s, s.wall_duration_s);
    if let Some(m) = s.metadata.get(SESSION_METADATA) {
        let _ = writeln!(o, "session:");
        for (k, v) in m {
            if k.ends_with("_text") {
                let _ = writeln!(o, "  {k:<16} ({} lines)", v.lines().count());
            } else {
                let _ = writeln!(o, "  {k:<16} {v}");
            }
        }
    }
    let _ = writeln!(o, "channels:");
    let _ = writeln!(o, "  {:>3} {:<44} {:<34} {:<5} {:>9} {:>10}", "id", "topic", "schema", "enc", "messages", "sim s");
    for c in &s.channels {
        let sim = c.publish_time_ns.map(|(a, b)| format!("{:.3}", (b - a) as f64 * 1e-9)).unwrap_or_default();
        let _ = writeln!(o, "  {:>3} {:<44} {:<34} {:<5} {:>9} {:>10}", c.id, c.topic, c.schema, c.encoding, c.messages, sim);
    }
    match s.metadata.get(COUNTS_METADATA) {
        Some(m) => {
            let _ = writeln!(o, "recorder counts (per channel, publisher id, epoch):");
            for (k, v) in m {
                let _ = writeln!(o, "  {k}: {v}");
            }
        }
        None => {
            let _ = writeln!(o, "recorder counts: none (the recorder did not stop cleanly)");
        }
    }
    if let Some(m) = s.metadata.get(vtol_bridges::recorder::COMPLETENESS_METADATA) {
        match m.get("complete").map(String::as_str) {
            Some("true") => {
                let _ = writeln!(o, "whole session recorded: yes");
            }
            _ => {
                let reasons = m.get("reasons").map_or(String::new(), |r| r.replace('\n', "; "));
                let _ = writeln!(o, "whole session recorded: NO ({reasons})");
            }
        }
    }
    if let Some(m) = s.metadata.get("repair") {
        let _ = writeln!(o, "repaired: {}", m.iter().map(|(k, v)| format!("{k}={v}")).collect::<Vec<_>>().join(" "));
    }
    for (name, media, bytes) in &s.attachments {
        let _ = writeln!(o, "attachment: {name} ({media}, {bytes} bytes)");
    }
    o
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
