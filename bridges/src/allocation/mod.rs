//! The control-allocation bridge: `ControlDemand` → `EffectorDemand`, by the aircraft
//! file's mixers or a weighted pseudo-inverse of the control-effectiveness matrix with
//! saturation handling; failed effectors (from `EffectorStatus`) are excluded.
//!
//! [`Allocator`] is the pure core (see [`allocator`] for the method and its sources);
//! [`run`] is the bus loop around it.

pub mod allocator;

use std::collections::BTreeMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use serde::Deserialize;
use vtol_dynamics::model::Aircraft;
use vtol_dynamics::state::RIGID_STATES;
use vtol_messages::topics;
use vtol_messages::{
    ControlDemand, EffectorDemand, EffectorStatus, Message, MessageKind, Pacing, ProcessState, TrimPoint,
};

pub use allocator::{AllocationInfo, Allocator, EffectorState, DEFAULT_AXIS_PRIORITY};

use crate::io::{self, HealthReporter, Input, InputCounters, Output};
use crate::BridgeError;

/// How demands become effector values.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AllocationMethod {
    /// Weighted pseudo-inverse of the effectiveness matrix with redistribution of
    /// saturated effectors.
    #[default]
    PseudoInverse,
    /// The aircraft file's pilot-control mixers (`[mixers.<mixer_mode>]`).
    Mixer,
}

/// `[allocation]` of a session file.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AllocationOptions {
    /// `pseudo_inverse` (default) or `mixer`.
    pub method: AllocationMethod,
    /// Mixer mode of the aircraft file for `method = "mixer"` (default `hover`).
    pub mixer_mode: String,
    /// Per-effector weight multipliers (name → factor > 0) on the default weight
    /// 1/range² (in Ω² for rotor speeds): 2 makes an effector twice as dear to move.
    pub effector_weight: BTreeMap<String, f64>,
    /// Priorities of (Fx, Fy, Fz, L, M, N) when a demand is unattainable, each axis in
    /// units of its full authority (default 0.01, 0.01, 1, 1, 1, 1: attitude and height
    /// before translation). A `ControlDemand` with non-zero `axis_weight` overrides them.
    pub axis_priority: [f64; 6],
    /// Allocate rotor speeds in Ω² (default true; see [`allocator`]).
    pub rotor_speed_squared: bool,
    /// Lockstep: longest wall-clock wait for the `EffectorStatus` of step k−1 before
    /// allocating step k, s (default 0.5); then the latest status is used and the wait counted.
    pub status_wait_s: f64,
}

impl Default for AllocationOptions {
    fn default() -> Self {
        AllocationOptions {
            method: AllocationMethod::PseudoInverse,
            mixer_mode: "hover".into(),
            effector_weight: BTreeMap::new(),
            axis_priority: DEFAULT_AXIS_PRIORITY,
            rotor_speed_squared: true,
            status_wait_s: 0.5,
        }
    }
}

impl AllocationOptions {
    /// Checks the options against the aircraft (weights name existing effectors, numbers
    /// finite and in range).
    pub fn validate(&self, ac: &Aircraft) -> Result<(), BridgeError> {
        let bad = |why: String| BridgeError::Design { what: "allocation options".into(), why };
        for (name, w) in &self.effector_weight {
            if ac.effector_index(name).is_none() {
                return Err(bad(format!("effector_weight: no effector `{name}`")));
            }
            if !(w.is_finite() && *w > 0.0) {
                return Err(bad(format!("effector_weight.{name} = {w}: must be finite and > 0")));
            }
        }
        if self.axis_priority.iter().any(|p| !(p.is_finite() && *p >= 0.0)) || self.axis_priority.iter().all(|p| *p == 0.0)
        {
            return Err(bad(format!("axis_priority {:?}: finite, >= 0, not all 0", self.axis_priority)));
        }
        if !(self.status_wait_s.is_finite() && (0.0..=60.0).contains(&self.status_wait_s)) {
            return Err(bad(format!("status_wait_s = {}: 0 to 60 s", self.status_wait_s)));
        }
        Ok(())
    }
}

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
        )
    }
}

/// The 13 rigid-body states of a trim point (`vtol_dynamics::state` layout).
pub fn trim_state(tp: &TrimPoint) -> [f64; RIGID_STATES] {
    let mut x = [0.0; RIGID_STATES];
    x[0..3].copy_from_slice(&tp.position_ned);
    x[3..6].copy_from_slice(&tp.velocity_body);
    x[6..10].copy_from_slice(&tp.quaternion);
    x[10..13].copy_from_slice(&tp.body_rates);
    x
}

