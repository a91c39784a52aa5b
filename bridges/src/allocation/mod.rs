//! The control-allocation bridge: `ControlDemand` → `EffectorDemand`, by the aircraft
//! file's mixers or a weighted pseudo-inverse of the control-effectiveness matrix with
//! saturation handling; failed effectors (from `EffectorStatus`) are excluded.
//!
//! [`Allocator`] is the pure core of `vtol-control` (see [`vtol_control::allocation::allocator`]
//! for the method and its sources); [`run`] is the bus loop around it:
//! * `TrimPoint` (aircraft/trim): the first one builds the allocator (B by central
//!   differences at the trim, a few ms); a later one (a reset) rebuilds it if the state or
//!   the effectors changed, and restarts the step count at its step.
//! * `ControlDemand` (control/demand), the primary input: each new step k is allocated and
//!   published as `EffectorDemand` stamped k (the demand's simulation time). Steps ≤ the
//!   last handled are stale (skipped, counted); a later step than expected is taken
//!   (resync, counted). Lockstep handles every demand in order; realtime and free take the
//!   newest. `axis_weight` of the demand sets the axis priorities (all 0: the options').
//! * `EffectorStatus` (effector/status): the latest one says which effectors are failed
//!   or stuck. In lockstep with the actuators bridge enabled (it publishes the status of
//!   every step), step k waits for the status of step k−1 (more exactly: of the last step
//!   this bridge published, k−1 except after a resync or a reset), at most
//!   `status_wait_s` (0.5 s) of wall-clock time; after a timeout (counted) the latest status is used and the wait
//!   is suspended until a status arrives again (so a dead actuators bridge costs one wait,
//!   not one per step).
//! * With `[schedule]` ([`vtol_control::schedule`]): the first trim point's altitude is
//!   where the grid is trimmed and an allocator built at each point (cost in the log and the
//!   report); `AircraftState` (aircraft/state) is read too, and step k is allocated at the
//!   airspeed of state k (lockstep: the node published it before the FCS answered it with
//!   demand k), else of the latest state (before any: the trim point's).
//! * `Health` at 10 Hz: Starting until the first trim point, then Running; Stopping at
//!   the end. `step_duration_max` is the longest `allocate` call.

use std::collections::BTreeMap;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

use vtol_control::allocation::{AllocationInfo, AllocationOptions, Allocator, EffectorState};
use vtol_control::schedule::{ScheduleCost, ScheduleOptions, ScheduledAllocator, TrimGrid};
use vtol_dynamics::model::Aircraft;
use vtol_messages::topics;
use vtol_messages::{AircraftState, ControlDemand, EffectorDemand, EffectorStatus, MessageKind, ProcessState, TrimPoint};

use crate::bridge_loop::{self, Bridge, Companion, CompanionWait, LoopOptions, Port, Turn};
use crate::context::BridgeContext;
use crate::convert;
use crate::error::BridgeError;
use crate::io::{Input, InputCounters, Output, Published};

/// What the allocation bridge did, printed when it stops.
#[derive(Clone, Debug, Default)]
pub struct AllocationReport {
    /// Steps handled (EffectorDemand published).
    pub steps: u64,
    /// Allocators built (one per new trim point).
    pub trims: u64,
    /// Demands for a step already handled, skipped.
    pub stale: u64,
    /// Demands later than the expected step (upstream restarted or node in failsafe).
    pub resyncs: u64,
    /// Lockstep waits for the EffectorStatus of step k−1 that timed out.
    pub status_timeouts: u64,
    /// Steps with at least one effector left at a limit.
    pub saturated_steps: u64,
    /// Steps with at least one failed or stuck effector excluded.
    pub degraded_steps: u64,
    /// Steps whose demand was not finite (trim returned).
    pub fallbacks: u64,
    /// Largest allocation time of one step, s.
    pub allocate_max_s: f64,
    /// Input messages refused (all reasons).
    pub rejected: u64,
    /// The last schedule's cost (points, trims, designs), when the allocation is scheduled.
    pub schedule: Option<ScheduleCost>,
    /// What it published, by topic (Health included).
    pub published: Published,
}

