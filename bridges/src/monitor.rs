//! The session monitor: what `vtol run` watches on the bus while a session runs (progress,
//! health of every process) and what it reports at the end (tracking of every command,
//! deadline misses, rejected messages, failures), computed from the recorded samples by
//! pure functions ([`track_axis`], [`failure_deviation`]).

use std::collections::BTreeMap;
use std::time::{Duration, Instant};

use serde::Serialize;
use vtol_messages::topics::{self, publisher_id};
use vtol_messages::{AircraftState, EffectorHealth, EffectorStatus, Health, PilotInput, ProcessState, RejectReason};

use crate::io::{Input, InputCounters};
use crate::laws::{Axis, CommandScaling, Law, LawSelection};
use crate::session::SessionFile;
use crate::{BridgeContext, BridgeError};

/// One aircraft state with the pilot's commands in force at its step.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Sample {
    /// Simulation time, s.
    pub t: f64,
    /// Roll, pitch, yaw, rad.
    pub euler: [f64; 3],
    /// Body rates p, q, r, rad/s.
    pub rates: [f64; 3],
    /// Velocity NED, m/s.
    pub velocity_ned: [f64; 3],
    /// Position NED, m.
    pub position_ned: [f64; 3],
    /// Command of each axis (pitch, roll, yaw, vertical) in SI, from the stick and the laws;
    /// NaN before the first pilot input.
    pub command: [f64; 4],
}

/// The response of `axis` flown under `law`, in SI, the quantity its command sets.
pub fn response(s: &Sample, axis: Axis, law: Law) -> f64 {
    let [phi, theta, psi] = s.euler;
    let [p, q, r] = s.rates;
    let [vn, ve, vd] = s.velocity_ned;
    match (axis, law) {
        (Axis::Pitch, Law::Acah | Law::Acvh) => theta,
        (Axis::Roll, Law::Acah | Law::Acvh) => phi,
        // Euler angle rates (ZYX kinematics).
        (Axis::Pitch, Law::Att) => q * phi.cos() - r * phi.sin(),
        (Axis::Roll, Law::Att) => p + (q * phi.sin() + r * phi.cos()) * theta.tan(),
        (Axis::Pitch, Law::Sas) => q,
        (Axis::Roll, Law::Sas) => p,
        (Axis::Yaw, Law::Sas) => r,
        (Axis::Pitch, Law::Trc) => vn * psi.cos() + ve * psi.sin(),
        (Axis::Roll, Law::Trc) => -vn * psi.sin() + ve * psi.cos(),
        (Axis::Yaw, Law::Rchh) => (q * phi.sin() + r * phi.cos()) / theta.cos(),
        (Axis::Vertical, Law::Vrc) => -vd,
        _ => f64::NAN,
    }
}

/// The band a response must settle in (issue 5): attitude ±1°, rates ±2°/s, speeds
/// ±0.2 m/s; SI.
pub fn band(law: Law) -> f64 {
    match law {
        Law::Acah | Law::Acvh => 1f64.to_radians(),
        Law::Att | Law::Sas | Law::Rchh => 2f64.to_radians(),
        Law::Trc | Law::Vrc => 0.2,
    }
}

/// Longest time a response may take to enter its band, s (issue 5).
pub const SETTLE_LIMIT_S: f64 = 3.0;

/// How one response followed one command (a stretch of constant command on one axis).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CommandReport {
    /// Axis name.
    pub axis: String,
    /// Law name.
    pub law: String,
    /// Unit of `command` and the errors ("deg", "deg/s", "m/s").
    pub unit: String,
    /// When the command started and ended (the next command, or the end), s.
    pub from_s: f64,
    /// End of the stretch, s.
    pub to_s: f64,
    /// The command, edge units.
    pub command: f64,
    /// Half-width of the band, edge units.
    pub band: f64,
    /// Time after the command from which the response stayed in its band to the end of the
    /// stretch, s (`None`: never settled).
    pub settled_after_s: Option<f64>,
    /// Mean error over the last second of the stretch (steady-state error), edge units.
    pub steady_state_error: f64,
    /// Largest |error| after [`SETTLE_LIMIT_S`], edge units.
    pub max_error_after_limit: f64,
    /// Settled within [`SETTLE_LIMIT_S`] and stayed in the band.
    pub pass: bool,
}

