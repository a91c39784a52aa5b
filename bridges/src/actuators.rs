//! The actuators bridge: the actuator bank of `vtol-control` ([`vtol_control::actuators`]:
//! per effector, the aircraft file's actuator model, motor lag, servo rate and position
//! limits) on the bus; failure injection from `SimControl`. Publishes the `EffectorCommand`
//! the node applies and `EffectorStatus`.
//!
//! Failures (failed, stuck, cleared) behave as [`vtol_control::actuators`] describes; they
//! are applied at the boundary of their `apply_at_step`.

use std::sync::atomic::AtomicBool;
use std::time::Instant;

use vtol_control::actuators::ActuatorBank;
use vtol_messages::topics;
use vtol_messages::{
    EffectorCommand, EffectorDemand, EffectorHealth, EffectorStatus, MessageKind, ProcessState, RejectReason, SimCommand, SimControl,
    TrimPoint, APPLY_NEXT_STEP, MAX_EFFECTORS,
};

use crate::bridge_loop::{self, Bridge, LoopOptions, Port, Turn};
use crate::context::BridgeContext;
use crate::convert;
use crate::error::BridgeError;
use crate::io::{Input, Output, Published};

/// What the actuators bridge did, printed when it stops.
#[derive(Clone, Debug, Default)]
pub struct ActuatorsReport {
    /// Steps handled.
    pub steps: u64,
    /// Trim points the bank was (re)initialised from.
    pub trims: u64,
    /// Demands for a step already handled (skipped).
    pub stale: u64,
    /// Jumps forward to a later step than expected (upstream restarted, node failsafe).
    pub resyncs: u64,
    /// Demands with at least one value outside its effector's range (clamped and used;
    /// also counted as `OutOfLimits` in Health.rejected).
    pub clamped_demands: u64,
    /// Values clamped, all demands.
    pub clamped_values: u64,
    /// Demands refused (wrong effector count).
    pub refused_demands: u64,
    /// Failure commands applied / refused.
    pub failures_applied: u64,
    /// Failure commands refused (bad index or value).
    pub failures_refused: u64,
    /// Failure commands that arrived after their step and were applied late.
    pub failures_late: u64,
    /// Messages refused at the inputs.
    pub rejected: u64,
    /// What it published, by topic (Health included).
    pub published: Published,
}

impl std::fmt::Display for ActuatorsReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "actuators: {} steps, {} trim points, {} stale, {} resyncs, {} demands clamped ({} values), {} refused, \
             failures {} applied / {} refused / {} late, {} messages rejected",
            self.steps,
            self.trims,
            self.stale,
            self.resyncs,
            self.clamped_demands,
            self.clamped_values,
            self.refused_demands,
            self.failures_applied,
            self.failures_refused,
            self.failures_late,
            self.rejected
        )
    }
}

/// A failure command waiting for its step.
#[derive(Clone, Copy, Debug)]
struct Queued {
    at_step: u64,
    control: SimControl,
}

/// Failure commands by step: applied at the boundary of `apply_at_step` (before that step's
/// update), in step then arrival order. `APPLY_NEXT_STEP` = the next step handled.
#[derive(Clone, Debug, Default)]
pub struct FailureQueue {
    queued: Vec<Queued>,
}

impl FailureQueue {
    /// Most queued commands (more are refused: a flood cannot grow memory).
    pub const CAPACITY: usize = 256;

    /// Queues `c` (an InjectFailure or ClearFailure); false when full.
    pub fn push(&mut self, c: SimControl) -> bool {
        if self.queued.len() >= Self::CAPACITY {
            return false;
        }
        self.queued.push(Queued { at_step: c.apply_at_step, control: c });
        true
    }

    /// Removes and returns the commands due at step `k` (apply_at_step ≤ k or next-step).
    pub fn due(&mut self, k: u64) -> Vec<SimControl> {
        let mut due: Vec<Queued> = Vec::new();
        self.queued.retain(|q| {
            let now = q.at_step == APPLY_NEXT_STEP || q.at_step <= k;
            if now {
                due.push(*q);
            }
            !now
        });
        due.sort_by_key(|q| if q.at_step == APPLY_NEXT_STEP { k } else { q.at_step });
        due.into_iter().map(|q| q.control).collect()
    }

    /// Number queued.
    pub fn len(&self) -> usize {
        self.queued.len()
    }

    /// True when empty.
    pub fn is_empty(&self) -> bool {
        self.queued.is_empty()
    }
}