/// An allocator for the trim point `tp` of aircraft `ac`.
pub fn allocator_for_trim(ac: &Aircraft, tp: &TrimPoint, options: &AllocationOptions) -> Result<Allocator, BridgeError> {
    let n = (tp.effector_count as usize).min(tp.effector_value.len());
    Allocator::new(ac, &trim_state(tp), &tp.effector_value[..n], options)
}

/// True when two trim points describe the same state and effectors (a re-announcement).
fn same_trim(a: &TrimPoint, b: &TrimPoint) -> bool {
    trim_state(a) == trim_state(b) && a.effector_count == b.effector_count && a.effector_value == b.effector_value
}

/// Runs the allocation bridge of a session until `stop` is set.
pub fn run(
    ctx: &crate::BridgeContext,
    session: &crate::session::SessionFile,
    stop: &AtomicBool,
) -> Result<AllocationReport, BridgeError> {
    let options = &session.allocation;
    let loaded = ctx.load_aircraft()?;
    let ac = &loaded.aircraft;
    options.validate(ac)?;
    let bus = ctx.connect()?;
    let hash = loaded.hash;
    let mut trim_in: Input<TrimPoint> = Input::new(&bus, &topics::trim_point(&ctx.session), hash)?;
    let mut demand_in: Input<ControlDemand> = Input::new(&bus, &topics::control_demand(&ctx.session), hash)?;
    let mut status_in: Input<EffectorStatus> = Input::new(&bus, &topics::effector_status(&ctx.session), hash)?;
    let mut out: Output<EffectorDemand> = Output::new(&bus, &topics::effector_demand(&ctx.session), hash)?;
    let mut health =
        HealthReporter::new(&bus, ctx.pacing, &[TrimPoint::KIND, ControlDemand::KIND, EffectorStatus::KIND])?;
    let lockstep = ctx.pacing == Pacing::Lockstep;
    // In lockstep with an actuators bridge, the status of step k-1 is published every step.
    let actuators_publish = lockstep && session.processes.actuators.enabled;
    let status_wait = Duration::from_secs_f64(options.status_wait_s);

    let mut counters = InputCounters::default();
    let mut report = AllocationReport::default();
    let mut allocator: Option<Allocator> = None;
    let mut trim: Option<TrimPoint> = None;
    let mut states = vec![EffectorState::HEALTHY; ac.n_effectors()];
    let mut status_step: Option<u64> = None;
    // Waiting for status is suspended after a timeout until a status arrives again.
    let mut expect_status = actuators_publish;
    let mut last_step: Option<u64> = None;
    let mut pending: Option<ControlDemand> = None;
    let mut last_time = 0.0;

    let result = (|| -> Result<(), BridgeError> {
        while !stop.load(Ordering::Relaxed) {
            // Trim points: (re)build on a new one.
            if let Some(tp) = trim_in.latest(&mut counters)? {
                // Re-announcements are identical bytes (skipped by `Input`): an accepted
                // trim point is the start-up one or a reset.
                if trim.as_ref().is_none_or(|t| !same_trim(t, &tp)) {
                    allocator = Some(allocator_for_trim(ac, &tp, options)?);
                    report.trims += 1;
                }
                if trim.is_some() {
                    // A reset: the node restarts from the trim point's step.
                    last_step = tp.header.step.checked_sub(1);
                    pending = None;
                }
                trim = Some(tp);
                health.set_state(ProcessState::Running);
            }
            take_status(&mut status_in, &mut counters, &mut states, &mut status_step, &mut expect_status, actuators_publish)?;

            // The primary input.
            if pending.is_none() {
                let next = if lockstep {
                    demand_in.wait_next_until(io::next_deadline(&health), &mut counters)?
                } else {
                    let mut latest = demand_in.latest(&mut counters)?;
                    if latest.is_none() {
                        latest = demand_in.wait_next_until(io::next_deadline(&health), &mut counters)?;
                    }
                    latest
                };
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
            let Some(d) = pending else {
                finish_tick(&mut health, &counters, &[&trim_in.last_at, &demand_in.last_at, &status_in.last_at], last_step, last_time)?;
                continue;
            };
            let Some(alloc) = allocator.as_mut() else {
                // No trim point yet: keep the demand and wait for one.
                finish_tick(&mut health, &counters, &[&trim_in.last_at, &demand_in.last_at, &status_in.last_at], last_step, last_time)?;
                if !lockstep {
                    pending = None;
                }
                std::thread::sleep(Duration::from_millis(1));
                continue;
            };
            let k = d.header.step;
            // Lockstep: the status of step k-1 first (bounded wait).
            if expect_status && k > 0 && status_step.is_none_or(|s| s + 1 < k) {
                let started = Instant::now();
                let mut timed_out = false;
                while status_step.is_none_or(|s| s + 1 < k) && !stop.load(Ordering::Relaxed) {
                    let waited = started.elapsed();
                    if waited >= status_wait {
                        timed_out = true;
                        break;
                    }
                    let deadline = io::next_deadline(&health).min(Instant::now() + (status_wait - waited));
                    if let Some(s) = status_in.wait_next_until(deadline, &mut counters)? {
                        apply_status(&s, &mut states, &mut status_step);
                    }
                    health.tick(last_step.unwrap_or(0), last_time)?;
                }
                if stop.load(Ordering::Relaxed) {
                    break;
                }
                if timed_out {
                    report.status_timeouts += 1;
                    expect_status = false;
                }
            }
            pending = None;
            alloc.set_axis_priority(d.axis_weight);
            let t0 = Instant::now();
            let values = alloc.allocate(d.force_body, d.moment_body, &states);
            let mut msg = EffectorDemand::default();
            msg.effector_count = values.len() as u32;
            msg.value[..values.len()].copy_from_slice(values);
            let elapsed = t0.elapsed().as_secs_f64();
            let info = *alloc.info();
            out.publish(&mut msg, k, d.header.time)?;
            report.steps += 1;
            report.allocate_max_s = report.allocate_max_s.max(elapsed);
            report.saturated_steps += u64::from(info.saturated > 0);
            report.degraded_steps += u64::from(info.excluded > 0);
            report.fallbacks += u64::from(info.fallback);
            health.health.step_duration_max = health.health.step_duration_max.max(elapsed);
            last_step = Some(k);
            last_time = d.header.time;
            finish_tick(&mut health, &counters, &[&trim_in.last_at, &demand_in.last_at, &status_in.last_at], last_step, last_time)?;
        }
        Ok(())
    })();
    report.rejected = counters.rejected_total();
    health.health.dropped = trim_in.dropped() + demand_in.dropped() + status_in.dropped();
    health.update_counters(&counters);
    health.set_state(if result.is_ok() { ProcessState::Stopping } else { ProcessState::Error });
    let final_health = health.publish_now(last_step.unwrap_or(0), last_time);
    result?;
    final_health?;
    Ok(report)
}

/// Reads every queued status (keeps the latest).
fn take_status(
    status_in: &mut Input<EffectorStatus>,
    counters: &mut InputCounters,
    states: &mut [EffectorState],
    status_step: &mut Option<u64>,
    expect_status: &mut bool,
    actuators_publish: bool,
) -> Result<(), BridgeError> {
    if let Some(s) = status_in.latest(counters)? {
        apply_status(&s, states, status_step);
        *expect_status = actuators_publish;
    }
    Ok(())
}

fn apply_status(s: &EffectorStatus, states: &mut [EffectorState], status_step: &mut Option<u64>) {
    EffectorState::fill_from_status(s, states);
    // A restarted actuators bridge may count from a lower step: take its step as it is.
    *status_step = Some(s.header.step);
}

/// Health bookkeeping of one loop iteration.
fn finish_tick(
    health: &mut HealthReporter,
    counters: &InputCounters,
    last_at: &[&Option<Instant>],
    last_step: Option<u64>,
    time_s: f64,
) -> Result<(), BridgeError> {
    health.update_counters(counters);
    let now = Instant::now();
    for (i, at) in last_at.iter().enumerate() {
        health.health.input_age[i] = at.map_or(-1.0, |t| now.duration_since(t).as_secs_f64());
    }
    health.tick(last_step.unwrap_or(0), time_s)
}

/// Message kinds this bridge reads (for tools).
pub const INPUT_KINDS: [MessageKind; 3] = [MessageKind::TrimPoint, MessageKind::ControlDemand, MessageKind::EffectorStatus];
