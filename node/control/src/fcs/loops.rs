//! The loop types of the FCS: the command models, the gains the design computes
//! ([`super::design`]) and the control law each loop applies with them, which the FCS core
//! steps ([`super::core`]).
//! Apart from both so that the design depends on no part of the stepping and the core only
//! on the design's results.

/// Command models (explicit model following): the response each loop is asked to follow,
/// so that a step of the stick asks for no more than the channel can give. Without them a
/// 10° roll step or a 15°/s yaw step saturates the moments and the integrators overshoot.
/// Attitude: second order, natural frequency [`ATTITUDE_MODEL_RAD_S`], critically damped
/// (5° → within 1° in 1.2 s unsaturated); rates (SAS, ATT, RCHH), climb rate (VRC): first
/// order [`RATE_MODEL_TAU_S`] (to 2/15 of a step in 1.0 s); ground speed (TRC):
/// [`VELOCITY_MODEL_TAU_S`]. The model's acceleration is limited to a share of the channel's
/// authority ([`MODEL_AUTHORITY`]), leaving the rest to the feedback.
pub const ATTITUDE_MODEL_RAD_S: f64 = 2.5;
/// First-order rate command models, s.
pub const RATE_MODEL_TAU_S: f64 = 0.5;
/// First-order ground-speed command model, s.
pub const VELOCITY_MODEL_TAU_S: f64 = 1.0;
/// Share of the channel authority the command models may use (roll, pitch, yaw, heave).
/// Yaw is authority-limited on the Lift+Cruise in hover (about 0.14 rad/s²): a 15°/s
/// step within ±2°/s in 3 s needs 13°/s in about 2.5 s, i.e. 0.09 rad/s², so its model may
/// use 80 %; the others keep half for the feedback.
pub const MODEL_AUTHORITY: [f64; 4] = [0.5, 0.5, 0.8, 0.5];

/// An angle-type loop: states [∫e, e, ė, a] (a: the lagged acceleration increment),
/// control ν (commanded acceleration increment, rad/s² or m/s²), ν = −k·x.
#[derive(Clone, Debug, PartialEq)]
pub struct AngleLoop {
    /// Gains on [∫e, e, ė, a].
    pub k: [f64; 4],
    /// Stiffness ∂ë/∂e of the axis at fixed effectors (from A), 1/s².
    pub stiffness: f64,
    /// Damping ∂ë/∂ė (from A), 1/s.
    pub damping: f64,
    /// First-order lag of the channel, s.
    pub tau_s: f64,
    /// Discrete lag factor 1 − exp(−dt/τ): a ← a + α(ν − a) is the exact ZOH lag.
    pub alpha: f64,
    /// Largest |ν|, the saturation the anti-windup sees.
    pub nu_max: f64,
    /// Closed-loop spectral radius of the design model.
    pub rho: f64,
}

/// A rate loop (SAS): states [∫ė, ė, a], ν = −k·x.
#[derive(Clone, Debug, PartialEq)]
pub struct RateLoop {
    /// Gains on [∫ė, ė, a].
    pub k: [f64; 3],
    /// Damping ∂ė'/∂ė (from A), 1/s.
    pub damping: f64,
    /// Lag of the channel, s.
    pub tau_s: f64,
    /// 1 − exp(−dt/τ).
    pub alpha: f64,
    /// Largest |ν|.
    pub nu_max: f64,
    /// Closed-loop spectral radius.
    pub rho: f64,
}

/// A TRC velocity loop around the closed attitude loop and its command model: states
/// [∫e_v, ∫e_θ, e_v, θ − θ₀, q, a, x_m − θ₀, v_m] (∫e_θ and a are the attitude loop's,
/// x_m, v_m its command model's), control: the model's target c = −k·x (rad from trim).
#[derive(Clone, Debug, PartialEq)]
pub struct VelocityLoop {
    /// Gains.
    pub k: [f64; 8],
    /// Largest attitude command, rad.
    pub tilt_max: f64,
    /// Closed-loop spectral radius (velocity and attitude loops together).
    pub rho: f64,
}

impl AngleLoop {
    /// ν and whether it saturated, from [∫e, e, ė] and the lag state, with the rate
    /// feedforward ë_ref − damping·ė_ref (the command model's acceleration, and what holds
    /// a commanded rate against the damping).
    pub(crate) fn control(&self, z: f64, e: f64, de: f64, lag: f64, rate_ref: f64, acc_ref: f64) -> (f64, f64, bool) {
        let raw = -(self.k[0] * z + self.k[1] * e + self.k[2] * de + self.k[3] * lag) + acc_ref - self.damping * rate_ref;
        let nu = raw.clamp(-self.nu_max, self.nu_max);
        (nu, raw, nu != raw)
    }
}

impl RateLoop {
    pub(crate) fn control(&self, z: f64, de: f64, lag: f64, rate_ref: f64, acc_ref: f64) -> (f64, f64, bool) {
        let raw = -(self.k[0] * z + self.k[1] * de + self.k[2] * lag) + acc_ref - self.damping * rate_ref;
        let nu = raw.clamp(-self.nu_max, self.nu_max);
        (nu, raw, nu != raw)
    }
}

impl VelocityLoop {
    pub(crate) fn command(&self, x: [f64; 8]) -> (f64, f64, bool) {
        let raw = -(0..8).map(|i| self.k[i] * x[i]).sum::<f64>();
        let c = raw.clamp(-self.tilt_max, self.tilt_max);
        (c, raw, c != raw)
    }
}
