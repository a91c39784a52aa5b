//! The wing-borne laws: airspeed hold on the speed axis (`ash`), the coordinated turn with
//! heading hold (`ct`), and the blend that brings the turn coordination in as the wing takes
//! over from the rotors (laws as in [`crate::laws`]; the FCS core steps them).
//!
//! # Speed axis (`ash`)
//! The transition lever commands the airspeed (0 … `scaling.airspeed_m_s`). The command goes
//! through a first-order model ([`SPEED_MODEL_TAU_S`]) whose acceleration is limited to
//! [`SPEED_ACCEL_M_S2`] (a Lift+Cruise accelerates on its pusher alone, at a fraction of g,
//! and decelerates on its drag); the loop tracks the model with its acceleration fed forward.
//! The demand is the body-x force: the trim force of the schedule at the current airspeed
//! (the drag of level flight there: the scheduled trim wrench) plus m·ν_x. Because the trim
//! force follows the measured airspeed, the drag's variation with speed is cancelled and the
//! design plant is u' = a, a' = (ν − a)/τ with τ the lag of the Fx channel (the pusher's
//! motor): the rate loop of SAS with no damping, its gains by LQR with Bryson's maxima
//! [`super::design::SPEED_WEIGHTS`]. Airspeed is |v_body| (the FCS sees no wind:
//! the designs are made in still air).
//!
//! # Coordinated turn (`ct`)
//! In a turn at bank φ and airspeed V without sideslip the heading rate is ψ̇ = g·tan φ / V
//! (e.g. Stevens, Lewis & Johnson, *Aircraft Control and Simulation*, 3rd ed., §4.6,
//! the coordinated-turn constraint). Under `ct` the heading-rate command of the yaw axis is
//! that rate at the roll reference, plus a sideslip feedback k_β·β that yaws the nose into
//! the relative wind (β' ≈ −r + … : a yaw rate k_β·β drives β to zero with time constant
//! 1/k_β), plus the pedal's rate as under `rchh`; the heading reference integrates it, so a
//! level aircraft with the pedals centred holds its heading.
//!
//! # Blend through transition
//! At low speed g·tan φ/V grows without bound and the sideslip has no meaning: a hovering
//! aircraft banks to move sideways, not to turn. The coordination and the sideslip feedback
//! are weighted by [`coordination`], 0 below [`BLEND_FROM_M_S`] (pure `rchh`), 1 above
//! [`BLEND_TO_M_S`], linear between (the weight is continuous in V: no step when it is
//! crossed). The allocation's blend, lift moved from the rotors to the wing, is that of the
//! schedule: the trim at each grid point (the wing carries the weight as the airspeed
//! grows, the lift rotors unload) and the effector weights interpolated on the grid
//! (`[schedule] effector_weights`, which park the lift rotors in cruise;
//! [`crate::schedule`]).

use super::loops::RateLoop;

/// Standard gravity, m/s².
pub const G: f64 = 9.806_65;

/// Below this airspeed the yaw axis under `ct` is `rchh` alone, m/s.
pub const BLEND_FROM_M_S: f64 = 12.0;
/// Above this airspeed the turn is fully coordinated, m/s.
pub const BLEND_TO_M_S: f64 = 22.0;

/// Sideslip feedback of the coordinated turn, 1/s: β decays with a time constant of 2 s.
pub const SIDESLIP_GAIN: f64 = 0.5;

/// Below this airspeed the speed axis accelerates by the pitch attitude alone (the rotors'
/// thrust tilted, as a helicopter does), m/s: the Lift+Cruise's pusher is trimmed stopped up
/// to 10 m/s, where its thrust has no first-order effect on Ω (∂T/∂Ω = 0 at Ω = 0), so the
/// allocation cannot use it there.
pub const PUSHER_FROM_M_S: f64 = 14.0;
/// Above this airspeed the pusher alone accelerates (trimmed at 1490 rpm at 20 m/s), m/s.
pub const PUSHER_TO_M_S: f64 = 24.0;

/// The pusher's share of the speed axis's acceleration at airspeed `v` (the rest by pitch
/// attitude): 0 below [`PUSHER_FROM_M_S`], 1 above [`PUSHER_TO_M_S`], linear between.
pub fn pusher_share(v: f64) -> f64 {
    ((v - PUSHER_FROM_M_S) / (PUSHER_TO_M_S - PUSHER_FROM_M_S)).clamp(0.0, 1.0)
}

/// Speed command model: first order, s.
pub const SPEED_MODEL_TAU_S: f64 = 2.0;
/// Largest acceleration the speed command model asks for, m/s².
pub const SPEED_ACCEL_M_S2: f64 = 1.5;

/// The weight of the turn coordination at airspeed `v` (module doc, "Blend").
pub fn coordination(v: f64) -> f64 {
    ((v - BLEND_FROM_M_S) / (BLEND_TO_M_S - BLEND_FROM_M_S)).clamp(0.0, 1.0)
}

/// The heading rate of a coordinated turn at bank `phi` and airspeed `v`, weighted by
/// [`coordination`], rad/s.
pub fn turn_rate(phi: f64, v: f64) -> f64 {
    let w = coordination(v);
    if w == 0.0 {
        return 0.0;
    }
    w * G * phi.tan() / v
}

/// Airspeed (still air) and sideslip of a body velocity, m/s and rad.
pub fn airspeed_and_sideslip(velocity_body: [f64; 3]) -> (f64, f64) {
    let [u, v, w] = velocity_body;
    let va = (u * u + v * v + w * w).sqrt();
    let beta = if va > 1e-6 { (v / va).clamp(-1.0, 1.0).asin() } else { 0.0 };
    (va, beta)
}

