//! `vtol run SESSION`: starts every process of an ESSENCE session (node, pilot, FCS,
//! allocation, actuators, recorder), waits until all report, runs it, supervises them
//! (a crashed process is reported, and restarted if the session says so), shows progress,
//! stops every process it started, then prints the summary and writes `summary.json` and a
//! PNG of commands against responses (the paper's Figure 25) into the output directory.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use anyhow::{anyhow, bail, Context, Result};
use serde::Serialize;
use vtol_bridges::launch::{self, BRIDGES};
use vtol_bridges::monitor::{self, CommandReport, FailureReport, Monitor, ProcessHealth};
use vtol_bridges::session::{check_base_port, Placement, Session};
use vtol_bus::launcher::ProcessPlan;
use vtol_bus::launcher::ProcessResult;
use vtol_bus::mesh_endpoints_on;
use vtol_bus::TransportKind;
use vtol_control::laws::{Axis, CommandScaling};
use vtol_messages::Pacing;
use vtol_node::supervisor::{self, Event, ProcessSpec, Supervisor};

use crate::plot::{panel_plot, Panel, Series};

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
    #[arg(long, value_parser = base_port)]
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
    /// No progress lines.
    #[arg(long)]
    pub quiet: bool,
    /// Print the summary as JSON (what `summary.json` holds) instead of the table; implies
    /// `--quiet`.
    #[arg(long)]
    pub json: bool,
}

/// The summary written to `summary.json`.
#[derive(Serialize)]
pub struct RunSummary {
    pub session: String,
    pub session_file: String,
    pub aircraft: String,
    pub transport: String,
    pub pacing: String,
    pub placement: String,
    pub dt_s: f64,
    pub duration_s: f64,
    pub steps_expected: u64,
    pub completed: bool,
    /// Completed, every tracking row passed, the recorder ran to the end: `vtol run`
    /// exits with success only then.
    pub ok: bool,
    /// Why not `ok`, one line each.
    pub reasons: Vec<String>,
    pub sim_time_s: f64,
    pub wall_s: f64,
    pub realtime_factor: f64,
    pub steps_per_s: f64,
    pub tracking: Vec<CommandReport>,
    pub all_commands_pass: bool,
    pub failures: Vec<FailureReport>,
    pub processes: Vec<ProcessHealth>,
    pub deadline_misses: u64,
    pub skipped_steps: u64,
    pub lateness_max_s: f64,
    pub rejected_total: u64,
    pub events: Vec<String>,
    pub restarts: Vec<(String, u32)>,
    pub png: Option<String>,
    /// The position of the first state and of the last, NED, m.
    pub first_position_ned: [f64; 3],
    pub last_position_ned: [f64; 3],
    /// Hash of every recorded state (position, velocity, attitude, rates; bit patterns):
    /// equal hashes = bit-identical state streams.
    pub state_stream_hash: String,
    pub states_received: usize,
    /// What each process published, by topic (distinct sequence numbers, Health included),
    /// from its exit report; a process that did not report (killed) is missing. A recording
    /// of the session holds exactly these counts.
    pub published: BTreeMap<String, BTreeMap<String, u64>>,
    /// The node's digest of every state it published (`vtol_messages::Digest`, hex), from
    /// its exit report.
    pub node_state_digest: Option<String>,
    /// The MCAP file, when the session was recorded.
    pub recording: Option<String>,
    /// The launcher's peak resident memory (`VmHWM`), kB: flat in the session's length.
    pub launcher_peak_rss_kb: Option<u64>,
}

/// `--base-port`: a port whose whole mesh fits, as the file's `[transport] base_port`.
fn base_port(s: &str) -> Result<u16, String> {
    let port: u16 = s.parse().map_err(|e| format!("{e}"))?;
    check_base_port(port).map(|()| port)
}

/// This process's peak resident set, kB (Linux `/proc/self/status`).
fn peak_rss_kb() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    status.lines().find_map(|l| l.strip_prefix("VmHWM:")).and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
}

fn apply_overrides(session: &mut Session, a: &Args) -> Result<()> {
    let f = &mut session.file;
    if let Some(n) = &a.session_name {
        vtol_messages::Session::new(n).map_err(|e| anyhow!("--session-name: {e}"))?;
        f.name = n.clone();
    }
    if let Some(t) = a.transport {
        f.transport.kind = t;
    }
    if let Some(p) = a.base_port {
        f.transport.base_port = p;
    }
    if let Some(p) = a.pacing {
        f.pacing = p;
    }
    if let Some(d) = a.duration_s {
        if !(d.is_finite() && d > 0.0) {
            bail!("--duration {d} must be positive");
        }
        f.duration_s = d;
    }
    if let Some(c) = a.cpu {
        f.cpu.placement = c;
    }
    if let Some(path) = &a.record {
        f.recording.enabled = true;
        f.recording.path = Some(path.clone());
        f.apply_recording_defaults();
    }
    Ok(())
}