/// Splits the samples of `axis` into stretches of constant command and reports each.
/// Stretches shorter than [`SETTLE_LIMIT_S`] are reported but cannot fail on settling.
pub fn track_axis(samples: &[Sample], axis: Axis, law: Law) -> Vec<CommandReport> {
    let ai = Axis::ALL.iter().position(|&a| a == axis).unwrap_or(0);
    let mut out = Vec::new();
    let mut start = 0;
    while start < samples.len() {
        let c = samples[start].command[ai];
        let mut end = start + 1;
        while end < samples.len() && samples[end].command[ai].to_bits() == c.to_bits() {
            end += 1;
        }
        if c.is_finite() {
            out.push(report_stretch(&samples[start..end], ai, axis, law, c));
        }
        start = end;
    }
    out
}

fn report_stretch(s: &[Sample], ai: usize, axis: Axis, law: Law, command: f64) -> CommandReport {
    let _ = ai;
    let from = s[0].t;
    let to = s[s.len() - 1].t;
    let b = band(law);
    let err = |x: &Sample| response(x, axis, law) - command;
    let last_out = s.iter().rposition(|x| err(x).abs() > b);
    let settled_after_s = match last_out {
        None => Some(0.0),
        Some(i) if i + 1 < s.len() => Some(s[i + 1].t - from),
        Some(_) => None,
    };
    let tail: Vec<f64> = s.iter().filter(|x| x.t >= to - 1.0).map(err).collect();
    let steady = tail.iter().sum::<f64>() / tail.len().max(1) as f64;
    let max_after = s.iter().filter(|x| x.t - from >= SETTLE_LIMIT_S).map(|x| err(x).abs()).fold(0.0, f64::max);
    let long_enough = to - from >= SETTLE_LIMIT_S;
    let pass = !long_enough || settled_after_s.is_some_and(|t| t <= SETTLE_LIMIT_S);
    let edge = |v: f64| CommandScaling::si_to_edge(law, v);
    CommandReport {
        axis: axis.name().into(),
        law: law.name().into(),
        unit: CommandScaling::edge_unit(law).into(),
        from_s: from,
        to_s: to,
        command: edge(command),
        band: edge(b),
        settled_after_s,
        steady_state_error: edge(steady),
        max_error_after_limit: edge(max_after),
        pass,
    }
}

/// Position deviation after a failure: the largest distance from the position at `at_s`
/// over the following `window_s`, m (horizontal, and 3-D).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FailureReport {
    /// Effector name.
    pub effector: String,
    /// When it failed, s.
    pub at_s: f64,
    /// Window observed, s (shorter than asked when the session ended first).
    pub window_s: f64,
    /// Largest horizontal distance from the position at failure, m.
    pub max_horizontal_m: f64,
    /// Largest 3-D distance, m.
    pub max_distance_m: f64,
}

/// See [`FailureReport`].
pub fn failure_deviation(samples: &[Sample], effector: &str, at_s: f64, window_s: f64) -> Option<FailureReport> {
    let i0 = samples.iter().position(|s| s.t >= at_s)?;
    let p0 = samples[i0].position_ned;
    let (mut h, mut d) = (0.0f64, 0.0f64);
    for s in samples[i0..].iter().take_while(|s| s.t <= at_s + window_s) {
        let dx = [s.position_ned[0] - p0[0], s.position_ned[1] - p0[1], s.position_ned[2] - p0[2]];
        h = h.max(dx[0].hypot(dx[1]));
        d = d.max((dx[0] * dx[0] + dx[1] * dx[1] + dx[2] * dx[2]).sqrt());
    }
    // The window actually observed (a session may end before `window_s` has passed).
    let seen_s = samples.last().map_or(0.0, |s| (s.t - at_s).min(window_s));
    Some(FailureReport { effector: effector.into(), at_s, window_s: seen_s, max_horizontal_m: h, max_distance_m: d })
}

