//! How a bridge process is started: `vtol bridge NAME --plan FILE` (or the `vtol-bridge`
//! binary). The launcher (`vtol run`) writes the plan ([`ProcessPlan`]: the session file, and
//! the session name, transport endpoints and pacing it decided); the bridge reads everything
//! else from the session file, and writes its [`ProcessResult`] where the plan says. By hand,
//! `--session-file FILE` and the flags below do the same without a plan.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use vtol_bus::{self as bus, TransportConfig};

use vtol_bus::launcher::{ProcessPlan, ProcessResult};
use vtol_bus::TransportKind;
use vtol_messages::Pacing;

use crate::context::BridgeContext;
use crate::error::BridgeError;
use crate::session::Session;

/// The bridges, in the order the launcher gives them zenoh ports (after the node).
pub const BRIDGES: [&str; 4] = ["pilot", "fcs", "allocation", "actuators"];

/// Flags of a bridge process.
#[derive(clap::Args, Debug, Clone)]
pub struct BridgeArgs {
    /// The plan the launcher wrote for this process (instead of the flags below).
    #[arg(long, conflicts_with_all = ["session_file", "session_name", "transport", "listen", "connect", "pacing", "recording_path"])]
    pub plan: Option<PathBuf>,
    /// The session file.
    #[arg(long, required_unless_present = "plan")]
    pub session_file: Option<PathBuf>,
    /// This process's name (default: the bridge's name).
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

/// Parses a transport name (`replay`'s `--transport`).
pub fn transport_name(s: &str) -> Result<TransportKind, String> {
    s.parse()
}

/// The bus configuration of one process of `session`.
pub fn transport_config(session: &Session, listen: &[String], connect: &[String]) -> TransportConfig {
    let t = &session.file.transport;
    match t.kind {
        TransportKind::Iceoryx2 => TransportConfig::Iceoryx2(bus::Iceoryx2Config {
            queue_depth: t.queue_depth.unwrap_or(bus::DEFAULT_QUEUE_DEPTH),
            ..Default::default()
        }),
        TransportKind::Zenoh => TransportConfig::Zenoh(bus::ZenohConfig {
            listen: listen.to_vec(),
            connect: connect.to_vec(),
            config_file: t.zenoh_config.clone(),
            queue_depth: t.queue_depth.unwrap_or(1024),
        }),
        TransportKind::InProcess => TransportConfig::InProcess(bus::InProcessConfig { queue_depth: t.queue_depth.unwrap_or(1024) }),
    }
}

/// The program and arguments that start process `name` of `session`: `program args`, run
/// through its `[processes.NAME] wrap` command when it has one (another namespace, another
/// machine). The launcher stops the wrapper's process: the wrapper must exec the command
/// (`ip netns exec`) or end it when stopped (`ssh -tt` hangs up the remote process).
pub fn command_line(session: &Session, name: &str, program: &Path, args: Vec<String>) -> (PathBuf, Vec<String>) {
    let wrap = session.process(name).map(|p| p.wrap).unwrap_or_default();
    match wrap.split_first() {
        Some((first, rest)) => {
            let mut a = rest.to_vec();
            a.push(program.display().to_string());
            a.extend(args);
            (PathBuf::from(first), a)
        }
        None => (program.to_path_buf(), args),
    }
}

/// The context of a process of `session` named `process`.
pub fn context(session: &Session, process: &str, listen: &[String], connect: &[String]) -> Result<BridgeContext, BridgeError> {
    let name = vtol_messages::Session::new(&session.file.name).map_err(|e| BridgeError::File {
        path: session.path.display().to_string(),
        line: 0,
        why: e.to_string(),
    })?;
    Ok(BridgeContext {
        transport: transport_config(session, listen, connect),
        session: name,
        process: process.to_string(),
        aircraft_path: session.file.aircraft.clone(),
        aircraft_set: session.file.set.clone(),
        pacing: session.file.pacing,
        dt_s: session.file.dt_s,
    })
}

impl BridgeArgs {
    /// These flags, or the plan they name.
    pub fn plan(&self, bridge: &str) -> Result<ProcessPlan, BridgeError> {
        let process = self.process.clone().unwrap_or_else(|| bridge.to_string());
        if let Some(path) = &self.plan {
            let plan =
                ProcessPlan::read(path).map_err(|e| BridgeError::File { path: path.display().to_string(), line: 0, why: e.to_string() })?;
            return Ok(ProcessPlan { process, ..plan });
        }
        let path = self.session_file.clone().unwrap_or_default();
        let session = Session::load(&path)?;
        Ok(ProcessPlan {
            process,
            session_file: path,
            session: self.session_name.clone().unwrap_or(session.file.name),
            transport: self.transport.unwrap_or(session.file.transport.kind),
            pacing: self.pacing.unwrap_or(session.file.pacing),
            listen: self.listen.clone(),
            connect: self.connect.clone(),
            recording_path: self.recording_path.clone(),
            result: None,
        })
    }
}

/// The session file with the plan's decisions applied, and the bridge's context.
pub fn load(plan: &ProcessPlan) -> Result<(Session, BridgeContext), BridgeError> {
    let mut session = Session::load(&plan.session_file)?;
    session.file.name.clone_from(&plan.session);
    session.file.transport.kind = plan.transport;
    session.file.pacing = plan.pacing;
    if let Some(p) = &plan.recording_path {
        session.file.recording.path = Some(p.clone());
    }
    let ctx = context(&session, &plan.process, &plan.listen, &plan.connect)?;
    Ok((session, ctx))
}

/// Runs bridge `bridge` as a process: its plan (or flags), its run until a signal, its
/// result written where the plan says (its error too). Returns its report.
pub fn run_process(bridge: &str, args: &BridgeArgs) -> Result<String, BridgeError> {
    let plan = args.plan(bridge)?;
    let outcome = signal_flag().and_then(|stop| {
        let (session, ctx) = load(&plan)?;
        run_bridge(bridge, &session, &ctx, &stop)
    });
    if let Some(path) = &plan.result {
        let r = match &outcome {
            Ok(r) => r.clone(),
            Err(e) => ProcessResult {
                process: plan.process.clone(),
                report: e.to_string(),
                // A failed process's counts are not used (the launcher reads them from the
                // processes that ended well).
                ..Default::default()
            },
        };
        if let Err(e) = r.write(path) {
            eprintln!("{bridge}: cannot write its result: {e}");
        }
    }
    outcome.map(|r| r.report)
}

/// Runs bridge `bridge` ("pilot", "fcs", "allocation", "actuators" or "recorder") until
/// `stop` is set; returns its result (its report, what it published).
pub fn run_bridge(bridge: &str, session: &Session, ctx: &BridgeContext, stop: &AtomicBool) -> Result<ProcessResult, BridgeError> {
    let file = &session.file;
    let mut incomplete = Vec::new();
    let (report, published) = match bridge {
        "pilot" => crate::pilot::run(ctx, file, stop).map(|r| (r.to_string(), r.published))?,
        "fcs" => crate::fcs::run(ctx, file, stop).map(|r| (r.to_string(), r.published))?,
        "allocation" => crate::allocation::run(ctx, file, stop).map(|r| (r.to_string(), r.published))?,
        "actuators" => crate::actuators::run(ctx, file, stop).map(|r| (r.to_string(), r.published))?,
        "recorder" => {
            let r = crate::recorder::run(ctx, session, stop)?;
            incomplete.clone_from(&r.incomplete);
            (r.to_string(), r.published)
        }
        other => {
            return Err(BridgeError::File {
                path: "command line".into(),
                line: 0,
                why: format!("unknown bridge `{other}` ({})", BRIDGES.join(", ")),
            })
        }
    };
    Ok(ProcessResult { process: ctx.process.clone(), ok: true, report, published, node: None, incomplete })
}

/// The process-wide stop flag set by SIGINT/SIGTERM, or by the launcher's death
/// ([`vtol_bus::launcher::stop_flag`]).
pub fn signal_flag() -> Result<std::sync::Arc<AtomicBool>, BridgeError> {
    vtol_bus::launcher::stop_flag("bridge").map_err(BridgeError::Signal)
}
