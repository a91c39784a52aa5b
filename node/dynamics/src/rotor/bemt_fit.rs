//! Fitting a BEMT rotor to measured propeller coefficients (paper 5.3, "grey model"):
//! the airfoil parameters that matter for a propeller below stall (lift slope, zero-lift
//! angle, linear range and its flatness, friction drag, drag bucket), and the rotor's
//! Reynolds exponent of lift, are adjusted by least squares so that CT(J) and CP(J) match
//! (at every rpm measured), in the UIUC convention (n in rev/s, D = 2R):
//! CT = T/(ρn²D⁴), CP = P/(ρn³D⁵), J = V/(nD).
//!
//! Residuals are relative, (model − measured)/measured, on the points with measured
//! CT > `min_ct` (near the zero-thrust end a relative error is meaningless).

use crate::aero::airfoil::{AnalyticAirfoil, N_PARAMS};
use crate::atmosphere::AirState;
use crate::loads::ElementFlow;
use crate::lsq::{levenberg_marquardt, LsqError, LsqOptions};

use super::{Rotor, RotorModel, RotorOperating};

/// One measured operating point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PropellerPoint {
    /// Rotor speed, rpm.
    pub rpm: f64,
    /// Advance ratio J = V/(nD).
    pub j: f64,
    /// Thrust coefficient C_T = T/(ρn²D⁴).
    pub ct: f64,
    /// Power coefficient C_P = P/(ρn³D⁵).
    pub cp: f64,
}

/// Why a propeller fit failed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum BemtFitError {
    /// The rotor’s model is not `bemt`.
    #[error("the rotor's model is not `bemt`")]
    NotBemt,
    /// No points with measured C_T above the threshold given.
    #[error("no points with measured CT > {0}")]
    NoPoints(f64),
    /// A parameter index that is not one of the fitted ones.
    #[error("parameter index {0} is neither one of the 13 airfoil parameters nor REYNOLDS_LIFT_EXPONENT (13)")]
    BadParameter(usize),
    /// The least-squares solver failed.
    #[error("least squares: {0}")]
    Lsq(#[from] LsqError),
}

/// (CT, CP) of `rotor` at `rpm` and advance ratio `j` (sea-level air; the coefficients
/// depend on it only through the model's Reynolds scalings).
pub fn coefficients(rotor: &Rotor, rpm: f64, j: f64) -> (f64, f64) {
    coefficients_prepared(&rotor.prepare(), rotor.radius_m, rpm, j)
}

fn coefficients_prepared(p: &super::PreparedRotor, radius: f64, rpm: f64, j: f64) -> (f64, f64) {
    let air = AirState::sea_level();
    let n = rpm / 60.0;
    let d = 2.0 * radius;
    let v = j * n * d;
    let flow = ElementFlow { velocity: glam::DVec3::new(0.0, 0.0, -v), angular_velocity: glam::DVec3::ZERO, air };
    let out = p.evaluate(&flow, &RotorOperating::at_speed(2.0 * std::f64::consts::PI * n));
    let rho = air.density;
    (out.thrust_n / (rho * n * n * d.powi(4)), out.power_w / (rho * n.powi(3) * d.powi(5)))
}

/// Mean relative errors |model − measured|/measured of CT and CP over the points with
/// measured CT > `min_ct`, and the number of such points.
pub fn mean_relative_errors(rotor: &Rotor, points: &[PropellerPoint], min_ct: f64) -> (f64, f64, usize) {
    let p = rotor.prepare();
    let (mut et, mut ep, mut n) = (0.0, 0.0, 0);
    for pt in points.iter().filter(|p| p.ct > min_ct) {
        let (ct, cp) = coefficients_prepared(&p, rotor.radius_m, pt.rpm, pt.j);
        et += ((ct - pt.ct) / pt.ct).abs();
        ep += ((cp - pt.cp) / pt.cp).abs();
        n += 1;
    }
    let k = n.max(1) as f64;
    (et / k, ep / k, n)
}