/// What the monitor knows of one process from its Health.
#[derive(Clone, Debug, Serialize)]
pub struct ProcessHealth {
    /// Process name.
    pub name: String,
    /// Last reported state name.
    pub state: String,
    /// States seen, in order of first appearance (e.g. Starting, Running, Failsafe).
    pub states_seen: Vec<String>,
    /// Last reported step.
    pub step: u64,
    /// Rejected messages by reason name (last report).
    pub rejected: BTreeMap<String, u64>,
    /// Overruns (realtime deadline misses), skipped steps, largest lateness (s), last report.
    pub overruns: u64,
    /// Steps skipped after stalls.
    pub skipped_steps: u64,
    /// Largest lateness, s.
    pub lateness_max_s: f64,
    /// Publisher epochs seen (more than one: the process restarted).
    pub epochs: usize,
    /// Failsafe policies seen active (names).
    pub failsafes_seen: Vec<String>,
}

/// The monitor's bus side.
pub struct Monitor {
    state: Input<AircraftState>,
    pilot: Input<PilotInput>,
    health: Input<Health>,
    status: Input<EffectorStatus>,
    counters: InputCounters,
    laws: LawSelection,
    scaling: CommandScaling,
    names: BTreeMap<u64, String>,
    processes: BTreeMap<String, ProcessHealth>,
    epochs: BTreeMap<String, Vec<u64>>,
    /// Every state received, with the commands in force.
    pub samples: Vec<Sample>,
    /// The commands of every pilot input, by step (40 bytes a step).
    pilot_by_step: BTreeMap<u64, [f64; 4]>,
    effector_names: Vec<String>,
    /// Failures seen in `EffectorStatus`: (effector index, first step it was not healthy).
    pub failures: Vec<(usize, u64)>,
    started: Option<Instant>,
    dt_s: f64,
    /// Declared last: the ports above are dropped before the connection.
    _bus: vtol_messages::Bus,
}

impl Monitor {
    /// Joins the session as process `ctx.process`, expecting Health from `processes`.
    pub fn new(ctx: &BridgeContext, session: &SessionFile, processes: &[&str]) -> Result<Monitor, BridgeError> {
        let aircraft = ctx.load_aircraft()?;
        let bus = ctx.connect()?;
        let s = bus.session().clone();
        let hash = aircraft.hash;
        let names = processes.iter().map(|p| (publisher_id(p), p.to_string())).collect();
        let state = Input::new(&bus, &topics::aircraft_state(&s), hash)?;
        let pilot = Input::new(&bus, &topics::pilot_input(&s), hash)?;
        let health = Input::new(&bus, &topics::health(&s), hash)?;
        let status = Input::new(&bus, &topics::effector_status(&s), hash)?;
        Ok(Monitor {
            state,
            pilot,
            health,
            status,
            counters: InputCounters::default(),
            laws: session.fcs.laws,
            scaling: session.fcs.scaling,
            names,
            processes: BTreeMap::new(),
            epochs: BTreeMap::new(),
            samples: Vec::new(),
            pilot_by_step: BTreeMap::new(),
            effector_names: aircraft.aircraft.effectors.iter().map(|e| e.name.clone()).collect(),
            failures: Vec::new(),
            started: None,
            dt_s: ctx.dt_s,
            _bus: bus,
        })
    }

    /// Processes not yet heard from.
    pub fn missing(&self) -> Vec<String> {
        self.names.values().filter(|n| !self.processes.contains_key(*n)).cloned().collect()
    }

    /// Receives everything queued, waiting at most `wait` for a state.
    pub fn poll(&mut self, wait: Duration) -> Result<(), BridgeError> {
        while let Some(h) = self.health.try_next(&mut self.counters)? {
            self.on_health(&h);
        }
        while let Some(st) = self.status.try_next(&mut self.counters)? {
            for i in 0..(st.effector_count as usize).min(st.health.len()) {
                let failed = st.health_of(i).is_some_and(|h| h != EffectorHealth::Healthy);
                if failed && !self.failures.iter().any(|(j, _)| *j == i) {
                    self.failures.push((i, st.header.step));
                }
            }
        }
        while let Some(p) = self.pilot.try_next(&mut self.counters)? {
            let c = self.command_of(&p);
            self.pilot_by_step.insert(p.header.step, c);
        }
        let deadline = Instant::now() + wait;
        let mut first = true;
        loop {
            let got = if first {
                self.state.wait_next_until(deadline, &mut self.counters)?
            } else {
                self.state.try_next(&mut self.counters)?
            };
            first = false;
            let Some(s) = got else { break };
            self.on_state(&s);
        }
        Ok(())
    }