impl std::fmt::Display for AllocationReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "allocation: {} steps, {} trim points, {} stale, {} resyncs, {} status timeouts, {} saturated steps, \
             {} degraded steps, {} fallbacks, allocate max {:.1} us, {} rejected",
            self.steps,
            self.trims,
            self.stale,
            self.resyncs,
            self.status_timeouts,
            self.saturated_steps,
            self.degraded_steps,
            self.fallbacks,
            self.allocate_max_s * 1e6,
            self.rejected
        )?;
        if let Some(c) = &self.schedule {
            write!(f, ", scheduled on airspeed: {c}")?;
        }
        Ok(())
    }
}

/// An allocator for the trim point `tp` of aircraft `ac`.
pub fn allocator_for_trim(ac: &Aircraft, tp: &TrimPoint, options: &AllocationOptions) -> Result<Allocator, BridgeError> {
    let tr = convert::trim_reference(tp);
    Ok(Allocator::new(ac, &tr.rigid_state(), &tr.effectors, options)?)
}

/// One allocator, or allocators scheduled on airspeed.
enum Allocation {
    One(Allocator),
    Scheduled(Box<ScheduledAllocator>),
}

impl Allocation {
    fn set_axis_priority(&mut self, priority: [f64; 6]) {
        match self {
            Allocation::One(a) => a.set_axis_priority(priority),
            Allocation::Scheduled(a) => a.set_axis_priority(priority),
        }
    }

    fn allocate(&mut self, airspeed_m_s: f64, d: &ControlDemand, health: &[EffectorState]) -> &[f64] {
        match self {
            Allocation::One(a) => a.allocate(d.force_body, d.moment_body, health),
            Allocation::Scheduled(a) => a.allocate(airspeed_m_s, d.force_body, d.moment_body, health),
        }
    }

    fn info(&self) -> AllocationInfo {
        match self {
            Allocation::One(a) => *a.info(),
            Allocation::Scheduled(a) => *a.info(),
        }
    }
}

/// The airspeed of each aircraft state by step (the scheduled allocation's input).
struct Airspeeds {
    input: Input<AircraftState>,
    by_step: BTreeMap<u64, f64>,
    latest: f64,
}

impl Airspeeds {
    /// The airspeed of step `k`: of state k if it came, else of the latest state.
    fn at(&mut self, k: u64, counters: &mut InputCounters) -> Result<f64, BridgeError> {
        while let Some(s) = self.input.try_next(counters)? {
            self.by_step.insert(s.header.step, s.airspeed);
            self.latest = s.airspeed;
        }
        let v = self.by_step.get(&k).copied().unwrap_or(self.latest);
        self.by_step = self.by_step.split_off(&k);
        Ok(v)
    }
}

/// |v|.
fn speed_of(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// True when two trim points describe the same state and effectors (a re-announcement).
fn same_trim(a: &TrimPoint, b: &TrimPoint) -> bool {
    convert::trim_reference(a).rigid_state() == convert::trim_reference(b).rigid_state()
        && a.effector_count == b.effector_count
        && a.effector_value == b.effector_value
}

/// The actuators' status: which effectors are failed or stuck, and the allocation's
/// lockstep companion (the status of the last step this bridge published).
struct StatusInput {
    input: Input<EffectorStatus>,
    states: Vec<EffectorState>,
    /// Step of the last status taken.
    status_step: Option<u64>,
    /// Step of the last EffectorDemand published (the status to wait for).
    last_published: Option<u64>,
}

impl StatusInput {
    fn apply(&mut self, s: &EffectorStatus) {
        convert::effector_states(s, &mut self.states);
        // A restarted actuators bridge may count from a lower step: take its step as it is.
        self.status_step = Some(s.header.step);
    }
}

impl Companion for StatusInput {
    /// Takes the latest queued status (older ones are superseded).
    fn drain(&mut self, counters: &mut InputCounters) -> Result<bool, BridgeError> {
        let got = self.input.latest(counters)?;
        Ok(got.map(|s| self.apply(&s)).is_some())
    }

    fn wait(&mut self, deadline: Instant, counters: &mut InputCounters) -> Result<bool, BridgeError> {
        let got = self.input.wait_next_until(deadline, counters)?;
        Ok(got.map(|s| self.apply(&s)).is_some())
    }

    fn has(&self, _k: u64) -> bool {
        // The status that follows our last EffectorDemand (of step k-1, or of the last step
        // handled before a resync).
        self.last_published.is_none_or(|p| self.status_step.is_some_and(|s| s >= p))
    }
}

/// The allocation on the shared loop.
struct AllocationBridge<'a> {
    ac: &'a Aircraft,
    options: &'a AllocationOptions,
    schedule: Option<&'a ScheduleOptions>,
    /// With a schedule: the states' airspeeds, and the grid's trims by altitude (bits).
    airspeeds: Option<Airspeeds>,
    grid: Option<(u64, TrimGrid)>,
    trim_in: Input<TrimPoint>,
    demand_in: Input<ControlDemand>,
    status: StatusInput,
    out: Output<EffectorDemand>,
    allocator: Option<Allocation>,
    trim: Option<TrimPoint>,
    report: AllocationReport,
}