/// Index, in a fit's parameter list, of the rotor's `reynolds_lift_exponent` (after the
/// 13 airfoil parameters of [`AnalyticAirfoil::to_vector`]).
pub const REYNOLDS_LIFT_EXPONENT: usize = N_PARAMS;

/// Bounds of the Reynolds lift exponent in a fit (lift does not grow as Re falls).
const REYNOLDS_LIFT_BOUNDS: (f64, f64) = (0.0, 1.0);

/// The parameters a propeller fit adjusts by default: the six low-angle airfoil ones, the
/// friction drag (indices into [`AnalyticAirfoil::to_vector`]) and the Reynolds exponent of
/// lift (its rpm dependence at a fixed advance ratio).
pub const PROPELLER_PARAMS: [usize; 8] = [6, 7, 8, 9, 10, 11, 12, REYNOLDS_LIFT_EXPONENT];

/// Fits the parameters `which` (airfoil indices, or [`REYNOLDS_LIFT_EXPONENT`]) of a BEMT
/// `rotor` to `points`; returns the rotor with the fitted airfoil (and exponent).
pub fn fit_propeller_airfoil(rotor: &Rotor, points: &[PropellerPoint], which: &[usize], min_ct: f64) -> Result<Rotor, BemtFitError> {
    let RotorModel::Bemt(model) = &rotor.model else {
        return Err(BemtFitError::NotBemt);
    };
    if let Some(&bad) = which.iter().find(|&&i| i > REYNOLDS_LIFT_EXPONENT) {
        return Err(BemtFitError::BadParameter(bad));
    }
    let pts: Vec<PropellerPoint> = points.iter().copied().filter(|p| p.ct > min_ct).collect();
    if pts.is_empty() {
        return Err(BemtFitError::NoPoints(min_ct));
    }
    let mut base = [0.0; N_PARAMS + 1];
    base[..N_PARAMS].copy_from_slice(&model.airfoil.to_vector());
    base[N_PARAMS] = model.reynolds_lift_exponent;
    let (lo_air, hi_air) = AnalyticAirfoil::bounds();
    let bound = |i: usize, b: &[f64; N_PARAMS], x: f64| if i < N_PARAMS { b[i] } else { x };
    let lo: Vec<f64> = which.iter().map(|&i| bound(i, &lo_air, REYNOLDS_LIFT_BOUNDS.0)).collect();
    let hi: Vec<f64> = which.iter().map(|&i| bound(i, &hi_air, REYNOLDS_LIFT_BOUNDS.1)).collect();
    let start: Vec<f64> = which.iter().map(|&i| base[i]).collect();
    let scale: Vec<f64> = which.iter().map(|&i| base[i].abs().max(0.01)).collect();
    let with = |p: &[f64]| -> Rotor {
        let mut v = base;
        for (k, &i) in which.iter().enumerate() {
            v[i] = p[k];
        }
        let mut r = rotor.clone();
        if let RotorModel::Bemt(m) = &mut r.model {
            let mut air = [0.0; N_PARAMS];
            air.copy_from_slice(&v[..N_PARAMS]);
            m.airfoil = AnalyticAirfoil::from_vector(&air);
            m.reynolds_lift_exponent = v[N_PARAMS];
        }
        r
    };
    let residuals = |p: &[f64], res: &mut [f64]| {
        let r = with(p);
        let prepared = r.prepare();
        for (k, pt) in pts.iter().enumerate() {
            let (ct, cp) = coefficients_prepared(&prepared, r.radius_m, pt.rpm, pt.j);
            res[2 * k] = (ct - pt.ct) / pt.ct;
            res[2 * k + 1] = (cp - pt.cp) / pt.cp;
        }
    };
    let rep = levenberg_marquardt(
        residuals,
        &start,
        &lo,
        &hi,
        &scale,
        2 * pts.len(),
        &LsqOptions { max_iterations: 60, relative_cost_tolerance: 1e-8 },
    )?;
    Ok(with(&rep.params))
}
