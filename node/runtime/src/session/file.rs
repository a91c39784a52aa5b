//! The session file (TOML, `sessions/*.toml`): the aircraft, the initial flight condition,
//! the transport, the pacing, the processes and their options, the pilot script, the
//! recording and the CPU placement of one ESSENCE session. The launcher reads it, checks it
//! (and the pilot script and the aircraft file it names) before any process starts, and
//! hands each process what it needs in its plan ([`super::plan`]): no bridge reads it.
//!
//! ```toml
//! name = "default"                      # topics under vtol/<name>/
//! aircraft = "../aircraft/lift_cruise.toml"
//! duration_s = 30.0
//! dt_s = 0.001
//! pacing = "lockstep"                   # lockstep | realtime | free
//! [initial]
//! airspeed_m_s = 0.0
//! altitude_m = 50.0
//! # on_ground = true                   # start at rest on the gear (needs a ground)
//! [environment]                         # optional: gravity and a ground plane
//! # gravity_m_s2 = 9.80665
//! # ground_height_m = 0.0
//! [transport]
//! kind = "iceoryx2"                     # iceoryx2 | zenoh | in_process
//! [cpu]
//! placement = "one_core"                # one_core (default) | unpinned
//! [pilot]
//! script = "default_pilot.toml"
//! [fcs.laws]
//! pitch = "acah"
//! # [fcs]                             # or a controller flies a waypoint file
//! # controller = "lqr"                # jpi | djpi | lqr | mpc | lmi
//! # waypoints = "../waypoints/lift_cruise_box.toml"
//! [schedule]                            # optional: FCS and allocation scheduled on airspeed
//! airspeeds_m_s = [0, 10, 20, 30, 40]   # trimmed level at the initial altitude at start
//! interpolation = "linear"
//! [processes.allocation]
//! restart = true
//! ```
//!
//! Relative paths are taken relative to the session file.

use std::path::{Path, PathBuf};

use serde::Deserialize;
pub use vtol_bus::launcher::{RecordingOptions, ViewerOptions};
use vtol_bus::TransportKind;
use vtol_dynamics::limits;
use vtol_messages::{Failsafe, Pacing};

use super::error::SessionError;
use super::lines::line_of_key;
use vtol_control::actuators::ActuatorOptions;
use vtol_control::allocation::AllocationOptions;
use vtol_control::fcs::FcsOptions;
use vtol_control::pilot::{PilotOptions, PilotSource};
use vtol_control::plan::CockpitOptions;
use vtol_control::schedule::ScheduleOptions;

/// The flight condition the node trims at and the session starts from.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct InitialFlight {
    /// True airspeed, m/s.
    pub airspeed_m_s: f64,
    /// Climb rate, m/s.
    pub climb_rate_m_s: f64,
    /// Altitude, m.
    pub altitude_m: f64,
    /// Start at rest on the ground (`[environment] ground_height_m` and gear in the
    /// aircraft file) instead of trimming at the condition above.
    pub on_ground: bool,
}

impl InitialFlight {
    /// The node's initial trim condition for this (level, no turn or sideslip).
    pub fn condition(&self) -> crate::config::InitialCondition {
        crate::config::InitialCondition {
            airspeed_m_s: self.airspeed_m_s,
            climb_rate_m_s: self.climb_rate_m_s,
            altitude_m: self.altitude_m,
            on_ground: self.on_ground,
            ..Default::default()
        }
    }
}

impl Default for InitialFlight {
    fn default() -> Self {
        InitialFlight { airspeed_m_s: 0.0, climb_rate_m_s: 0.0, altitude_m: 50.0, on_ground: false }
    }
}

/// The transport, as `replay` and `resim` name it.
pub use vtol_bus::TransportKind as TransportName;

/// `[transport]`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SessionTransport {
    /// Which transport.
    pub kind: TransportKind,
    /// zenoh: process i of the session listens on `tcp/127.0.0.1:(base_port + i)` and
    /// connects to all the others (a full mesh).
    pub base_port: u16,
    /// Receive-queue depth of every subscriber (iceoryx2: every process must agree).
    pub queue_depth: Option<usize>,
    /// zenoh: the IP address the launcher's monitor and every process without its own
    /// `[processes.NAME] host` listen on (default 127.0.0.1). A session across machines
    /// gives each process the address of its machine ([`Session::listen_host`]).
    pub host: Option<String>,
    /// zenoh: a JSON5 configuration file every process loads (e.g. TLS); required once an
    /// address is not loopback, so that leaving the machine is always written down.
    pub zenoh_config: Option<PathBuf>,
}

impl Default for SessionTransport {
    fn default() -> Self {
        SessionTransport { kind: TransportKind::Iceoryx2, base_port: 7600, queue_depth: None, host: None, zenoh_config: None }
    }
}

/// Where the processes run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
#[value(rename_all = "snake_case")]
pub enum Placement {
    /// Every loop process pinned to `core`: a lockstep ring is about four times faster
    /// with every hop on one core here (DESIGN.md "Transports": a wake-up across cores
    /// costs tens of microseconds on this VM).
    #[default]
    OneCore,
    /// Left to the scheduler.
    Unpinned,
}

