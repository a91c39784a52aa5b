//! The flight-control-laws bridge: ACAH, ATT, SAS, TRC, ACVH, RCHH, VRC per axis (the
//! paper's section 8, laws as in [`crate::laws`]), with gains designed from the engine's
//! linear model at the trim point. Publishes `ControlDemand`: the TOTAL aero + propulsive
//! body wrench demand (trim wrench + control increment; gravity excluded), FRD, about the CG.
//!
//! # Design method ([`design`], [`lqr`])
//! 1. **Plant.** `vtol_dynamics::linearize::linearize` at the trim point (x₀, u₀) gives A
//!    (12 rigid states x_N y_E z_D u v w e_x e_y e_z p q r, body rotation-vector attitude)
//!    and B (effectors). The FCS's input is the body wrench w, so the design plant is
//!    x' = A x + G w, with G = [0; 1/m; 0; I⁻¹] on (u', v', w') and (p', q', r'): exact for
//!    the rigid body, A carrying the aerodynamic and rotor damping at fixed effectors. The
//!    moment demand is written ΔM = I·ν, so that I⁻¹ΔM = ν exactly: each rotational axis
//!    sees a unit-gain angular-acceleration input ν, with no inertia cross-coupling; the
//!    vertical axis likewise ΔF_z = m·ν_z.
//! 2. **Effectiveness and lag.** ∂(F, M)/∂u = G⁻¹·B (rigid rows). Each wrench channel
//!    gets a first-order lag, the time constant of the slowest effector that counts for it
//!    (share |∂wᵢ/∂uⱼ|·headroomⱼ ≥ [`design::USED_FRACTION`] of the largest): on
//!    `aircraft/lift_cruise.toml` in hover, the lift motors' τ = 0.2 s for Fz, L, M, N
//!    (the control surfaces have no authority without airspeed). The authority of a channel
//!    is Σⱼ |∂wᵢ/∂uⱼ|·headroomⱼ (an upper bound: every effector on that channel alone); it is
//!    the saturation of ν that the anti-windup sees.
//! 3. **Axis models** (decoupled, cross-coupling left to the integrators): roll (e_x, p),
//!    pitch (e_y, q), yaw (e_z, r), heave (z_D, w): ė = ω, ω' = a_e·e + a_r·ω + a,
//!    a' = (ν − a)/τ, with a_e, a_r the axis's entries of A (stiffness, damping) and a the
//!    lagged acceleration increment; SAS drops the angle: ω' = a_r·ω + a. Each model is
//!    discretised by zero-order hold at the FCS step (matrix exponential) and augmented with
//!    the integrator of its error z ← z + dt·e (integral action: zero steady-state error).
//!    TRC's velocity loops (forward: u' = X_u u + X_θ θ, q' gains M_u u; lateral likewise
//!    with v, φ) are designed around the *closed* attitude loop: the attitude reference is
//!    their control, so attitude is the inner loop.
//! 4. **Gains.** Discrete LQR, the DARE solved by the structure-preserving doubling
//!    algorithm ([`lqr::dare`]; Chu, Fan, Lin & Wang 2004), weights by Bryson's rule on the
//!    bands the session monitor checks ([`design::ATTITUDE_WEIGHTS`] ±1°, [`design::HEADING_WEIGHTS`] ±2°/s,
//!    [`design::HEIGHT_WEIGHTS`] ±0.2 m/s, [`design::RATE_WEIGHTS`],
//!    [`design::VELOCITY_WEIGHTS`] 0.5 m), control maxima a fraction of the channel's
//!    authority (TRC: the attitude limit `scaling.attitude_deg`). A design whose closed loop
//!    is not stable, or an axis without authority, is refused ([`crate::BridgeError::Design`]).
//! 5. **Laws** ([`core::Fcs::step`]). Each stick command goes through a command model
//!    (explicit model following: second-order attitude, first-order rates, climb rate and
//!    ground speed, their accelerations limited to a share of the channel's authority:
//!    [`core::MODEL_AUTHORITY`]); the loops track the model with its acceleration fed
//!    forward, so a step never asks for more than the channel gives. References per law: ACAH attitude =
//!    stick; ATT attitude reference integrates the stick's rate, held at release; SAS rate =
//!    stick (no attitude feedback); RCHH heading reference integrates the commanded yaw rate;
//!    VRC down-position reference integrates the commanded climb rate; TRC ground speed in
//!    heading axes = stick (velocity loops give the attitude reference); ACVH attitude =
//!    stick, ground speed captured and held while the stick is centred. The attitude error is
//!    the body rotation vector of q_ref⁻¹⊗q (the linear model's e), body-rate references
//!    come from the Euler-rate references by the 3-2-1 kinematics, a feedforward −a_r·ω_ref
//!    holds a commanded rate against the damping. The lag states are estimated by the exact
//!    discrete lag driven by the (clamped) demand. Anti-windup: ν is clamped to the
//!    channel's authority and the integrators integrate conditionally.
//! 6. **Bus loop** ([`bus::run`]): TrimPoint → design; AircraftState k (primary) and
//!    PilotInput k → ControlDemand k (lockstep: the pilot of step k, waited for at most
//!    [`PILOT_WAIT`]; realtime/free: the latest pilot).
//!
//! Verified in `bridges/tests/fcs_closed_loop.rs` (FCS → `allocation::Allocator` → engine
//! with internal actuators, RK4 at 1 ms; [`crate::closed_loop`]).

