//! The flight-control-laws bridge: the bus loop ([`bus::run`]) around the FCS core of
//! `vtol-control` ([`vtol_control::fcs`]: the laws, their design and its method). Publishes
//! `ControlDemand`: the TOTAL aero + propulsive body wrench demand (trim wrench + control
//! increment; gravity excluded), FRD, about the CG.
//!
//! TrimPoint → design; AircraftState k (primary) and PilotInput k → ControlDemand k
//! (lockstep: the pilot of step k, waited for at most [`PILOT_WAIT`]; realtime/free: the
//! latest pilot).

pub mod bus;
pub mod engage;
mod report;

pub use self::bus::PILOT_WAIT;
pub use report::FcsReport;

/// Runs the fcs bridge of a session until `stop` is set ([`bus::run`]).
pub fn run(
    ctx: &crate::context::BridgeContext,
    plan: &vtol_control::plan::FcsPlan,
    stop: &std::sync::atomic::AtomicBool,
) -> Result<FcsReport, crate::error::BridgeError> {
    bus::run(ctx, plan, stop)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::{Input, InputCounters, Output};
    use crate::testing::{until, LoopFixture};
    use std::sync::atomic::Ordering;
    use std::time::Duration;
    use vtol_control::fcs::{Fcs, FcsOptions};
    use vtol_messages::{topics, AircraftState, ControlDemand, Health, PilotInput, ProcessState, TrimPoint};

    fn trim_message(t: &vtol_dynamics::trim::TrimResult, step: u64, reason: u32) -> TrimPoint {
        let mut m = crate::testing::trim_point(t);
        m.reason = reason;
        m.header.step = step;
        m
    }

    fn state_message(t: &vtol_dynamics::trim::TrimResult) -> AircraftState {
        crate::convert::aircraft_state(&vtol_control::MeasuredState::from_state(&t.state))
    }

    fn centred() -> PilotInput {
        let mut p = PilotInput::default();
        p.throttle = 0.5;
        p
    }

    /// The bus loop over the in-process transport, lockstep: trim point, state and pilot of
    /// each step → ControlDemand of that step (the trim wrench at the trim state); a silent
    /// pilot is waited for 0.5 s then the step is flown on its last input; a stale state is
    /// skipped; a new trim point (a reset) makes a new design and restarts from its step.
    #[test]
    fn lockstep_loop_pairs_state_and_pilot_of_each_step() {
        let fx = LoopFixture::new("fcs", "fcs-loop-test", "");
        let (ac, t, bus, s, hash, ctx) = (&fx.loaded.aircraft, &fx.hover, &fx.bus, &fx.ctx.session, fx.hash(), &fx.ctx);
        let mut health_in: Input<Health> = Input::new(bus, &topics::health(s), hash).unwrap();
        let mut demand_in: Input<ControlDemand> = Input::new(bus, &topics::control_demand(s), hash).unwrap();
        let mut trim_pub: Output<TrimPoint> = Output::new(bus, &topics::trim_point(s), hash).unwrap();
        let mut state_pub: Output<AircraftState> = Output::new(bus, &topics::aircraft_state(s), hash).unwrap();
        let mut pilot_pub: Output<PilotInput> = Output::new(bus, &topics::pilot_input(s), hash).unwrap();

        let (stop, handle) = fx.spawn(run);
        let mut c = InputCounters::default();
        let h = health_in.wait_next_until(until(30.0), &mut c).unwrap().expect("fcs health");
        assert_eq!(h.state, ProcessState::Starting.code());
        let mut tp = trim_message(t, 0, 0);
        trim_pub.publish(&mut tp, 0, 0.0).unwrap();
        let fcs = Fcs::from_trim(ac, &crate::convert::trim_reference(&tp), &FcsOptions::default(), ctx.dt_s).unwrap();
        let f0 = fcs.design().trim_force;
        let mut state = |k: u64| state_pub.publish(&mut state_message(t), k, k as f64 * ctx.dt_s).unwrap();
        let mut pilot = |k: u64| pilot_pub.publish(&mut centred(), k, k as f64 * ctx.dt_s).unwrap();
        let mut next = |c: &mut InputCounters| demand_in.wait_next_until(until(10.0), c).unwrap().expect("ControlDemand");
        let check = |d: &ControlDemand, k: u64| {
            assert_eq!(d.header.step, k);
            assert_eq!(d.mode, 0);
            // At the trim state with the stick centred: the trim wrench (the first step's
            // references are the trim itself).
            assert!((d.force_body[2] - f0.z).abs() < 1e-6 * f0.z.abs(), "{:?} vs {f0:?}", d.force_body);
        };
        // Pilot first, then state; then state first, then pilot (lockstep waits for it).
        for k in 0..3 {
            if k % 2 == 0 {
                pilot(k);
                state(k);
            } else {
                state(k);
                std::thread::sleep(Duration::from_millis(20));
                pilot(k);
            }
            check(&next(&mut c), k);
        }
        // A silent pilot: step 3 is flown after 0.5 s on the input of step 2.
        state(3);
        check(&next(&mut c), 3);
        // A stale state (step 2 again) is skipped; step 4 goes on.
        state(2);
        pilot(4);
        state(4);
        check(&next(&mut c), 4);
        // A reset to step 10: a new design, the loop restarts there.
        let mut tp = trim_message(t, 10, 1);
        trim_pub.publish(&mut tp, 10, 0.01).unwrap();
        std::thread::sleep(Duration::from_millis(50));
        pilot(10);
        state(10);
        check(&next(&mut c), 10);

        stop.store(true, Ordering::Relaxed);
        let report = handle.join().unwrap().unwrap();
        eprintln!("{report}");
        assert_eq!(report.steps, 6);
        assert_eq!(report.designs, 2);
        assert_eq!(report.pilot_timeouts, 1);
        assert_eq!(report.stale, 1);
        assert_eq!(report.rejected, 0);
    }
}