/// `[cpu]`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CpuPlacement {
    /// Placement policy.
    pub placement: Placement,
    /// The core of `one_core`.
    pub core: usize,
}

/// `[node]`: the node's own options (as `vtol node` flags).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NodeOptions {
    /// Failsafe when commands stop.
    pub failsafe: Failsafe,
    /// Valid commands older than this start the failsafe, s.
    pub command_timeout_s: f64,
    /// Publish AircraftState every n-th step.
    pub state_every: u64,
    /// Publish Loads every n-th step (0: never).
    pub loads_every: u64,
    /// The model the node steps: `nonlinear` or `linear` (its linear models scheduled on
    /// airspeed, [`crate::linear`]).
    pub plant: crate::linear::Plant,
    /// The linear plant's trim airspeeds, m/s, strictly increasing (empty: the initial
    /// airspeed alone), at the initial altitude.
    pub linear_airspeeds_m_s: Vec<f64>,
}

impl Default for NodeOptions {
    fn default() -> Self {
        NodeOptions {
            failsafe: Failsafe::Trim,
            command_timeout_s: 0.5,
            state_every: 1,
            loads_every: 10,
            plant: crate::linear::Plant::Nonlinear,
            linear_airspeeds_m_s: Vec::new(),
        }
    }
}

/// `[processes.NAME]`: how the launcher runs one process.
#[derive(Clone, Debug, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ProcessOptions {
    /// Run it (a disabled bridge's topic must then come from elsewhere).
    pub enabled: bool,
    /// Leave its place to an outside process (a bridge only): the launcher does not start
    /// it but keeps its zenoh port, its credentials file and its topics for the process that
    /// takes its place, and the processes that wait for those topics say so
    /// (docs/sessions.md, "An outside process").
    pub external: bool,
    /// Restart it when it exits before the end of the session.
    pub restart: bool,
    /// Pin it to this core instead of the `[cpu]` placement.
    pub cpu: Option<usize>,
    /// zenoh: the IP address it listens on and the others connect to, instead of
    /// `[transport] host` (its machine's address in a session across machines).
    pub host: Option<String>,
    /// A command the launcher runs it through, its own command line appended: e.g.
    /// `["ip", "netns", "exec", "sim"]` (another network namespace) or
    /// `["ssh", "-tt", "rig2", "--"]` (another machine with the same paths).
    pub wrap: Vec<String>,
}

impl Default for ProcessOptions {
    fn default() -> Self {
        ProcessOptions { enabled: true, external: false, restart: false, cpu: None, host: None, wrap: Vec::new() }
    }
}

/// `[processes]`.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Processes {
    /// The flight-dynamics node.
    pub node: ProcessOptions,
    /// The pilot bridge.
    pub pilot: ProcessOptions,
    /// The flight control laws.
    pub fcs: ProcessOptions,
    /// The control allocation.
    pub allocation: ProcessOptions,
    /// The actuator models.
    pub actuators: ProcessOptions,
    /// The MCAP recorder (runs when `[recording] enabled`).
    pub recorder: ProcessOptions,
    /// The browser cockpit page (runs when `[cockpit] address` is set).
    pub cockpit: ProcessOptions,
    /// The live Foxglove viewer (runs when `[viewer] enabled`).
    pub viewer: ProcessOptions,
}

/// `[supervision]`: how `vtol run` watches the session.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Supervision {
    /// Longest wait for every process to report Health at start-up, s.
    pub connect_timeout_s: f64,
    /// Most restarts of one process.
    pub max_restarts: u32,
    /// Progress line period, s (wall clock).
    pub progress_s: f64,
    /// Longest wall-clock time of the whole session after start-up, s (0: 10 × duration
    /// at realtime, 600 s otherwise).
    pub max_wall_s: f64,
}

impl Default for Supervision {
    fn default() -> Self {
        Supervision { connect_timeout_s: 60.0, max_restarts: 3, progress_s: 1.0, max_wall_s: 0.0 }
    }
}

/// iceoryx2 receive-queue depth of a recorded session without `[transport] queue_depth`.
pub const RECORDED_QUEUE_DEPTH: usize = 1024;

