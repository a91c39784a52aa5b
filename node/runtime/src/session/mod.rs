//! An ESSENCE session (the paper's section 8) as library code: the session file
//! ([`file`](mod@file)), the typed plan of what runs where ([`plan`]), starting and stopping the
//! processes ([`launch`]), watching them ([`supervise`], [`monitor`]) and the summary
//! ([`summary`]). [`run`] does all of it; `vtol run` parses its arguments, calls it and
//! prints.
//!
//! Every process gets ONE plan file: a bridge never reads the session file. Bridges run
//! as threads (in-process transport) through an injected [`launch::BridgeRunner`]: this
//! crate may not depend on the bridges, nor they on it (DESIGN.md, Layout).

mod error;
pub mod file;
pub mod launch;
mod lines;
pub mod monitor;
pub mod plan;
pub mod plot;
pub mod summary;
mod summary_text;
pub mod supervise;
pub mod terminal;

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

pub use error::SessionError;
pub use file::{Placement, Session, SessionFile};
pub use launch::{BoxError, BridgeRunner, Console, Reporter};
pub use plan::{SessionPlan, BRIDGES};
pub use summary::RunSummary;

use vtol_bus::TransportKind;
use vtol_control::pilot::{PilotScript, PilotSource};
use vtol_dynamics::model::ActuatorMode;
use vtol_messages::Pacing;

use self::monitor::{Monitor, MonitorView};

/// What the launcher changes in a session file before it runs it (`vtol run`'s flags).
#[derive(Clone, Debug, Default)]
pub struct Overrides {
    /// Session name (topics `vtol/<name>/`; sessions side by side).
    pub name: Option<String>,
    /// Transport.
    pub transport: Option<TransportKind>,
    /// zenoh: first loopback port of the session's full mesh.
    pub base_port: Option<u16>,
    /// Pacing.
    pub pacing: Option<Pacing>,
    /// Simulated duration, s.
    pub duration_s: Option<f64>,
    /// CPU placement.
    pub cpu: Option<Placement>,
    /// Record the session into this MCAP file (as `[recording] enabled = true` with this
    /// `path` would).
    pub record: Option<PathBuf>,
    /// Serve the cockpit page on this address (as `[cockpit] address` would).
    pub cockpit: Option<String>,
    /// Serve the live Foxglove viewer on this `HOST:PORT` (as `[viewer] enabled = true`
    /// with this `address` would).
    pub view: Option<String>,
}

impl Session {
    /// Applies `o`. The name must be a valid session name and the duration positive.
    pub fn apply(&mut self, o: &Overrides) -> Result<(), SessionError> {
        let f = &mut self.file;
        if let Some(n) = &o.name {
            vtol_messages::Session::new(n)?;
            f.name.clone_from(n);
        }
        if let Some(t) = o.transport {
            f.transport.kind = t;
        }
        if let Some(p) = o.base_port {
            f.transport.base_port = p;
        }
        if let Some(p) = o.pacing {
            f.pacing = p;
        }
        if let Some(d) = o.duration_s {
            if !(d.is_finite() && d > 0.0) {
                let path = self.path.display().to_string();
                return Err(SessionError::File { path, line: 0, why: format!("duration {d} s must be positive") });
            }
            f.duration_s = d;
        }
        if let Some(c) = o.cpu {
            f.cpu.placement = c;
        }
        if let Some(path) = &o.record {
            f.recording.enabled = true;
            f.recording.path = Some(path.clone());
            f.apply_recording_defaults();
        }
        if let Some(a) = &o.cockpit {
            f.cockpit.address = Some(a.clone());
            f.cockpit.socket_address().map_err(|(key, why)| SessionError::File {
                path: "--cockpit".into(),
                line: 0,
                why: format!("cockpit.{key}: {why}"),
            })?;
        }
        if let Some(addr) = &o.view {
            f.viewer.enabled = true;
            f.viewer.address.clone_from(addr);
            f.viewer.check().map_err(|(key, why)| SessionError::File {
                path: "--view".into(),
                line: 0,
                why: format!("viewer.{key}: {why}"),
            })?;
        }
        if let Some(why) = file::interactive_pacing(f) {
            return Err(SessionError::File { path: self.path.display().to_string(), line: 0, why });
        }
        Ok(())
    }

