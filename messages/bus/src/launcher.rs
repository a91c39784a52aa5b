//! How a session's processes stop: SIGINT/SIGTERM set a process-wide flag ([`stop_flag`]),
//! and a process started by a launcher (`vtol run`) stops when the launcher is gone, so that
//! a killed launcher (SIGKILL, a crash) leaves no loop process waiting for ever on a bus that
//! no one drives.
//!
//! The launcher names itself in [`LAUNCHER_PID_ENV`]; [`stop_when_launcher_is_gone`] polls
//! the parent process id (a dead parent's children are re-parented, so it changes) and then
//! raises SIGTERM in its own process: the process's SIGTERM handler sets its stop flag and
//! wakes its bus waits, the same path as a `kill`, which releases the bus resources.
//!
//! What passes between the launcher and each process is typed: the launcher writes each
//! bridge's [`ProcessPlan`] into the session's output directory, and each process writes its
//! [`ProcessResult`] there at its end (the node's plan is its own configuration file).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, OnceLock};
use std::time::Duration;

use vtol_messages::Pacing;
use vtol_messages::TransportKind;

/// The environment variable holding the launcher's process id.
pub const LAUNCHER_PID_ENV: &str = "VTOL_LAUNCHER_PID";

/// How often the parent is checked.
const POLL: Duration = Duration::from_millis(200);

/// The process-wide stop flag, set by SIGINT and SIGTERM; the handler is installed on the
/// first call, with [`stop_when_launcher_is_gone`]. The error says why the handler could not
/// be installed.
pub fn stop_flag(process: &str) -> Result<Arc<AtomicBool>, String> {
    static FLAG: OnceLock<Result<Arc<AtomicBool>, String>> = OnceLock::new();
    FLAG.get_or_init(|| {
        let flag = Arc::new(AtomicBool::new(false));
        let f = flag.clone();
        ctrlc::set_handler(move || f.store(true, Ordering::SeqCst)).map_err(|e| e.to_string())?;
        stop_when_launcher_is_gone(process);
        Ok(flag)
    })
    .clone()
}

/// When this process was started by a launcher ([`LAUNCHER_PID_ENV`] is set), starts a
/// thread that raises SIGTERM once the parent is no longer that launcher. Call it after the
/// SIGTERM handler is installed. Does nothing without the variable (a process started by
/// hand), and says so when its value is not a process id.
pub fn stop_when_launcher_is_gone(process: &str) {
    let Ok(value) = std::env::var(LAUNCHER_PID_ENV) else {
        return;
    };
    let Ok(launcher) = value.trim().parse::<u32>() else {
        eprintln!("{process}: {LAUNCHER_PID_ENV}={value:?} is not a process id: the launcher is not watched");
        return;
    };
    let name = process.to_string();
    let spawned = std::thread::Builder::new().name("launcher-watch".into()).spawn(move || loop {
        let parent = std::os::unix::process::parent_id();
        if parent != launcher {
            eprintln!("{name}: the launcher (pid {launcher}) is gone (parent now {parent}): stopping");
            let _ = nix::sys::signal::raise(nix::sys::signal::Signal::SIGTERM);
            return;
        }
        std::thread::sleep(POLL);
    });
    if let Err(e) = spawned {
        eprintln!("{process}: cannot watch the launcher (pid {launcher}): {e}");
    }
}

/// How the launcher configures one bridge process of a session: ONE file (TOML, written into
/// the session's output directory, `plans/<process>.toml`) instead of a list of flags. The
/// bridge reads its own tables from `session_file`; the plan says what the launcher decided
/// over the file (name, transport, endpoints, pacing) and where the result goes.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProcessPlan {
    /// The process's name (its publisher name, e.g. "fcs").
    pub process: String,
    /// The session file.
    pub session_file: PathBuf,
    /// The session name (topics under `vtol/<session>/`), which may differ from the file's.
    pub session: String,
    /// The transport.
    pub transport: TransportKind,
    /// The pacing.
    pub pacing: Pacing,
    /// zenoh: endpoints to listen on.
    #[serde(default)]
    pub listen: Vec<String>,
    /// zenoh: endpoints to connect to.
    #[serde(default)]
    pub connect: Vec<String>,
    /// The recorder's MCAP file, instead of the file's `[recording] path`.
    #[serde(default)]
    pub recording_path: Option<PathBuf>,
    /// Where the process writes its [`ProcessResult`] at its end.
    #[serde(default)]
    pub result: Option<PathBuf>,
}

/// Why a plan or a result file could not be read or written.
#[derive(Debug, thiserror::Error)]
pub enum PlanError {
    /// The file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// Why.
        source: std::io::Error,
    },
    /// The file holds something else.
    #[error("{path}: {why}")]
    Format {
        /// The file.
        path: String,
        /// What is wrong.
        why: String,
    },
}

