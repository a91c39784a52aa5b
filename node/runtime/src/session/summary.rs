//! The summary of a session run (`summary.json`): from the monitor (tracking of every
//! command, failures, health of every process, the state stream's hash) and from each
//! process's result file (what it published, the node's end and state digest).

use std::collections::BTreeMap;
use std::path::Path;
use std::time::Duration;

use serde::Serialize;
use vtol_bus::launcher::ProcessResult;

use super::error::SessionError;
use super::monitor::{AxisStats, CommandReport, FailureReport, Monitor, ProcessHealth, SETTLE_LIMIT_S};
use super::plan::SessionPlan;

/// The summary written to `summary.json`.
#[derive(Clone, Debug, Serialize)]
pub struct RunSummary {
    pub session: String,
    pub session_file: String,
    pub aircraft: String,
    pub transport: String,
    pub pacing: String,
    /// Where the pilot's inputs came from (`script`, `keyboard`, `gamepad`).
    pub pilot: String,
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
    /// One row per stretch of constant command of a scripted pilot; empty for a person
    /// at the controls (whose command changes at nearly every step): `axis_stats` then.
    pub tracking: Vec<CommandReport>,
    pub all_commands_pass: bool,
    /// Per commanded axis over the whole session: RMS and largest error, time in band.
    pub axis_stats: Vec<AxisStats>,
    /// Steps with an effector demand saturated (on a limit it was not on at the trim).
    pub saturated_steps: u64,
    /// The flight-envelope bands of `[bands]`, checked.
    pub bands: Vec<crate::session::monitor::BandReport>,
    pub failures: Vec<FailureReport>,
    pub processes: Vec<ProcessHealth>,
    pub deadline_misses: u64,
    pub skipped_steps: u64,
    pub lateness_max_s: f64,
    pub rejected_total: u64,
    pub events: Vec<String>,
    pub restarts: Vec<(String, u32)>,
    /// The plot of commands against responses, when one was drawn.
    pub png: Option<String>,
    /// What the plot shows, when one was drawn.
    pub plot: Option<PlotOutline>,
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

/// What a session's plot shows: its panels' titles and its markers' labels.
#[derive(Clone, Debug, Default, Serialize)]
pub struct PlotOutline {
    /// Panel titles, top to bottom.
    pub panels: Vec<String>,
    /// Marker labels (vertical lines at failures), in time order.
    pub markers: Vec<String>,
}

impl RunSummary {
    /// Writes it as `summary.json` into `out`; returns the JSON.
    pub fn write(&self, out: &Path) -> Result<String, SessionError> {
        let json = serde_json::to_string_pretty(self).expect("a summary serializes");
        let path = out.join("summary.json");
        std::fs::write(&path, &json).map_err(|source| SessionError::Write { path, source })?;
        Ok(json)
    }
}

/// What the processes said at exit: per process, what it published; the node's state digest.
#[derive(Default)]
pub struct ExitReports {
    published: BTreeMap<String, BTreeMap<String, u64>>,
    node_state_digest: Option<String>,
    /// Why the node stopped (`steps`, `signal`, `wall_time`) and after how many steps.
    node_stop: Option<(String, u64)>,
}

impl ExitReports {
    /// From each process's result (its file, or its thread's return value); a process that
    /// failed or was killed reports nothing.
    pub fn from_results(results: &BTreeMap<String, ProcessResult>) -> Self {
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

/// This process's peak resident set, kB (Linux `/proc/self/status`).
fn peak_rss_kb() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    status.lines().find_map(|l| l.strip_prefix("VmHWM:")).and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
}

/// The end of a run as the launcher saw it.
pub struct RunEnd {
    /// The supervision ended normally (not by a signal, a limit, a lost recorder).
    pub ran: bool,
    /// Wall-clock time since the monitor joined.
    pub wall: Duration,
    /// What happened.
    pub events: Vec<String>,
    /// Why the session is not ok so far.
    pub reasons: Vec<String>,
    /// Restarts per process.
    pub restarts: Vec<(String, u32)>,
    /// Each process's result.
    pub results: BTreeMap<String, ProcessResult>,
}

/// The summary of the run of `plan`.
pub fn summarize(plan: &SessionPlan, mon: &mut Monitor, end: RunEnd) -> RunSummary {
    let RunEnd { ran, wall, events, mut reasons, restarts, results } = end;
    let session = &plan.session;
    let f = &session.file;
    if let Some(r) = results.get("recorder").filter(|r| r.ok && !r.incomplete.is_empty()) {
        reasons.push(format!("the recording is incomplete: {}", r.incomplete.join("; ")));
    }
    let reports = ExitReports::from_results(&results);
    // The node says whether it ran every step; without its report (killed), the states the
    // monitor received do.
    let last = session.steps() as f64 * f.dt_s;
    let completed = ran
        && match &reports.node_stop {
            Some((stop, steps)) => stop == "steps" && *steps >= session.steps(),
            None => mon.sim_time() >= last - 0.5 * f.dt_s,
        };
    if !completed {
        let why = match &reports.node_stop {
            Some((stop, steps)) => format!("the node stopped ({stop}) after {steps} of {} steps", session.steps()),
            None => "the node did not report its end".into(),
        };
        // A loop that never got going says what it was waiting for, not only that it stopped.
        // (Their last Health says Stopping: the ones that waited and never stepped.)
        let waiting: Vec<&str> = mon
            .processes()
            .values()
            .filter(|p| p.step == 0 && p.states_seen.iter().any(|s| s == "Waiting"))
            .map(|p| p.name.as_str())
            .collect();
        let waited = match (waiting.is_empty(), vtol_bus::launcher::waiting_for_outside(&plan.expected_outside())) {
            (true, _) => String::new(),
            (false, Some(outside)) => format!("; {} {outside}", waiting.join(", ")),
            (false, None) => format!("; {} waiting for their inputs (see their logs)", waiting.join(", ")),
        };
        reasons.insert(
            0,
            format!("the session did not run to its end (simulated {:.3} s of {} s; {why}{waited})", mon.sim_time(), f.duration_s),
        );
    }
    mon.settle_commands();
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
            SETTLE_LIMIT_S,
            t.band,
            t.unit
        ));
    }
    let bands = mon.bands.reports();
    for b in bands.iter().filter(|b| !b.pass) {
        reasons.push(format!("{} band: {:.3} {} at {:.2} s ({}), limit {} {}", b.band, b.worst, b.unit, b.at_s, b.detail, b.limit, b.unit));
    }
    let procs: Vec<ProcessHealth> = mon.processes().values().cloned().collect();
    let node = mon.processes().get("node");
    let sim = mon.sim_time();
    let wall_s = wall.as_secs_f64();
    RunSummary {
        session: f.name.clone(),
        session_file: session.path.display().to_string(),
        aircraft: f.aircraft.display().to_string(),
        transport: f.transport.kind.name().into(),
        pacing: f.pacing.name().into(),
        // The session file's own word for it.
        pilot: serde_json::to_value(f.pilot.input).ok().and_then(|v| v.as_str().map(str::to_string)).unwrap_or_default(),
        placement: plan.core.map_or("unpinned".into(), |c| format!("core {c}")),
        dt_s: f.dt_s,
        duration_s: f.duration_s,
        steps_expected: session.steps(),
        completed,
        ok: reasons.is_empty(),
        reasons,
        sim_time_s: sim,
        wall_s,
        realtime_factor: sim / wall_s.max(1e-9),
        steps_per_s: mon.samples.len() as f64 / wall_s.max(1e-9),
        all_commands_pass: tracking.iter().all(|t| t.pass),
        tracking,
        axis_stats: mon.samples.axis_stats(),
        saturated_steps: mon.effectors.saturated_steps(),
        bands,
        failures,
        deadline_misses: node.map_or(0, |n| n.overruns),
        skipped_steps: node.map_or(0, |n| n.skipped_steps),
        lateness_max_s: node.map_or(0.0, |n| n.lateness_max_s),
        rejected_total: procs.iter().map(|p| p.rejected.values().sum::<u64>()).sum(),
        processes: procs,
        events,
        restarts,
        png: None,
        plot: None,
        first_position_ned: mon.samples.first().map_or([0.0; 3], |s| s.position_ned),
        last_position_ned: mon.samples.last().map_or([0.0; 3], |s| s.position_ned),
        state_stream_hash: mon.samples.state_hash(),
        states_received: mon.samples.len() as usize,
        published: reports.published,
        node_state_digest: reports.node_state_digest,
        launcher_peak_rss_kb: peak_rss_kb(),
        recording: plan.recording.as_ref().map(|p| p.display().to_string()),
    }
}
