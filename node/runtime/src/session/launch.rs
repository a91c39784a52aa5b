//! Starting a session's processes and stopping them: child processes under the
//! [`Supervisor`], or threads of the launcher for the in-process transport, each started
//! from its plan file. A bridge thread is run by an injected [`BridgeRunner`] (the `vtol`
//! command supplies the bridges' own): this crate may not depend on the bridges (DESIGN.md,
//! Layout).
//!
//! The recorder starts first, the bridges once it reports Health (it then holds every
//! message they publish, their first Health included), the node once they all report, i.e.
//! once all their subscriptions exist: the bus keeps no history, and a bridge that
//! subscribed after its upstream's first message would wait forever for it (the node
//! re-announces its state, but a bridge does not re-send what it already sent). The bridges
//! start one at a time, each once the one before it reported: processes that set up their
//! iceoryx2 nodes and services all at once (and clean up dead nodes meanwhile) were seen to
//! hang one of them before its first Health (iceoryx2 issues #1578, #1584 describe such
//! races). Each start costs well under a second.

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use vtol_bus::launcher::ProcessResult;

use super::error::SessionError;
use super::monitor::Monitor;
use super::plan::{Hosting, SessionPlan};
use crate::supervisor::{ProcessSpec, Supervisor};

/// An error of a bridge run in a thread, whatever its type.
pub type BoxError = Box<dyn std::error::Error + Send + Sync>;

/// What runs a bridge of the session as a thread of the launcher (in-process transport).
pub trait BridgeRunner: Send + Sync {
    /// Runs bridge `bridge` ("pilot", "fcs", "allocation", "actuators", "recorder", "viewer") from its
    /// plan file `plan` until `stop` is set; returns its result.
    fn run(&self, bridge: &str, plan: &Path, stop: &AtomicBool) -> Result<ProcessResult, BoxError>;
}

/// Where the launcher's lines go: status lines (what happens: starts, exits, stops) and
/// progress lines (once per `[supervision] progress_s`).
pub trait Reporter {
    /// A line about what happened.
    fn status(&mut self, line: &str);
    /// A progress line.
    fn progress(&mut self, line: &str);
}

/// The launcher's lines on the console: on stdout, or on stderr when stdout carries a JSON
/// summary alone; progress lines only when neither `quiet` nor `json`.
pub struct Console {
    /// Stdout is for the JSON summary: lines go to stderr, progress is dropped.
    pub json: bool,
    /// No progress lines.
    pub quiet: bool,
}

impl Reporter for Console {
    fn status(&mut self, line: &str) {
        if self.json {
            eprintln!("{line}");
        } else {
            println!("{line}");
        }
    }

    fn progress(&mut self, line: &str) {
        if !(self.quiet || self.json) {
            self.status(line);
        }
    }
}

/// A session's processes run as threads, all stopped by one flag.
#[derive(Default)]
pub struct Threads {
    stop: Arc<AtomicBool>,
    pub(super) handles: Vec<(String, JoinHandle<Result<ProcessResult, BoxError>>)>,
}

impl Threads {
    /// Sets the stop flag and joins every thread: (name, its result or error).
    fn stop_and_join(self) -> Vec<(String, std::thread::Result<Result<ProcessResult, BoxError>>)> {
        self.stop.store(true, Ordering::SeqCst);
        self.handles.into_iter().map(|(n, h)| (n, h.join())).collect()
    }

    /// Whether the thread of `name` has ended.
    pub(super) fn finished(&self, name: &str) -> bool {
        self.handles.iter().any(|(n, h)| n == name && h.is_finished())
    }

    /// Starts processes `names` of `plan` as threads.
    fn start(&mut self, plan: &SessionPlan, names: &[&'static str], runner: &Arc<dyn BridgeRunner>) -> Result<(), SessionError> {
        for &name in names {
            let p = plan.process(name).expect("a planned process");
            let stop = self.stop.clone();
            let node = (name == "node").then(|| plan.node_config(p));
            let (runner, path) = (runner.clone(), p.plan.clone());
            let h = std::thread::Builder::new()
                .name(name.to_string())
                .spawn(move || -> Result<ProcessResult, BoxError> {
                    match node {
                        Some(cfg) => Ok(crate::run_until(cfg, &stop)?.result(name)),
                        None => runner.run(name, &path, &stop),
                    }
                })
                .map_err(|source| SessionError::Thread { name: name.to_string(), source })?;
            self.handles.push((name.to_string(), h));
        }
        Ok(())
    }
}

/// The running processes of a session.
pub enum Hosted {
    /// Child processes.
    Children(Supervisor),
    /// Threads.
    Threads(Threads),
}

impl Hosted {
    /// The supervisor of child processes.
    pub fn supervisor(&self) -> Option<&Supervisor> {
        match self {
            Hosted::Children(s) => Some(s),
            Hosted::Threads(_) => None,
        }
    }