impl AllocationBridge<'_> {
    /// The allocation for the trim point `tp`: one allocator there, or allocators over the
    /// schedule's grid trimmed at its altitude (the trims kept for a reset at the same one).
    fn build(&mut self, tp: &TrimPoint) -> Result<Allocation, BridgeError> {
        let Some(schedule) = self.schedule else {
            return Ok(Allocation::One(allocator_for_trim(self.ac, tp, self.options)?));
        };
        let tr = convert::trim_reference(tp);
        let altitude = -tr.position_ned[2];
        let key = altitude.to_bits();
        let grid = match self.grid.take() {
            Some((k, g)) if k == key => g,
            _ => TrimGrid::new(self.ac, schedule, altitude)?,
        };
        let a = ScheduledAllocator::new(self.ac, &grid, self.options)?;
        eprintln!("allocation: schedule on airspeed {:?} m/s: {}", grid.airspeeds_m_s, a.cost());
        self.report.schedule = Some(a.cost());
        if let Some(s) = self.airspeeds.as_mut() {
            s.latest = speed_of(tr.velocity_body);
        }
        self.grid = Some((key, grid));
        Ok(Allocation::Scheduled(Box::new(a)))
    }
}

impl Bridge for AllocationBridge<'_> {
    type Primary = ControlDemand;
    const INPUTS: &'static [MessageKind] = &INPUT_KINDS;

    fn ports(&self) -> Vec<&dyn Port> {
        let mut ports: Vec<&dyn Port> = vec![&self.trim_in, &self.demand_in, &self.status.input];
        if let Some(s) = &self.airspeeds {
            ports.push(&s.input);
        }
        ports
    }

    fn primary(&mut self) -> &mut Input<ControlDemand> {
        &mut self.demand_in
    }

    fn companion(&mut self) -> Option<&mut dyn Companion> {
        Some(&mut self.status)
    }

    fn poll(&mut self, turn: &mut Turn) -> Result<(), BridgeError> {
        // Trim points: (re)build on a new one.
        if let Some(tp) = self.trim_in.latest(&mut turn.counters)? {
            // Re-announcements are identical bytes (skipped by `Input`): an accepted
            // trim point is the start-up one or a reset.
            if self.trim.as_ref().is_none_or(|t| !same_trim(t, &tp)) {
                self.allocator = Some(self.build(&tp)?);
                self.report.trims += 1;
            }
            if self.trim.is_some() {
                // A reset: the node restarts from the trim point's step.
                turn.restart_at(tp.header.step);
                self.status.last_published = None;
            }
            self.trim = Some(tp);
            turn.health.set_state(ProcessState::Running);
        }
        Ok(())
    }

    fn ready(&self) -> bool {
        self.allocator.is_some()
    }

    fn step(&mut self, d: ControlDemand, turn: &mut Turn) -> Result<bool, BridgeError> {
        let k = d.header.step;
        let airspeed = match self.airspeeds.as_mut() {
            Some(s) => s.at(k, &mut turn.counters)?,
            None => 0.0,
        };
        let Some(alloc) = self.allocator.as_mut() else { return Ok(false) };
        alloc.set_axis_priority(d.axis_weight);
        let t0 = Instant::now();
        let values = alloc.allocate(airspeed, &d, &self.status.states);
        let mut msg = EffectorDemand::default();
        msg.effector_count = values.len() as u32;
        msg.value[..values.len()].copy_from_slice(values);
        let elapsed = t0.elapsed().as_secs_f64();
        let info = alloc.info();
        let report = &mut self.report;
        report.steps += 1;
        report.allocate_max_s = report.allocate_max_s.max(elapsed);
        report.saturated_steps += u64::from(info.saturated > 0);
        report.degraded_steps += u64::from(info.excluded > 0);
        report.fallbacks += u64::from(info.fallback);
        turn.health.health.step_duration_max = turn.health.health.step_duration_max.max(elapsed);
        self.status.last_published = Some(k);
        turn.last_time = d.header.time;
        self.out.publish(&mut msg, k, d.header.time)?;
        Ok(true)
    }

    fn count_published(&self, published: &mut Published) {
        self.out.count_into(published);
    }
}

