//! The FCS bridge's bus loop around [`Fcs`] (`vtol-control`): TrimPoint (the design point; a new one after a
//! reset rebuilds the design), AircraftState (the primary input), PilotInput and SimControl
//! (law engagements, [`super::engage`]) in; ControlDemand out, stamped with the state's step,
//! and the acknowledgements of the law engagements.
//!
//! Lockstep: the demand of step k needs state k and the pilot input of step k (the pilot
//! answers each state). A pilot silent for [`PILOT_WAIT`] is replaced by its last input (or
//! the centred sticks) and counted; waiting resumes once it is heard again. Realtime and
//! free: each new state with the latest pilot input.
//!
//! With `[fcs] controller` and `[fcs] waypoints` a controller of the paper's section 8 flies
//! the waypoints instead of the pilot laws ([`WaypointLaw`], whose module doc says why the
//! demand is the wrench of its effector command, re-allocated by the allocation bridge); the
//! pilot is then not listened to, nor waited for.

use std::collections::BTreeMap;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

use vtol_messages::{
    topics, AircraftState, ControlDemand, Message, MessageKind, PilotInput, ProcessState, RejectReason, SimControl, TrimPoint,
};

use vtol_control::controllers::law::WaypointLaw;
use vtol_control::controllers::waypoints::WaypointPlan;
use vtol_control::fcs::{Fcs, FcsOptions, LawSwitch, ModeError, WrenchDemand};
use vtol_control::laws::LawSelection;
use vtol_control::plan::FcsPlan;
use vtol_control::schedule::{ScheduleOptions, ScheduledFcs, TrimGrid};
use vtol_control::{MeasuredState, PilotValues};

use super::report::FcsReport;
use crate::bridge_loop::{self, Bridge, Companion, CompanionWait, LoopOptions, Port, Turn};
use crate::context::BridgeContext;
use crate::convert;
use crate::error::BridgeError;
use crate::io::{Input, InputCounters, Output, Published};

/// Longest wait for the pilot input of a step in lockstep, wall clock.
pub const PILOT_WAIT: Duration = Duration::from_millis(500);

/// Centred sticks (the VRC lever's centre is 0.5).
fn centred() -> PilotInput {
    let mut p = PilotInput::default();
    p.throttle = 0.5;
    p
}

fn same_trim(a: &TrimPoint, b: &TrimPoint) -> bool {
    a.header.step == b.header.step
        && a.reason == b.reason
        && a.source_sequence == b.source_sequence
        && a.effector_value == b.effector_value
        && a.quaternion == b.quaternion
        && a.position_ned == b.position_ned
}

/// The pilot's inputs by step: the FCS's lockstep companion (the pilot answers the state).
struct PilotInputs {
    input: Input<PilotInput>,
    by_step: BTreeMap<u64, PilotInput>,
}

impl Companion for PilotInputs {
    fn drain(&mut self, counters: &mut InputCounters) -> Result<bool, BridgeError> {
        let mut any = false;
        while let Some(p) = self.input.try_next(counters)? {
            self.by_step.insert(p.header.step, p);
            any = true;
        }
        Ok(any)
    }

    fn wait(&mut self, deadline: Instant, counters: &mut InputCounters) -> Result<bool, BridgeError> {
        let got = self.input.wait_next_until(deadline, counters)?;
        Ok(got.map(|p| self.by_step.insert(p.header.step, p)).is_some())
    }

    fn has(&self, k: u64) -> bool {
        self.by_step.contains_key(&k)
    }
}

/// The laws of a session: designed once at the node's trim point, or scheduled on airspeed
/// (`[schedule]`, [`vtol_control::schedule`]).
enum Laws {
    One(Fcs),
    Scheduled(Box<ScheduledFcs>),
}

impl Laws {
    fn step(&mut self, airspeed_m_s: f64, state: &MeasuredState, pilot: &PilotValues, dt: f64) -> WrenchDemand {
        match self {
            Laws::One(f) => f.step(state, pilot, dt),
            Laws::Scheduled(f) => f.step(airspeed_m_s, state, pilot, dt),
        }
    }