/// A whole session file.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SessionFile {
    /// Session name: topics under `vtol/<name>/` (1 to 64 of `[A-Za-z0-9_-]`).
    pub name: String,
    /// The aircraft file.
    pub aircraft: PathBuf,
    /// Parameter overrides of the aircraft file, `PATH=VALUE`.
    #[serde(default)]
    pub set: Vec<String>,
    /// Simulated duration, s.
    pub duration_s: f64,
    /// Fixed step, s.
    #[serde(default = "default_dt")]
    pub dt_s: f64,
    /// Pacing.
    #[serde(default = "lockstep")]
    pub pacing: Pacing,
    /// Realtime pacing: wall-clock speed factor (2 = twice as fast as real time).
    #[serde(default = "one")]
    pub realtime_factor: f64,
    /// Initial flight condition.
    #[serde(default)]
    pub initial: InitialFlight,
    /// Gravity and the ground plane (default: standard gravity, free air).
    #[serde(default)]
    pub environment: crate::config::EnvironmentConfig,
    /// Transport.
    #[serde(default)]
    pub transport: SessionTransport,
    /// CPU placement.
    #[serde(default)]
    pub cpu: CpuPlacement,
    /// The processes.
    #[serde(default)]
    pub processes: Processes,
    /// Supervision.
    #[serde(default)]
    pub supervision: Supervision,
    /// Node options.
    #[serde(default)]
    pub node: NodeOptions,
    /// Pilot options.
    #[serde(default)]
    pub pilot: PilotOptions,
    /// FCS options.
    #[serde(default)]
    pub fcs: FcsOptions,
    /// Allocation options.
    #[serde(default)]
    pub allocation: AllocationOptions,
    /// The FCS designs and allocators scheduled on airspeed (none: one design at the
    /// node's trim point).
    #[serde(default)]
    pub schedule: Option<ScheduleOptions>,
    /// Actuator options.
    #[serde(default)]
    pub actuators: ActuatorOptions,
    /// Recording.
    #[serde(default)]
    pub recording: RecordingOptions,
    /// The browser cockpit page.
    #[serde(default)]
    pub cockpit: CockpitOptions,
    /// The live Foxglove viewer.
    #[serde(default)]
    pub viewer: ViewerOptions,
    /// Flight-envelope bands the monitor checks (none by default).
    #[serde(default)]
    pub bands: super::monitor::Bands,
}

impl SessionFile {
    /// The linear plant's grid: `[node] linear_airspeeds_m_s`, or else the `[schedule]` grid the
    /// FCS and the allocation are designed on (one envelope grid for the whole loop).
    pub fn linear_airspeeds(&self) -> Vec<f64> {
        match (&self.node.linear_airspeeds_m_s, &self.schedule) {
            (own, Some(s)) if own.is_empty() => s.airspeeds_m_s.clone(),
            (own, _) => own.clone(),
        }
    }
}

impl SessionFile {
    /// What recording implies for the rest of the session (called on load, and by whoever
    /// turns recording on afterwards, e.g. `vtol run --record`): an iceoryx2 session without
    /// `[transport] queue_depth` gets [`RECORDED_QUEUE_DEPTH`]. The recorder drains every
    /// topic from its own process: at 1 kHz a 64-message iceoryx2 queue overflows on a loaded
    /// machine (BENCHMARKS.md, Recorder), and the depth is a property of the topic every
    /// process shares.
    pub fn apply_recording_defaults(&mut self) {
        if self.recording.enabled && self.transport.kind == TransportKind::Iceoryx2 && self.transport.queue_depth.is_none() {
            self.transport.queue_depth = Some(RECORDED_QUEUE_DEPTH);
        }
    }
}

fn default_dt() -> f64 {
    1e-3
}

fn lockstep() -> Pacing {
    Pacing::Lockstep
}

fn one() -> f64 {
    1.0
}

/// A session file as loaded: where it is, its text, and its content.
#[derive(Clone, Debug)]
pub struct Session {
    /// The file.
    pub path: PathBuf,
    /// Its text (recordings store it).
    pub text: String,
    /// Its content, relative paths resolved against the file's directory.
    pub file: SessionFile,
}

/// Most ports of a zenoh session's mesh: its eight processes (the node, four bridges, the
/// recorder, the cockpit, the viewer) and the monitor.
pub const MESH_PORTS: u16 = 9;

/// `--base-port` as text: a port number that passes [`check_base_port`].
pub fn parse_base_port(text: &str) -> Result<u16, String> {
    let port: u16 = text.parse().map_err(|e| format!("{e}"))?;
    check_base_port(port).map(|()| port)
}

/// A zenoh `base_port` whose mesh (`base_port` to `base_port + MESH_PORTS - 1`) lies within
/// the unprivileged ports; else why not. Also for a `--base-port` flag.
pub fn check_base_port(port: u16) -> Result<(), String> {
    let last = u32::from(port) + u32::from(MESH_PORTS) - 1;
    if port < 1024 {
        Err(format!("{port} is a privileged port; use 1024 or above"))
    } else if last > u32::from(u16::MAX) {
        Err(format!(
            "{port}: the session's {MESH_PORTS} processes listen on {port} to {last}, beyond port 65535; use at most {}",
            u16::MAX - MESH_PORTS + 1
        ))
    } else {
        Ok(())
    }
}

/// Resolves `p` against `dir` unless it is absolute.
pub fn resolve(dir: &Path, p: &Path) -> PathBuf {
    if p.is_absolute() {
        p.to_path_buf()
    } else {
        dir.join(p)
    }
}