    /// Reads the files the session names (the aircraft, the pilot script, the FCS's
    /// waypoints) and checks them,
    /// before anything starts; returns the aircraft.
    pub fn check_files(&self) -> Result<vtol_control::LoadedAircraft, SessionError> {
        let f = &self.file;
        let read = |p: &Path| vtol_messages::files::read_text(p).map_err(|source| SessionError::Read { path: p.to_path_buf(), source });
        let name = f.aircraft.display().to_string();
        if f.pilot.input == PilotSource::Cockpit {
            let refuse = |why: &str| SessionError::File { path: self.path.display().to_string(), line: 0, why: why.into() };
            if f.cockpit.address.is_none() {
                return Err(refuse(
                    "pilot.input = \"cockpit\" needs the cockpit page: set [cockpit] address (e.g. \"127.0.0.1:8780\") or give --cockpit ADDR",
                ));
            }
            // Its pacing is checked with the other interactive sources (file::interactive_pacing).
        }
        let loaded = vtol_control::parse_aircraft(&read(&f.aircraft)?, &name, &f.set, ActuatorMode::External)?;
        if let Some(schedule) = &f.schedule {
            // Every grid point in the envelope and trimmed, as the bridges will at start.
            vtol_control::schedule::TrimGrid::new(&loaded.aircraft, schedule, f.initial.altitude_m)?;
        }
        if f.pilot.input == PilotSource::Script {
            if let Some(script) = &f.pilot.script {
                PilotScript::parse(&read(script)?, script, &f.fcs.laws, &f.fcs.scaling, &loaded.aircraft)?;
            }
        }
        if let Some(w) = &f.fcs.waypoints {
            vtol_control::controllers::waypoints::WaypointPlan::parse(&read(w)?, &w.display().to_string())?;
        }
        Ok(loaded)
    }
}

/// The trims of the session's schedule for the monitor: (airspeed, pitch rad, effector
/// values) at each grid point; empty without a schedule.
fn schedule_trims(grid: Option<&vtol_control::schedule::TrimGrid>) -> Vec<(f64, f64, Vec<f64>)> {
    let Some(g) = grid else { return Vec::new() };
    g.airspeeds_m_s
        .iter()
        .zip(&g.points)
        .map(|(v, p)| (*v, vtol_dynamics::state::RigidBody::read(&p.state).euler()[1], p.effectors.clone()))
        .collect()
}

/// What [`run`] needs besides the session.
pub struct Launcher {
    /// Where logs, plans, results and `summary.json` go.
    pub out: PathBuf,
    /// The `vtol` executable that runs each child process (`vtol node`, `vtol bridge`).
    pub program: PathBuf,
    /// What runs a bridge as a thread (in-process transport).
    pub runner: Arc<dyn BridgeRunner>,
}

/// What an outside process needs to take its place (printed at the start of the session):
/// the topics the session expects from it, its credentials file, its zenoh endpoints.
pub fn outside_instructions(o: &plan::PlannedOutside, transport: TransportKind) -> String {
    let mut line = format!(
        "vtol run: the {name} is an outside process (external = true): the session expects {topics} from it, signed with the key in {creds} as publisher \"{name}\"",
        name = o.name,
        topics = o.expected.topics.join(", "),
        creds = o.credentials.display(),
    );
    if transport == TransportKind::Zenoh {
        line.push_str(&format!("; zenoh: listen on {}, connect to {}", o.listen.join(", "), o.connect.join(", ")));
    }
    line
}

/// A finished run: its summary, and the monitor that saw it (its samples, for a plot).
pub struct Outcome {
    /// The summary (`summary.json` is written by [`RunSummary::write`]).
    pub summary: RunSummary,
    /// The monitor.
    pub monitor: Monitor,
    /// The plan the session ran by.
    pub plan: SessionPlan,
}

impl Outcome {
    /// Writes the PNG of commands against responses (`<session>.png`, named in the summary;
    /// one that cannot be drawn is a warning, the numbers are the result) and `summary.json`
    /// into `out`; returns the warning, if any, and the summary's JSON.
    pub fn write(&mut self, out: &Path) -> Result<(Option<String>, String), SessionError> {
        let s = &mut self.summary;
        let png = out.join(format!("{}.png", s.session));
        let warning = match plot::write(&png, &s.session, &self.monitor) {
            Ok(outline) => {
                (s.png, s.plot) = (Some(png.display().to_string()), Some(outline));
                None
            }
            Err(e) => Some(format!("no plot: {e}")),
        };
        Ok((warning, s.write(out)?))
    }
}

