//! Fitting the Rotor Performance Model's coefficients (C_zm, C_xp, κ) to reference thrust
//! and power (paper 5.3, "grey model": a surrogate fitted on a database by least squares),
//! here to BEMT results or measurements, so that the two fidelities agree where data exist.
//!
//! # What is compared
//! The reference points give, at a hub flow (rotor axes), a rotor speed Ω, the thrust T and
//! the shaft power P. The performance model is run in thrust control at that T (what a trim
//! asks of a rotor: the thrust it needs), which gives its speed Ω_m (fixed pitch: from C_zm)
//! and its power P_m. Residuals per point: (P_m − P)/P and, for a fixed-pitch rotor,
//! (Ω_m − Ω)/Ω (which identifies C_zm; a variable-pitch rotor runs at its nominal tip speed
//! whatever C_zm, which is then held). Relative errors weigh hover and fast points alike.
//! Minimised by the bounded Levenberg–Marquardt of [`crate::lsq`].

use glam::DVec3;

use super::{Pitch, Rotor, RotorModel, RotorOperating};
use crate::atmosphere::AirState;
use crate::loads::ElementFlow;
use crate::lsq::{levenberg_marquardt, LsqError, LsqOptions};

/// One reference operating point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PerformancePoint {
    /// Hub velocity relative to the air, rotor axes (m/s; z > 0 toward the wake).
    pub velocity: DVec3,
    /// Air density (kg/m³).
    pub density: f64,
    /// Rotor speed (rad/s).
    pub speed_rad_s: f64,
    /// Thrust (N) and shaft power (W).
    pub thrust_n: f64,
    /// Shaft power, W.
    pub power_w: f64,
}

impl PerformancePoint {
    /// Edgewise advance ratio μ = |V_xy|/(ΩR).
    pub fn advance_ratio(&self, radius_m: f64) -> f64 {
        self.velocity.truncate().length() / (self.speed_rad_s.abs() * radius_m)
    }
}

/// Why a fit could not run.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PerformanceFitError {
    /// The rotor to fit is not a `performance` rotor; its model name.
    #[error("the rotor to fit has model `{0}`, not `performance`")]
    NotPerformance(&'static str),
    /// The reference rotor cannot be evaluated at a point.
    #[error("the reference rotor has no model that can be evaluated at point {index}: {why}")]
    Reference {
        /// Point index.
        index: usize,
        /// Why.
        why: String,
    },
    /// A reference point is not usable.
    #[error("reference point {index} is not usable: {why}")]
    Point {
        /// Point index.
        index: usize,
        /// Why.
        why: String,
    },
    /// No reference points.
    #[error("no reference points")]
    NoPoints,
    /// The least-squares solver failed.
    #[error("least squares: {0}")]
    Lsq(#[from] LsqError),
}

/// Result of [`fit_performance`].
#[derive(Clone, Debug, PartialEq)]
pub struct PerformanceFit {
    /// The rotor with the fitted performance model.
    pub rotor: Rotor,
    /// Per point: relative power error (P_m − P)/P and relative speed error (Ω_m − Ω)/Ω.
    pub power_errors: Vec<f64>,
    /// Per point: relative speed error (Ω_m − Ω)/Ω.
    pub speed_errors: Vec<f64>,
    /// Least-squares iterations.
    pub iterations: usize,
}

fn model_name(m: &RotorModel) -> &'static str {
    match m {
        RotorModel::Coefficients(_) => "coefficients",
        RotorModel::CoefficientTable(_) => "coefficient_table",
        RotorModel::Performance(_) => "performance",
        RotorModel::Bemt(_) => "bemt",
    }
}

fn flow(velocity: DVec3, density: f64) -> ElementFlow {
    ElementFlow { velocity, angular_velocity: DVec3::ZERO, air: AirState { density, ..AirState::sea_level() } }
}