/// Runs the allocation bridge of a session until `stop` is set.
pub fn run(ctx: &BridgeContext, plan: &vtol_control::plan::AllocationPlan, stop: &AtomicBool) -> Result<AllocationReport, BridgeError> {
    run_scheduled(ctx, &plan.allocation, plan.schedule.as_ref(), plan.actuators_enabled, stop)
}

/// [`run`] with the allocation's options; `actuators_expected`: an actuators bridge takes
/// part (it publishes the status of every step, which lockstep then waits for).
pub fn run_with(
    ctx: &BridgeContext,
    options: &AllocationOptions,
    actuators_expected: bool,
    stop: &AtomicBool,
) -> Result<AllocationReport, BridgeError> {
    run_scheduled(ctx, options, None, actuators_expected, stop)
}

/// [`run_with`] with the allocators scheduled on airspeed when `schedule` is given.
pub fn run_scheduled(
    ctx: &BridgeContext,
    options: &AllocationOptions,
    schedule: Option<&ScheduleOptions>,
    actuators_expected: bool,
    stop: &AtomicBool,
) -> Result<AllocationReport, BridgeError> {
    let loaded = ctx.load_aircraft()?;
    let ac = &loaded.aircraft;
    options.validate(ac)?;
    let bus = ctx.connect()?;
    let hash = loaded.hash;
    let s = &ctx.session;
    let mut bridge = AllocationBridge {
        ac,
        options,
        schedule,
        airspeeds: match schedule {
            Some(_) => {
                Some(Airspeeds { input: Input::new(&bus, &topics::aircraft_state(s), hash)?, by_step: BTreeMap::new(), latest: 0.0 })
            }
            None => None,
        },
        grid: None,
        trim_in: Input::new(&bus, &topics::trim_point(s), hash)?,
        demand_in: Input::new(&bus, &topics::control_demand(s), hash)?,
        status: StatusInput {
            input: Input::new(&bus, &topics::effector_status(s), hash)?,
            states: vec![EffectorState::HEALTHY; ac.n_effectors()],
            status_step: None,
            last_published: None,
        },
        out: Output::new(&bus, &topics::effector_demand(s), hash)?,
        allocator: None,
        trim: None,
        report: AllocationReport::default(),
    };
    // The status of step k-1 comes before the demand of step k (actuators, node, pilot and
    // FCS answer in between): the demand is waited for first.
    let companion =
        CompanionWait { expected: actuators_expected, bound: Duration::from_secs_f64(options.status_wait_s), answers_primary: false };
    let options =
        LoopOptions { pacing: ctx.pacing, companion: Some(companion), initial_state: ProcessState::Starting, outside: &ctx.outside };
    let end = bridge_loop::run(&mut bridge, &bus, options, stop)?;
    let mut report = bridge.report;
    report.stale = end.stale;
    report.resyncs = end.resyncs;
    report.status_timeouts = end.companion_timeouts;
    report.rejected = end.rejected;
    report.published = end.published;
    Ok(report)
}