/// The heading-rate command of the yaw axis under `ct`: the pedal's `pedal_rate`, the turn
/// rate at the roll reference `phi_ref` and the sideslip feedback, at airspeed `v`, rad/s.
pub fn heading_rate_command(pedal_rate: f64, phi_ref: f64, v: f64, beta: f64) -> f64 {
    pedal_rate + turn_rate(phi_ref, v) + coordination(v) * SIDESLIP_GAIN * beta
}

/// Loop memory of the speed axis.
#[derive(Clone, Copy, Debug, Default)]
pub struct SpeedHold {
    /// ∫(V − V_model) dt, m.
    z: f64,
    /// The lagged acceleration increment (the design's lag state), m/s².
    lag: f64,
    /// Command model: airspeed, m/s, and its acceleration, m/s².
    v_model: f64,
    a_model: f64,
    started: bool,
}

impl SpeedHold {
    /// The command model's airspeed, m/s (the reference of the last step).
    pub fn reference(&self) -> f64 {
        self.v_model
    }

    /// One step: the body-x acceleration increment ν_x (m/s²) for the airspeed command
    /// `v_cmd` at the measured airspeed `v`, with the loop `l` (None: no Fx authority, ν = 0),
    /// and whether it saturated. The model starts at the measured airspeed.
    pub fn step(&mut self, v_cmd: f64, v: f64, l: Option<&RateLoop>, dt: f64) -> (f64, bool) {
        if !self.started {
            self.started = true;
            self.v_model = v;
        }
        self.a_model = ((v_cmd - self.v_model) / SPEED_MODEL_TAU_S).clamp(-SPEED_ACCEL_M_S2, SPEED_ACCEL_M_S2);
        self.v_model += self.a_model * dt;
        let Some(l) = l else { return (0.0, false) };
        let e = v - self.v_model;
        let (nu, raw, sat) = l.control(self.z, e, self.lag, 0.0, self.a_model);
        // Conditional integration, as the other loops (core::integrate).
        if !(sat && (-l.k[0] * e).signum() == raw.signum()) {
            self.z += dt * e;
        }
        self.lag += l.alpha * (nu - self.lag);
        (nu, sat)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The speed loop as the design makes it (no damping, [`super::super::design::SPEED_WEIGHTS`]).
    fn speed_loop(tau: f64, nu_max: f64, dt: f64) -> RateLoop {
        let w = &super::super::design::SPEED_WEIGHTS;
        super::super::design::rate_loop("speed axis", 0.0, tau, nu_max, w, dt).expect("designs")
    }

    #[test]
    fn coordination_blends_in_with_airspeed_and_gives_the_turn_rate() {
        assert_eq!(coordination(0.0), 0.0);
        assert_eq!(coordination(BLEND_FROM_M_S), 0.0);
        assert_eq!(coordination(BLEND_TO_M_S), 1.0);
        assert!((coordination(0.5 * (BLEND_FROM_M_S + BLEND_TO_M_S)) - 0.5).abs() < 1e-12);
        // The cruise session's turn: 3° of bank at 40 m/s is 0.72°/s.
        let r = turn_rate(3f64.to_radians(), 40.0).to_degrees();
        assert!((r - 0.736).abs() < 1e-3, "{r}");
        assert_eq!(turn_rate(0.3, 0.0), 0.0);
        // Sideslip to the right (wind from the right) yaws the nose right.
        let (v, beta) = airspeed_and_sideslip([40.0, 2.0, 0.0]);
        assert!((v - 1604f64.sqrt()).abs() < 1e-12 && beta > 0.0);
        assert!(heading_rate_command(0.0, 0.0, 40.0, beta) > 0.0);
        assert_eq!(heading_rate_command(0.01, 0.2, 5.0, beta), 0.01);
        assert_eq!(airspeed_and_sideslip([0.0; 3]), (0.0, 0.0));
    }

    /// A point mass on the pusher: u' = ν lagged by the motor (τ = 0.3 s), the command
    /// stepped 0 → 40 m/s: the model limits the acceleration, the airspeed follows it and
    /// ends within 0.1 m/s of the command, 5 s after the model's ramp would end.
    #[test]
    fn airspeed_hold_follows_its_rate_limited_model() {
        let (dt, tau) = (0.001, 0.3);
        let l = speed_loop(tau, 3.0, dt);
        assert!(l.rho < 1.0);
        let mut hold = SpeedHold::default();
        let (mut v, mut a) = (0.0, 0.0);
        let mut worst_lag = 0.0f64;
        let mut worst_acc = 0.0f64;
        let n = (40.0 / SPEED_ACCEL_M_S2 / dt) as usize + 8000;
        for _ in 0..n {
            let (nu, _) = hold.step(40.0, v, Some(&l), dt);
            a += (1.0 - (-dt / tau).exp()) * (nu - a);
            v += a * dt;
            worst_lag = worst_lag.max((hold.reference() - v).abs());
            worst_acc = worst_acc.max(a.abs());
        }
        assert!((v - 40.0).abs() < 0.1, "{v}");
        assert!(worst_lag < 1.0, "{worst_lag}");
        assert!(worst_acc < 1.2 * SPEED_ACCEL_M_S2, "{worst_acc}");
        // Without Fx authority: no demand, the model still runs.
        let mut h = SpeedHold::default();
        assert_eq!(h.step(10.0, 0.0, None, dt), (0.0, false));
        assert!(h.reference() > 0.0);
    }
}
