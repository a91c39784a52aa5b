//! Blade-element momentum theory rotor (paper 5.3 "Rotor BEMT model", 5.4 "uniform rotor
//! inflow models") with the analytic full-range airfoil of [`crate::aero::airfoil`].
//!
//! # Discretisation
//! The blade is described by sections (r/R, c/R, twist); it is cut into `radial_elements`
//! equal-width segments between the hub and the tip, each evaluated at its middle with
//! chord and twist interpolated linearly between the two neighbouring sections, and swept
//! over `azimuthal_elements` equally spaced azimuths ψ_j = 2πj/N. Each element stands for
//! b/N of the b blades (the loads are averages over one revolution).
//!
//! # Kinematics (rotor axes, see the module doc of [`super`])
//! ψ is measured from the rear (−x) in the sense of rotation; with the spin sign s the
//! blade points along e_r = (−cos ψ, s sin ψ, 0) and moves along e_t = (sin ψ, s cos ψ, 0),
//! so ψ = 90° is the advancing side. At radius r the element moves relative to the air
//! with V_hub + Ω r e_t + ω × r e_r − v ẑ (v: induced velocity, along +z). Its tangential
//! and perpendicular airspeeds are
//! U_T = V_x sin ψ + s V_y cos ψ + Ω r − s ω_z r,
//! U_P = v − V_z − r (s ω_x sin ψ + ω_y cos ψ),
//! with any sign (reversed flow, descent, windmilling). The blade pitch is
//! θ = twist(r) + θ₀ + θ_1c cos ψ + θ_1s sin ψ (collective and cyclic effectors), the
//! angle of attack α = θ − atan2(U_P, U_T), evaluated through sin α and cos α only.
//! Radial flow is ignored (independence principle).
//!
//! # Loads
//! dL = ½ρU²c CL(α) F dr, dD = ½ρU²c CD(α) dr, U² = U_T² + U_P²; thrust
//! dT = (dL U_T − dD U_P)/U, in-plane force along e_t dF_t = −(dL U_P + dD U_T)/U, torque
//! dQ = −r dF_t. Summed: T, the in-plane force (H and Y = the x, y components of
//! Σ dF_t e_t), Q, and the hub moments of the thrust distribution Σ −r dT (s sin ψ, cos ψ)
//! (roll, pitch, rotor axes: the rotor is rigid, without flapping). F is Prandtl's tip and
//! hub loss factor applied to the lift (Leishman, *Principles of Helicopter Aerodynamics*,
//! 2nd ed., §3.6.1), per element with its own inflow angle:
//! F = (2/π)² acos(e^{−f_t}) acos(e^{−f_h}), f_t = (b/2)(R − r)/(r |sin φ|),
//! f_h = (b/2)(r − r_h)/(r_h |sin φ|).
//!
//! Reynolds number (optional, per element, Re = ρUc/μ): CD·(Re/Re_ref)^n, the low-Reynolds
//! drag scaling of Drela's QPROP (*QPROP Formulation*, MIT, 2006; n = −0.5 there), and
//! CL·(Re/Re_ref)^m with m ≥ 0. Below Re ≈ 1e5 the attached boundary layer of a thin
//! section stays laminar long enough to thicken and separate, so lift at a given angle falls
//! as Re falls (Lissaman, "Low-Reynolds-number airfoils", Annu. Rev. Fluid Mech. 15, 1983;
//! Mueller & DeLaurier, "Aerodynamics of small vehicles", Annu. Rev. Fluid Mech. 35, 2003);
//! the UIUC propellers show it as CT rising with rpm at a fixed advance ratio (Brandt &
//! Selig, AIAA 2011-1255). The power law for lift is our empirical form (the same form as
//! the drag law, one exponent, no published constant): m is fitted to measurements
//! (`bemt_fit`), 0 turns it off. It scales the whole CL, post-stall included, and the
//! Newton slopes with it.
//!
//! # Inflow (paper 5.4)
//! Uniform: v from the rotor's thrust through a momentum law (Glauert with the engine's
//! vortex-ring bridge, or Johnson's VRS model, [`super::vrs`]); the blade-element thrust and
//! the momentum inflow are made consistent by Newton's method on v. It starts from the
//! inflow consistent with linear blade aerodynamics averaged over the azimuth (closed form,
//! `PreparedBemt::linear_start`), takes a first Newton step on a coarse grid of 4
//! azimuths (when the azimuth count is a multiple of 4 above 4; without it one pass is
//! about 20× less accurate, median 2.3e−3 on the grid below), then `inflow_passes`
//! (default 1) passes over every element, each returning T
//! and its exact slope ∂T/∂v (and those of the other loads), the scalar equation
//! v = v_m(T + ∂T/∂v·(v − v_k)) being solved exactly after each. The last step's loads are
//! the last pass's extrapolated to its v (first order): T and v then satisfy the momentum
//! law exactly, and the error is that of the Newton iterate, O(Δv²). A fixed number of
//! passes keeps f(x, u) smooth. Accuracy against the converged inflow over 672 flows of the
//! Lift+Cruise lift rotor (BENCHMARKS.md, "Rotor fidelity"): thrust error median 1.1e−4,
//! 90 % 2.1e−3 with 1 pass; 2.7e−6 and 1.0e−4 with 2. Thrust control (a demanded thrust):
//! v comes from the momentum law of the demand directly (the quartic root), and the
//! collective (when the speed is given) or the speed (otherwise) that gives that thrust is
//! found by Newton passes. Dynamic inflow (Pitt–Peters, [`super::dynamic_inflow`]): the
//! inflow is a state, one pass.
//!
//! The element loop runs on 8 lanes (`wide::f64x8`: two AVX registers whose independent
//! halves interleave, hiding the latency of the loop's long dependency chains), elements
//! padded with zero weight and stored eight by eight (`Block`). Its transcendental functions are those of
//! `lanes` (exp, ln, acos and Prandtl's factor without `wide`'s special-case
//! handling; each tested against the standard library to 1e−15), the blade pitch goes
//! through sin/cos of the twist (once) and of the collective and cyclic (once per azimuth),
//! and the slopes are computed only on the passes whose Newton step reads them. None of
//! this is an approximation beyond rounding.

//!
//! # The files
//! `schema.rs`: the file's description of the blade and its validation; `prepare.rs`: the
//! description turned into SIMD blocks of elements; `kernel.rs`: the prepared rotor and one
//! pass of the element loop (the SIMD kernel); `solve.rs`: the inflow solutions over passes
//! (uniform momentum, VRS laws, per-annulus momentum, Pitt–Peters, thrust control).

mod kernel;
mod prepare;
mod schema;
mod solve;
#[cfg(test)]
mod tests;

pub use kernel::{ElementDiagnostic, InflowField, PassSums, PreparedBemt};
pub use schema::{BemtInflow, BemtModel, BladeSection, MAX_ELEMENTS};
pub use solve::BemtSolution;
