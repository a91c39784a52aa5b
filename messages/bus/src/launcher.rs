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
//! process's [`ProcessPlan`] into the session's output directory, and each process writes its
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

/// How the launcher configures one process of a session: ONE file (TOML, written into the
/// session's output directory, `plans/<process>.toml`) instead of a list of flags. It holds
/// everything the process needs: its place in the session ([`PlanContext`]) and its own
/// options `O` (a bridge's `vtol_control::plan` type, the recorder's [`RecorderPlan`]); the
/// process never reads the session file.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProcessPlan<O> {
    /// The process's name (its publisher name, e.g. "fcs").
    pub process: String,
    /// Where the process writes its [`ProcessResult`] at its end.
    #[serde(default)]
    pub result: Option<PathBuf>,
    /// The session around it.
    pub context: PlanContext,
    /// Its own options.
    pub options: O,
}

/// What every process of a session shares: the session's name, its transport and this
/// process's endpoints on it, the pacing and step, and the aircraft (paths absolute).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanContext {
    /// The session name (topics under `vtol/<session>/`).
    pub session: String,
    /// The transport.
    pub transport: TransportKind,
    /// zenoh: endpoints to listen on.
    #[serde(default)]
    pub listen: Vec<String>,
    /// zenoh: endpoints to connect to.
    #[serde(default)]
    pub connect: Vec<String>,
    /// Receive-queue depth of every subscriber (none: the transport's default).
    #[serde(default)]
    pub queue_depth: Option<usize>,
    /// zenoh: the JSON5 configuration file every process loads.
    #[serde(default)]
    pub zenoh_config: Option<PathBuf>,
    /// The pacing.
    pub pacing: Pacing,
    /// Fixed step of the node, s.
    pub dt_s: f64,
    /// The aircraft file the node flies.
    pub aircraft: PathBuf,
    /// Parameter overrides `PATH=VALUE` of the aircraft file.
    #[serde(default)]
    pub set: Vec<String>,
    /// The processes of the session that run outside the launcher (`[processes.NAME]
    /// external = true`): a process that waits for their topics says so.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub outside: Vec<OutsideProcess>,
}

/// A bridge's place left empty for a process the launcher does not start (an FCS of one's
/// own, in any language: docs/sessions.md "An outside process"): its name, which it signs
/// and publishes under, and the topics the session expects from it.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutsideProcess {
    /// The process name (`fcs`): its publisher id and its credentials file.
    pub process: String,
    /// The topics it publishes (`vtol/<session>/control/demand`), as the session's plan of
    /// who publishes what ([`crate::auth::session_plan`]) gives them, Health aside.
    pub topics: Vec<String>,
}

impl OutsideProcess {
    /// The outside process `process` of `session`, with the topics the session's plan
    /// gives it (every standard topic it may publish on but `health`, `control/sim` and
    /// `control/ack`: the ones its readers wait for).
    pub fn new(session: &vtol_messages::Session, process: &str) -> OutsideProcess {
        use vtol_messages::topics as t;
        let topics = crate::auth::session_plan(&[])
            .into_iter()
            .filter(|(suffix, who)| {
                who.iter().any(|w| w == process) && ![t::HEALTH, t::SIM_CONTROL, t::SIM_CONTROL_ACK].contains(&suffix.as_str())
            })
            .map(|(suffix, _)| format!("{}/{}/{suffix}", t::ROOT, session.name()))
            .collect();
        OutsideProcess { process: process.to_string(), topics }
    }

    /// What a process waiting for it says: `waiting for an outside fcs on topic
    /// vtol/s/control/demand`.
    pub fn waiting_line(&self) -> String {
        let s = if self.topics.len() == 1 { "" } else { "s" };
        format!("waiting for an outside {} on topic{s} {}", self.process, self.topics.join(", "))
    }
}

/// The line a process waiting for the `outside` processes of its session says (none
/// without any): each one's [`OutsideProcess::waiting_line`], joined.
pub fn waiting_for_outside(outside: &[OutsideProcess]) -> Option<String> {
    (!outside.is_empty()).then(|| outside.iter().map(OutsideProcess::waiting_line).collect::<Vec<_>>().join("; "))
}

/// How a process that waits for an input says so: never silently. After [`WaitingNote::GRACE`]
/// without the input it is waiting (its Health says `Waiting`), and it says what it waits for
/// on its standard error every [`WaitingNote::EVERY`] until the input comes.
#[derive(Clone, Debug)]
pub struct WaitingNote {
    since: std::time::Instant,
    next: std::time::Instant,
    /// How many times it was said.
    pub said: u64,
}