impl ProcessPlan {
    /// Writes the plan to `path` (TOML).
    pub fn write(&self, path: &Path) -> Result<(), PlanError> {
        let text = toml::to_string(self).map_err(|e| PlanError::Format { path: path.display().to_string(), why: e.to_string() })?;
        write_whole(path, text.as_bytes())
    }

    /// Reads a plan written by [`ProcessPlan::write`].
    pub fn read(path: &Path) -> Result<ProcessPlan, PlanError> {
        let text = vtol_messages::files::read_text(path)
            .map_err(|e| PlanError::Format { path: path.display().to_string(), why: e.to_string() })?;
        toml::from_str(&text).map_err(|e| PlanError::Format { path: path.display().to_string(), why: e.to_string() })
    }
}

/// What a process of a session reports at its end, for its launcher (`results/<process>.json`
/// in the session's output directory, or a thread's return value): whether it ended
/// cleanly, its report, and what it published.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ProcessResult {
    /// The process's name.
    pub process: String,
    /// Its run ended without an error.
    pub ok: bool,
    /// Its report (a paragraph), or its error.
    pub report: String,
    /// Messages it published, by topic (distinct sequence numbers, Health included).
    pub published: BTreeMap<String, u64>,
    /// The node's end: why it stopped (`steps`, `signal`, `wall_time`), after how many steps,
    /// and the digest of every state it published.
    #[serde(default)]
    pub node: Option<NodeEnd>,
    /// The recorder: why its recording is incomplete, one reason each (empty: whole).
    #[serde(default)]
    pub incomplete: Vec<String>,
}

/// The end of a node run, in its [`ProcessResult`].
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct NodeEnd {
    /// Why it stopped: `steps`, `signal` or `wall_time`.
    pub stop: String,
    /// Steps run.
    pub steps: u64,
    /// [`vtol_messages::Digest`] of every state published, hex.
    pub state_digest: String,
}

impl ProcessResult {
    /// Writes the result to `path` (JSON), whole or not at all: the launcher never reads
    /// half a file.
    pub fn write(&self, path: &Path) -> Result<(), PlanError> {
        let text =
            serde_json::to_string_pretty(self).map_err(|e| PlanError::Format { path: path.display().to_string(), why: e.to_string() })?;
        write_whole(path, text.as_bytes())
    }

    /// Reads a result written by [`ProcessResult::write`]; `None` if there is none (the
    /// process was killed, or never ran).
    pub fn read(path: &Path) -> Result<Option<ProcessResult>, PlanError> {
        let text = match std::fs::read_to_string(path) {
            Ok(t) => t,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(source) => return Err(PlanError::Io { path: path.display().to_string(), source }),
        };
        serde_json::from_str(&text).map(Some).map_err(|e| PlanError::Format { path: path.display().to_string(), why: e.to_string() })
    }
}

/// Writes `bytes` to a temporary file beside `path`, then renames it over `path`.
fn write_whole(path: &Path, bytes: &[u8]) -> Result<(), PlanError> {
    let io = |source| PlanError::Io { path: path.display().to_string(), source };
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    std::fs::write(&tmp, bytes).map_err(io)?;
    std::fs::rename(&tmp, path).map_err(io)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plans_and_results_round_trip_and_a_missing_result_is_none() {
        let dir = std::env::temp_dir().join(format!("ln-plan-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let plan = ProcessPlan {
            process: "fcs".into(),
            session_file: "/s/default.toml".into(),
            session: "ln-x".into(),
            transport: TransportKind::InProcess,
            pacing: Pacing::Lockstep,
            listen: vec!["tcp/127.0.0.1:8400".into()],
            connect: Vec::new(),
            recording_path: None,
            result: Some(dir.join("fcs.json")),
        };
        plan.write(&dir.join("fcs.toml")).unwrap();
        assert_eq!(ProcessPlan::read(&dir.join("fcs.toml")).unwrap(), plan);
        assert!(ProcessResult::read(&dir.join("fcs.json")).unwrap().is_none());
        let r = ProcessResult {
            process: "node".into(),
            ok: true,
            report: "ran".into(),
            published: [("vtol/ln-x/aircraft/state".to_string(), 7)].into(),
            node: Some(NodeEnd { stop: "steps".into(), steps: 6, state_digest: "00ff".into() }),
            incomplete: Vec::new(),
        };
        r.write(&dir.join("node.json")).unwrap();
        assert_eq!(ProcessResult::read(&dir.join("node.json")).unwrap(), Some(r));
        std::fs::write(dir.join("bad.json"), "{").unwrap();
        let e = ProcessResult::read(&dir.join("bad.json")).unwrap_err().to_string();
        assert!(e.contains("bad.json"), "{e}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
