//! The session monitor: what the launcher watches on the bus while a session runs (progress,
//! health of every process) and what it reports at the end (tracking of every command,
//! deadline misses, rejected messages, failures), computed from the received samples by
//! [`tracking`]'s pure functions.

pub mod bands;
mod effectors;
mod sample;
pub mod stats;
pub mod tracking;

use std::collections::BTreeMap;
use std::time::{Duration, Instant};

use serde::Serialize;
use vtol_bus::validated::Input;
pub use vtol_bus::validated::InputCounters;
use vtol_bus::Bus;
use vtol_control::law_mode::{decode_mode, latch, overlay};
use vtol_control::laws::{Axis, CommandScaling, LawSelection};
use vtol_control::schedule::AttitudeDatum;
use vtol_messages::topics::{self, publisher_id};
use vtol_messages::{
    AircraftState, EffectorDemand, EffectorHealth, EffectorStatus, Health, PilotInput, ProcessState, RejectReason, SimCommand, SimControl,
    TrimPoint, APPLY_NEXT_STEP,
};

pub use self::bands::{BandReport, BandWatch, Bands};
pub use self::effectors::{EffectorLog, EffectorSample};
pub use self::stats::AxisStats;
pub use self::tracking::*;
use crate::session::error::SessionError;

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

/// The longest sleep of [`Monitor::poll`] after a batch of states.
const MAX_BATCH_SLEEP: Duration = Duration::from_millis(5);

/// How the monitor reads a session: the aircraft's hash (every message carries it) and
/// effector names, the laws and scaling that turn pilot inputs into commands, the step, the
/// depth of its receive queues (the session's).
#[derive(Clone, Debug)]
pub struct MonitorView {
    /// The aircraft hash.
    pub aircraft_hash: u64,
    /// The aircraft's effector names, in order.
    pub effector_names: Vec<String>,
    /// The law of each axis.
    pub laws: LawSelection,
    /// Full-stick authorities.
    pub scaling: CommandScaling,
    /// The attitude laws' datum when the FCS is scheduled (`None`: the node's trim point's,
    /// read from its `TrimPoint`).
    pub datum: Option<AttitudeDatum>,
    /// Fixed step, s.
    pub dt_s: f64,
    /// Receive-queue depth.
    pub queue_depth: usize,
    /// The pilot is a person (keyboard, game controller): statistics per axis only, no
    /// tracking row per input change ([`SampleLog::statistics_only`]).
    pub interactive: bool,
    /// Each effector's limits, SI (min, max), in order.
    pub effector_limits: Vec<(f64, f64)>,
    /// The schedule's trim pitch at each grid airspeed (airspeed m/s, pitch rad), for `pac`;
    /// empty without a schedule.
    pub trim_pitch: Vec<(f64, f64)>,
    /// The flight-envelope bands to check (`[bands]`).
    pub bands: Bands,
    /// The schedule's trim effector values at each grid airspeed (where an effector is
    /// parked, for the saturation band); empty without a schedule.
    pub trim_effectors: Vec<(f64, Vec<f64>)>,
}

/// The monitor's bus side.
pub struct Monitor {
    state: Input<AircraftState>,
    pilot: Input<PilotInput>,
    /// SimControl: the law engagements (`EngageLaw`), laid over the pilot's requests as the
    /// FCS lays them (`vtol_control::law_mode::overlay`), by step.
    control: Input<SimControl>,
    engagements: Vec<(u64, u32)>,
    engaged: u32,
    health: Input<Health>,
    status: Input<EffectorStatus>,
    demand: Input<EffectorDemand>,
    trim: Input<TrimPoint>,
    counters: InputCounters,
    laws: LawSelection,
    /// The laws in force as the pilot asks (`PilotInput.mode`); a refused request keeps
    /// them, as the FCS does.
    laws_now: LawSelection,
    /// The attitude laws' datum, and whether it is the schedule's (else the trim point's).
    datum: AttitudeDatum,
    scheduled_datum: bool,
    /// Laws engaged in flight as the pilot's inputs asked: (time s, "axis law").
    law_switches: Vec<(f64, String)>,
    scaling: CommandScaling,
    names: BTreeMap<u64, String>,
    processes: BTreeMap<String, ProcessHealth>,
    epochs: BTreeMap<String, Vec<u64>>,
    /// Every state received, with the commands in force, reduced as it arrives.
    pub samples: SampleLog,
    effector_names: Vec<String>,
    /// Failures seen in `EffectorStatus`: (effector index, first step it was not healthy).
    pub failures: Vec<(usize, u64)>,
    /// The allocation's effector demands, for the plot, and its saturated steps.
    pub effectors: EffectorLog,
    /// The flight-envelope bands (`[bands]`).
    pub bands: BandWatch,
    started: Option<Instant>,
    dt_s: f64,
    /// Depth of the monitor's receive queues (the session's).
    queue_depth: usize,
    /// How long [`Monitor::poll`] sleeps after a batch of states (adapted to the rate).
    batch_sleep: Duration,
    trim_pitch: Vec<(f64, f64)>,
    /// Declared last: the ports above are dropped before the connection.
    _bus: Bus,
}

