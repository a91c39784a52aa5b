//! Engaging control laws in flight: which laws the pilot asks for (carried by
//! `PilotInput.mode`), and the transfer from one law to another without a transient.
//!
//! # The request: `PilotInput.mode`
//! Encoded as [`crate::law_mode`] says (bit 31 set, a law code per axis; no flag: the
//! session's laws). The request is a function of the step's input alone (no latch): a
//! pilot restarted mid-session, or a recording replayed, asks for the same laws at the same
//! steps. A selection the axes cannot fly (`LawSelection::check`) or an unknown code is
//! refused ([`crate::law_mode::ModeError`]) and the laws in force are kept.
//!
//! # Bumpless transfer
//! At the step a law changes on an axis ([`crate::fcs::Fcs::engage`]), the new law starts
//! from the flight condition and from the old law's reference (Åström & Hägglund, *Advanced
//! PID Control*, ISA 2006, §3.5 "bumpless transfer"; the same back-calculation as in
//! Åström & Murray, *Feedback Systems*, §11.3):
//! - **command models** keep their state: the attitude model's angle and rate are the old
//!   law's attitude reference (ACAH, ATT), or the measured attitude (SAS, which holds
//!   none); the heading model likewise (RCHH, or ψ under SAS). A TRC ground-speed model
//!   starts at the measured ground speed; an ACVH hold is captured anew.
//! - **integrators** of the attitude loops (all three: a new reference on one axis moves the
//!   attitude error of the others) are back-calculated so that each loop's output at the
//!   switch equals its last output ν (the angular-acceleration demand): with every other term
//!   of the new law evaluated, ν_new = raw(0) − k_z·z, so z = (raw(0) − ν_old)/k_z. The
//!   lag states (the channel's acceleration) belong to the channel, not the law, and stay.
//! - a velocity loop (TRC, ACVH) taking over an attitude model aims it where the model
//!   would go on with the acceleration it had: target c with ω²(θ₀ + c − x) − 2ωv = a, its
//!   integrator back-calculated to give that c.
//!
//! The wrench demand is therefore continuous across the switch; what the aircraft does next
//! is the new law's response to the stick, from the old law's reference.

use serde::Serialize;

use super::loops::{AngleLoop, RateLoop, VelocityLoop};
use crate::laws::{Axis, Law};

/// One law engaged in place of another on one axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct LawSwitch {
    /// The axis.
    pub axis: Axis,
    /// The law disengaged.
    pub from: Law,
    /// The law engaged.
    pub to: Law,
}

impl std::fmt::Display for LawSwitch {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} {} -> {}", self.axis.name(), self.from.name(), self.to.name())
    }
}

/// What the FCS keeps for a transfer: the last demand of each attitude loop, and which
/// loops take over at the next step.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Engagement {
    /// ν of the last step (roll, pitch, yaw), rad/s².
    pub last_nu: [f64; 3],
    /// The law changed on this attitude axis (roll, pitch, yaw): its command models and
    /// velocity loop start over at the next step.
    pub pending: [bool; 3],
    /// Some attitude axis changed: every attitude loop's integrator is back-calculated at
    /// the next step. One axis's new reference changes the attitude error of the others
    /// (the error is the body rotation vector of q_ref⁻¹⊗q: a heading reference that
    /// becomes the measured heading moves the roll and pitch errors at a pitched attitude),
    /// so all three are re-based to keep every demand continuous.
    pub rebase: bool,
}

/// The index of an attitude axis in the FCS's loops (roll 0, pitch 1, yaw 2).
pub(super) fn loop_index(axis: Axis) -> Option<usize> {
    match axis {
        Axis::Roll => Some(0),
        Axis::Pitch => Some(1),
        Axis::Yaw => Some(2),
        Axis::Vertical | Axis::Speed => None,
    }
}

/// The integrator of an attitude loop that makes its output `nu_old` (module doc).
pub(super) fn angle_integrator(l: &AngleLoop, e: f64, de: f64, lag: f64, rate_ref: f64, acc_ref: f64, nu_old: f64) -> f64 {
    let (_, raw0, _) = l.control(0.0, e, de, lag, rate_ref, acc_ref);
    back_calculate(raw0, nu_old, l.k[0])
}

/// The integrator of a rate loop that makes its output `nu_old`.
pub(super) fn rate_integrator(l: &RateLoop, de: f64, lag: f64, rate_ref: f64, acc_ref: f64, nu_old: f64) -> f64 {
    let (_, raw0, _) = l.control(0.0, de, lag, rate_ref, acc_ref);
    back_calculate(raw0, nu_old, l.k[0])
}

/// The velocity integrator that makes the loop's attitude command `c` (x: its states, the
/// integrator's ignored).
pub(super) fn velocity_integrator(l: &VelocityLoop, mut x: [f64; 8], c: f64) -> f64 {
    x[0] = 0.0;
    let (_, raw0, _) = l.command(x);
    back_calculate(raw0, c, l.k[0])
}

/// The target of a second-order model (angle x, rate v, acceleration a, natural frequency
/// ω, critically damped) that keeps its acceleration: ω²(target − x) − 2ωv = a.
pub(super) fn continuing_target(x: f64, v: f64, a: f64, omega: f64) -> f64 {
    x + (a + 2.0 * omega * v) / (omega * omega)
}

/// z with raw(0) − k·z = want (an integrator without gain is left at 0).
fn back_calculate(raw0: f64, want: f64, k: f64) -> f64 {
    if k.abs() > 1e-12 && raw0.is_finite() && want.is_finite() {
        (raw0 - want) / k
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn back_calculation_gives_the_old_output() {
        let l = RateLoop { k: [2.0, 3.0, 0.5], damping: -0.4, tau_s: 0.2, alpha: 0.005, nu_max: 10.0, rho: 0.9 };
        let z = rate_integrator(&l, 0.01, 0.2, 0.05, 0.0, 0.7);
        let (nu, _, _) = l.control(z, 0.01, 0.2, 0.05, 0.0);
        assert!((nu - 0.7).abs() < 1e-12);
        let (x, v, a, w) = (0.1, -0.2, 0.3, 2.5);
        let t = continuing_target(x, v, a, w);
        assert!((w * w * (t - x) - 2.0 * w * v - a).abs() < 1e-12);
    }
}