    /// Restarts of `name` so far.
    pub fn restarts(&self, name: &str) -> u32 {
        self.supervisor().map_or(0, |s| s.restarts(name))
    }
}

/// The process-wide stop flag set by SIGINT/SIGTERM.
pub fn signal_flag() -> Result<Arc<AtomicBool>, SessionError> {
    vtol_bus::launcher::stop_flag("vtol run").map_err(SessionError::Signal)
}

/// Waits until every process of `who` has reported Health. `dead()` names a process of the
/// phase that stopped, so that a bridge failing at start (e.g. a recorder that cannot create
/// its file) ends the wait at once with its error.
fn wait_for(plan: &SessionPlan, mon: &mut Monitor, who: &[&str], dead: &mut dyn FnMut() -> Option<String>) -> Result<(), SessionError> {
    let timeout_s = plan.session.file.supervision.connect_timeout_s;
    let deadline = Instant::now() + Duration::from_secs_f64(timeout_s);
    loop {
        let missing: Vec<String> = mon.missing().into_iter().filter(|n| who.contains(&n.as_str())).collect();
        if missing.is_empty() {
            return Ok(());
        }
        if let Some(name) = dead() {
            let log = plan.out.join("logs").join(format!("{name}.log"));
            let last = std::fs::read_to_string(&log).ok().and_then(|t| t.lines().last().map(str::to_string));
            return Err(SessionError::StoppedAtStart { name, how: last.unwrap_or_else(|| "no output".into()), log });
        }
        if signal_flag()?.load(Ordering::Relaxed) {
            return Err(SessionError::Interrupted);
        }
        if Instant::now() >= deadline {
            return Err(SessionError::NoHealth { missing, timeout_s, out: plan.out.clone() });
        }
        mon.poll(Duration::from_millis(20))?;
    }
}

/// Starts every process of `plan` in its phases (module doc), `program` being the `vtol`
/// executable that runs child processes; stops what it started when a phase fails.
pub fn start(
    plan: &SessionPlan,
    mon: &mut Monitor,
    program: &Path,
    runner: &Arc<dyn BridgeRunner>,
    rep: &mut dyn Reporter,
) -> Result<Hosted, SessionError> {
    let phases = plan.phases();
    let f = &plan.session.file;
    if plan.hosting == Hosting::Threads {
        let mut t = Threads::default();
        for (i, phase) in phases.iter().enumerate() {
            if let Err(e) = t.start(plan, phase, runner) {
                t.stop_and_join();
                return Err(e);
            }
            if i + 1 == phases.len() {
                break;
            }
            let mut dead = || t.handles.iter().find(|(n, h)| phase.contains(&n.as_str()) && h.is_finished()).map(|(n, _)| n.clone());
            if let Err(e) = wait_for(plan, mon, phase, &mut dead) {
                // A thread's own error says more than its missing log.
                let errors: Vec<String> = t
                    .stop_and_join()
                    .into_iter()
                    .filter_map(|(n, r)| r.ok().and_then(|r| r.err()).map(|err| format!("{n}: {err}")))
                    .collect();
                return Err(if errors.is_empty() { e } else { SessionError::Threads(errors) });
            }
        }
        return Ok(Hosted::Threads(t));
    }
    let mut specs: Vec<ProcessSpec> = plan
        .processes
        .iter()
        .map(|p| {
            let (program, args) = plan.command_line(p, program);
            ProcessSpec {
                name: p.name.to_string(),
                program,
                args,
                cpu: p.cpu,
                restart: p.restart,
                max_restarts: f.supervision.max_restarts,
                log: Some(p.log.clone()),
                terminal: p.terminal,
            }
        })
        .collect();
    let mut s = Supervisor::start(Vec::new())?;
    for (i, phase) in phases.iter().enumerate() {
        let (now, later): (Vec<ProcessSpec>, Vec<ProcessSpec>) = specs.into_iter().partition(|p| phase.contains(&p.name.as_str()));
        specs = later;
        s.add(now)?;
        if i + 1 == phases.len() {
            break;
        }
        let mut dead = || {
            // Not `poll`: its events (starts, with the pids) are reported by the supervision.
            s.check();
            phase.iter().find(|n| !s.is_running(n)).map(|n| n.to_string())
        };
        if let Err(e) = wait_for(plan, mon, phase, &mut dead) {
            for ev in s.poll() {
                rep.status(&plan.describe_event(&ev));
            }
            s.stop_all(Duration::from_secs(3));
            return Err(e);
        }
    }
    Ok(Hosted::Children(s))
}

/// Stops every process (the recorder last, so that it has every message the others
/// published) and collects their results: read back from their result files (a restarted
/// process rewrites its own: it is its last run's), or their threads' return values. Lines
/// about how each ended go to `events`.
pub fn stop(plan: &SessionPlan, hosted: Hosted, events: &mut Vec<String>) -> (BTreeMap<String, ProcessResult>, Vec<(String, u32)>) {
    let mut results = BTreeMap::new();
    let restarts = plan.names().iter().map(|n| (n.to_string(), hosted.restarts(n))).collect();
    match hosted {
        Hosted::Children(mut s) => {
            let mut ended = s.stop_where(|n| n != "recorder", Duration::from_secs(3));
            ended.extend(s.stop_all(Duration::from_secs(5)));
            for p in &plan.processes {
                match ProcessResult::read(&p.result) {
                    Ok(Some(r)) => drop(results.insert(p.name.to_string(), r)),
                    Ok(None) => {}
                    Err(e) => events.push(format!("{}: unreadable result: {e}", p.name)),
                }
            }
            for (name, how) in ended {
                events.push(format!("{name} stopped ({how})"));
            }
        }
        Hosted::Threads(t) => {
            for (name, joined) in t.stop_and_join() {
                match joined {
                    Ok(Ok(r)) => {
                        events.push(format!("{name}: {}", r.report.lines().next().unwrap_or_default()));
                        results.insert(name, r);
                    }
                    Ok(Err(e)) => events.push(format!("{name} failed: {e}")),
                    Err(_) => events.push(format!("{name} panicked")),
                }
            }
        }
    }
    (results, restarts)
}