/// Reference points from any rotor model (typically BEMT) at the given hub velocities and
/// speeds (speed control, zero collective and cyclic), sea-level viscosity at `density`.
pub fn reference_points(
    reference: &Rotor,
    conditions: &[(DVec3, f64)],
    density: f64,
) -> Result<Vec<PerformancePoint>, PerformanceFitError> {
    let prepared = reference.prepare();
    conditions
        .iter()
        .enumerate()
        .map(|(index, &(velocity, speed))| {
            let out = prepared.evaluate(&flow(velocity, density), &RotorOperating::at_speed(speed));
            if !(out.thrust_n.is_finite() && out.power_w.is_finite() && out.thrust_n > 0.0 && out.power_w > 0.0) {
                return Err(PerformanceFitError::Reference {
                    index,
                    why: format!("thrust {} N, power {} W (a fit needs positive thrust and power)", out.thrust_n, out.power_w),
                });
            }
            Ok(PerformancePoint { velocity, density, speed_rad_s: speed, thrust_n: out.thrust_n, power_w: out.power_w })
        })
        .collect()
}

/// Speed and power of a performance-model rotor in thrust control at a point's thrust.
pub fn predict(rotor: &Rotor, p: &PerformancePoint) -> (f64, f64) {
    let out = rotor.prepare().evaluate(&flow(p.velocity, p.density), &RotorOperating::at_thrust(p.thrust_n));
    (out.speed_rad_s, out.power_w)
}

/// Fits C_zm (fixed pitch only), C_xp and κ of `start` (a rotor with a performance model:
/// its values are the starting point) to `points`. Bounds: C_zm within (0.05, C_zm,max],
/// C_xp within [0.002, 0.1], κ within [0.8, 2.5].
pub fn fit_performance(start: &Rotor, points: &[PerformancePoint]) -> Result<PerformanceFit, PerformanceFitError> {
    let RotorModel::Performance(m0) = &start.model else {
        return Err(PerformanceFitError::NotPerformance(model_name(&start.model)));
    };
    if points.is_empty() {
        return Err(PerformanceFitError::NoPoints);
    }
    for (index, p) in points.iter().enumerate() {
        let ok = p.velocity.is_finite() && p.density > 0.0 && p.speed_rad_s > 0.0 && p.thrust_n > 0.0 && p.power_w > 0.0;
        if !ok || !p.density.is_finite() || !p.speed_rad_s.is_finite() || !p.thrust_n.is_finite() || !p.power_w.is_finite() {
            return Err(PerformanceFitError::Point {
                index,
                why: format!("{p:?}: needs finite velocity and positive density, speed, thrust and power"),
            });
        }
    }
    let fixed = m0.pitch == Pitch::Fixed;
    let with = |q: &[f64]| {
        let mut r = start.clone();
        if let RotorModel::Performance(m) = &mut r.model {
            if fixed {
                m.czm = q[0];
            }
            m.cxp = q[1];
            m.kappa = q[2];
        }
        r
    };
    let n = points.len();
    let m = if fixed { 2 * n } else { n };
    let residuals = |q: &[f64], r: &mut [f64]| {
        let rotor = with(q);
        for (i, p) in points.iter().enumerate() {
            let (speed, power) = predict(&rotor, p);
            r[i] = (power - p.power_w) / p.power_w;
            if fixed {
                r[n + i] = (speed - p.speed_rad_s) / p.speed_rad_s;
            }
        }
    };
    let start_q = [m0.czm.clamp(0.05, m0.czm_max), m0.cxp.clamp(0.002, 0.1), m0.kappa.clamp(0.8, 2.5)];
    let czm_range = if fixed { (0.05, m0.czm_max) } else { (start_q[0], start_q[0]) };
    let report = levenberg_marquardt(
        residuals,
        &start_q,
        &[czm_range.0, 0.002, 0.8],
        &[czm_range.1, 0.1, 2.5],
        &[0.5, 0.01, 1.0],
        m,
        &LsqOptions::default(),
    )?;
    let rotor = with(&report.params);
    let mut power_errors = Vec::with_capacity(n);
    let mut speed_errors = Vec::with_capacity(n);
    for p in points {
        let (speed, power) = predict(&rotor, p);
        power_errors.push((power - p.power_w) / p.power_w);
        speed_errors.push((speed - p.speed_rad_s) / p.speed_rad_s);
    }
    Ok(PerformanceFit { rotor, power_errors, speed_errors, iterations: report.iterations })
}