    fn on_health(&mut self, h: &Health) {
        let Some(name) = self.names.get(&h.header.publisher_id).cloned() else { return };
        let state = ProcessState::from_code(h.state).map_or("unknown".to_string(), |s| format!("{s:?}"));
        let epochs = self.epochs.entry(name.clone()).or_default();
        if !epochs.contains(&h.header.publisher_epoch) {
            epochs.push(h.header.publisher_epoch);
        }
        let n_epochs = epochs.len();
        let e = self.processes.entry(name.clone()).or_insert_with(|| ProcessHealth {
            name: name.clone(),
            state: state.clone(),
            states_seen: Vec::new(),
            step: 0,
            rejected: BTreeMap::new(),
            overruns: 0,
            skipped_steps: 0,
            lateness_max_s: 0.0,
            epochs: 0,
            failsafes_seen: Vec::new(),
        });
        if !e.states_seen.contains(&state) {
            e.states_seen.push(state.clone());
        }
        let failsafe = vtol_messages::FailsafeMode::from_code(h.failsafe);
        if let Some(f) = failsafe.filter(|f| *f != vtol_messages::FailsafeMode::None) {
            let f = format!("{f:?}");
            if !e.failsafes_seen.contains(&f) {
                e.failsafes_seen.push(f);
            }
        }
        e.state = state;
        e.step = h.step;
        e.epochs = n_epochs;
        e.overruns = h.overruns;
        e.skipped_steps = h.skipped_steps;
        e.lateness_max_s = h.lateness_max;
        e.rejected = RejectReason::ALL
            .iter()
            .map(|&r| (r.name().to_string(), h.rejections(r)))
            .filter(|(_, n)| *n > 0)
            .collect();
    }

    fn command_of(&self, p: &PilotInput) -> [f64; 4] {
        let stick = [p.pitch, p.roll, p.yaw, p.throttle];
        let mut c = [0.0; 4];
        for (i, axis) in Axis::ALL.iter().enumerate() {
            c[i] = self.scaling.stick_to_command(*axis, self.laws.of(*axis), stick[i]);
        }
        c
    }

    fn on_state(&mut self, s: &AircraftState) {
        if self.samples.last().is_some_and(|l| s.header.time <= l.t) {
            return;
        }
        if self.started.is_none() {
            self.started = Some(Instant::now());
        }
        // The pilot input of this step (lockstep: it follows the state, and
        // `settle_commands` fixes it up) or the last one.
        let command = self.pilot_by_step.range(..=s.header.step).next_back().map_or([f64::NAN; 4], |(_, c)| *c);
        self.samples.push(Sample {
            t: s.header.time,
            euler: s.euler,
            rates: s.body_rates,
            velocity_ned: s.velocity_ned,
            position_ned: s.position_ned,
            command,
        });
    }

    /// Fixes the commands of the samples whose pilot input arrived after the state
    /// (lockstep: the pilot answers each state): call before reporting.
    pub fn settle_commands(&mut self) {
        let dt = self.dt_s;
        for s in &mut self.samples {
            let step = (s.t / dt).round() as u64;
            if let Some((_, c)) = self.pilot_by_step.range(..=step).next_back() {
                s.command = *c;
            }
        }
    }

    /// Simulation time of the last state, s.
    pub fn sim_time(&self) -> f64 {
        self.samples.last().map_or(0.0, |s| s.t)
    }

    /// Simulated over wall time since the first state.
    pub fn realtime_factor(&self) -> f64 {
        match (self.started, self.samples.first(), self.samples.last()) {
            (Some(t0), Some(a), Some(b)) => (b.t - a.t) / t0.elapsed().as_secs_f64().max(1e-9),
            _ => 0.0,
        }
    }