/// Applies one failure command to the bank; the error is the ack's refusal reason.
pub fn apply_failure(bank: &mut ActuatorBank, c: &SimControl) -> Result<(), RejectReason> {
    let i = c.effector_index as usize;
    match c.command() {
        Some(SimCommand::ClearFailure) => bank.set_health(i, vtol_control::EffectorHealth::Healthy, None),
        Some(SimCommand::InjectFailure) => {
            let h = u8::try_from(c.failure).ok().and_then(EffectorHealth::from_code).ok_or(RejectReason::InvalidCode)?;
            if h == EffectorHealth::Healthy {
                return Err(RejectReason::InvalidCode);
            }
            bank.set_health(i, convert::effector_health(h), Some(c.failure_value))
        }
        _ => return Err(RejectReason::InvalidCode),
    }
    .map_err(|e| convert::reject_reason(&e))
}

/// The acknowledgement of `c` (as the node's, `node/runtime/src/node.rs` `ack`): took effect
/// at `effective_step` (result 0) or was refused (1 + the reason code).
pub fn ack_of(c: &SimControl, effective_step: u64, result: Result<(), RejectReason>) -> SimControl {
    let mut m = SimControl::default();
    m.command = SimCommand::Acknowledge.code();
    m.ack_publisher_id = c.header.publisher_id;
    m.ack_sequence = c.header.sequence;
    m.effective_step = effective_step;
    m.apply_at_step = effective_step;
    m.ack_result = match result {
        Ok(()) => 0,
        Err(r) => r as u32 + 1,
    };
    m
}

/// The status message of the bank (unstamped).
pub fn status_of(bank: &ActuatorBank) -> EffectorStatus {
    let mut m = EffectorStatus::default();
    m.effector_count = bank.len().min(MAX_EFFECTORS) as u32;
    for i in 0..bank.len().min(MAX_EFFECTORS) {
        m.health[i] = convert::health_message(bank.health(i)).code();
        m.value[i] = bank.held_value(i);
    }
    m
}

/// True when `b` is another trim point than `a` (not a re-announcement).
fn new_trim(a: &TrimPoint, b: &TrimPoint) -> bool {
    a.header.step != b.header.step
        || a.reason != b.reason
        || a.source_publisher_id != b.source_publisher_id
        || a.source_sequence != b.source_sequence
        || a.effector_count != b.effector_count
        || a.effector_value != b.effector_value
}

/// The actuator bank on the shared loop.
struct ActuatorsBridge<'a> {
    ac: &'a vtol_dynamics::model::Aircraft,
    dt: f64,
    trim_in: Input<TrimPoint>,
    demand_in: Input<EffectorDemand>,
    control_in: Input<SimControl>,
    command_out: Output<EffectorCommand>,
    status_out: Output<EffectorStatus>,
    ack_out: Output<SimControl>,
    bank: Option<ActuatorBank>,
    trim: Option<TrimPoint>,
    queue: FailureQueue,
    report: ActuatorsReport,
}