impl Session {
    /// Reads and checks a session file: TOML syntax and types (with the line of the
    /// problem), then values (positive durations, a valid name, laws allowed on their axes).
    /// Does not read the files it names: `vtol check` and `vtol run` do, before a process starts.
    pub fn load(path: &Path) -> Result<Session, SessionError> {
        let text = vtol_messages::files::read_text(path).map_err(|e| SessionError::Read { path: path.to_path_buf(), source: e })?;
        Session::parse(&text, path)
    }

    /// [`Session::load`] from text (`path` names it in errors and anchors relative paths).
    pub fn parse(text: &str, path: &Path) -> Result<Session, SessionError> {
        let name = path.display().to_string();
        let mut file: SessionFile = vtol_dynamics::toml_located::from_str(text).map_err(|e| SessionError::File {
            path: name.clone(),
            line: e.line(text).unwrap_or(0),
            why: e.describe(),
        })?;
        let err = |table: &str, key: &str, why: String| SessionError::File {
            path: name.clone(),
            line: line_of_key(text, table, key),
            why: if table.is_empty() { format!("{key}: {why}") } else { format!("{table}.{key}: {why}") },
        };
        if vtol_messages::Session::new(&file.name).is_err() {
            return Err(err(
                "",
                "name",
                format!(
                    "\"{}\" must be 1 to 64 characters of [A-Za-z0-9_-]",
                    limits::truncate_quoted(&file.name, limits::MAX_QUOTED_CHARS)
                ),
            ));
        }
        // The key is named again by `err`, with the line: the range error says the value.
        let range = |table: &str, key: &str, r: &limits::Range, v: f64| {
            r.check("", v).map(drop).map_err(|e| {
                err(table, key, format!("{} is outside [{}, {}]{}", limits::show(v), limits::show(e.min), limits::show(e.max), e.unit))
            })
        };
        range("", "duration_s", &limits::TIMEOUT_S, file.duration_s)?;
        range("", "dt_s", &limits::DT_S, file.dt_s)?;
        limits::step_count("", file.duration_s, file.dt_s).map_err(|e| {
            err(
                "",
                "duration_s",
                format!(
                    "{} s at dt_s = {} s is {} steps, more than {}",
                    limits::show(file.duration_s),
                    limits::show(file.dt_s),
                    limits::show(e.value),
                    limits::MAX_STEPS
                ),
            )
        })?;
        range("", "realtime_factor", &limits::REALTIME_FACTOR, file.realtime_factor)?;
        let i = file.initial;
        range("initial", "airspeed_m_s", &limits::AIRSPEED_M_S, i.airspeed_m_s)?;
        range("initial", "climb_rate_m_s", &limits::CLIMB_RATE_M_S, i.climb_rate_m_s)?;
        range("initial", "altitude_m", &limits::ALTITUDE_M, i.altitude_m)?;
        if let Some(h) = file.environment.ground_height_m {
            range("environment", "ground_height_m", &limits::ALTITUDE_M, h)?;
        }
        if i.on_ground && file.environment.ground_height_m.is_none() {
            return Err(err("initial", "on_ground", "needs a ground: set [environment] ground_height_m".to_string()));
        }
        let depth = |table: &str, d: usize| {
            if (1..=limits::MAX_QUEUE_DEPTH).contains(&d) {
                Ok(())
            } else {
                Err(err(table, "queue_depth", format!("{d} is outside [1, {}]", limits::MAX_QUEUE_DEPTH)))
            }
        };
        if let Some(d) = file.transport.queue_depth {
            depth("transport", d)?;
        }
        if file.transport.kind == TransportKind::Zenoh {
            let port = file.transport.base_port;
            check_base_port(port).map_err(|why| err("transport", "base_port", why))?;
        }
        check_hosts(&file).map_err(|(table, key, why)| err(&table, key, why))?;
        range("recording", "flush_s", &limits::TIMEOUT_S, file.recording.flush_s)?;
        depth("recording", file.recording.queue_depth)?;
        file.viewer.check().map_err(|(key, why)| err("viewer", key, why))?;
        range("node", "command_timeout_s", &limits::TIMEOUT_S, file.node.command_timeout_s)?;
        if file.node.state_every == 0 {
            return Err(err("node", "state_every", "must be at least 1".into()));
        }
        if file.node.plant == crate::linear::Plant::Linear {
            crate::linear::check_grid(&file.node.linear_airspeeds_m_s).map_err(|e| err("node", "linear_airspeeds_m_s", e.to_string()))?;
            if i.on_ground || file.environment.ground_height_m.is_some() {
                return Err(err("node", "plant", "the linear plant takes no ground (gear contact is not a linear model)".into()));
            }
        }
        file.fcs.laws.check().map_err(|(key, why)| err("fcs.laws", key, why))?;
        file.fcs.scaling.check().map_err(|(key, why)| err("fcs.scaling", key, why))?;
        file.allocation.check().map_err(|(key, why)| err("allocation", key, why))?;
        file.bands.check().map_err(|(key, why)| err("bands", key, why))?;
        if let Some(s) = &file.schedule {
            s.check().map_err(|(key, why)| err("schedule", key, why))?;
        }
        let s = file.supervision;
        range("supervision", "connect_timeout_s", &limits::TIMEOUT_S, s.connect_timeout_s)?;
        range("supervision", "progress_s", &limits::TIMEOUT_S, s.progress_s)?;
        if s.max_wall_s != 0.0 {
            // 0: no limit.
            range("supervision", "max_wall_s", &limits::TIMEOUT_S, s.max_wall_s)?;
        }
        file.cockpit.socket_address().map_err(|(key, why)| err("cockpit", key, why))?;
        match (&file.fcs.controller, &file.fcs.waypoints) {
            (Some(_), None) => {
                return Err(err("fcs", "controller", "needs the waypoint file it flies: [fcs] waypoints = \"FILE.toml\"".into()))
            }
            (None, Some(_)) => {
                return Err(err(
                    "fcs",
                    "waypoints",
                    "needs the controller that flies them: [fcs] controller = \"lqr\" (jpi, djpi, lqr, mpc or lmi)".into(),
                ))
            }
            _ => {}
        }
        // A controller flies the session: the pilot, if any, is not listened to.
        if file.pilot.input == PilotSource::Script && file.pilot.script.is_none() && file.fcs.controller.is_none() {
            return Err(err("pilot", "script", "a pilot script is required when input = \"script\"".into()));
        }
        if let Some(why) = interactive_pacing(&file) {
            // Named on the `pacing` line when the file has one, else on the pilot's `input`.
            let line = match line_of_key(text, "", "pacing") {
                0 => line_of_key(text, "pilot", "input"),
                l => l,
            };
            return Err(SessionError::File { path: name, line, why });
        }
        file.apply_recording_defaults();
        let dir = path.parent().unwrap_or(Path::new("."));
        file.aircraft = resolve(dir, &file.aircraft);
        if let Some(p) = &file.fcs.waypoints {
            file.fcs.waypoints = Some(resolve(dir, p));
        }
        if let Some(p) = &file.pilot.script {
            file.pilot.script = Some(resolve(dir, p));
        }
        if let Some(p) = &file.recording.path {
            file.recording.path = Some(resolve(dir, p));
        }
        if let Some(p) = &file.transport.zenoh_config {
            file.transport.zenoh_config = Some(resolve(dir, p));
        }
        Ok(Session { path: path.to_path_buf(), text: text.to_string(), file })
    }

