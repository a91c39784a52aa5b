//! The flight condition and trim controls of the keyword arguments that trim (`trim`,
//! `linearize`, `simulate`, the analyses), read as the command line reads its flags, so a
//! Python trim equals `vtol trim --json` at the same condition bit for bit.

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use vtol_dynamics::atmosphere::Atmosphere;
use vtol_dynamics::prelude::{Aircraft, Environment, FlightCondition, TrimControls, TrimOptions, TrimResult};
use vtol_dynamics::trim::{trim_sweep_by, TrimError as EngineTrimError};

use crate::errors::{chain, TrimError};

/// A flight condition as keyword arguments: airspeed (m/s), climb rate (m/s) or climb
/// angle (deg), sideslip (deg), turn rate (deg/s), altitude (m, default the file's
/// envelope altitude), the trim controls and the ISA temperature offset (K).
#[derive(Clone, Debug)]
pub struct Condition {
    pub climb_rate: Option<f64>,
    pub climb_angle_deg: Option<f64>,
    pub sideslip_deg: f64,
    pub turn_rate_deg_s: f64,
    pub altitude: Option<f64>,
    pub controls: String,
    pub isa_offset_k: f64,
}

impl Condition {
    /// The still-air environment of the analysis (trims are relative to the air mass).
    pub fn environment(&self) -> PyResult<Environment> {
        if !self.isa_offset_k.is_finite() || self.isa_offset_k.abs() > 60.0 {
            return Err(PyValueError::new_err(format!("isa_offset_k {}: must be a finite offset within ±60 K", self.isa_offset_k)));
        }
        Ok(Environment { atmosphere: Atmosphere::new(self.isa_offset_k), ..Environment::default() })
    }

    /// The condition at airspeed `speed`.
    pub fn at(&self, ac: &Aircraft, speed: f64) -> Result<FlightCondition, EngineTrimError> {
        let at_angle = FlightCondition {
            airspeed_m_s: speed,
            climb_angle_rad: self.climb_angle_deg.map_or(0.0, f64::to_radians),
            sideslip_rad: self.sideslip_deg.to_radians(),
            turn_rate_rad_s: self.turn_rate_deg_s.to_radians(),
            altitude_m: self.altitude.unwrap_or(ac.description.envelope.altitude_m),
        };
        match self.climb_rate {
            Some(rate) => at_angle.at_speed_climbing(speed, rate),
            None => Ok(at_angle),
        }
    }

    /// The condition at `speed`, a refusal as `vtol.TrimError`.
    pub fn at_py(&self, ac: &Aircraft, speed: f64) -> PyResult<FlightCondition> {
        self.at(ac, speed).map_err(|e| TrimError::new_err(chain(&e)))
    }

    /// What the trim may move: `all` effectors, or the pilot controls of the file's mixers
    /// (`hover`, `airplane`, `hover+airplane`, any `+`-joined mixer names).
    pub fn options(&self) -> TrimOptions {
        let controls = match self.controls.as_str() {
            "all" => TrimControls::AllEffectors,
            modes => TrimControls::Mixers(modes.split('+').map(|m| m.trim().to_string()).collect()),
        };
        TrimOptions { controls, ..TrimOptions::default() }
    }

    /// Trims at every speed by the engine's sweep (each speed fresh and continued from the
    /// previous one), as `vtol trim` does.
    pub fn sweep(&self, ac: &Aircraft, speeds: &[f64], env: &Environment) -> Vec<Result<TrimResult, EngineTrimError>> {
        trim_sweep_by(ac, speeds, |speed| self.at(ac, speed), env, &self.options())
    }

    /// The trim at one speed, a failure as `vtol.TrimError`.
    pub fn trim_one(&self, ac: &Aircraft, speed: f64, env: &Environment) -> PyResult<TrimResult> {
        if !(speed.is_finite() && speed >= 0.0) {
            return Err(PyValueError::new_err(format!("speed {speed}: must be a finite speed ≥ 0 m/s")));
        }
        match self.sweep(ac, &[speed], env).pop() {
            Some(Ok(t)) => Ok(t),
            Some(Err(e)) => Err(TrimError::new_err(format!("cannot trim at {speed} m/s: {}", chain(&e)))),
            None => Err(TrimError::new_err(format!("cannot trim at {speed} m/s"))),
        }
    }
}