impl Bridge for ActuatorsBridge<'_> {
    type Primary = EffectorDemand;
    const INPUTS: &'static [MessageKind] = &INPUT_KINDS;

    fn ports(&self) -> Vec<&dyn Port> {
        vec![&self.trim_in, &self.demand_in, &self.control_in]
    }

    fn primary(&mut self) -> &mut Input<EffectorDemand> {
        &mut self.demand_in
    }

    fn poll(&mut self, turn: &mut Turn) -> Result<(), BridgeError> {
        if let Some(tp) = self.trim_in.latest(&mut turn.counters)? {
            if self.trim.as_ref().is_none_or(|t| new_trim(t, &tp)) {
                let values = &tp.effector_value[..(tp.effector_count as usize).min(MAX_EFFECTORS)];
                match self.bank.as_mut() {
                    None => self.bank = Some(ActuatorBank::new(self.ac, values)?),
                    // A reset: restart from the new trim values, failures kept (as the node
                    // keeps its own across a reset).
                    Some(b) => {
                        b.set_values(values)?;
                        turn.restart_at(tp.header.step);
                    }
                }
                self.report.trims += 1;
                self.trim = Some(tp);
                turn.health.set_state(ProcessState::Running);
            }
        }
        while let Some(c) = self.control_in.try_next(&mut turn.counters)? {
            if !matches!(c.command(), Some(SimCommand::InjectFailure | SimCommand::ClearFailure)) {
                continue; // for the node
            }
            if !self.queue.push(c) {
                self.report.failures_refused += 1;
                let at = turn.last_step.unwrap_or(0);
                let mut a = ack_of(&c, at, Err(RejectReason::CountAboveCapacity));
                self.ack_out.publish(&mut a, at, turn.last_time)?;
            }
        }
        Ok(())
    }

    fn ready(&self) -> bool {
        self.bank.is_some()
    }

    fn step(&mut self, d: EffectorDemand, turn: &mut Turn) -> Result<bool, BridgeError> {
        let Some(b) = self.bank.as_mut() else { return Ok(false) };
        let (k, time, n) = (d.header.step, d.header.time, self.ac.n_effectors());
        let report = &mut self.report;
        if d.effector_count as usize != n {
            report.refused_demands += 1;
            turn.counters.rejected[RejectReason::CountAboveCapacity as usize] += 1;
            return Ok(false);
        }
        for c in self.queue.due(k) {
            let late = c.apply_at_step != APPLY_NEXT_STEP && c.apply_at_step < k;
            let r = apply_failure(b, &c);
            match r {
                Ok(()) => report.failures_applied += 1,
                Err(_) => report.failures_refused += 1,
            }
            report.failures_late += u64::from(late && r.is_ok());
            let mut a = ack_of(&c, k, r);
            self.ack_out.publish(&mut a, k, time)?;
        }
        let values = d.values();
        let clamped = b.out_of_limits(values);
        if clamped > 0 {
            report.clamped_demands += 1;
            report.clamped_values += clamped as u64;
            turn.counters.rejected[RejectReason::OutOfLimits as usize] += 1;
        }
        let t0 = Instant::now();
        let achieved = b.step(values, self.dt)?;
        let mut cmd = EffectorCommand::default();
        cmd.effector_count = n as u32;
        cmd.value[..n].copy_from_slice(achieved);
        turn.health.health.step_duration_max = turn.health.health.step_duration_max.max(t0.elapsed().as_secs_f64());
        report.steps += 1;
        turn.last_time = time;
        // The status first: the command wakes the node (one core: what is published after
        // it waits for the rest of the ring's turn), the status waits in its queue for the
        // allocation's next step.
        let mut st = status_of(b);
        self.status_out.publish(&mut st, k, time)?;
        self.command_out.publish(&mut cmd, k, time)?;
        Ok(true)
    }

    fn count_published(&self, published: &mut Published) {
        self.command_out.count_into(published);
        self.status_out.count_into(published);
        self.ack_out.count_into(published);
    }
}

/// Runs the actuators bridge of a session until `stop` is set (module doc; the session's
/// lockstep protocol in DESIGN.md): EffectorDemand k → one `dt` of the actuator models →
/// EffectorCommand k and EffectorStatus k. Failure commands (`SimControl` InjectFailure /
/// ClearFailure) are applied at the boundary of their `apply_at_step`, before that step's
/// update, and acknowledged on `control/ack`. A demand value outside its effector's range is
/// clamped and used, and counted (`OutOfLimits` in Health.rejected, `clamped_*` here): the
/// allocation saturates on purpose at times, and refusing would stall the lockstep ring.
pub fn run(ctx: &BridgeContext, plan: &vtol_control::plan::ActuatorsPlan, stop: &AtomicBool) -> Result<ActuatorsReport, BridgeError> {
    // The bank's models come from the aircraft file: the plan carries no options of its own.
    let _ = plan;
    run_with(ctx, stop)
}

/// [`run`] with the context only (the actuator models are the aircraft file's).
pub fn run_with(ctx: &BridgeContext, stop: &AtomicBool) -> Result<ActuatorsReport, BridgeError> {
    let loaded = ctx.load_aircraft()?;
    let hash = loaded.hash;
    let bus = ctx.connect()?;
    let s = &ctx.session;
    let mut bridge = ActuatorsBridge {
        ac: &loaded.aircraft,
        dt: ctx.dt_s,
        trim_in: Input::new(&bus, &topics::trim_point(s), hash)?,
        demand_in: Input::new(&bus, &topics::effector_demand(s), hash)?,
        control_in: Input::new(&bus, &topics::sim_control(s), hash)?,
        command_out: Output::new(&bus, &topics::effector_command(s), hash)?,
        status_out: Output::new(&bus, &topics::effector_status(s), hash)?,
        ack_out: Output::new(&bus, &topics::sim_control_ack(s), hash)?,
        bank: None,
        trim: None,
        queue: FailureQueue::default(),
        report: ActuatorsReport::default(),
    };
    let options = LoopOptions { pacing: ctx.pacing, companion: None, initial_state: ProcessState::Starting, outside: &ctx.outside };
    let end = bridge_loop::run(&mut bridge, &bus, options, stop)?;
    let mut report = bridge.report;
    report.stale = end.stale;
    report.resyncs = end.resyncs;
    report.rejected = end.rejected;
    report.published = end.published;
    Ok(report)
}

/// Message kinds this bridge reads (Health.input_kind order).
pub const INPUT_KINDS: [MessageKind; 3] = [MessageKind::TrimPoint, MessageKind::EffectorDemand, MessageKind::SimControl];