impl WaitingNote {
    /// How long a process may wait for its first input before it says so (start-up: the
    /// other processes connect and trim within it).
    pub const GRACE: Duration = Duration::from_secs(2);
    /// How often it says so again.
    pub const EVERY: Duration = Duration::from_secs(5);

    /// Starts waiting now.
    pub fn new() -> WaitingNote {
        let now = std::time::Instant::now();
        WaitingNote { since: now, next: now + Self::GRACE, said: 0 }
    }

    /// True once the wait is longer than [`Self::GRACE`].
    pub fn is_waiting(&self) -> bool {
        self.since.elapsed() >= Self::GRACE
    }

    /// Writes `process: <line> (for N s)` on standard error when due.
    pub fn say_if_due(&mut self, process: &str, line: impl FnOnce() -> String) {
        let now = std::time::Instant::now();
        if now >= self.next {
            eprintln!("{process}: {} (for {:.0} s)", line(), now.duration_since(self.since).as_secs_f64());
            self.said += 1;
            self.next = now + Self::EVERY;
        }
    }
}

impl Default for WaitingNote {
    fn default() -> Self {
        Self::new()
    }
}

impl PlanContext {
    /// The bus configuration of this process: its endpoints, the session's queue depth and
    /// zenoh configuration file.
    pub fn transport_config(&self) -> crate::TransportConfig {
        crate::TransportConfig::new(self.transport, &self.listen, &self.connect, self.zenoh_config.clone(), self.queue_depth)
    }
}

/// `[recording]` of a session file: the MCAP recorder's options (docs/recording.md). Here,
/// with the launch protocol, because the session file (`vtol-node`) and the recorder
/// (`vtol-bridges`) both need the type and neither may depend on the other.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RecordingOptions {
    /// Record the session.
    pub enabled: bool,
    /// The MCAP file (relative to the session file; default `<output_dir>/<name>.mcap`).
    pub path: Option<PathBuf>,
    /// Longest time between two flushes (the current chunk closed and written out), s of
    /// wall-clock time: what a killed recorder can lose at most.
    pub flush_s: f64,
    /// Foxglove pose channels: one pose every n-th AircraftState step (0: none).
    pub pose_every: u64,
    /// Foxglove scene channel (the live viewer's 3-D scene, docs/viewer.md): one
    /// `SceneUpdate` every n-th AircraftState step (0: none).
    pub scene_every: u64,
    /// zstd level of the chunks (1 fastest; 0 = zstd's default, 3).
    pub zstd_level: u32,
    /// Receive-queue depth of the recorder's subscribers on zenoh and in-process (iceoryx2:
    /// the session's `[transport] queue_depth`, a property of the service every process shares).
    pub queue_depth: usize,
}

impl Default for RecordingOptions {
    fn default() -> Self {
        RecordingOptions { enabled: false, path: None, flush_s: 0.5, pose_every: 10, scene_every: 100, zstd_level: 1, queue_depth: 4096 }
    }
}

/// The recorder's own options: what it records into and what it writes into the file's
/// `session` metadata and attachments (the session file's path and text, for re-simulation;
/// the pilot script), and what it checks the file against at its end.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RecorderPlan {
    /// `[recording]`; `path` is the MCAP file (none: `<session name>.mcap`).
    pub recording: RecordingOptions,
    /// The session file.
    pub session_file: PathBuf,
    /// Its text.
    pub session_text: String,
    /// The session's simulated duration, s.
    pub duration_s: f64,
    /// The pilot script, attached to the recording.
    #[serde(default)]
    pub pilot_script: Option<PathBuf>,
    /// The node publishes AircraftState every n-th step: the gaps the recorder expects.
    pub state_every: u64,
}

/// `[viewer]` of a session file: the live Foxglove viewer bridge's options (docs/viewer.md).
/// Here, beside [`RecordingOptions`], for the same reason: the session file (`vtol-node`)
/// and the bridge (`vtol-bridges`) both need the type.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ViewerOptions {
    /// Run the viewer (off by default; `vtol run --view ADDR` turns it on).
    pub enabled: bool,
    /// `HOST:PORT` of the Foxglove WebSocket server (port 0: any free port).
    pub address: String,
    /// Publish rate to the clients, Hz of wall-clock time: the newest message of every
    /// channel at most this often.
    pub rate_hz: f64,
    /// Accept an address that is not loopback (the server has no authentication: anyone who
    /// reaches the port sees the session).
    pub allow_remote: bool,
    /// Most points of the flight-path trail (one per published frame).
    pub trail_points: usize,
}

/// The default viewer address: loopback, Foxglove's usual port.
pub const DEFAULT_VIEWER_ADDRESS: &str = "127.0.0.1:8765";

/// Bounds of `[viewer] rate_hz`.
pub const VIEWER_RATE_HZ: std::ops::RangeInclusive<f64> = 0.1..=1000.0;