    fn engage(&mut self, laws: LawSelection) -> Result<Vec<LawSwitch>, ModeError> {
        match self {
            Laws::One(f) => f.engage(laws),
            Laws::Scheduled(f) => f.engage(laws),
        }
    }

    fn laws(&self) -> LawSelection {
        match self {
            Laws::One(f) => f.laws(),
            Laws::Scheduled(f) => f.fcs().laws(),
        }
    }

    fn saturated_steps(&self) -> u64 {
        match self {
            Laws::One(f) => f.saturated_steps,
            Laws::Scheduled(f) => f.saturated_steps(),
        }
    }
}

/// The FCS on the shared loop.
struct FcsBridge<'a> {
    ac: &'a vtol_dynamics::model::Aircraft,
    options: &'a FcsOptions,
    schedule: Option<&'a ScheduleOptions>,
    /// The schedule's trims, by the altitude (bits) they were made at: a reset to the same
    /// altitude designs again (fresh loop memory) without trimming again.
    grid: Option<(u64, TrimGrid)>,
    dt_s: f64,
    trim_in: Input<TrimPoint>,
    state_in: Input<AircraftState>,
    pilots: PilotInputs,
    control_in: Input<SimControl>,
    out: Output<ControlDemand>,
    ack_out: Output<SimControl>,
    fcs: Option<Laws>,
    /// The waypoints a controller flies (`[fcs] controller`), and its law once designed.
    waypoints: Option<WaypointPlan>,
    law: Option<WaypointLaw>,
    trim: Option<TrimPoint>,
    last_pilot: PilotInput,
    last_state_time: Option<f64>,
    report: FcsReport,
}

impl FcsBridge<'_> {
    /// The laws for the trim point `tp`: designed there, or scheduled over the grid trimmed
    /// at its altitude (the trims kept for a later reset at the same altitude).
    fn design(&mut self, tp: &TrimPoint) -> Result<Laws, BridgeError> {
        let tr = convert::trim_reference(tp);
        let Some(schedule) = self.schedule else {
            return Ok(Laws::One(Fcs::from_trim(self.ac, &tr, self.options, self.dt_s)?));
        };
        let altitude = -tr.position_ned[2];
        let key = altitude.to_bits();
        let grid = match self.grid.take() {
            Some((k, g)) if k == key => g,
            _ => TrimGrid::new(self.ac, schedule, altitude)?,
        };
        let laws = ScheduledFcs::new(self.ac, &grid, self.options, self.dt_s)?;
        let cost = laws.cost();
        eprintln!("fcs: schedule on airspeed {:?} m/s: {cost}", grid.airspeeds_m_s);
        self.report.schedule = Some(cost);
        self.grid = Some((key, grid));
        Ok(Laws::Scheduled(Box::new(laws)))
    }
}