/// The enabled processes in port order: node, bridges, recorder.
fn enabled(session: &Session) -> Vec<&'static str> {
    let mut names = vec!["node"];
    names.extend(BRIDGES.iter().copied().filter(|b| session.process(b).is_some_and(|p| p.enabled)));
    if session.process("recorder").is_some_and(|p| p.enabled) {
        names.push("recorder");
    }
    names
}

/// The node's configuration in `session`: its plan, written for a process, handed over as
/// it is to a thread.
fn node_config(session: &Session, listen: &[String], connect: &[String]) -> vtol_node::NodeConfig {
    let f = &session.file;
    let mut c = vtol_node::NodeConfig {
        aircraft: f.aircraft.clone(),
        set: f.set.clone(),
        session: f.name.clone(),
        name: "node".into(),
        pacing: f.pacing,
        dt_s: f.dt_s,
        realtime_factor: f.realtime_factor,
        actuators: vtol_node::config::Actuators::External,
        steps: session.steps(),
        failsafe: f.node.failsafe,
        command_timeout_s: f.node.command_timeout_s,
        state_every: f.node.state_every,
        loads_every: f.node.loads_every,
        ..Default::default()
    };
    c.initial.airspeed_m_s = f.initial.airspeed_m_s;
    c.initial.climb_rate_m_s = f.initial.climb_rate_m_s;
    c.initial.altitude_m = f.initial.altitude_m;
    c.bus = vtol_node::config::BusConfig {
        transport: f.transport.kind,
        listen: listen.to_vec(),
        connect: connect.to_vec(),
        zenoh_config: f.transport.zenoh_config.clone(),
        queue_depth: f.transport.queue_depth,
        // The launcher always draws the session's credentials (docs/security.md).
        open: false,
    };
    c
}

/// The plan of bridge `name` in `session`.
fn bridge_plan(session: &Session, name: &str, listen: &[String], connect: &[String], out: &Path) -> ProcessPlan {
    let f = &session.file;
    ProcessPlan {
        process: name.to_string(),
        session_file: std::path::absolute(&session.path).unwrap_or_else(|_| session.path.clone()),
        session: f.name.clone(),
        transport: f.transport.kind,
        pacing: f.pacing,
        listen: listen.to_vec(),
        connect: connect.to_vec(),
        recording_path: (name == "recorder").then(|| recording_path(session, out)),
        result: Some(result_path(out, name)),
    }
}

/// Where process `name` writes its result.
fn result_path(out: &Path, name: &str) -> PathBuf {
    out.join("results").join(format!("{name}.json"))
}

/// Writes the plan of process `name` into `<out>/plans` and returns the arguments of the
/// `vtol` command that runs it.
fn write_plan(session: &Session, name: &str, listen: &[String], connect: &[String], out: &Path) -> Result<Vec<String>> {
    // Absolute paths: the plan file's directory is not the session file's.
    let absolute = |p: &Path| std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf());
    let out = &absolute(out);
    let path = out.join("plans").join(format!("{name}.toml"));
    if name == "node" {
        let mut c = node_config(session, listen, connect);
        c.aircraft = absolute(&c.aircraft);
        c.bus.zenoh_config = c.bus.zenoh_config.as_deref().map(absolute);
        c.result = Some(result_path(out, name));
        c.write_file(&path)?;
        // `--json`: its whole run summary (lateness, command age) in its log, for a reader of
        // the log; the launcher reads only its result.
        Ok(vec!["node".into(), "--config".into(), path.display().to_string(), "--json".into()])
    } else {
        bridge_plan(session, name, listen, connect, out).write(&path)?;
        Ok(vec!["bridge".into(), name.into(), "--plan".into(), path.display().to_string()])
    }
}

/// The session's MCAP file: `[recording] path`, else `<output dir>/<session name>.mcap`.
fn recording_path(session: &Session, out: &Path) -> PathBuf {
    session.file.recording.path.clone().unwrap_or_else(|| out.join(format!("{}.mcap", session.file.name)))
}

/// The zenoh endpoints of process `index` of `count` (the monitor is the last).
fn endpoints(session: &Session, index: usize, count: usize) -> (Vec<String>, Vec<String>) {
    if session.file.transport.kind == TransportKind::Zenoh {
        // Each process on its own host's address (`[processes.NAME] host`), the monitor last.
        let mut hosts: Vec<String> = enabled(session).iter().map(|n| session.listen_host(n)).collect();
        hosts.push(session.listen_host("monitor"));
        debug_assert_eq!(hosts.len(), count);
        mesh_endpoints_on(&hosts, session.file.transport.base_port, index)
    } else {
        (Vec::new(), Vec::new())
    }
}

/// Checks the files the session names before anything starts.
fn check_files(session: &Session) -> Result<()> {
    let ctx = launch::context(session, "check", &[], &[])?;
    let aircraft = ctx.load_aircraft()?;
    if session.file.pilot.input == vtol_control::pilot::PilotSource::Script {
        vtol_bridges::pilot::script_for_session(&session.file, &aircraft.aircraft)?;
    }
    Ok(())
}

