//! Watching a running session: every process's start-up Health, then progress until the
//! node has run every step or stopped; crashed processes are reported (and restarted by the
//! [`Supervisor`] when the session says so), a recorder gone for good or a lockstep loop
//! stalled behind a dead process ends the session, and so do a signal and the wall-clock
//! limit.

use std::sync::atomic::Ordering;
use std::time::{Duration, Instant};

use vtol_messages::Pacing;

use super::error::SessionError;
use super::launch::{signal_flag, Hosted, Reporter};
use super::monitor::Monitor;
use super::plan::SessionPlan;
use crate::supervisor::{Event, Supervisor};
use vtol_bus::launcher::{waiting_for_outside, WaitingNote};

/// How long the simulation may stand still, with a process gone for good, before the
/// launcher gives up on the session.
pub const STALL_WITH_A_DEAD_PROCESS: Duration = Duration::from_secs(5);

/// What the supervision collects for the summary.
#[derive(Default)]
pub struct Watch {
    /// What happened, one line each.
    pub events: Vec<String>,
    /// Why the session is not ok, one line each.
    pub reasons: Vec<String>,
}

/// Reports the supervisor's events; true once the node has ended (its process exited or its
/// thread returned).
fn handle_events(plan: &SessionPlan, hosted: &mut Hosted, watch: &mut Watch, rep: &mut dyn Reporter) -> bool {
    let mut node_done = false;
    match hosted {
        Hosted::Children(s) => {
            let pid_dir = plan.out.join("pids");
            for e in s.poll() {
                match &e {
                    Event::Started { name, pid, .. } => {
                        let _ = std::fs::write(pid_dir.join(name), pid.to_string());
                    }
                    Event::Exited { name, .. } if name == "node" => node_done = true,
                    Event::Exited { .. } => {}
                }
                let line = plan.describe_event(&e);
                rep.status(&line);
                watch.events.push(line);
            }
        }
        Hosted::Threads(t) => node_done = t.finished("node"),
    }
    node_done
}

/// True once the process that reads the terminal (the keyboard pilot) has quit on the
/// pilot's request: it exited with success and is not restarted (a thread: it returned).
fn pilot_quit(plan: &SessionPlan, hosted: &Hosted) -> bool {
    if !plan.process("pilot").is_some_and(|p| p.terminal) {
        return false;
    }
    match hosted {
        Hosted::Children(s) => s.has("pilot") && s.succeeded("pilot"),
        Hosted::Threads(t) => t.finished("pilot"),
    }
}

/// Why the session's recorder is gone for good, if it is (it is never restarted: a new one
/// would start a new file).
fn recorder_gone(hosted: &Hosted, sim_s: f64) -> Option<String> {
    let how = match hosted {
        Hosted::Children(s) if s.has("recorder") && !s.is_running("recorder") => {
            s.last_status("recorder").unwrap_or_else(|| "exited".into())
        }
        Hosted::Threads(t) if t.finished("recorder") => "its thread ended".into(),
        _ => return None,
    };
    Some(format!("the recorder stopped during the session ({how}) at {sim_s:.3} s simulated: the recording ends there"))
}