impl Monitor {
    /// Watches the session on `bus`, expecting Health from `processes`; `view` says how to
    /// read what it receives.
    pub fn new(bus: Bus, view: MonitorView, processes: &[&str]) -> Result<Monitor, SessionError> {
        let s = bus.session().clone();
        let hash = view.aircraft_hash;
        let names = processes.iter().map(|p| (publisher_id(p), p.to_string())).collect();
        let state = Input::new(&bus, &topics::aircraft_state(&s), hash)?;
        let pilot = Input::new(&bus, &topics::pilot_input(&s), hash)?;
        let control = Input::new(&bus, &topics::sim_control(&s), hash)?;
        let health = Input::new(&bus, &topics::health(&s), hash)?;
        let status = Input::new(&bus, &topics::effector_status(&s), hash)?;
        let demand = Input::new(&bus, &topics::effector_demand(&s), hash)?;
        let trim = Input::new(&bus, &topics::trim_point(&s), hash)?;
        let samples = SampleLog::new(view.laws);
        let bands = BandWatch::new(view.bands, view.effector_limits.clone(), view.effector_names.clone(), view.trim_effectors);
        Ok(Monitor {
            state,
            pilot,
            control,
            engagements: Vec::new(),
            engaged: 0,
            health,
            status,
            demand,
            trim,
            counters: InputCounters::default(),
            laws: view.laws,
            laws_now: view.laws,
            scheduled_datum: view.datum.is_some(),
            datum: view.datum.unwrap_or_else(|| AttitudeDatum::fixed([0.0; 3])),
            law_switches: Vec::new(),
            scaling: view.scaling,
            names,
            processes: BTreeMap::new(),
            epochs: BTreeMap::new(),
            samples: if view.interactive { samples.statistics_only() } else { samples },
            effector_names: view.effector_names,
            failures: Vec::new(),
            bands,
            effectors: EffectorLog::new(view.effector_limits),
            started: None,
            dt_s: view.dt_s,
            queue_depth: view.queue_depth,
            batch_sleep: MAX_BATCH_SLEEP / 4,
            trim_pitch: view.trim_pitch,
            _bus: bus,
        })
    }

    /// Processes not yet heard from.
    pub fn missing(&self) -> Vec<String> {
        self.names.values().filter(|n| !self.processes.contains_key(*n)).cloned().collect()
    }

    /// Receives everything queued, waiting at most `wait` for a state.
    pub fn poll(&mut self, wait: Duration) -> Result<(), SessionError> {
        while let Some(h) = self.health.try_next(&mut self.counters)? {
            self.on_health(&h);
        }
        while let Some(st) = self.status.try_next(&mut self.counters)? {
            for i in 0..(st.effector_count as usize).min(st.health.len()) {
                let failed = st.health_of(i).is_some_and(|h| h != EffectorHealth::Healthy);
                if failed && !self.failures.iter().any(|(j, _)| *j == i) {
                    self.failures.push((i, st.header.step));
                    self.effectors.exclude(i);
                    let name = self.effector_name(i);
                    self.samples.failure(&name, st.header.step as f64 * self.dt_s, FAILURE_WINDOW_S);
                }
            }
        }
        while let Some(d) = self.demand.try_next(&mut self.counters)? {
            let n = (d.effector_count as usize).min(d.value.len());
            self.effectors.push(d.header.time, &d.value[..n]);
            self.bands.demand(d.header.time, &d.value[..n]);
        }
        while let Some(tp) = self.trim.try_next(&mut self.counters)? {
            if !self.scheduled_datum {
                self.datum = AttitudeDatum::fixed(tp.euler);
            }
        }
        while let Some(c) = self.control.try_next(&mut self.counters)? {
            if c.command() == Some(SimCommand::EngageLaw) && decode_mode(c.law_mode, &self.laws).is_ok() {
                self.engagements.push((c.apply_at_step, c.law_mode));
            }
        }
        while let Some(p) = self.pilot.try_next(&mut self.counters)? {
            let k = p.header.step;
            for (_, m) in self.engagements.iter().filter(|(at, _)| *at <= k || *at == APPLY_NEXT_STEP) {
                self.engaged = latch(self.engaged, *m);
            }
            self.engagements.retain(|(at, _)| *at > k && *at != APPLY_NEXT_STEP);
            if let Ok(laws) = decode_mode(overlay(p.mode, self.engaged), &self.laws) {
                for axis in Axis::ALL.into_iter().filter(|a| laws.of(*a) != self.laws_now.of(*a)) {
                    self.law_switches.push((p.header.time, format!("{} {}", axis.name(), laws.of(axis).name())));
                }
                self.laws_now = laws;
            }
            let c = self.command_of(&p);
            let laws = (self.laws_now != self.laws).then_some(self.laws_now);
            self.samples.pilot_under(p.header.step, c, laws);
            if let Some(law) = self.laws.speed {
                let v = self.scaling.stick_to_command(Axis::Speed, law, p.transition);
                self.bands.speed_command(p.header.step as f64 * self.dt_s, v);
            }
        }
        // States in batches: what is queued, then a short sleep, instead of a wake-up per
        // state. On the lockstep loop's core the monitor's wake-up per step was one more
        // process woken per step (about 14 % of that core's time at 10k steps/s). The sleep
        // adapts so that a batch stays under a quarter of the receive queue: a full queue
        // would drop states the summary's stream hash counts.
        let mut drained = self.drain_states()?;
        if drained == 0 {
            // Nothing queued: wait for the first state, then take what came with it.
            match self.state.wait_next_until(Instant::now() + wait, &mut self.counters)? {
                Some(s) => {
                    self.on_state(&s);
                    drained = 1 + self.drain_states()?;
                }
                None => return Ok(()),
            }
        }
        if drained * 4 > self.queue_depth {
            self.batch_sleep /= 2;
        } else if drained * 16 < self.queue_depth {
            self.batch_sleep = (self.batch_sleep * 2).clamp(Duration::from_micros(100), MAX_BATCH_SLEEP);
        }
        std::thread::sleep(self.batch_sleep.min(wait));
        Ok(())
    }