/// Bounds of `[viewer] trail_points`.
pub const VIEWER_TRAIL_POINTS: std::ops::RangeInclusive<usize> = 2..=100_000;

impl Default for ViewerOptions {
    fn default() -> Self {
        ViewerOptions { enabled: false, address: DEFAULT_VIEWER_ADDRESS.into(), rate_hz: 30.0, allow_remote: false, trail_points: 3000 }
    }
}

impl ViewerOptions {
    /// The socket address, checked: a `HOST:PORT` with an IP address, loopback unless
    /// `allow_remote`. Returns (key, why) of what is wrong.
    pub fn socket_address(&self) -> Result<std::net::SocketAddr, (&'static str, String)> {
        let addr: std::net::SocketAddr = self
            .address
            .parse()
            .map_err(|_| ("address", format!("{:?} is not IP:PORT (e.g. \"{DEFAULT_VIEWER_ADDRESS}\")", self.address)))?;
        if !addr.ip().is_loopback() && !self.allow_remote {
            return Err((
                "address",
                format!("{addr} is not a loopback address: the viewer has no authentication; set `allow_remote = true` to serve it anyway"),
            ));
        }
        Ok(addr)
    }

    /// Checks every key: (key, why) of the first that is wrong.
    pub fn check(&self) -> Result<(), (&'static str, String)> {
        self.socket_address()?;
        if !VIEWER_RATE_HZ.contains(&self.rate_hz) {
            return Err(("rate_hz", format!("{} is outside [{}, {}] Hz", self.rate_hz, VIEWER_RATE_HZ.start(), VIEWER_RATE_HZ.end())));
        }
        if !VIEWER_TRAIL_POINTS.contains(&self.trail_points) {
            return Err((
                "trail_points",
                format!("{} is outside [{}, {}]", self.trail_points, VIEWER_TRAIL_POINTS.start(), VIEWER_TRAIL_POINTS.end()),
            ));
        }
        Ok(())
    }
}

/// The viewer's own options (`[viewer]`).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ViewerPlan {
    /// `[viewer]`.
    pub viewer: ViewerOptions,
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

impl<O: serde::Serialize + serde::de::DeserializeOwned> ProcessPlan<O> {
    /// Writes the plan to `path` (TOML).
    pub fn write(&self, path: &Path) -> Result<(), PlanError> {
        let text = toml::to_string(self).map_err(|e| PlanError::Format { path: path.display().to_string(), why: e.to_string() })?;
        write_whole(path, text.as_bytes())
    }

    /// Reads a plan written by [`ProcessPlan::write`].
    pub fn read(path: &Path) -> Result<ProcessPlan<O>, PlanError> {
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
    fn an_outside_process_is_expected_on_the_topics_the_session_plan_gives_it() {
        let s = vtol_messages::Session::new("out-x").unwrap();
        let fcs = OutsideProcess::new(&s, "fcs");
        assert_eq!(fcs.topics, ["vtol/out-x/control/demand"]);
        assert_eq!(fcs.waiting_line(), "waiting for an outside fcs on topic vtol/out-x/control/demand");
        let act = OutsideProcess::new(&s, "actuators");
        assert_eq!(act.topics, ["vtol/out-x/effector/command", "vtol/out-x/effector/status"]);
        assert!(OutsideProcess::new(&s, "pilot").topics == ["vtol/out-x/pilot/input"]);
        assert_eq!(waiting_for_outside(&[]), None);
        assert_eq!(waiting_for_outside(&[fcs.clone(), fcs]).unwrap().matches("; ").count(), 1);
    }

    #[test]
    fn plans_and_results_round_trip_and_a_missing_result_is_none() {
        let dir = std::env::temp_dir().join(format!("ln-plan-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let plan = ProcessPlan {
            process: "recorder".into(),
            result: Some(dir.join("recorder.json")),
            context: PlanContext {
                session: "ln-x".into(),
                transport: TransportKind::InProcess,
                listen: vec!["tcp/127.0.0.1:8400".into()],
                connect: Vec::new(),
                queue_depth: Some(64),
                zenoh_config: None,
                pacing: Pacing::Lockstep,
                dt_s: 1e-3,
                aircraft: "/a/quadrotor.toml".into(),
                set: vec!["mass.kg=2".into()],
                outside: Vec::new(),
            },
            options: RecorderPlan { session_text: "name = \"x\"\n".into(), state_every: 1, ..Default::default() },
        };
        plan.write(&dir.join("fcs.toml")).unwrap();
        assert_eq!(ProcessPlan::<RecorderPlan>::read(&dir.join("fcs.toml")).unwrap(), plan);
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
