//! A trim point as its users read it: effectors named and in their file units, rotors named,
//! angles in degrees (the JSON of the `vtol` analyses that show a trim).

use serde::Serialize;

use super::types::TrimResult;
use crate::model::Aircraft;
use crate::units::rad_s_to_rpm;

/// A trimmed point, named and in file units; serializes as the analyses' `trim` object.
#[derive(Clone, Debug, Serialize)]
pub struct TrimReport {
    /// Always true (an untrimmable point has no report).
    pub trimmed: bool,
    /// Airspeed of the condition, m/s.
    pub airspeed_m_s: f64,
    /// Flight-path angle, deg.
    pub climb_angle_deg: f64,
    /// Sideslip, deg.
    pub sideslip_deg: f64,
    /// Turn rate, deg/s.
    pub turn_rate_deg_s: f64,
    /// Altitude, m.
    pub altitude_m: f64,
    /// Pitch attitude, deg.
    pub pitch_deg: f64,
    /// Roll attitude, deg.
    pub roll_deg: f64,
    /// Angle of attack, deg.
    pub alpha_deg: f64,
    /// Every effector's trimmed value.
    pub effectors: Vec<EffectorReport>,
    /// Every rotor at the trim.
    pub rotors: Vec<RotorReport>,
    /// Total shaft power, W.
    pub total_power_w: f64,
    /// [u̇, v̇, ẇ, ṗ, q̇, ṙ] at the solution (m/s², rad/s²).
    pub residual: [f64; 6],
    /// Norm of `residual`.
    pub residual_norm: f64,
    /// Iterations of the trim solver.
    pub iterations: usize,
}

/// One effector's trimmed value.
#[derive(Clone, Debug, Serialize)]
pub struct EffectorReport {
    /// The effector's name in the aircraft file.
    pub name: String,
    /// The unit of the aircraft file.
    pub unit: String,
    /// In `unit`.
    pub value: f64,
    /// In SI.
    pub value_si: f64,
    /// Whether it sits at one of its limits.
    pub at_limit: bool,
}

/// One rotor at the trim.
#[derive(Clone, Debug, Serialize)]
pub struct RotorReport {
    /// The rotor's name.
    pub name: String,
    /// Thrust, N.
    pub thrust_n: f64,
    /// Shaft power, W.
    pub power_w: f64,
    /// Shaft torque, N·m.
    pub torque_nm: f64,
    /// Rotor speed, rpm.
    pub speed_rpm: f64,
}

/// One point of a trim sweep as reports give it: the trim, or the airspeed that did not trim
/// and why (the `points` of `vtol trim --json`).
#[derive(Clone, Debug, Serialize)]
#[serde(untagged)]
pub enum TrimPointReport {
    /// The trim, named and in file units.
    Trimmed(Box<TrimReport>),
    /// No trim.
    Failed {
        /// Airspeed, m/s.
        airspeed_m_s: f64,
        /// Always false.
        trimmed: bool,
        /// Why.
        error: String,
    },
}

impl TrimPointReport {
    /// The point of `ac` at `airspeed_m_s`.
    pub fn new(ac: &Aircraft, airspeed_m_s: f64, r: &Result<TrimResult, String>) -> Self {
        match r {
            Ok(t) => TrimPointReport::Trimmed(Box::new(t.report(ac))),
            Err(e) => TrimPointReport::Failed { airspeed_m_s, trimmed: false, error: e.clone() },
        }
    }
}

impl TrimResult {
    /// This trim of `ac`, named and in file units.
    pub fn report(&self, ac: &Aircraft) -> TrimReport {
        let effectors = ac
            .effectors
            .iter()
            .enumerate()
            .map(|(i, e)| EffectorReport {
                name: e.name.clone(),
                unit: e.unit.clone(),
                value: e.from_si(self.effectors[i]),
                value_si: self.effectors[i],
                at_limit: self.at_limits.contains(&i),
            })
            .collect();
        let rotors = ac
            .rotor_names()
            .zip(&self.rotors)
            .map(|(n, o)| RotorReport {
                name: n.to_string(),
                thrust_n: o.thrust_n,
                power_w: o.power_w,
                torque_nm: o.torque_nm,
                speed_rpm: rad_s_to_rpm(o.speed_rad_s),
            })
            .collect();
        let c = &self.condition;
        TrimReport {
            trimmed: true,
            airspeed_m_s: c.airspeed_m_s,
            climb_angle_deg: c.climb_angle_rad.to_degrees(),
            sideslip_deg: c.sideslip_rad.to_degrees(),
            turn_rate_deg_s: c.turn_rate_rad_s.to_degrees(),
            altitude_m: c.altitude_m,
            pitch_deg: self.pitch_rad.to_degrees(),
            roll_deg: self.roll_rad.to_degrees(),
            alpha_deg: self.alpha_rad.to_degrees(),
            effectors,
            rotors,
            total_power_w: self.total_power_w,
            residual: self.residual,
            residual_norm: self.residual_norm,
            iterations: self.iterations,
        }
    }
}
