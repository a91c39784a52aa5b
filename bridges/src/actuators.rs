//! The actuators bridge: the actuator bank of `vtol-control` ([`vtol_control::actuators`]:
//! per effector, the aircraft file's actuator model, motor lag, servo rate and position
//! limits) on the bus; failure injection from `SimControl`. Publishes the `EffectorCommand`
//! the node applies and `EffectorStatus`.
//!
//! Failures (failed, stuck, cleared) behave as [`vtol_control::actuators`] describes; they
//! are applied at the boundary of their `apply_at_step`.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use vtol_control::actuators::ActuatorBank;
use vtol_messages::topics;
use vtol_messages::{
    EffectorCommand, EffectorDemand, EffectorHealth, EffectorStatus, MessageKind, Pacing, ProcessState, RejectReason, SimCommand,
    SimControl, TrimPoint, APPLY_NEXT_STEP, MAX_EFFECTORS,
};

use crate::context::BridgeContext;
use crate::convert;
use crate::error::BridgeError;
use crate::io::{self, HealthReporter, Input, InputCounters, Output};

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

/// Runs the actuators bridge of a session until `stop` is set (module doc; the session's
/// lockstep protocol in DESIGN.md): EffectorDemand k → one `dt` of the actuator models →
/// EffectorCommand k and EffectorStatus k. Failure commands (`SimControl` InjectFailure /
/// ClearFailure) are applied at the boundary of their `apply_at_step`, before that step's
/// update, and acknowledged on `control/ack`. A demand value outside its effector's range is
/// clamped and used, and counted (`OutOfLimits` in Health.rejected, `clamped_*` here): the
/// allocation saturates on purpose at times, and refusing would stall the lockstep ring.
pub fn run(ctx: &BridgeContext, plan: &vtol_control::plan::ActuatorsPlan, stop: &AtomicBool) -> Result<ActuatorsReport, BridgeError> {
    let _ = plan;
    let loaded = ctx.load_aircraft()?;
    let ac = &loaded.aircraft;
    let n = ac.n_effectors();
    let hash = loaded.hash;
    let dt = ctx.dt_s;
    let bus = ctx.connect()?;
    let s = &ctx.session;
    let mut trim_in: Input<TrimPoint> = Input::new(&bus, &topics::trim_point(s), hash)?;
    let mut demand_in: Input<EffectorDemand> = Input::new(&bus, &topics::effector_demand(s), hash)?;
    let mut control_in: Input<SimControl> = Input::new(&bus, &topics::sim_control(s), hash)?;
    let mut command_out: Output<EffectorCommand> = Output::new(&bus, &topics::effector_command(s), hash)?;
    let mut status_out: Output<EffectorStatus> = Output::new(&bus, &topics::effector_status(s), hash)?;
    let mut ack_out: Output<SimControl> = Output::new(&bus, &topics::sim_control_ack(s), hash)?;
    let mut health = HealthReporter::new(&bus, ctx.pacing, &INPUT_KINDS)?;
    let lockstep = ctx.pacing == Pacing::Lockstep;

    let mut counters = InputCounters::default();
    let mut report = ActuatorsReport::default();
    let mut bank: Option<ActuatorBank> = None;
    let mut trim: Option<TrimPoint> = None;
    let mut queue = FailureQueue::default();
    let mut last_step: Option<u64> = None;
    let mut last_time = 0.0;
    let mut pending: Option<EffectorDemand> = None;

    let result = (|| -> Result<(), BridgeError> {
        while !stop.load(Ordering::Relaxed) {
            if let Some(tp) = trim_in.latest(&mut counters)? {
                if trim.as_ref().is_none_or(|t| new_trim(t, &tp)) {
                    let values = &tp.effector_value[..(tp.effector_count as usize).min(MAX_EFFECTORS)];
                    match bank.as_mut() {
                        None => bank = Some(ActuatorBank::new(ac, values)?),
                        // A reset: restart from the new trim values, failures kept (as the node
                        // keeps its own across a reset).
                        Some(b) => {
                            b.set_values(values)?;
                            last_step = tp.header.step.checked_sub(1);
                            pending = None;
                        }
                    }
                    report.trims += 1;
                    trim = Some(tp);
                    health.set_state(ProcessState::Running);
                }
            }
            while let Some(c) = control_in.try_next(&mut counters)? {
                if !matches!(c.command(), Some(SimCommand::InjectFailure | SimCommand::ClearFailure)) {
                    continue; // for the node
                }
                if !queue.push(c) {
                    report.failures_refused += 1;
                    let mut a = ack_of(&c, last_step.unwrap_or(0), Err(RejectReason::CountAboveCapacity));
                    ack_out.publish(&mut a, last_step.unwrap_or(0), last_time)?;
                }
            }
            if pending.is_none() {
                let next = demand_in.next_primary(lockstep, io::next_deadline(&health), &mut counters)?;
                if let Some(d) = next {
                    let k = d.header.step;
                    match last_step {
                        Some(l) if k <= l => report.stale += 1,
                        Some(l) if k > l + 1 => {
                            report.resyncs += 1;
                            pending = Some(d);
                        }
                        _ => pending = Some(d),
                    }
                }
            }
            let (Some(d), Some(b)) = (pending, bank.as_mut()) else {
                // No demand, or no trim point yet (the demand waits for it).
                health.tick_inputs(
                    &counters,
                    &[trim_in.last_at, demand_in.last_at, control_in.last_at],
                    last_step.unwrap_or(0),
                    last_time,
                )?;
                if pending.is_some() {
                    std::thread::sleep(std::time::Duration::from_millis(1));
                }
                continue;
            };
            pending = None;
            let k = d.header.step;
            let time = d.header.time;
            if d.effector_count as usize != n {
                report.refused_demands += 1;
                counters.rejected[RejectReason::CountAboveCapacity as usize] += 1;
                continue;
            }
            for c in queue.due(k) {
                let late = c.apply_at_step != APPLY_NEXT_STEP && c.apply_at_step < k;
                let r = apply_failure(b, &c);
                match r {
                    Ok(()) => report.failures_applied += 1,
                    Err(_) => report.failures_refused += 1,
                }
                report.failures_late += u64::from(late && r.is_ok());
                let mut a = ack_of(&c, k, r);
                ack_out.publish(&mut a, k, time)?;
            }
            let values = d.values();
            let clamped = b.out_of_limits(values);
            if clamped > 0 {
                report.clamped_demands += 1;
                report.clamped_values += clamped as u64;
                counters.rejected[RejectReason::OutOfLimits as usize] += 1;
            }
            let t0 = Instant::now();
            let achieved = b.step(values, dt)?;
            let mut cmd = EffectorCommand::default();
            cmd.effector_count = n as u32;
            cmd.value[..n].copy_from_slice(achieved);
            health.health.step_duration_max = health.health.step_duration_max.max(t0.elapsed().as_secs_f64());
            command_out.publish(&mut cmd, k, time)?;
            let mut st = status_of(b);
            status_out.publish(&mut st, k, time)?;
            report.steps += 1;
            last_step = Some(k);
            last_time = time;
            health.tick_inputs(&counters, &[trim_in.last_at, demand_in.last_at, control_in.last_at], last_step.unwrap_or(0), last_time)?;
        }
        Ok(())
    })();
    report.rejected = counters.rejected_total();
    let dropped = trim_in.dropped() + demand_in.dropped() + control_in.dropped();
    let finished = health.finish(result, &counters, dropped, last_step.unwrap_or(0), last_time);
    finished?;
    Ok(report)
}

/// Message kinds this bridge reads (Health.input_kind order).
pub const INPUT_KINDS: [MessageKind; 3] = [MessageKind::TrimPoint, MessageKind::EffectorDemand, MessageKind::SimControl];