/// Processes run as threads (in-process transport), all stopped by one flag.
#[derive(Default)]
struct Threads {
    stop: Arc<AtomicBool>,
    handles: Vec<(String, std::thread::JoinHandle<Result<ProcessResult>>)>,
}

impl Threads {
    /// Sets the stop flag and joins every thread: (name, its report or error).
    fn stop_and_join(self) -> Vec<(String, std::thread::Result<Result<ProcessResult>>)> {
        self.stop.store(true, Ordering::SeqCst);
        self.handles.into_iter().map(|(n, h)| (n, h.join())).collect()
    }
}

/// Starts `names` as threads of `threads`.
fn start_threads(threads: &mut Threads, session: &Session, names: &[&'static str], out: &Path) -> Result<()> {
    let mut session = session.clone();
    session.file.recording.path = Some(recording_path(&session, out));
    let session = &session;
    for &name in names {
        let stop_flag = threads.stop.clone();
        let s = session.clone();
        let node_cfg = (name == "node").then(|| node_config(session, &[], &[]));
        let h = std::thread::Builder::new().name(name.to_string()).spawn(move || -> Result<ProcessResult> {
            if let Some(cfg) = node_cfg {
                let summary = vtol_node::run_until(cfg, &stop_flag).map_err(|e| anyhow!("node: {e}"))?;
                Ok(summary.result(name))
            } else {
                let ctx = launch::context(&s, name, &[], &[])?;
                Ok(launch::run_bridge(name, &s, &ctx, &stop_flag)?)
            }
        })?;
        threads.handles.push((name.to_string(), h));
    }
    Ok(())
}

/// A status line: on stdout, or on stderr under `--json`, whose stdout is the summary alone.
macro_rules! status {
    ($a:expr, $($t:tt)*) => {
        if $a.json { eprintln!($($t)*) } else { println!($($t)*) }
    };
}

pub fn run(a: &Args) -> Result<()> {
    let mut session = Session::load(&a.session)?;
    apply_overrides(&mut session, a)?;
    check_files(&session)?;
    let f = session.file.clone();
    let out = a.output_dir.clone().unwrap_or_else(|| Path::new("runs").join(&f.name));
    // The name is this session's until every process it starts has stopped: a second
    // session under it would take this one's messages for its own.
    let shown = std::path::absolute(&out).unwrap_or_else(|_| out.clone());
    let _claim = vtol_bus::claim::claim(&f.name, "vtol run", &shown)?;
    // A result left by an earlier run in the same directory is not this run's.
    let _ = std::fs::remove_dir_all(out.join("results"));
    for dir in ["logs", "plans", "results"] {
        std::fs::create_dir_all(out.join(dir)).with_context(|| format!("cannot create {}", out.join(dir).display()))?;
    }
    let names = enabled(&session);
    let count = names.len() + 1;
    // Every process signs what it publishes and hears only whom the session allows
    // (docs/security.md); the monitor is this process.
    let members: Vec<&str> = names.iter().copied().chain(["monitor"]).collect();
    let wire_session = vtol_messages::Session::new(&f.name).map_err(|e| anyhow!("session name: {e}"))?;
    let operator = vtol_bus::auth::issue_session_credentials(&wire_session, &out.join("credentials"), &members)?;
    let exe = std::env::current_exe().context("cannot find the vtol executable")?;
    let core = match f.cpu.placement {
        Placement::OneCore => Some(f.cpu.core.min(supervisor::available_cores().saturating_sub(1))),
        Placement::Unpinned => None,
    };
    status!(
        a,
        "vtol run: session {} ({}), {} over {}, {} pacing, dt {} s, {} s; processes {}; {}",
        f.name,
        session.path.display(),
        f.aircraft.display(),
        f.transport.kind.name(),
        f.pacing.name(),
        f.dt_s,
        f.duration_s,
        names.join(", "),
        match core {
            Some(c) => format!("all on core {c} (a lockstep ring is ~4x faster on one core here)"),
            None => "unpinned".into(),
        }
    );
    status!(a, "vtol run: operator credentials (SimControl from other tools): {}", operator.display());
    // The monitor joins first so that it hears every process's first Health.
    let (ml, mc) = endpoints(&session, count - 1, count);
    let mctx = launch::context(&session, "monitor", &ml, &mc)?;
    if let Some(c) = core {
        // The monitor shares the loop's core too: it wakes on every state.
        let _ = supervisor::pin(std::process::id(), c);
    }
    let mut mon = Monitor::new(&mctx, &f, &names)?;
    let wall0 = Instant::now();
    let mut events_log = Vec::new();
    let mut sup = None;
    let mut threads = None;
    // The recorder starts first, the bridges once it reports Health (it then holds every
    // message they publish, their first Health included), the node once they all report,
    // i.e. once all their subscriptions exist: the bus keeps no history, and a bridge that
    // subscribed after its upstream's first message would wait forever for it (the node
    // re-announces its state, but a bridge does not re-send what it already sent).
    // `dead()` names a process of the phase that stopped (so that a bridge failing at start,
    // e.g. a recorder that cannot create its file, ends the wait at once with its error).
    let wait_for = |mon: &mut Monitor, who: &[&str], dead: &mut dyn FnMut() -> Option<String>| -> Result<()> {
        let deadline = Instant::now() + Duration::from_secs_f64(f.supervision.connect_timeout_s);
        loop {
            let missing: Vec<String> = mon.missing().into_iter().filter(|n| who.contains(&n.as_str())).collect();
            if missing.is_empty() {
                return Ok(());
            }
            if let Some(name) = dead() {
                let log = out.join("logs").join(format!("{name}.log"));
                let last = std::fs::read_to_string(&log).ok().and_then(|t| t.lines().last().map(str::to_string));
                bail!("{name} stopped during start-up: {} (log: {})", last.unwrap_or_else(|| "no output".into()), log.display());
            }
            if launch::signal_flag()?.load(Ordering::Relaxed) {
                bail!("stopped by a signal during start-up");
            }
            if Instant::now() >= deadline {
                return Err(no_health(&missing, f.supervision.connect_timeout_s, &out));
            }
            mon.poll(Duration::from_millis(20))?;
        }
    };
    // The bridges one at a time, each once the one before it reported: processes that set up
    // their iceoryx2 nodes and services all at once (and clean up dead nodes meanwhile) were
    // seen to hang one of them before its first Health (a CI run; iceoryx2 issues #1578,
    // #1584 describe such races). Each start costs well under a second.
    let phases: Vec<Vec<&'static str>> = std::iter::once(names.iter().copied().filter(|n| *n == "recorder").collect::<Vec<_>>())
        .chain(names.iter().copied().filter(|n| *n != "recorder" && *n != "node").map(|n| vec![n]))
        .chain(std::iter::once(vec!["node"]))
        .filter(|p| !p.is_empty())
        .collect();
    if f.transport.kind == TransportKind::InProcess {
        let mut t = Threads::default();
        for (i, phase) in phases.iter().enumerate() {
            if let Err(e) = start_threads(&mut t, &session, phase, &out) {
                t.stop_and_join();
                return Err(e);
            }
            if i + 1 == phases.len() {
                break;
            }
            let mut dead = || t.handles.iter().find(|(n, h)| phase.contains(&n.as_str()) && h.is_finished()).map(|(n, _)| n.clone());
            if let Err(e) = wait_for(&mut mon, phase, &mut dead) {
                // A thread's own error says more than its missing log.
                let errors: Vec<String> = t
                    .stop_and_join()
                    .into_iter()
                    .filter_map(|(n, r)| r.ok().and_then(|r| r.err()).map(|err| format!("{n}: {err:#}")))
                    .collect();
                return Err(if errors.is_empty() { e } else { anyhow!("{}", errors.join("; ")) });
            }
        }
        threads = Some(t);
    } else {
        let mut specs: Vec<ProcessSpec> = names
            .iter()
            .enumerate()
            .map(|(i, &name)| {
                let (l, c) = endpoints(&session, i, count);
                let opts = session.process(name).unwrap_or_default();
                let args = write_plan(&session, name, &l, &c, &out)?;
                let (program, args) = launch::command_line(&session, name, &exe, args);
                Ok(ProcessSpec {
                    name: name.to_string(),
                    program,
                    args,
                    cpu: opts.cpu.or(core),
                    // A restarted recorder would start its file anew: its death stops the session.
                    restart: opts.restart && name != "recorder",
                    max_restarts: f.supervision.max_restarts,
                    log: Some(out.join("logs").join(format!("{name}.log"))),
                })
            })
            .collect::<Result<_>>()?;
        let mut s = Supervisor::start(Vec::new())?;
        for (i, phase) in phases.iter().enumerate() {
            let (now, later): (Vec<ProcessSpec>, Vec<ProcessSpec>) = specs.into_iter().partition(|p| phase.contains(&p.name.as_str()));
            specs = later;
            s.add(now)?;
            if i + 1 == phases.len() {
                break;
            }
            let mut dead = || {
                // Not `poll`: its events (starts, with the pids) are reported by `supervise`.
                s.check();
                phase.iter().find(|n| !s.is_running(n)).map(|n| n.to_string())
            };
            if let Err(e) = wait_for(&mut mon, phase, &mut dead) {
                for ev in s.poll() {
                    status!(a, "{ev:?}");
                }
                s.stop_all(Duration::from_secs(3));
                return Err(e);
            }
        }
        sup = Some(s);
    }
    let mut reasons = Vec::new();
    let result = supervise(&session, a, &mut mon, sup.as_mut(), threads.as_ref(), &mut events_log, &mut reasons, &out);
    // Stop everything, whatever happened.
    let mut ended = Vec::new();
    let mut results: BTreeMap<String, ProcessResult> = BTreeMap::new();
    if let Some(s) = sup.as_mut() {
        // The recorder last, so that it has every message the others published.
        ended = s.stop_where(|n| n != "recorder", Duration::from_secs(3));
        ended.extend(s.stop_all(Duration::from_secs(5)));
        for name in &names {
            // A restarted process rewrites its result: it is its last run's.
            match ProcessResult::read(&result_path(&out, name)) {
                Ok(Some(r)) => drop(results.insert(name.to_string(), r)),
                Ok(None) => {}
                Err(e) => events_log.push(format!("{name}: unreadable result: {e}")),
            }
        }
    }
    if let Some(t) = threads {
        for (name, joined) in t.stop_and_join() {
            match joined {
                Ok(Ok(r)) => {
                    events_log.push(format!("{name}: {}", r.report.lines().next().unwrap_or_default()));
                    results.insert(name, r);
                }
                Ok(Err(e)) => events_log.push(format!("{name} failed: {e:#}")),
                Err(_) => events_log.push(format!("{name} panicked")),
            }
        }
    }
    for (name, how) in ended {
        events_log.push(format!("{name} stopped ({how})"));
    }
    if f.transport.kind == TransportKind::Iceoryx2 {
        vtol_bus::cleanup_dead_iceoryx2_nodes();
    }
    let ran = result?;
    if let Some(r) = results.get("recorder").filter(|r| r.ok && !r.incomplete.is_empty()) {
        reasons.push(format!("the recording is incomplete: {}", r.incomplete.join("; ")));
    }
    let restarts = names.iter().map(|n| (n.to_string(), sup.as_ref().map_or(0, |s| s.restarts(n)))).collect();
    let reports = ExitReports::from_results(&results);
    // The node says whether it ran every step (`--steps`); without its report (killed), the
    // states the monitor received do.
    let end = session.steps() as f64 * f.dt_s;
    let completed = ran
        && match &reports.node_stop {
            Some((stop, steps)) => stop == "steps" && *steps >= session.steps(),
            None => mon.sim_time() >= end - 0.5 * f.dt_s,
        };
    if !completed {
        let why = match &reports.node_stop {
            Some((stop, steps)) => format!("the node stopped ({stop}) after {steps} of {} steps", session.steps()),
            None => "the node did not report its end".into(),
        };
        reasons.insert(0, format!("the session did not run to its end (simulated {:.3} s of {} s; {why})", mon.sim_time(), f.duration_s));
    }
    summarize(a, &session, &mut mon, completed, wall0.elapsed(), events_log, restarts, reports, reasons, &out, core)
}

/// What the processes said at exit: per process, what it published; the node's state digest.
#[derive(Default)]
struct ExitReports {
    published: BTreeMap<String, BTreeMap<String, u64>>,
    node_state_digest: Option<String>,
    /// Why the node stopped (`steps`, `signal`, `wall_time`) and after how many steps.
    node_stop: Option<(String, u64)>,
}

impl ExitReports {
    /// From each process's result (its file, or its thread's return value); a process that
    /// failed or was killed reports nothing.
    fn from_results(results: &BTreeMap<String, ProcessResult>) -> Self {
        let mut r = ExitReports::default();
        for (name, result) in results.iter().filter(|(_, r)| r.ok) {
            r.published.insert(name.clone(), result.published.clone());
            if let Some(end) = &result.node {
                r.node_state_digest = Some(end.state_digest.clone());
                r.node_stop = Some((end.stop.clone(), end.steps));
            }
        }
        r
    }
}

/// The start-up timeout: which processes never reported.
fn no_health(missing: &[String], timeout_s: f64, out: &Path) -> anyhow::Error {
    anyhow!("no Health from {} within {timeout_s} s of start (see the logs in {}/logs)", missing.join(", "), out.display())
}

/// How long the simulation may stand still, with a process gone for good, before `vtol run`
/// gives up on the session.
const STALL_WITH_A_DEAD_PROCESS: Duration = Duration::from_secs(5);

/// Waits for every process, then until the node has run every step (or stopped). Returns
/// whether the session ran to its end.
#[allow(clippy::too_many_arguments)]
fn supervise(
    session: &Session,
    a: &Args,
    mon: &mut Monitor,
    mut sup: Option<&mut Supervisor>,
    threads: Option<&Threads>,
    events: &mut Vec<String>,
    reasons: &mut Vec<String>,
    out: &Path,
) -> Result<bool> {
    let f = &session.file;
    let say = |quiet: bool, line: &str| {
        if !quiet {
            status!(a, "{line}");
        }
    };
    let pid_dir = out.join("pids");
    let _ = std::fs::create_dir_all(&pid_dir);
    let handle_events = |sup: &mut Option<&mut Supervisor>, events: &mut Vec<String>| -> bool {
        let mut node_done = false;
        if let Some(s) = sup.as_deref_mut() {
            for e in s.poll() {
                let line = match &e {
                    Event::Started { name, pid, restart } => {
                        let _ = std::fs::write(pid_dir.join(name), pid.to_string());
                        if *restart == 0 {
                            format!("started {name} (pid {pid})")
                        } else {
                            format!("restarted {name} (pid {pid}, restart {restart})")
                        }
                    }
                    Event::Exited { name, pid, status, success } => {
                        if name == "node" {
                            node_done = true;
                        }
                        let log = out.join("logs").join(format!("{name}.log"));
                        // The human-readable end of the log (not the exit reports for summary.json).
                        let tail = std::fs::read_to_string(&log)
                            .map(|t| {
                                let last: Vec<&str> = t.lines().rev().take(3).collect();
                                last.into_iter().rev().collect::<Vec<_>>().join(" | ")
                            })
                            .unwrap_or_default();
                        format!(
                            "{name} (pid {pid}) exited: {status}{}{}",
                            if *success { "" } else { " — CRASHED" },
                            if tail.is_empty() { String::new() } else { format!("; log: {tail}") }
                        )
                    }
                };
                status!(a, "{line}");
                events.push(line);
            }
        }
        if let Some(t) = threads {
            if t.handles.iter().any(|(n, h)| n == "node" && h.is_finished()) {
                node_done = true;
            }
        }
        node_done
    };
    // Start-up: every process reports Health.
    let deadline = Instant::now() + Duration::from_secs_f64(f.supervision.connect_timeout_s);
    let mut ended_early = false;
    loop {
        mon.poll(Duration::from_millis(20))?;
        let missing = mon.missing();
        if handle_events(&mut sup, events) {
            // A node that ran every step before every process was heard from (a very high
            // real-time factor, a short session) did not fail: its run is judged as any other.
            let failed = sup.as_deref().is_some_and(|s| !s.succeeded("node"));
            if failed {
                let how = events.iter().rev().find(|e| e.starts_with("node (pid")).cloned().unwrap_or_else(|| "node exited".into());
                bail!("the node stopped during start-up: {how} (see {}/logs/node.log)", out.display());
            }
            let unheard = if missing.is_empty() { "none".to_string() } else { missing.join(", ") };
            let line = format!("the node ended its run during start-up (not heard from yet: {unheard})");
            status!(a, "{line}");
            events.push(line);
            ended_early = true;
            break;
        }
        if missing.is_empty() {
            break;
        }
        if let Some(s) = sup.as_deref() {
            if let Some(dead) = missing.iter().find(|n| !s.is_running(n)) {
                bail!("{dead} stopped during start-up and was not restarted (see {}/logs/{dead}.log)", out.display());
            }
        }
        if launch::signal_flag()?.load(Ordering::Relaxed) {
            bail!("stopped by a signal during start-up");
        }
        if Instant::now() >= deadline {
            return Err(no_health(&missing, f.supervision.connect_timeout_s, out));
        }
    }
    if !ended_early {
        status!(a, "all processes connected");
    }
    let max_wall = if f.supervision.max_wall_s > 0.0 {
        f.supervision.max_wall_s
    } else if f.pacing == Pacing::Realtime {
        10.0 * f.duration_s / f.realtime_factor + 30.0
    } else {
        600.0
    };
    let run_deadline = Instant::now() + Duration::from_secs_f64(max_wall);
    let stop = launch::signal_flag()?;
    let mut next_progress = Instant::now() + Duration::from_secs_f64(f.supervision.progress_s);
    // Simulated time and when it last advanced. In lockstep, a process that exited for good
    // (no restart left) while the simulation stands still (the node waits for the whole loop
    // to start) could only end by the wall-clock limit, so the session stops at once instead.
    // (Once the loop runs, the node's failsafe flies on without the process.)
    let lockstep = f.pacing == Pacing::Lockstep;
    let (mut last_sim, mut last_advance) = (mon.sim_time(), Instant::now());
    loop {
        mon.poll(Duration::from_millis(20))?;
        if mon.sim_time() != last_sim {
            (last_sim, last_advance) = (mon.sim_time(), Instant::now());
        }
        if let Some(s) = sup.as_deref() {
            if lockstep && last_advance.elapsed() >= STALL_WITH_A_DEAD_PROCESS {
                let names: Vec<String> = mon.processes().values().map(|p| p.name.clone()).collect();
                if let Some(dead) = names.iter().find(|n| !s.is_running(n) && !s.succeeded(n)) {
                    bail!(
                        "{dead} exited and was not restarted ({} restart(s) used), and the simulation has not advanced for {} s since ({:.3} s of {} s simulated); stopping the session (see {}/logs/{dead}.log)",
                        s.restarts(dead),
                        STALL_WITH_A_DEAD_PROCESS.as_secs(),
                        last_sim,
                        f.duration_s,
                        out.display()
                    );
                }
            }
        }
        if let Some(why) = recorder_gone(sup.as_deref(), threads, mon.sim_time()) {
            // The recording is a result of the session: one that ends early is not hidden
            // behind a completed run (docs/sessions.md).
            status!(a, "vtol run: {why}; stopping the session");
            reasons.push(why);
            return Ok(false);
        }
        if ended_early || handle_events(&mut sup, events) {
            // Let the last messages in: until nothing arrived for 300 ms (at most 5 s).
            let until = Instant::now() + Duration::from_secs(5);
            let mut quiet_since = Instant::now();
            let mut seen = mon.samples.len();
            while Instant::now() < until && quiet_since.elapsed() < Duration::from_millis(300) {
                mon.poll(Duration::from_millis(20))?;
                if mon.samples.len() != seen {
                    seen = mon.samples.len();
                    quiet_since = Instant::now();
                }
            }
            break;
        }
        if Instant::now() >= next_progress {
            next_progress += Duration::from_secs_f64(f.supervision.progress_s);
            let states: Vec<String> = mon.processes().values().map(|p| format!("{} {}", p.name, p.state)).collect();
            say(
                a.quiet || a.json,
                &format!(
                    "[{:7.2} s / {:.1} s] real-time factor {:6.2} | {}",
                    mon.sim_time(),
                    f.duration_s,
                    mon.realtime_factor(),
                    states.join(" · ")
                ),
            );
        }
        if stop.load(Ordering::Relaxed) {
            events.push("stopped by a signal".into());
            status!(a, "vtol run: stopped by a signal; stopping every process");
            return Ok(false);
        }
        if Instant::now() >= run_deadline {
            events.push(format!("stopped after the wall-clock limit of {max_wall:.0} s"));
            status!(a, "vtol run: wall-clock limit of {max_wall:.0} s reached; stopping");
            return Ok(false);
        }
    }
    // Whether the node ran every step is its exit report's to say (`ExitReports`); the
    // monitor may have missed the very last states of a transport that closes with them.
    Ok(true)
}

/// Why the session's recorder is gone for good, if it is (it is never restarted: a new
/// one would start a new file).
fn recorder_gone(sup: Option<&Supervisor>, threads: Option<&Threads>, sim_s: f64) -> Option<String> {
    let how = match (sup, threads) {
        (Some(s), _) if s.has("recorder") && !s.is_running("recorder") => s.last_status("recorder").unwrap_or_else(|| "exited".into()),
        (None, Some(t)) if t.handles.iter().any(|(n, h)| n == "recorder" && h.is_finished()) => "its thread ended".into(),
        _ => return None,
    };
    Some(format!("the recorder stopped during the session ({how}) at {sim_s:.3} s simulated: the recording ends there"))
}

#[allow(clippy::too_many_arguments)]
fn summarize(
    a: &Args,
    session: &Session,
    mon: &mut Monitor,
    completed: bool,
    wall: Duration,
    events: Vec<String>,
    restarts: Vec<(String, u32)>,
    reports: ExitReports,
    mut reasons: Vec<String>,
    out: &Path,
    core: Option<usize>,
) -> Result<()> {
    mon.settle_commands();
    let f = &session.file;
    let tracking = mon.tracking();
    let failures: Vec<FailureReport> = mon.samples.failure_reports();
    for t in tracking.iter().filter(|t| !t.pass) {
        reasons.push(format!(
            "{} ({}) command {:.3} {} from {:.2} s to {:.2} s: {} (limit {} s, band ±{:.3} {})",
            t.axis,
            t.law,
            t.command,
            t.unit,
            t.from_s,
            t.to_s,
            t.settled_after_s.map_or("never settled".into(), |v| format!("settled after {v:.3} s")),
            monitor::SETTLE_LIMIT_S,
            t.band,
            t.unit
        ));
    }
    let procs: Vec<ProcessHealth> = mon.processes().values().cloned().collect();
    let node = mon.processes().get("node");
    let sim = mon.sim_time();
    let wall_s = wall.as_secs_f64();
    let png = out.join(format!("{}.png", f.name));
    let png_ok = match plot_session(&png, session, mon) {
        Ok(()) => Some(png.display().to_string()),
        Err(e) => {
            eprintln!("warning: no plot: {e:#}");
            None
        }
    };
    let summary = RunSummary {
        session: f.name.clone(),
        session_file: session.path.display().to_string(),
        aircraft: f.aircraft.display().to_string(),
        transport: f.transport.kind.name().into(),
        pacing: f.pacing.name().into(),
        placement: core.map_or("unpinned".into(), |c| format!("core {c}")),
        dt_s: f.dt_s,
        duration_s: f.duration_s,
        steps_expected: session.steps(),
        completed,
        ok: reasons.is_empty(),
        reasons: reasons.clone(),
        sim_time_s: sim,
        wall_s,
        realtime_factor: sim / wall_s.max(1e-9),
        steps_per_s: mon.samples.len() as f64 / wall_s.max(1e-9),
        all_commands_pass: tracking.iter().all(|t| t.pass),
        tracking,
        failures,
        deadline_misses: node.map_or(0, |n| n.overruns),
        skipped_steps: node.map_or(0, |n| n.skipped_steps),
        lateness_max_s: node.map_or(0.0, |n| n.lateness_max_s),
        rejected_total: procs.iter().map(|p| p.rejected.values().sum::<u64>()).sum(),
        processes: procs,
        events,
        restarts,
        png: png_ok,
        first_position_ned: mon.samples.first().map_or([0.0; 3], |s| s.position_ned),
        last_position_ned: mon.samples.last().map_or([0.0; 3], |s| s.position_ned),
        state_stream_hash: mon.samples.state_hash(),
        states_received: mon.samples.len() as usize,
        published: reports.published,
        node_state_digest: reports.node_state_digest,
        launcher_peak_rss_kb: peak_rss_kb(),
        recording: session.process("recorder").filter(|p| p.enabled).map(|_| recording_path(session, out).display().to_string()),
    };
    let json = serde_json::to_string_pretty(&summary)?;
    if a.json {
        println!("{json}");
    } else {
        print_summary(&summary);
    }
    std::fs::write(out.join("summary.json"), json).with_context(|| format!("cannot write {}/summary.json", out.display()))?;
    status!(a, "wrote {}/summary.json", out.display());
    if !reasons.is_empty() {
        bail!("session {} failed: {}", f.name, reasons.join("; "));
    }
    Ok(())
}

fn print_summary(s: &RunSummary) {
    println!();
    println!(
        "session {}: {} ({} steps of {} s), {:.2} s simulated in {:.2} s wall: real-time factor {:.2}, {:.0} steps/s",
        s.session,
        if s.completed { "completed" } else { "INCOMPLETE" },
        s.steps_expected,
        s.dt_s,
        s.sim_time_s,
        s.wall_s,
        s.realtime_factor,
        s.steps_per_s
    );
    println!("tracking (band, settled within {} s of the command?):", monitor::SETTLE_LIMIT_S);
    println!(
        "  {:<9} {:<5} {:>7} {:>7} {:>9} {:>6} {:>10} {:>12} {:>12}",
        "axis", "law", "from s", "to s", "command", "unit", "settled s", "steady err", "max err >3s"
    );
    for t in &s.tracking {
        println!(
            "  {:<9} {:<5} {:>7.2} {:>7.2} {:>9.3} {:>6} {:>10} {:>12.4} {:>12.4} {}",
            t.axis,
            t.law,
            t.from_s,
            t.to_s,
            t.command,
            t.unit,
            t.settled_after_s.map_or("never".into(), |v| format!("{v:.3}")),
            t.steady_state_error,
            t.max_error_after_limit,
            if t.pass { "ok" } else { "FAIL" }
        );
    }
    for fr in &s.failures {
        println!(
            "failure of {} at {:.2} s: over the next {:.0} s the aircraft stayed within {:.3} m horizontally ({:.3} m in 3-D) of its position",
            fr.effector, fr.at_s, fr.window_s, fr.max_horizontal_m, fr.max_distance_m
        );
    }
    println!(
        "node: deadline misses {}, skipped steps {}, largest lateness {:.3} ms; messages rejected: {}",
        s.deadline_misses,
        s.skipped_steps,
        s.lateness_max_s * 1e3,
        s.rejected_total
    );
    for p in &s.processes {
        let rej: Vec<String> = p.rejected.iter().map(|(k, v)| format!("{k} {v}")).collect();
        println!(
            "  {:<10} last {:<9} states seen {:<30} epochs {}{}{}",
            p.name,
            p.state,
            p.states_seen.join(","),
            p.epochs,
            if p.failsafes_seen.is_empty() { String::new() } else { format!(" failsafe {}", p.failsafes_seen.join(",")) },
            if rej.is_empty() { String::new() } else { format!(" rejected: {}", rej.join(", ")) }
        );
    }
    for (n, r) in &s.restarts {
        if *r > 0 {
            println!("  {n} restarted {r} time(s)");
        }
    }
    if let Some(r) = &s.recording {
        println!("recorded into {r} (vtol recording info {r})");
    }
    if let Some(kb) = s.launcher_peak_rss_kb {
        println!("launcher peak memory {:.1} MB", kb as f64 / 1024.0);
    }
    for r in &s.reasons {
        println!("NOT OK: {r}");
    }
}

/// Commands against responses, one panel per axis (the paper's Figure 25).
fn plot_session(path: &Path, session: &Session, mon: &Monitor) -> Result<()> {
    let laws = mon.laws();
    let mut panels = Vec::new();
    for (ai, axis) in Axis::ALL.iter().enumerate() {
        let law = laws.of(*axis);
        let edge = |v: f64| CommandScaling::si_to_edge(law, v);
        let pts = |g: &dyn Fn(&monitor::Sample) -> f64| -> Vec<(f64, f64)> {
            mon.samples.plot_samples().iter().map(|s| (s.t, edge(g(s)))).filter(|p| p.1.is_finite()).collect()
        };
        panels.push(Panel {
            title: format!("{} ({})", axis.name(), law.name()),
            y_label: CommandScaling::edge_unit(law).into(),
            series: vec![
                Series { name: "command".into(), points: pts(&|s| s.command[ai]) },
                Series { name: "response".into(), points: pts(&|s| monitor::response(s, *axis, law)) },
            ],
        });
    }
    panel_plot(path, &format!("{}: commands and responses", session.file.name), "time, s", &panels)
}
