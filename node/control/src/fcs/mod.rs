//! The flight control laws: ACAH, ATT, SAS, TRC, ACVH, RCHH, VRC per axis and the
//! wing-borne PAC, CT and ASH ([`wingborne`]) (the paper's section 8, laws as in [`crate::laws`]), with gains designed from the engine's
//! linear model at the trim point. The demand ([`WrenchDemand`]) is the TOTAL aero + propulsive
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
//!    is not stable, or an axis without authority, is refused ([`crate::ControlError::Design`]).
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
//!    channel's authority and the integrators integrate conditionally. The attitude
//!    commands of ACAH and ACVH are about the trim attitude ([`crate::schedule::datum`]); laws are engaged in
//!    flight at the pilot's request, with a bumpless transfer ([`engage`]).
//! 6. **Bus loop**: the fcs bridge of `vtol-bridges` (TrimPoint → design; AircraftState k
//!    and PilotInput k → ControlDemand k).
//!
//! Verified in `node/control/tests/fcs_closed_loop.rs` (FCS → `allocation::Allocator` →
//! engine with internal actuators, RK4 at 1 ms; [`crate::closed_loop`]).

pub mod core;
pub mod design;
pub mod engage;
pub mod loops;
pub mod lqr;
mod options;
pub mod wingborne;

pub use self::core::{Fcs, References, WrenchDemand};
pub use crate::law_mode::{decode_mode, encode_mode, ModeError, LAW_MODE_FLAG};
pub use engage::LawSwitch;
pub use options::FcsOptions;