/// Waits for every process, then until the node has run every step (or stopped). Returns
/// whether the session ran to its end.
pub fn supervise(
    plan: &SessionPlan,
    mon: &mut Monitor,
    hosted: &mut Hosted,
    watch: &mut Watch,
    rep: &mut dyn Reporter,
) -> Result<bool, SessionError> {
    let f = &plan.session.file;
    let _ = std::fs::create_dir_all(plan.out.join("pids"));
    // Start-up: every process reports Health.
    let deadline = Instant::now() + Duration::from_secs_f64(f.supervision.connect_timeout_s);
    let mut ended_early = false;
    loop {
        mon.poll(Duration::from_millis(20))?;
        let missing = mon.missing();
        if handle_events(plan, hosted, watch, rep) {
            // A node that ran every step before every process was heard from (a very high
            // real-time factor, a short session) did not fail: its run is judged as any other.
            if hosted.supervisor().is_some_and(|s| !s.succeeded("node")) {
                let how = watch.events.iter().rev().find(|e| e.starts_with("node (pid")).cloned().unwrap_or_else(|| "node exited".into());
                return Err(SessionError::StoppedAtStart { name: "node".into(), how, log: plan.out.join("logs/node.log") });
            }
            let unheard = if missing.is_empty() { "none".to_string() } else { missing.join(", ") };
            let line = format!("the node ended its run during start-up (not heard from yet: {unheard})");
            rep.status(&line);
            watch.events.push(line);
            ended_early = true;
            break;
        }
        if missing.is_empty() {
            break;
        }
        if let Some(s) = hosted.supervisor() {
            if let Some(dead) = missing.iter().find(|n| !s.is_running(n)) {
                let log = plan.out.join("logs").join(format!("{dead}.log"));
                return Err(SessionError::StoppedAtStart { name: dead.clone(), how: "not restarted".into(), log });
            }
        }
        if signal_flag()?.load(Ordering::Relaxed) {
            return Err(SessionError::Interrupted);
        }
        if Instant::now() >= deadline {
            return Err(SessionError::NoHealth { missing, timeout_s: f.supervision.connect_timeout_s, out: plan.out.clone() });
        }
    }
    if !ended_early {
        rep.status("all processes connected");
    }
    let max_wall = if f.supervision.max_wall_s > 0.0 {
        f.supervision.max_wall_s
    } else if f.pacing == Pacing::Realtime {
        10.0 * f.duration_s / f.realtime_factor + 30.0
    } else {
        600.0
    };
    let run_deadline = Instant::now() + Duration::from_secs_f64(max_wall);
    let stop = signal_flag()?;
    let mut next_progress = Instant::now() + Duration::from_secs_f64(f.supervision.progress_s);
    // Simulated time and when it last advanced. In lockstep, a process that exited for good
    // (no restart left) while the simulation stands still (the node waits for the whole loop
    // to start) could only end by the wall-clock limit, so the session stops at once instead.
    // (Once the loop runs, the node's failsafe flies on without the process.)
    let lockstep = f.pacing == Pacing::Lockstep;
    let (mut last_sim, mut last_advance) = (mon.sim_time(), Instant::now());
    let mut waiting = WaitingWatch::default();
    loop {
        mon.poll(Duration::from_millis(20))?;
        waiting.report(plan, mon, watch, rep);
        if mon.sim_time() != last_sim {
            (last_sim, last_advance) = (mon.sim_time(), Instant::now());
        }
        if let Some(s) = hosted.supervisor() {
            if lockstep && last_advance.elapsed() >= STALL_WITH_A_DEAD_PROCESS {
                if let Some(dead) = mon.processes().values().map(|p| &p.name).find(|n| !s.is_running(n) && !s.succeeded(n)) {
                    return Err(stalled(plan, s, dead, last_sim));
                }
            }
        }
        if let Some(why) = recorder_gone(hosted, mon.sim_time()) {
            // The recording is a result of the session: one that ends early is not hidden
            // behind a completed run (docs/sessions.md).
            rep.status(&format!("vtol run: {why}; stopping the session"));
            watch.reasons.push(why);
            return Ok(false);
        }
        let node_ended = ended_early || handle_events(plan, hosted, watch, rep);
        if !node_ended && pilot_quit(plan, hosted) {
            let line = format!("the pilot quit at the keyboard (Esc or Ctrl-C) at {:.2} s simulated; stopping the session", mon.sim_time());
            rep.status(&format!("vtol run: {line}"));
            watch.events.push(line);
            return Ok(false);
        }
        if node_ended {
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
            rep.progress(&format!(
                "[{:7.2} s / {:.1} s] real-time factor {:6.2} | {}",
                mon.sim_time(),
                f.duration_s,
                mon.realtime_factor(),
                states.join(" · ")
            ));
        }
        if stop.load(Ordering::Relaxed) {
            watch.events.push("stopped by a signal".into());
            rep.status("vtol run: stopped by a signal; stopping every process");
            return Ok(false);
        }
        if Instant::now() >= run_deadline {
            watch.events.push(format!("stopped after the wall-clock limit of {max_wall:.0} s"));
            rep.status(&format!("vtol run: wall-clock limit of {max_wall:.0} s reached; stopping"));
            return Ok(false);
        }
    }
    // Whether the node ran every step is its exit report's to say; the monitor may have
    // missed the very last states of a transport that closes with them.
    Ok(true)
}

/// Says on the console, every [`WaitingNote::EVERY`], which processes report `Waiting` in
/// their Health and for what (the session's outside processes, or a lockstep node's first
/// command), and once when the wait is over: a session waiting for a process never waits
/// silently.
#[derive(Default)]
struct WaitingWatch {
    next: Option<Instant>,
    was_waiting: bool,
}

impl WaitingWatch {
    fn report(&mut self, plan: &SessionPlan, mon: &Monitor, watch: &mut Watch, rep: &mut dyn Reporter) {
        let waiting: Vec<&str> = mon.processes().values().filter(|p| p.state == "Waiting").map(|p| p.name.as_str()).collect();
        if waiting.is_empty() {
            if std::mem::take(&mut self.was_waiting) {
                let line = match plan.outside.is_empty() {
                    true => "vtol run: the wait is over: the loop runs".to_string(),
                    false => format!(
                        "vtol run: the outside {} is heard: the loop runs",
                        plan.outside.iter().map(|o| o.name).collect::<Vec<_>>().join(", ")
                    ),
                };
                rep.status(&line);
                watch.events.push(line);
                self.next = None;
            }
            return;
        }
        let now = Instant::now();
        if self.next.is_some_and(|t| now < t) {
            return;
        }
        self.next = Some(now + WaitingNote::EVERY);
        let what = match waiting_for_outside(&plan.expected_outside()) {
            Some(outside) => outside,
            None => "waiting for the loop's first command (lockstep: the node steps only on the command answering its state; is every bridge of the loop running?)".into(),
        };
        let line = format!("vtol run: {what} ({} waiting, see their logs)", waiting.join(", "));
        rep.status(&line);
        if !self.was_waiting {
            watch.events.push(line);
        }
        self.was_waiting = true;
    }
}

fn stalled(plan: &SessionPlan, s: &Supervisor, dead: &str, sim_s: f64) -> SessionError {
    SessionError::Stalled {
        name: dead.to_string(),
        restarts: s.restarts(dead),
        stall_s: STALL_WITH_A_DEAD_PROCESS.as_secs(),
        sim_s,
        duration_s: plan.session.file.duration_s,
        log: plan.out.join("logs").join(format!("{dead}.log")),
    }
}
