//! The FCS bridge's bus loop around [`Fcs`] (`vtol-control`): TrimPoint (the design point; a new one after a
//! reset rebuilds the design), AircraftState (the primary input) and PilotInput in;
//! ControlDemand out, stamped with the state's step.
//!
//! Lockstep: the demand of step k needs state k and the pilot input of step k (the pilot
//! answers each state). A pilot silent for [`PILOT_WAIT`] is replaced by its last input (or
//! the centred sticks) and counted; waiting resumes once it is heard again. Realtime and
//! free: each new state with the latest pilot input.

use std::collections::BTreeMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use vtol_messages::{topics, AircraftState, ControlDemand, Message, Pacing, PilotInput, ProcessState, TrimPoint};

use vtol_control::fcs::Fcs;
use vtol_control::plan::FcsPlan;

use super::report::FcsReport;
use crate::context::BridgeContext;
use crate::convert;
use crate::error::BridgeError;
use crate::io::{self, HealthReporter, Input, InputCounters, Output};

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

/// Runs the FCS bridge until `stop` is set.
pub fn run(ctx: &BridgeContext, plan: &FcsPlan, stop: &AtomicBool) -> Result<FcsReport, BridgeError> {
    let loaded = ctx.load_aircraft()?;
    let ac = &loaded.aircraft;
    let hash = loaded.hash;
    let bus = ctx.connect()?;
    let s = &ctx.session;
    let mut trim_in: Input<TrimPoint> = Input::new(&bus, &topics::trim_point(s), hash)?;
    let mut state_in: Input<AircraftState> = Input::new(&bus, &topics::aircraft_state(s), hash)?;
    let mut pilot_in: Input<PilotInput> = Input::new(&bus, &topics::pilot_input(s), hash)?;
    let mut out: Output<ControlDemand> = Output::new(&bus, &topics::control_demand(s), hash)?;
    let mut health = HealthReporter::new(&bus, ctx.pacing, &[TrimPoint::KIND, AircraftState::KIND, PilotInput::KIND])?;
    let lockstep = ctx.pacing == Pacing::Lockstep;
    let pilot_expected = plan.pilot_enabled;

    let mut counters = InputCounters::default();
    let mut report = FcsReport::default();
    let mut fcs: Option<Fcs> = None;
    let mut trim: Option<TrimPoint> = None;
    let mut pilots: BTreeMap<u64, PilotInput> = BTreeMap::new();
    let mut last_pilot = centred();
    let mut wait_for_pilot = lockstep && pilot_expected;
    let mut pending: Option<AircraftState> = None;
    let mut last_step: Option<u64> = None;
    let mut last_time = 0.0;
    let mut last_state_time: Option<f64> = None;

    let result = (|| -> Result<(), BridgeError> {
        while !stop.load(Ordering::Relaxed) {
            if let Some(tp) = trim_in.latest(&mut counters)? {
                if trim.as_ref().is_none_or(|t| !same_trim(t, &tp)) {
                    fcs = Some(Fcs::from_trim(ac, &convert::trim_reference(&tp), &plan.fcs, ctx.dt_s)?);
                    report.designs += 1;
                    if trim.is_some() {
                        // A reset: the node restarts from the trim point's step.
                        last_step = tp.header.step.checked_sub(1);
                        pending = None;
                        last_state_time = None;
                    }
                }
                trim = Some(tp);
                health.set_state(ProcessState::Running);
            }
            while let Some(p) = pilot_in.try_next(&mut counters)? {
                pilots.insert(p.header.step, p);
                wait_for_pilot = lockstep && pilot_expected;
            }
            // Lockstep: the pilot answers the same state as this process, so its input for
            // the next step comes after that state. Waiting for it first wakes this process
            // once per step (the state is queued by then) instead of twice, on the loop's
            // one core. Bounded by the health period (at most io::MAX_WAIT) and counting no
            // timeout: a pilot that does not answer is found by the wait below, once the
            // state of its step came.
            if let (true, None, Some(l)) = (wait_for_pilot, pending, last_step) {
                if !pilots.contains_key(&(l + 1)) {
                    if let Some(p) = pilot_in.wait_next_until(io::next_deadline(&health), &mut counters)? {
                        pilots.insert(p.header.step, p);
                    }
                }
            }
            if pending.is_none() {
                let next = state_in.next_primary(lockstep, io::next_deadline(&health), &mut counters)?;
                if let Some(st) = next {
                    match last_step {
                        Some(l) if st.header.step <= l => report.stale += 1,
                        Some(l) if st.header.step > l + 1 => {
                            report.resyncs += 1;
                            pending = Some(st);
                        }
                        _ => pending = Some(st),
                    }
                }
            }
            let ages = [trim_in.last_at, state_in.last_at, pilot_in.last_at];
            let (Some(st), Some(f)) = (pending, fcs.as_mut()) else {
                health.tick_inputs(&counters, &ages, last_step.unwrap_or(0), last_time)?;
                continue;
            };
            let k = st.header.step;
            // Lockstep: the pilot input of this step (bounded wait).
            if wait_for_pilot && !pilots.contains_key(&k) {
                let started = Instant::now();
                while !pilots.contains_key(&k) && !stop.load(Ordering::Relaxed) {
                    let waited = started.elapsed();
                    if waited >= PILOT_WAIT {
                        report.pilot_timeouts += 1;
                        wait_for_pilot = false;
                        break;
                    }
                    let deadline = io::next_deadline(&health).min(Instant::now() + (PILOT_WAIT - waited));
                    if let Some(p) = pilot_in.wait_next_until(deadline, &mut counters)? {
                        pilots.insert(p.header.step, p);
                    }
                    health.tick_inputs(&counters, &ages, last_step.unwrap_or(0), last_time)?;
                }
                if stop.load(Ordering::Relaxed) {
                    break;
                }
            }
            if let Some((_, p)) = pilots.range(..=k).next_back() {
                last_pilot = *p;
            }
            pilots = pilots.split_off(&k);
            pending = None;
            let dt = last_state_time.map_or(ctx.dt_s, |t| st.header.time - t);
            let t0 = Instant::now();
            let w = f.step(&convert::measured_state(&st), &convert::pilot_values(&last_pilot), dt);
            let mut m = ControlDemand::default();
            m.force_body = w.force_body;
            m.moment_body = w.moment_body;
            out.publish(&mut m, k, st.header.time)?;
            let elapsed = t0.elapsed().as_secs_f64();
            health.health.step_duration_max = health.health.step_duration_max.max(elapsed);
            report.step_max_s = report.step_max_s.max(elapsed);
            report.saturated_steps = f.saturated_steps;
            report.steps += 1;
            last_step = Some(k);
            last_time = st.header.time;
            last_state_time = Some(st.header.time);
            health.tick_inputs(&counters, &ages, k, last_time)?;
        }
        Ok(())
    })();
    report.rejected = counters.rejected_total();
    let dropped = trim_in.dropped() + state_in.dropped() + pilot_in.dropped();
    let finished = health.finish(result, &counters, dropped, last_step.unwrap_or(0), last_time);
    finished?;
    Ok(report)
}