/// Runs `session`: checks its files, claims its name, issues its credentials, writes every
/// process's plan, starts them (the monitor first), supervises them, stops them all, reads
/// their results back and summarizes. An error means the session could not run; a run that
/// ran but is not ok says why in its summary's `reasons`.
pub fn run(session: Session, l: &Launcher, rep: &mut dyn Reporter) -> Result<Outcome, SessionError> {
    let aircraft = session.check_files()?;
    let plan = SessionPlan::new(session, &l.out, crate::supervisor::available_cores());
    // Declared before the processes start: dropped (the terminal's mode put back) after
    // every one of them has stopped.
    let _terminal = terminal::TerminalGuard::for_plan(&plan)?;
    let f = &plan.session.file;
    let out = &plan.out;
    // The name is this session's until every process it starts has stopped: a second
    // session under it would take this one's messages for its own.
    let _claim = vtol_bus::claim::claim(&f.name, "vtol run", out)?;
    // A result left by an earlier run in the same directory is not this run's.
    let _ = std::fs::remove_dir_all(out.join("results"));
    for dir in ["logs", "plans", "results"] {
        let path = out.join(dir);
        std::fs::create_dir_all(&path).map_err(|source| SessionError::Write { path, source })?;
    }
    let names = plan.names();
    // Every process signs what it publishes and hears only whom the session allows
    // (docs/security.md); the monitor is this process.
    // An outside process has its credentials like any member (it signs what it publishes).
    let members: Vec<&str> = plan.members().into_iter().chain(["monitor"]).collect();
    let wire_session = vtol_messages::Session::new(&f.name)?;
    let operator = vtol_bus::auth::issue_session_credentials(&wire_session, &out.join("credentials"), &members)?;
    plan.write_plans()?;
    rep.status(&format!(
        "vtol run: session {} ({}), {} over {}, {} pacing, dt {} s, {} s; processes {}; {}",
        f.name,
        plan.session.path.display(),
        f.aircraft.display(),
        f.transport.kind.name(),
        f.pacing.name(),
        f.dt_s,
        f.duration_s,
        names.join(", "),
        match plan.core {
            Some(c) => format!("all on core {c} (a lockstep ring is ~4x faster on one core here)"),
            None => "unpinned".into(),
        }
    ));
    rep.status(&format!("vtol run: operator credentials (SimControl from other tools): {}", operator.display()));
    if let Some(addr) = &f.cockpit.address {
        let keys = " (its keys fly: W/S or arrows pitch, A/D roll, Q/E yaw, R/F vertical, T/G transition, space centres)";
        rep.status(&format!("vtol run: cockpit page at http://{addr}/{}", if f.pilot.input == PilotSource::Cockpit { keys } else { "" }));
    }
    if f.viewer.enabled {
        rep.status(&format!(
            "vtol run: live view on ws://{} at {} Hz: in Foxglove, Open connection, Foxglove WebSocket; layout recordings/foxglove_layout_live.json",
            f.viewer.address, f.viewer.rate_hz
        ));
    }
    for o in &plan.outside {
        rep.status(&outside_instructions(o, f.transport.kind));
    }
    // The monitor joins first so that it hears every process's first Health.
    let context = plan.context(&plan.monitor.0, &plan.monitor.1);
    let transport = context.transport_config();
    if let Some(c) = plan.core {
        // The monitor shares the loop's core too: it wakes on every state.
        let _ = crate::supervisor::pin(std::process::id(), c);
    }
    let bus = vtol_bus::connect(&transport, &wire_session, "monitor").map_err(|e| SessionError::Connect(Box::new(e)))?;
    // The schedule's grid trimmed again here, as the fcs and allocation bridges trim it (a
    // few ms): the attitude laws' datum, PAC's trim pitch and the bands' parked effectors.
    let grid = match &f.schedule {
        Some(s) => Some(vtol_control::schedule::TrimGrid::new(&aircraft.aircraft, s, f.initial.altitude_m)?),
        None => None,
    };
    let trims = schedule_trims(grid.as_ref());
    let view = MonitorView {
        aircraft_hash: aircraft.hash,
        effector_names: aircraft.aircraft.effectors.iter().map(|e| e.name.clone()).collect(),
        effector_limits: aircraft.aircraft.effectors.iter().map(|e| (e.min, e.max)).collect(),
        interactive: f.pilot.input != PilotSource::Script,
        laws: f.fcs.laws,
        scaling: f.fcs.scaling,
        // The attitude laws' datum over the grid; without a schedule, the node's trim point's.
        datum: grid.as_ref().map(vtol_control::schedule::AttitudeDatum::scheduled),
        trim_pitch: trims.iter().map(|(v, pitch, _)| (*v, *pitch)).collect(),
        trim_effectors: trims.into_iter().map(|(v, _, u)| (v, u)).collect(),
        bands: f.bands,
        dt_s: f.dt_s,
        queue_depth: match &transport {
            vtol_bus::TransportConfig::Iceoryx2(c) => c.queue_depth,
            vtol_bus::TransportConfig::Zenoh(c) => c.queue_depth,
            vtol_bus::TransportConfig::InProcess(c) => c.queue_depth,
        },
    };
    let mut mon = Monitor::new(bus, view, &names)?;
    let wall0 = Instant::now();
    let mut hosted = launch::start(&plan, &mut mon, &l.program, &l.runner, rep)?;
    let mut watch = supervise::Watch::default();
    let ran = supervise::supervise(&plan, &mut mon, &mut hosted, &mut watch, rep);
    // Stop everything, whatever happened.
    let (results, restarts) = launch::stop(&plan, hosted, &mut watch.events);
    if f.transport.kind == TransportKind::Iceoryx2 {
        vtol_bus::cleanup_dead_iceoryx2_nodes();
    }
    let ran = ran?;
    let end = summary::RunEnd { ran, wall: wall0.elapsed(), events: watch.events, reasons: watch.reasons, restarts, results };
    let summary = summary::summarize(&plan, &mut mon, end);
    Ok(Outcome { summary, monitor: mon, plan })
}