    /// The number of steps of the session (at most [`limits::MAX_STEPS`]: checked on load).
    pub fn steps(&self) -> u64 {
        limits::step_count("duration_s", self.file.duration_s, self.file.dt_s).unwrap_or(limits::MAX_STEPS)
    }

    /// The options of process `name` ("node", "pilot", "fcs", "allocation", "actuators",
    /// "recorder", "cockpit", "viewer"). The pilot bridge does not run when the cockpit page pilots,
    /// the cockpit only with an address.
    pub fn process(&self, name: &str) -> Option<ProcessOptions> {
        let p = &self.file.processes;
        Some(match name {
            "node" => p.node.clone(),
            "pilot" => ProcessOptions { enabled: p.pilot.enabled && self.file.pilot.input != PilotSource::Cockpit, ..p.pilot.clone() },
            "cockpit" => ProcessOptions { enabled: p.cockpit.enabled && self.file.cockpit.address.is_some(), ..p.cockpit.clone() },
            "fcs" => p.fcs.clone(),
            "allocation" => p.allocation.clone(),
            "actuators" => p.actuators.clone(),
            "recorder" => ProcessOptions { enabled: p.recorder.enabled && self.file.recording.enabled, ..p.recorder.clone() },
            "viewer" => ProcessOptions { enabled: p.viewer.enabled && self.file.viewer.enabled, ..p.viewer.clone() },
            _ => return None,
        })
    }

    /// The address process `name` listens on over zenoh: its `[processes.NAME] host`, else
    /// `[transport] host`, else loopback. `"monitor"` is the launcher's own monitor.
    pub fn listen_host(&self, name: &str) -> String {
        self.process(name).and_then(|p| p.host).or_else(|| self.file.transport.host.clone()).unwrap_or_else(|| "127.0.0.1".to_string())
    }
}

/// Why the pilot's input cannot be flown at the session's pacing, if it cannot: a person
/// at a keyboard or a game controller flies in real time, and a lockstep or free-running loop
/// would either wait for nobody or run past the pilot.
pub fn interactive_pacing(file: &SessionFile) -> Option<String> {
    let input = match file.pilot.input {
        PilotSource::Script => return None,
        PilotSource::Keyboard => "keyboard",
        PilotSource::Gamepad => "gamepad",
        PilotSource::Cockpit => "cockpit",
    };
    (file.pacing != Pacing::Realtime).then(|| {
        format!(
            "pacing = \"{}\" cannot be flown with pilot.input = \"{input}\": a person flies in real time; set pacing = \"realtime\" (or run with --pacing realtime)",
            file.pacing.name()
        )
    })
}