    /// The processes' health, by name.
    pub fn processes(&self) -> &BTreeMap<String, ProcessHealth> {
        &self.processes
    }

    /// Name of effector `i`.
    pub fn effector_name(&self, i: usize) -> String {
        self.effector_names.get(i).cloned().unwrap_or_else(|| format!("#{i}"))
    }

    /// The monitor's own input counters.
    pub fn counters(&self) -> &InputCounters {
        &self.counters
    }

    /// Every command of every axis, tracked.
    pub fn tracking(&self) -> Vec<CommandReport> {
        Axis::ALL.iter().flat_map(|&a| track_axis(&self.samples, a, self.laws.of(a))).collect()
    }

    /// The laws in use.
    pub fn laws(&self) -> LawSelection {
        self.laws
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn first_order(t: f64, t0: f64, target: f64, tau: f64) -> f64 {
        if t < t0 {
            0.0
        } else {
            target * (1.0 - (-(t - t0) / tau).exp())
        }
    }

    #[test]
    fn settling_time_of_a_first_order_response() {
        // θ follows a −5° command with τ = 0.5 s: |e| = 5 e^(−t/τ) < 1° after τ ln 5 = 0.80 s.
        let cmd = (-5f64).to_radians();
        let samples: Vec<Sample> = (0..8000)
            .map(|k| {
                let t = k as f64 * 1e-3;
                let c = if t >= 1.0 { cmd } else { 0.0 };
                Sample { t, euler: [0.0, first_order(t, 1.0, cmd, 0.5), 0.0], command: [c, 0.0, 0.0, 0.0], ..Default::default() }
            })
            .collect();
        let r = track_axis(&samples, Axis::Pitch, Law::Acah);
        assert_eq!(r.len(), 2);
        assert_eq!(r[0].settled_after_s, Some(0.0));
        let t = r[1].settled_after_s.unwrap();
        assert!((t - 0.5 * 5f64.ln()).abs() < 2e-3, "{t}");
        assert!(r[1].pass && r[1].steady_state_error.abs() < 1e-3);
        assert_eq!(r[1].unit, "deg");
        assert!((r[1].command + 5.0).abs() < 1e-12);
        // Too slow (τ = 2 s: 3.2 s to settle) fails.
        let slow: Vec<Sample> = samples
            .iter()
            .map(|s| Sample { euler: [0.0, first_order(s.t, 1.0, cmd, 2.0), 0.0], ..*s })
            .collect();
        assert!(!track_axis(&slow, Axis::Pitch, Law::Acah)[1].pass);
    }

    #[test]
    fn failure_deviation_is_the_largest_distance_in_the_window() {
        let samples: Vec<Sample> = (0..200)
            .map(|k| {
                let t = k as f64 * 0.1;
                let x = if t >= 5.0 { (t - 5.0).min(3.0) } else { 0.0 };
                Sample { t, position_ned: [x, 0.0, -50.0 + 0.5 * x], ..Default::default() }
            })
            .collect();
        let r = failure_deviation(&samples, "lift_3", 5.0, 2.0).unwrap();
        assert!((r.max_horizontal_m - 2.0).abs() < 1e-9);
        assert!((r.max_distance_m - (4.0f64 + 1.0).sqrt()).abs() < 1e-9);
    }

    #[test]
    fn responses_of_the_laws() {
        let s = Sample {
            euler: [0.1, -0.05, 0.3],
            rates: [0.01, 0.02, 0.2],
            velocity_ned: [3.0, 1.0, -1.5],
            ..Default::default()
        };
        assert_eq!(response(&s, Axis::Pitch, Law::Acah), -0.05);
        assert_eq!(response(&s, Axis::Vertical, Law::Vrc), 1.5);
        let fwd = response(&s, Axis::Pitch, Law::Trc);
        let right = response(&s, Axis::Roll, Law::Trc);
        assert!((fwd.hypot(right) - 10f64.sqrt()).abs() < 1e-12);
        assert!(response(&s, Axis::Yaw, Law::Vrc).is_nan());
    }
}
