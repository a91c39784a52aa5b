//! How a bridge process is started: `vtol bridge NAME --session-file FILE ...` (or the
//! `vtol-bridge` binary). The launcher (`vtol run`) passes the session name, the transport
//! endpoints and the pacing it decided; the bridge reads everything else from the file.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use vtol_bus::{self as bus, TransportConfig};

use crate::session::{PacingName, Session, TransportName};
use crate::{BridgeContext, BridgeError};

/// The bridges, in the order the launcher gives them zenoh ports (after the node).
pub const BRIDGES: [&str; 4] = ["pilot", "fcs", "allocation", "actuators"];

/// Flags of a bridge process.
#[derive(clap::Args, Debug, Clone)]
pub struct BridgeArgs {
    /// The session file.
    #[arg(long)]
    pub session_file: PathBuf,
    /// This process's name (default: the bridge's name).
    #[arg(long)]
    pub process: Option<String>,
    /// Session name instead of the file's (sessions side by side never cross-talk).
    #[arg(long)]
    pub session_name: Option<String>,
    /// Transport instead of the file's: iceoryx2, zenoh or inprocess.
    #[arg(long)]
    pub transport: Option<String>,
    /// zenoh: endpoint to listen on (repeatable).
    #[arg(long)]
    pub listen: Vec<String>,
    /// zenoh: endpoint to connect to (repeatable).
    #[arg(long)]
    pub connect: Vec<String>,
    /// Pacing instead of the file's: lockstep, realtime or free.
    #[arg(long)]
    pub pacing: Option<String>,
    /// The recorder's MCAP file instead of the file's `[recording] path`.
    #[arg(long)]
    pub recording_path: Option<PathBuf>,
}

/// Parses a transport name.
pub fn transport_name(s: &str) -> Result<TransportName, String> {
    match s {
        "iceoryx2" => Ok(TransportName::Iceoryx2),
        "zenoh" => Ok(TransportName::Zenoh),
        "inprocess" | "in_process" | "in-process" => Ok(TransportName::InProcess),
        other => Err(format!("unknown transport `{other}` (iceoryx2, zenoh or inprocess)")),
    }
}

/// Parses a pacing name.
pub fn pacing_name(s: &str) -> Result<PacingName, String> {
    match s {
        "lockstep" => Ok(PacingName::Lockstep),
        "realtime" => Ok(PacingName::Realtime),
        "free" => Ok(PacingName::Free),
        other => Err(format!("unknown pacing `{other}` (lockstep, realtime or free)")),
    }
}

/// The bus configuration of one process of `session`.
pub fn transport_config(session: &Session, listen: &[String], connect: &[String]) -> TransportConfig {
    let t = &session.file.transport;
    match t.kind {
        TransportName::Iceoryx2 => TransportConfig::Iceoryx2(bus::Iceoryx2Config {
            queue_depth: t.queue_depth.unwrap_or(bus::DEFAULT_QUEUE_DEPTH),
            ..Default::default()
        }),
        TransportName::Zenoh => TransportConfig::Zenoh(bus::ZenohConfig {
            listen: listen.to_vec(),
            connect: connect.to_vec(),
            config_file: t.zenoh_config.clone(),
            queue_depth: t.queue_depth.unwrap_or(1024),
        }),
        TransportName::InProcess => {
            TransportConfig::InProcess(bus::InProcessConfig { queue_depth: t.queue_depth.unwrap_or(1024) })
        }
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
        pacing: session.file.pacing.wire(),
        dt_s: session.file.dt_s,
    })
}

impl BridgeArgs {
    /// The session file with this process's overrides applied, and the bridge's context.
    pub fn load(&self, bridge: &str) -> Result<(Session, BridgeContext), BridgeError> {
        let mut session = Session::load(&self.session_file)?;
        let flag = |why: String| BridgeError::File { path: "command line".into(), line: 0, why };
        if let Some(n) = &self.session_name {
            session.file.name = n.clone();
        }
        if let Some(t) = &self.transport {
            session.file.transport.kind = transport_name(t).map_err(flag)?;
        }
        if let Some(p) = &self.pacing {
            session.file.pacing = pacing_name(p).map_err(flag)?;
        }
        if let Some(p) = &self.recording_path {
            session.file.recording.path = Some(p.clone());
        }
        let process = self.process.clone().unwrap_or_else(|| bridge.to_string());
        let ctx = context(&session, &process, &self.listen, &self.connect)?;
        Ok((session, ctx))
    }
}

/// Runs bridge `bridge` ("pilot", "fcs", "allocation" or "actuators") until `stop` is set;
/// returns its one-paragraph report.
pub fn run_bridge(bridge: &str, session: &Session, ctx: &BridgeContext, stop: &AtomicBool) -> Result<String, BridgeError> {
    let file = &session.file;
    Ok(match bridge {
        "pilot" => crate::pilot::run(ctx, file, stop)?.to_string(),
        "fcs" => crate::fcs::run(ctx, file, stop)?.to_string(),
        "allocation" => crate::allocation::run(ctx, file, stop)?.to_string(),
        "actuators" => crate::actuators::run(ctx, file, stop)?.to_string(),
        "recorder" => crate::recorder::run(ctx, session, stop)?.to_string(),
        other => {
            return Err(BridgeError::File {
                path: "command line".into(),
                line: 0,
                why: format!("unknown bridge `{other}` ({})", BRIDGES.join(", ")),
            })
        }
    })
}

/// The line a bridge process prints at exit: `published {"<topic>":<count>,...}`, the
/// messages `process` published per topic (JSON after the first space; `vtol run` reads it
/// from the log into `summary.json`).
pub fn published_line(process: &str) -> String {
    let counts = crate::io::published_by(process);
    format!("{PUBLISHED_PREFIX}{}", serde_json::to_string(&counts).unwrap_or_default())
}

/// How [`published_line`] starts.
pub const PUBLISHED_PREFIX: &str = "published ";

/// The process-wide stop flag set by SIGINT/SIGTERM, or by the launcher's death
/// ([`vtol_bus::launcher::stop_flag`]).
pub fn signal_flag() -> Result<std::sync::Arc<AtomicBool>, BridgeError> {
    vtol_bus::launcher::stop_flag("bridge").map_err(BridgeError::Signal)
}