/// Every host is an IP address, and one that is not loopback needs a zenoh configuration
/// file: (table, key, why) of the first that is not so.
fn check_hosts(file: &SessionFile) -> Result<(), (String, &'static str, String)> {
    let p = &file.processes;
    let named = [
        ("node", &p.node),
        ("pilot", &p.pilot),
        ("fcs", &p.fcs),
        ("allocation", &p.allocation),
        ("actuators", &p.actuators),
        ("recorder", &p.recorder),
        ("cockpit", &p.cockpit),
        ("viewer", &p.viewer),
    ];
    let hosts = std::iter::once(("transport".to_string(), &file.transport.host))
        .chain(named.iter().map(|(n, o)| (format!("processes.{n}"), &o.host)));
    for (table, host) in hosts {
        let Some(host) = host else { continue };
        let ip: std::net::IpAddr =
            host.parse().map_err(|_| (table.clone(), "host", format!("{host:?} is not an IP address (e.g. \"10.0.0.2\")")))?;
        if file.transport.kind != TransportKind::Zenoh {
            return Err((table, "host", format!("only a zenoh session has hosts (transport.kind is {})", file.transport.kind.name())));
        }
        if !ip.is_loopback() && file.transport.zenoh_config.is_none() {
            return Err((
                table,
                "host",
                format!("{host} is not loopback: a session that leaves the machine names a zenoh configuration file in transport.zenoh_config (e.g. sessions/zenoh_across_hosts.json5)"),
            ));
        }
    }
    for (n, o) in named {
        if o.wrap.first().is_some_and(|c| c.is_empty()) {
            return Err((format!("processes.{n}"), "wrap", "the command must not be empty".into()));
        }
        let table = format!("processes.{n}");
        if o.external {
            if matches!(n, "node" | "recorder") {
                return Err((table, "external", format!("only a bridge's place can be left to an outside process, not the {n}'s")));
            }
            if !o.enabled {
                return Err((
                    table,
                    "external",
                    "an outside process takes the place of an enabled bridge: remove `enabled = false`".into(),
                ));
            }
            if file.transport.kind == TransportKind::InProcess {
                return Err((
                    table,
                    "external",
                    "an outside process cannot join threads of the launcher: use transport.kind = \"zenoh\" (or \"iceoryx2\")".into(),
                ));
            }
            if o.restart || !o.wrap.is_empty() {
                return Err((
                    table,
                    "external",
                    "the launcher does not start an outside process: `restart` and `wrap` do not apply".into(),
                ));
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const MINIMAL: &str = "name = \"t\"\naircraft = \"a.toml\"\nduration_s = 2.0\n[pilot]\nscript = \"p.toml\"\n";

    #[test]
    fn minimal_session_gets_defaults_and_resolved_paths() {
        let s = Session::parse(MINIMAL, Path::new("/x/sessions/s.toml")).unwrap();
        assert_eq!(s.file.dt_s, 1e-3);
        assert_eq!(s.steps(), 2000);
        assert_eq!(s.file.pacing, Pacing::Lockstep);
        assert_eq!(s.file.cpu.placement, Placement::OneCore);
        assert_eq!(s.file.aircraft, Path::new("/x/sessions/a.toml"));
        assert_eq!(s.file.pilot.script.as_deref(), Some(Path::new("/x/sessions/p.toml")));
        assert!(s.process("node").unwrap().enabled);
        assert!(!s.process("recorder").unwrap().enabled);
    }

    /// Each text is refused at its line with a message containing the needle.
    fn assert_errors(cases: &[(String, usize, &str)]) {
        for (text, line, needle) in cases {
            let e = Session::parse(text, Path::new("s.toml")).unwrap_err().to_string();
            assert!(e.starts_with(&format!("s.toml:{line}:")), "{e}");
            assert!(e.contains(needle), "{e}");
        }
    }

    #[test]
    fn only_an_enabled_bridge_on_a_bus_of_processes_can_be_left_to_an_outside_process() {
        let zenoh = "[transport]\nkind = \"zenoh\"\n";
        let ok = Session::parse(&format!("{MINIMAL}{zenoh}[processes.fcs]\nexternal = true\n"), Path::new("/x/s.toml")).unwrap();
        assert!(ok.process("fcs").unwrap().external);
        assert!(!Session::parse(MINIMAL, Path::new("/x/s.toml")).unwrap().process("fcs").unwrap().external);
        let cases = [
            (format!("{MINIMAL}{zenoh}[processes.node]\nexternal = true\n"), "not the node's"),
            (format!("{MINIMAL}{zenoh}[processes.recorder]\nexternal = true\n"), "not the recorder's"),
            (format!("{MINIMAL}{zenoh}[processes.fcs]\nexternal = true\nenabled = false\n"), "remove `enabled = false`"),
            (format!("{MINIMAL}[transport]\nkind = \"in_process\"\n[processes.fcs]\nexternal = true\n"), "cannot join threads"),
            (format!("{MINIMAL}{zenoh}[processes.fcs]\nexternal = true\nrestart = true\n"), "does not start an outside process"),
        ];
        for (text, why) in cases {
            let e = Session::parse(&text, Path::new("/x/s.toml")).unwrap_err().to_string();
            assert!(e.contains("external") && e.contains(why), "{e}");
        }
    }

    #[test]
    fn hosts_place_processes_and_leaving_loopback_needs_a_zenoh_config() {
        let zenoh = format!("{MINIMAL}[transport]\nkind = \"zenoh\"\nhost = \"10.0.0.2\"\nzenoh_config = \"z.json5\"\n");
        let split = format!("{zenoh}[processes.node]\nhost = \"10.0.0.1\"\nwrap = [\"ip\", \"netns\", \"exec\", \"a\"]\n");
        let s = Session::parse(&split, Path::new("/x/s.toml")).unwrap();
        assert_eq!(s.listen_host("node"), "10.0.0.1");
        assert_eq!(s.listen_host("fcs"), "10.0.0.2");
        assert_eq!(s.listen_host("monitor"), "10.0.0.2");
        assert_eq!(s.file.transport.zenoh_config.as_deref(), Some(Path::new("/x/z.json5")));
        assert_eq!(s.process("node").unwrap().wrap, ["ip", "netns", "exec", "a"]);
        assert_eq!(Session::parse(MINIMAL, Path::new("s.toml")).unwrap().listen_host("node"), "127.0.0.1");
        let cases = [
            (zenoh.replace("zenoh_config = \"z.json5\"\n", ""), 8, "transport.host: 10.0.0.2 is not loopback"),
            (split.replace("\"10.0.0.1\"", "\"rig1\""), 11, "processes.node.host: \"rig1\" is not an IP address"),
            (split.replace("\"ip\", \"netns\", \"exec\", \"a\"", "\"\""), 12, "processes.node.wrap: the command must not be empty"),
            (format!("{MINIMAL}[processes.fcs]\nhost = \"127.0.0.1\"\n"), 7, "processes.fcs.host: only a zenoh session has hosts"),
        ];
        for (text, line, needle) in cases {
            let e = Session::parse(&text, Path::new("s.toml")).unwrap_err().to_string();
            assert!(e.starts_with(&format!("s.toml:{line}:")) && e.contains(needle), "{e}");
        }
    }

    #[test]
    fn errors_name_file_line_and_key() {
        let cases = [
            (format!("{MINIMAL}bogus = 1\n"), 6, "bogus"),
            (MINIMAL.replace("duration_s = 2.0", "duration_s = -1.0"), 3, "duration_s"),
            (format!("{MINIMAL}[fcs.laws]\npitch = \"acah\"\nroll = \"acah\"\nyaw = \"vrc\"\nvertical = \"vrc\"\n"), 9, "yaw"),
            (format!("{MINIMAL}[node]\nfailsafe = \"panic\"\n"), 7, "failsafe"),
            (MINIMAL.replace("name = \"t\"", "name = \"a/b\""), 1, "name"),
            (format!("{MINIMAL}[transport]\nkind = \"carrier_pigeon\"\n"), 7, "transport.kind: unknown variant `carrier_pigeon`"),
            // Type errors name their key; a number for a choice says what was given.
            (MINIMAL.replace("duration_s = 2.0", "duration_s = \"x\""), 3, "duration_s: invalid type"),
            (format!("{MINIMAL}[transport]\nkind = 3\n"), 7, "transport.kind: expected a string naming one of the choices, got 3"),
            (format!("{MINIMAL}[processes.fcs]\nrestart = 1\n"), 7, "processes.fcs.restart: invalid type: integer `1`"),
            // The linear plant: its grid, and no ground.
            (format!("{MINIMAL}[node]\nplant = \"bilinear\"\n"), 7, "node.plant: unknown variant `bilinear`"),
            (format!("{MINIMAL}[node]\nplant = \"linear\"\nlinear_airspeeds_m_s = [5.0, 1.0]\n"), 8, "strictly increasing"),
            (
                format!("{MINIMAL}[environment]\nground_height_m = 0.0\n[node]\nplant = \"linear\"\n"),
                9,
                "gear contact is not a linear model",
            ),
        ];
        assert_errors(&cases);
    }

    /// `[fcs] controller` and `[fcs] waypoints` go together; an unknown controller is named
    /// with its line; the waypoint file is resolved beside the session file.
    #[test]
    fn a_controller_flies_the_waypoints_it_is_given() {
        let cases = [
            (format!("{MINIMAL}[fcs]\ncontroller = \"lqr\"\n"), 7, "fcs.controller: needs the waypoint file"),
            (format!("{MINIMAL}[fcs]\nwaypoints = \"w.toml\"\n"), 7, "fcs.waypoints: needs the controller"),
            (format!("{MINIMAL}[fcs]\ncontroller = \"pid\"\nwaypoints = \"w.toml\"\n"), 7, "fcs.controller: unknown variant `pid`"),
        ];
        assert_errors(&cases);
        let text = "name = \"t\"\naircraft = \"a.toml\"\nduration_s = 2.0\n[fcs]\ncontroller = \"lqr\"\nwaypoints = \"../w/w.toml\"\n";
        let s = Session::parse(text, Path::new("/x/sessions/s.toml")).unwrap();
        assert_eq!(s.file.fcs.waypoints.as_deref(), Some(Path::new("/x/sessions/../w/w.toml")));
    }

    #[test]
    fn values_that_reach_a_duration_or_a_loop_bound_are_range_checked() {
        let cases = [
            (
                format!("{MINIMAL}[supervision]\nconnect_timeout_s = 1e300\n"),
                7,
                "supervision.connect_timeout_s: 1e300 is outside [1e-6, 86400] s",
            ),
            (format!("{MINIMAL}[supervision]\nprogress_s = 1e300\n"), 7, "supervision.progress_s: 1e300 is outside"),
            (format!("{MINIMAL}[supervision]\nmax_wall_s = 1e300\n"), 7, "supervision.max_wall_s: 1e300 is outside"),
            (format!("{MINIMAL}[node]\ncommand_timeout_s = 1e300\n"), 7, "node.command_timeout_s: 1e300 is outside"),
            (format!("{MINIMAL}[recording]\nflush_s = 1e300\n"), 7, "recording.flush_s: 1e300 is outside"),
            (
                MINIMAL.replace("duration_s = 2.0\n", "duration_s = 2.0\nrealtime_factor = 1e-300\n"),
                4,
                "realtime_factor: 1e-300 is outside [0.001, 1000]",
            ),
            (MINIMAL.replace("duration_s = 2.0\n", "duration_s = 2.0\ndt_s = 1e-12\n"), 4, "dt_s: 1e-12 is outside [1e-6, 0.1] s"),
            (
                MINIMAL.replace("duration_s = 2.0", "duration_s = 80000.0\ndt_s = 0.000001"),
                3,
                "duration_s: 80000 s at dt_s = 1e-6 s is 8e10 steps, more than 86400000",
            ),
            (format!("{MINIMAL}[initial]\naltitude_m = 1e300\n"), 7, "initial.altitude_m: 1e300 is outside [-1000, 20000] m"),
            (format!("{MINIMAL}[initial]\non_ground = true\n"), 7, "initial.on_ground: needs a ground"),
            (format!("{MINIMAL}[environment]\nground_height_m = 1e300\n"), 7, "environment.ground_height_m: 1e300 is outside"),
            (
                format!("{MINIMAL}[transport]\nkind = \"zenoh\"\nbase_port = 65533\n"),
                8,
                "transport.base_port: 65533: the session's 9 processes listen on 65533 to 65541, beyond port 65535; use at most 65527",
            ),
            (format!("{MINIMAL}[transport]\nqueue_depth = 100000000\n"), 7, "transport.queue_depth: 100000000 is outside [1, 65536]"),
        ];
        assert_errors(&cases);
        assert!(check_base_port(65527).is_ok());
    }

    #[test]
    fn keyboard_or_gamepad_input_needs_realtime_pacing() {
        let keyboard = "name = \"t\"\naircraft = \"a.toml\"\nduration_s = 2.0\npacing = \"lockstep\"\n[pilot]\ninput = \"keyboard\"\n";
        let e = Session::parse(keyboard, Path::new("s.toml")).err().unwrap().to_string();
        assert!(e.starts_with("s.toml:4: pacing = \"lockstep\" cannot be flown with pilot.input = \"keyboard\""), "{e}");
        assert!(e.contains("set pacing = \"realtime\""), "{e}");
        // No pacing key: lockstep by default, named on the pilot's input line.
        let gamepad = "name = \"t\"\naircraft = \"a.toml\"\nduration_s = 2.0\n[pilot]\ninput = \"gamepad\"\n";
        let e = Session::parse(gamepad, Path::new("s.toml")).err().unwrap().to_string();
        assert!(e.starts_with("s.toml:5: pacing = \"lockstep\" cannot be flown with pilot.input = \"gamepad\""), "{e}");
        let ok = keyboard.replace("lockstep", "realtime");
        let mut s = Session::parse(&ok, Path::new("s.toml")).unwrap();
        // A pacing override is held to the same rule.
        let free = crate::session::Overrides { pacing: Some(Pacing::Free), ..Default::default() };
        let e = s.apply(&free).err().unwrap().to_string();
        assert!(e.contains("pacing = \"free\" cannot be flown with pilot.input = \"keyboard\""), "{e}");
    }

    #[test]
    fn a_problem_not_on_a_line_names_no_line_and_a_long_value_is_cut() {
        let text = MINIMAL.replace("[pilot]\nscript = \"p.toml\"\n", "");
        let e = Session::parse(&text, Path::new("s.toml")).unwrap_err().to_string();
        assert!(e.starts_with("s.toml: pilot.script: a pilot script is required"), "{e}");
        let text = MINIMAL.replace("name = \"t\"", &format!("name = \"{}\"", "n".repeat(10_000_000)));
        let e = Session::parse(&text, Path::new("s.toml")).unwrap_err().to_string();
        assert!(e.len() < 300 && e.contains("(10000000 characters)"), "{e}");
    }
}