use serde::Deserialize;

pub mod bus;
pub mod core;
pub mod design;
pub mod lqr;

pub use self::core::{Fcs, References, WrenchDemand};

use crate::laws::{CommandScaling, LawSelection};

/// `[fcs]` of a session file.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FcsOptions {
    /// The law of each axis.
    pub laws: LawSelection,
    /// Full-stick authorities.
    pub scaling: CommandScaling,
}

/// What the fcs bridge did, printed when it stops.
#[derive(Clone, Debug, Default)]
pub struct FcsReport {
    /// Steps handled (ControlDemand published).
    pub steps: u64,
    /// Designs made (one per distinct TrimPoint: start-up, resets).
    pub designs: u64,
    /// Lockstep steps flown on the previous pilot input because the pilot stayed silent
    /// more than [`PILOT_WAIT`].
    pub pilot_timeouts: u64,
    /// States for a step already handled (skipped).
    pub stale: u64,
    /// Jumps forward to a later step than expected.
    pub resyncs: u64,
    /// Steps in which a control increment was at its limit.
    pub saturated_steps: u64,
    /// Refused input messages.
    pub rejected: u64,
    /// Longest `Fcs::step`, s.
    pub step_max_s: f64,
}

impl std::fmt::Display for FcsReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "fcs: {} steps, {} designs, {} pilot timeouts, {} stale, {} resyncs, {} saturated steps, {} rejected, step max {:.1} us",
            self.steps,
            self.designs,
            self.pilot_timeouts,
            self.stale,
            self.resyncs,
            self.saturated_steps,
            self.rejected,
            self.step_max_s * 1e6
        )
    }
}

pub use self::bus::PILOT_WAIT;

/// Runs the fcs bridge of a session until `stop` is set ([`bus::run`]).
pub fn run(
    ctx: &crate::BridgeContext,
    session: &crate::session::SessionFile,
    stop: &std::sync::atomic::AtomicBool,
) -> Result<FcsReport, crate::BridgeError> {
    bus::run(ctx, session, stop)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::{Input, InputCounters, Output};
    use crate::testing::{until, LoopFixture};
    use std::sync::atomic::Ordering;
    use std::time::Duration;
    use vtol_messages::{topics, AircraftState, ControlDemand, Health, PilotInput, ProcessState, TrimPoint};

    fn trim_message(t: &vtol_dynamics::trim::TrimResult, step: u64, reason: u32) -> TrimPoint {
        let mut m = crate::closed_loop::trim_point(t);
        m.reason = reason;
        m.header.step = step;
        m
    }

    fn state_message(t: &vtol_dynamics::trim::TrimResult) -> AircraftState {
        crate::closed_loop::aircraft_state(&t.state)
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
        let fcs = Fcs::from_trim_point(ac, &tp, &FcsOptions::default(), ctx.dt_s).unwrap();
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
