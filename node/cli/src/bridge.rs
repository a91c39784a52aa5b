//! `vtol bridge NAME --plan FILE`: one bridge of an ESSENCE session in this process (what
//! `vtol run` starts; the same as the `vtol-bridge` binary). By hand, `--session-file FILE`
//! and the flags below make the same plan from a session file (`vtol_node::session`).

use std::path::{Path, PathBuf};

use anyhow::{anyhow, bail, Result};
use vtol_bridges::launch::{run_process, BridgePlan};
use vtol_bus::launcher::ProcessPlan;
use vtol_bus::TransportKind;
use vtol_messages::Pacing;
use vtol_node::session::{Overrides, Session, SessionPlan};

#[derive(clap::Args, Debug)]
pub struct Args {
    /// pilot, fcs, allocation, actuators, recorder, cockpit or viewer.
    pub bridge: String,
    /// The plan the launcher wrote for this process (instead of the flags below).
    #[arg(long, conflicts_with_all = ["session_file", "session_name", "transport", "listen", "connect", "pacing", "recording_path"])]
    pub plan: Option<PathBuf>,
    /// The session file.
    #[arg(long, required_unless_present = "plan")]
    pub session_file: Option<PathBuf>,
    /// This process's name (default: the bridge's name, or the plan's).
    #[arg(long)]
    pub process: Option<String>,
    /// Session name instead of the file's (sessions side by side never cross-talk).
    #[arg(long)]
    pub session_name: Option<String>,
    /// Transport instead of the file's.
    #[arg(long, value_enum)]
    pub transport: Option<TransportKind>,
    /// zenoh: endpoint to listen on (repeatable).
    #[arg(long)]
    pub listen: Vec<String>,
    /// zenoh: endpoint to connect to (repeatable).
    #[arg(long)]
    pub connect: Vec<String>,
    /// Pacing instead of the file's.
    #[arg(long, value_enum)]
    pub pacing: Option<Pacing>,
    /// The recorder's MCAP file instead of the file's `[recording] path`.
    #[arg(long)]
    pub recording_path: Option<PathBuf>,
}

/// The plan of bridge `a.bridge` from a session file and the by-hand flags.
fn plan_by_hand(a: &Args, file: &Path) -> Result<BridgePlan> {
    let mut session = Session::load(file)?;
    let overrides = Overrides { name: a.session_name.clone(), transport: a.transport, pacing: a.pacing, ..Default::default() };
    session.apply(&overrides).map_err(|e| anyhow!("--session-name: {e}"))?;
    let file_recording = session.file.recording.path.clone();
    let plan = SessionPlan::new(session, Path::new("."), 1);
    let process = a.process.clone().unwrap_or_else(|| a.bridge.clone());
    let context = plan.context(&a.listen, &a.connect);
    let base = ProcessPlan { process, result: None, context, options: () };
    fn with<O>(p: &ProcessPlan<()>, options: O) -> ProcessPlan<O> {
        ProcessPlan { process: p.process.clone(), result: None, context: p.context.clone(), options }
    }
    Ok(match a.bridge.as_str() {
        "pilot" => BridgePlan::Pilot(with(&base, plan.pilot_plan())),
        "fcs" => BridgePlan::Fcs(with(&base, plan.fcs_plan())),
        "allocation" => BridgePlan::Allocation(with(&base, plan.allocation_plan())),
        "actuators" => BridgePlan::Actuators(with(&base, plan.actuators_plan())),
        "recorder" => {
            let mut r = plan.recorder_plan();
            r.recording.path = a.recording_path.clone().or(file_recording);
            BridgePlan::Recorder(with(&base, r))
        }
        "cockpit" => BridgePlan::Cockpit(with(&base, plan.cockpit_plan())),
        "viewer" => BridgePlan::Viewer(with(&base, plan.viewer_plan())),
        other => bail!("unknown bridge `{other}` (pilot, fcs, allocation, actuators, recorder, cockpit, viewer)"),
    })
}

pub fn run(a: &Args) -> Result<()> {
    let plan = match (&a.plan, &a.session_file) {
        (Some(path), _) => {
            let mut plan = BridgePlan::read(&a.bridge, path)?;
            if let Some(p) = &a.process {
                plan.rename(p);
            }
            plan
        }
        (None, Some(file)) => plan_by_hand(a, file)?,
        (None, None) => bail!("--plan or --session-file is required"),
    };
    let report = run_process(&plan).map_err(|e| anyhow!("{} bridge: {e}", a.bridge))?;
    println!("{report}");
    Ok(())
}
