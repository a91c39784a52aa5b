//! `vtol run SESSION`: runs an ESSENCE session (node, pilot, FCS, allocation, actuators,
//! recorder, viewer) with `vtol_node::session`, which starts, supervises and stops every process;
//! this command parses the flags, supplies the bridges that run as threads (in-process
//! transport), shows the launcher's lines, prints the summary, writes `summary.json` and a
//! PNG of commands against responses (the paper's Figure 25) and of the effector demands
//! (`vtol_node::session::plot`) into the output directory.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use anyhow::{anyhow, bail, Context, Result};
use vtol_bridges::launch::{run_bridge, BridgePlan};
use vtol_bus::launcher::ProcessResult;
use vtol_bus::TransportKind;
use vtol_messages::Pacing;
use vtol_node::session::file::parse_base_port;
use vtol_node::session::{BoxError, BridgeRunner, Console, Launcher, Overrides, Placement, Reporter, Session};

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The session file (TOML, e.g. sessions/default.toml).
    pub session: PathBuf,
    /// Session name instead of the file's (topics vtol/<name>/; sessions side by side).
    #[arg(long)]
    pub session_name: Option<String>,
    /// Transport instead of the file's.
    #[arg(long, value_enum)]
    pub transport: Option<TransportKind>,
    /// zenoh: first loopback port of the session's full mesh instead of the file's.
    #[arg(long, value_parser = parse_base_port)]
    pub base_port: Option<u16>,
    /// Pacing instead of the file's.
    #[arg(long, value_enum)]
    pub pacing: Option<Pacing>,
    /// Simulated duration instead of the file's, s (`--duration-s` is accepted too).
    #[arg(long = "duration", alias = "duration-s", value_name = "S")]
    pub duration_s: Option<f64>,
    /// CPU placement instead of the file's.
    #[arg(long, value_enum)]
    pub cpu: Option<Placement>,
    /// Where logs, summary.json and the PNG go (default runs/<session name>).
    #[arg(long)]
    pub output_dir: Option<PathBuf>,
    /// Record the session into this MCAP file (starts the recorder bridge, as
    /// `[recording] enabled = true` with this `path` would).
    #[arg(long, value_name = "FILE")]
    pub record: Option<PathBuf>,
    /// Serve the cockpit page (primary flight display, laws, effectors, health; the keys
    /// fly the session with `[pilot] input = "cockpit"`) on this loopback address, e.g.
    /// 127.0.0.1:8780 (as `[cockpit] address` would).
    #[arg(long, value_name = "ADDR")]
    pub cockpit: Option<String>,
    /// Serve a live view of the session to Foxglove on this loopback `IP:PORT` (starts the
    /// viewer bridge, as `[viewer] enabled = true` with this `address` would; e.g.
    /// 127.0.0.1:8765). Layout: recordings/foxglove_layout_live.json.
    #[arg(long, value_name = "ADDR")]
    pub view: Option<String>,
    /// No progress lines.
    #[arg(long)]
    pub quiet: bool,
    /// Print the summary as JSON (what `summary.json` holds) instead of the table; implies
    /// `--quiet`.
    #[arg(long)]
    pub json: bool,
}

/// The bridges, run as threads of this process from their plan files.
struct Bridges;

impl BridgeRunner for Bridges {
    fn run(&self, bridge: &str, plan: &Path, stop: &AtomicBool) -> Result<ProcessResult, BoxError> {
        Ok(run_bridge(&BridgePlan::read(bridge, plan)?, stop)?)
    }
}

pub fn run(a: &Args) -> Result<()> {
    if let Some(n) = &a.session_name {
        vtol_messages::Session::new(n).map_err(|e| anyhow!("--session-name: {e}"))?;
    }
    if let Some(d) = a.duration_s.filter(|d| !(d.is_finite() && *d > 0.0)) {
        bail!("--duration {d} must be positive");
    }
    let mut session = Session::load(&a.session)?;
    let overrides = Overrides {
        name: a.session_name.clone(),
        transport: a.transport,
        base_port: a.base_port,
        pacing: a.pacing,
        duration_s: a.duration_s,
        cpu: a.cpu,
        record: a.record.clone(),
        cockpit: a.cockpit.clone(),
        view: a.view.clone(),
    };
    session.apply(&overrides)?;
    let out = a.output_dir.clone().unwrap_or_else(|| Path::new("runs").join(&session.file.name));
    let launcher = Launcher {
        out: out.clone(),
        program: std::env::current_exe().context("cannot find the vtol executable")?,
        runner: Arc::new(Bridges),
    };
    let mut lines = Console { json: a.json, quiet: a.quiet };
    let mut outcome = vtol_node::session::run(session, &launcher, &mut lines)?;
    let (warning, json) = outcome.write(&out)?;
    if let Some(w) = warning {
        eprintln!("warning: {w}");
    }
    let s = &outcome.summary;
    match a.json {
        true => println!("{json}"),
        false => print!("\n{s}"),
    }
    lines.status(&format!("wrote {}/summary.json", out.display()));
    if !s.reasons.is_empty() {
        bail!("session {} failed: {}", s.session, s.reasons.join("; "));
    }
    Ok(())
}