impl Bridge for FcsBridge<'_> {
    type Primary = AircraftState;
    const INPUTS: &'static [MessageKind] = &[TrimPoint::KIND, AircraftState::KIND, PilotInput::KIND, SimControl::KIND];

    fn ports(&self) -> Vec<&dyn Port> {
        vec![&self.trim_in, &self.state_in, &self.pilots.input, &self.control_in]
    }

    fn primary(&mut self) -> &mut Input<AircraftState> {
        &mut self.state_in
    }

    fn companion(&mut self) -> Option<&mut dyn Companion> {
        Some(&mut self.pilots)
    }

    fn poll(&mut self, turn: &mut Turn) -> Result<(), BridgeError> {
        if let Some(tp) = self.trim_in.latest(&mut turn.counters)? {
            if self.trim.as_ref().is_none_or(|t| !same_trim(t, &tp)) {
                match (self.options.controller, &self.waypoints) {
                    (Some(kind), Some(plan)) => {
                        let reference = convert::trim_reference(&tp);
                        let env = vtol_dynamics::dynamics::Environment::default();
                        self.law = Some(WaypointLaw::new(self.ac, &reference, &env, plan, kind, self.dt_s)?);
                    }
                    _ => self.fcs = Some(self.design(&tp)?),
                }
                self.report.designs += 1;
                if self.trim.is_some() {
                    // A reset: the node restarts from the trim point's step.
                    turn.restart_at(tp.header.step);
                    self.last_state_time = None;
                }
            }
            self.trim = Some(tp);
            turn.health.set_state(ProcessState::Running);
        }
        while let Some(c) = self.control_in.try_next(&mut turn.counters)? {
            // A controller flying waypoints has no pilot laws to engage.
            let refusal = match self.waypoints.is_some() && c.command() == Some(vtol_messages::SimCommand::EngageLaw) {
                true => Some(Err(RejectReason::InvalidCode)),
                false => self.report.engagement.receive(c, &self.options.laws),
            };
            if let Some(r) = refusal {
                self.acknowledge(&c, turn.last_step.unwrap_or(0), turn.last_time, r)?;
            }
        }
        Ok(())
    }

    fn ready(&self) -> bool {
        self.fcs.is_some() || self.law.is_some()
    }

    fn step(&mut self, st: AircraftState, turn: &mut Turn) -> Result<bool, BridgeError> {
        if self.law.is_some() {
            return self.step_law(st, turn);
        }
        if self.fcs.is_none() {
            return Ok(false);
        }
        let k = st.header.step;
        let pilots = &mut self.pilots.by_step;
        if let Some((_, p)) = pilots.range(..=k).next_back() {
            self.last_pilot = *p;
        }
        // The inputs of earlier steps are done with (removed in place: `split_off` would
        // allocate a new tree every step).
        while let Some(e) = pilots.first_entry().filter(|e| *e.key() < k) {
            e.remove();
        }
        // The laws SimControl engages from this step, then the laws the pilot asks for with
        // them over its request (engaged in flight, bumpless).
        for c in self.report.engagement.due(k) {
            let a = crate::actuators::ack_of(&c, k, Ok(()));
            self.ack(a, k, st.header.time)?;
        }
        let Some(f) = self.fcs.as_mut() else { return Ok(false) };
        let mode = self.report.engagement.mode(self.last_pilot.mode);
        if let Some(laws) = self.report.engagement.wanted(mode, &self.options.laws, k) {
            if laws != f.laws() {
                match f.engage(laws) {
                    Ok(switches) => self.report.engagement.engaged(&switches, k, st.header.time),
                    Err(e) => self.report.engagement.refused_by_fcs(&e, mode, k),
                }
            }
        }
        let dt = self.last_state_time.map_or(self.dt_s, |t| st.header.time - t);
        let t0 = Instant::now();
        let w = f.step(st.airspeed, &convert::measured_state(&st), &convert::pilot_values(&self.last_pilot), dt);
        self.report.saturated_steps = f.saturated_steps();
        self.publish(w.force_body, w.moment_body, &st, t0, turn)
    }

    fn count_published(&self, published: &mut Published) {
        self.out.count_into(published);
        self.ack_out.count_into(published);
    }
}

impl FcsBridge<'_> {
    /// Acknowledges the SimControl `c` with `result` at step `k`.
    fn acknowledge(&mut self, c: &SimControl, k: u64, time_s: f64, result: Result<(), RejectReason>) -> Result<(), BridgeError> {
        self.ack(crate::actuators::ack_of(c, k, result), k, time_s)
    }

    fn ack(&mut self, mut a: SimControl, k: u64, time_s: f64) -> Result<(), BridgeError> {
        self.ack_out.publish(&mut a, k, time_s)
    }

    /// A step of the controller flying the waypoints.
    fn step_law(&mut self, st: AircraftState, turn: &mut Turn) -> Result<bool, BridgeError> {
        let Some(law) = self.law.as_mut() else { return Ok(false) };
        let dt = self.last_state_time.map_or(self.dt_s, |t| st.header.time - t);
        let t0 = Instant::now();
        let w = law.step(&convert::measured_state(&st), dt)?;
        self.report.waypoints = Some(law.reached());
        self.report.design_switches = law.switches() as u64;
        self.publish(w.force_body, w.moment_body, &st, t0, turn)
    }

    /// Publishes the demand answering state `st` (the laws' or the controller's, computed
    /// since `t0`) and accounts for the step.
    fn publish(
        &mut self,
        force_body: [f64; 3],
        moment_body: [f64; 3],
        st: &AircraftState,
        t0: Instant,
        turn: &mut Turn,
    ) -> Result<bool, BridgeError> {
        let mut m = ControlDemand::default();
        (m.force_body, m.moment_body) = (force_body, moment_body);
        let elapsed = t0.elapsed().as_secs_f64();
        turn.health.health.step_duration_max = turn.health.health.step_duration_max.max(elapsed);
        self.report.step_max_s = self.report.step_max_s.max(elapsed);
        self.report.steps += 1;
        turn.last_time = st.header.time;
        self.last_state_time = Some(st.header.time);
        self.out.publish(&mut m, st.header.step, st.header.time)?;
        Ok(true)
    }
}