    /// Takes every queued state; how many there were.
    fn drain_states(&mut self) -> Result<usize, SessionError> {
        let mut n = 0;
        while let Some(s) = self.state.try_next(&mut self.counters)? {
            self.on_state(&s);
            n += 1;
        }
        Ok(n)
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
        e.rejected = RejectReason::ALL.iter().map(|&r| (r.name().to_string(), h.rejections(r))).filter(|(_, n)| *n > 0).collect();
    }

    fn command_of(&self, p: &PilotInput) -> [f64; 4] {
        let stick = [p.pitch, p.roll, p.yaw, p.throttle];
        let mut c = [0.0; 4];
        for (i, axis) in Axis::ALL.iter().enumerate() {
            c[i] = self.scaling.stick_to_command(*axis, self.laws_now.of(*axis), stick[i]);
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
        self.bands.state(s.header.time, -s.position_ned[2], s.airspeed, s.beta);
        // The command is the pilot input's of this step (lockstep: it follows the state, and
        // the log waits for it) or the last one's.
        self.samples.state(
            s.header.step,
            Sample {
                t: s.header.time,
                euler: s.euler,
                rates: s.body_rates,
                velocity_ned: s.velocity_ned,
                position_ned: s.position_ned,
                command: [f64::NAN; 4],
                datum: self.datum.at(s.airspeed),
                laws: None,
                airspeed: s.airspeed,
                trim_pitch: self.trim_pitch_at(s.airspeed),
            },
        );
    }

    /// The schedule's trim pitch at `airspeed` (linear between grid points, the ends held), rad.
    /// With a speed law, NaN where the pitch attitude is also the speed axis's control (the
    /// pusher's share below 1, `vtol_control::fcs::wingborne`): the airspeed band checks it there.
    fn trim_pitch_at(&self, airspeed: f64) -> f64 {
        if self.laws.speed.is_some() && vtol_control::fcs::wingborne::pusher_share(airspeed) < 1.0 {
            return f64::NAN;
        }
        let grid: Vec<f64> = self.trim_pitch.iter().map(|p| p.0).collect();
        if grid.len() < 2 {
            return self.trim_pitch.first().map_or(0.0, |p| p.1);
        }
        let (i, t) = vtol_control::schedule::locate(&grid, airspeed);
        self.trim_pitch[i].1 + t * (self.trim_pitch[i + 1].1 - self.trim_pitch[i].1)
    }

    /// Makes the commands of every sample final (lockstep: the pilot answers each state):
    /// call before reporting.
    pub fn settle_commands(&mut self) {
        self.samples.settle();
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
        self.samples.tracking()
    }

    /// The laws in use.
    pub fn laws(&self) -> LawSelection {
        self.laws
    }

    /// The laws engaged in flight as (time s, "axis law"), in order.
    pub fn law_switch_times(&self) -> &[(f64, String)] {
        &self.law_switches
    }

    /// The failures as (time s, effector name), in order.
    pub fn failure_times(&self) -> Vec<(f64, String)> {
        self.failures.iter().map(|&(i, step)| (step as f64 * self.dt_s, self.effector_name(i))).collect()
    }
}