/// Message kinds this bridge reads (for tools).
pub const INPUT_KINDS: [MessageKind; 3] = [MessageKind::TrimPoint, MessageKind::ControlDemand, MessageKind::EffectorStatus];

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::{until, LoopFixture};
    use std::sync::atomic::Ordering;
    use vtol_control::allocation::AllocationOptions;
    use vtol_messages::{EffectorHealth, Health};

    /// The bus loop over the in-process transport, lockstep: trim point, demands of steps
    /// 0..3, the wait for the status of step k−1, its timeout, a stale demand.
    #[test]
    fn lockstep_loop_waits_for_status_and_allocates() {
        let fx = LoopFixture::new("allocation", "alloc-loop-test", "[allocation]\nstatus_wait_s = 0.3\n");
        let (ac, t, bus, s, hash) = (&fx.loaded.aircraft, &fx.hover, &fx.bus, &fx.ctx.session, fx.hash());
        let mut health_in: Input<Health> = Input::new(bus, &topics::health(s), hash).unwrap();
        let mut demand_out: Input<EffectorDemand> = Input::new(bus, &topics::effector_demand(s), hash).unwrap();
        let mut trim_pub: Output<TrimPoint> = Output::new(bus, &topics::trim_point(s), hash).unwrap();
        let mut cd_pub: Output<ControlDemand> = Output::new(bus, &topics::control_demand(s), hash).unwrap();
        let mut st_pub: Output<EffectorStatus> = Output::new(bus, &topics::effector_status(s), hash).unwrap();

        let (stop, handle) = fx.spawn(run);
        let mut c = InputCounters::default();
        // The bridge's first Health: its inputs exist.
        let h = health_in.wait_next_until(until(30.0), &mut c).unwrap().expect("allocation health");
        assert_eq!(h.state, ProcessState::Starting.code());
        trim_pub.publish(&mut crate::testing::trim_point(t), 0, 0.0).unwrap();

        let mut alloc = allocator_for_trim(ac, &crate::testing::trim_point(t), &AllocationOptions::default()).unwrap();
        let w0 = alloc.trim_wrench();
        let mut demand = |k: u64, dfz: f64| {
            let mut m = ControlDemand::default();
            m.force_body = [w0[0], w0[1], w0[2] + dfz];
            m.moment_body = [w0[3], w0[4], w0[5]];
            cd_pub.publish(&mut m, k, k as f64 * 1e-3).unwrap();
        };
        let mut status = |k: u64, failed: Option<usize>| {
            let mut m = EffectorStatus::default();
            m.effector_count = 4;
            if let Some(j) = failed {
                m.health[j] = EffectorHealth::Failed.code();
            }
            st_pub.publish(&mut m, k, k as f64 * 1e-3).unwrap();
        };
        let mut next = |c: &mut InputCounters| demand_out.wait_next_until(until(10.0), c).unwrap().expect("EffectorDemand");

        // Step 0: the trim wrench gives the trim values.
        demand(0, 0.0);
        let d0 = next(&mut c);
        assert_eq!(d0.header.step, 0);
        for (a, b) in d0.values().iter().zip(&t.effectors) {
            assert!((a - b).abs() < 1e-9 * b.abs().max(1.0), "{a} vs {b}");
        }
        // Step 1 after the status of step 0 (motor_1 failed): motor_1 at 0, others make up.
        status(0, Some(0));
        demand(1, 0.0);
        let d1 = next(&mut c);
        assert_eq!(d1.header.step, 1);
        assert_eq!(d1.values()[0], 0.0);
        // Step 2 published before the status of step 1: the bridge waits for it (0.3 s
        // bound), so the allocation of step 2 sees the repaired motor_1.
        demand(2, -0.5);
        std::thread::sleep(Duration::from_millis(30));
        status(1, None);
        let d2 = next(&mut c);
        assert_eq!(d2.header.step, 2);
        let expect = alloc.allocate([w0[0], w0[1], w0[2] - 0.5], [w0[3], w0[4], w0[5]], &[EffectorState::HEALTHY; 4]).to_vec();
        for (a, b) in d2.values().iter().zip(&expect) {
            assert!((a - b).abs() < 1e-9 * b.abs().max(1.0), "{a} vs {b}");
        }
        // A stale demand (step 1 again) is skipped. Step 4 (a jump: resync) waits for the
        // status of step 2, the last one this bridge published.
        demand(1, 0.0);
        demand(4, 0.0);
        std::thread::sleep(Duration::from_millis(30));
        status(2, Some(1));
        let d4 = next(&mut c);
        assert_eq!(d4.header.step, 4);
        assert_eq!(d4.values()[1], 0.0, "allocated with the status of step 2 (motor_2 failed)");
        // Step 5 without the status of step 4: the wait times out once (0.3 s), then the
        // latest status (motor_2 failed) is used.
        demand(5, 0.0);
        let d5 = next(&mut c);
        assert_eq!(d5.header.step, 5);
        assert_eq!(d5.values()[1], 0.0);

        stop.store(true, Ordering::Relaxed);
        let report = handle.join().unwrap().unwrap();
        eprintln!("{report}");
        assert_eq!(report.steps, 5);
        assert_eq!(report.trims, 1);
        assert_eq!(report.stale, 1);
        assert_eq!(report.resyncs, 1);
        assert_eq!(report.status_timeouts, 1);
        assert_eq!(report.degraded_steps, 3);
        assert_eq!(report.rejected, 0);
    }
}