/// Reads and checks the waypoint file of `[fcs] waypoints`.
pub fn load_waypoints(path: &std::path::Path) -> Result<WaypointPlan, BridgeError> {
    let text = vtol_messages::files::read_text(path).map_err(|source| BridgeError::Io { path: path.display().to_string(), source })?;
    Ok(WaypointPlan::parse(&text, &path.display().to_string())?)
}

/// Runs the FCS bridge until `stop` is set.
pub fn run(ctx: &BridgeContext, plan: &FcsPlan, stop: &AtomicBool) -> Result<FcsReport, BridgeError> {
    run_scheduled(ctx, &plan.fcs, plan.schedule.as_ref(), plan.pilot_enabled, stop)
}

/// [`run`] with the FCS's options; `pilot_expected`: a pilot bridge takes part (lockstep
/// then waits for its input of each step).
pub fn run_with(ctx: &BridgeContext, options: &FcsOptions, pilot_expected: bool, stop: &AtomicBool) -> Result<FcsReport, BridgeError> {
    run_scheduled(ctx, options, None, pilot_expected, stop)
}

/// [`run_with`] with the designs scheduled on airspeed when `schedule` is given.
pub fn run_scheduled(
    ctx: &BridgeContext,
    options: &FcsOptions,
    schedule: Option<&ScheduleOptions>,
    pilot_expected: bool,
    stop: &AtomicBool,
) -> Result<FcsReport, BridgeError> {
    let waypoints = match (options.controller, &options.waypoints) {
        (Some(_), Some(path)) => Some(load_waypoints(path)?),
        _ => None,
    };
    let pilot_expected = pilot_expected && waypoints.is_none();
    let loaded = ctx.load_aircraft()?;
    let hash = loaded.hash;
    let bus = ctx.connect()?;
    let s = &ctx.session;
    let mut bridge = FcsBridge {
        ac: &loaded.aircraft,
        options,
        schedule,
        grid: None,
        dt_s: ctx.dt_s,
        trim_in: Input::new(&bus, &topics::trim_point(s), hash)?,
        state_in: Input::new(&bus, &topics::aircraft_state(s), hash)?,
        pilots: PilotInputs { input: Input::new(&bus, &topics::pilot_input(s), hash)?, by_step: BTreeMap::new() },
        control_in: Input::new(&bus, &topics::sim_control(s), hash)?,
        out: Output::new(&bus, &topics::control_demand(s), hash)?,
        ack_out: Output::new(&bus, &topics::sim_control_ack(s), hash)?,
        fcs: None,
        waypoints,
        law: None,
        trim: None,
        last_pilot: centred(),
        last_state_time: None,
        report: FcsReport::default(),
    };
    // Lockstep: the pilot answers the same state as this process, so its input of a step
    // comes after that state: waited for first (one wake-up per step).
    let companion = CompanionWait { expected: pilot_expected, bound: PILOT_WAIT, answers_primary: true };
    let options =
        LoopOptions { pacing: ctx.pacing, companion: Some(companion), initial_state: ProcessState::Starting, outside: &ctx.outside };
    let end = bridge_loop::run(&mut bridge, &bus, options, stop)?;
    let mut report = bridge.report;
    report.stale = end.stale;
    report.resyncs = end.resyncs;
    report.pilot_timeouts = end.companion_timeouts;
    report.rejected = end.rejected;
    report.published = end.published;
    Ok(report)
}
