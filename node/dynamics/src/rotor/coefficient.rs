//! Coefficient rotor models: constant coefficients (T = k_T Ω², Q = k_Q Ω²) and measured
//! propeller tables CT(J), CP(J) in the UIUC convention (Brandt & Selig, AIAA 2011-1255),
//! with the parser for the UIUC data files.
//!
//! Both models are axial: they ignore edgewise flow (no H-force, no hub moment, no change of
//! thrust with advance ratio μ). That is adequate for propellers in near-axial flow and for
//! small multirotors at low speed (μ ≲ 0.1); beyond, use the performance model, which has the
//! profile-power μ² term, or a BEMT model.

use std::f64::consts::PI;

use serde::{Deserialize, Serialize};

use super::common::{AxialLoads, Disc, RotorOperating};
use super::inflow;
use crate::loads::ElementFlow;
use crate::problems::Problems;

/// Constant coefficients: T = k_T Ω|Ω|, Q = k_Q Ω|Ω| (SI: Ω in rad/s).
///
/// Ω|Ω| rather than Ω² extends the law to reversed rotation as an odd function (thrust and
/// torque reverse). Density and flow are ignored unless `reference_density_kg_m3` is given,
/// in which case both scale with ρ/ρ_ref. Supports thrust control: Ω = √(T/k_T).
/// The reported induced velocity is the hover momentum value √(|T|/(2ρA)), signed like T.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct CoefficientModel {
    /// Thrust coefficient k_T (N/(rad/s)² = N·s²/rad²). From a per-rpm² value:
    /// k_T = k_T,rpm · (60/2π)².
    pub kt_n_s2_per_rad2: f64,
    /// Torque coefficient k_Q (N·m/(rad/s)² = N·m·s²/rad²).
    pub kq_n_m_s2_per_rad2: f64,
    /// Density at which the coefficients were measured (kg/m³). When given, thrust and
    /// torque scale with ρ/ρ_ref; when absent, they do not depend on density.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reference_density_kg_m3: Option<f64>,
}

/// Measured propeller table in the UIUC convention, with n = Ω/2π (rev/s) and D = 2R:
/// J = V/(nD), CT = T/(ρn²D⁴), CP = P/(ρn³D⁵); V is the axial speed of the air into the
/// propeller, V = −`flow.velocity.z` (the rotor moving along its thrust).
///
/// Interpolation: monotone piecewise-cubic Hermite (PCHIP, Fritsch & Carlson 1980, with the
/// Fritsch–Butland harmonic-mean slopes and the shape-preserving three-point end slopes, as in
/// SciPy's `PchipInterpolator`): C¹, reproduces the table exactly at its points, and adds no
/// overshoot between them.
/// Outside the table: for J below the first point (e.g. J < 0, flow from behind) the first
/// row is held constant; beyond the last point CT and CP are extended linearly with the end
/// slopes of the interpolant (C¹ there; the windmilling trend continues). Never NaN for finite
/// inputs. Q = P/Ω. Edgewise flow is ignored (see the module doc). Ω = 0 gives zero loads.
/// Reversed rotation mirrors the forward map, T(−Ω, V) = −T(Ω, −V), which is exact only for
/// symmetric blades. The speed is always an input: `thrust_demand_n` is not used.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct CoefficientTable {
    /// Advance ratio J = V/(nD), strictly increasing (dimensionless).
    pub j: Vec<f64>,
    /// Thrust coefficient CT = T/(ρn²D⁴) at each J (dimensionless, n in rev/s).
    pub ct: Vec<f64>,
    /// Power coefficient CP = P/(ρn³D⁵) at each J (dimensionless, n in rev/s).
    pub cp: Vec<f64>,
}

impl CoefficientModel {
    /// Records the out-of-range parameters under `key` in `p`.
    pub fn validate(&self, key: &str, p: &mut Problems) {
        p.finite(&format!("{key}.kt_n_s2_per_rad2"), self.kt_n_s2_per_rad2);
        p.non_negative(&format!("{key}.kq_n_m_s2_per_rad2"), self.kq_n_m_s2_per_rad2);
        if let Some(rho) = self.reference_density_kg_m3 {
            p.positive(&format!("{key}.reference_density_kg_m3"), rho);
        }
    }

    pub(crate) fn prepare(&self) -> PreparedCoefficients {
        PreparedCoefficients {
            kt: self.kt_n_s2_per_rad2,
            kq: self.kq_n_m_s2_per_rad2,
            inv_rho_ref: self.reference_density_kg_m3.map(|r| 1.0 / r),
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub(crate) struct PreparedCoefficients {
    kt: f64,
    kq: f64,
    inv_rho_ref: Option<f64>,
}

impl PreparedCoefficients {
    pub(crate) fn kt(&self) -> f64 {
        self.kt
    }

    pub(crate) fn kq(&self) -> f64 {
        self.kq
    }

    pub(crate) fn inv_rho_ref(&self) -> Option<f64> {
        self.inv_rho_ref
    }

    /// (k_T, k_Q) at density `rho`: scaled by ρ/ρ_ref when the file gives ρ_ref.
    #[inline(always)]
    pub(crate) fn at_density(&self, rho: f64) -> (f64, f64) {
        let scale = match self.inv_rho_ref {
            Some(inv) => rho * inv,
            None => 1.0,
        };
        (self.kt * scale, self.kq * scale)
    }

    #[inline]
    pub(crate) fn evaluate(&self, disc: &Disc, flow: &ElementFlow, op: &RotorOperating) -> AxialLoads {
        let rho = flow.air.density;
        let (kt, kq) = self.at_density(rho);
        let omega = if op.thrust_demand_n.is_finite() && kt != 0.0 {
            let r = op.thrust_demand_n / kt;
            r.signum() * r.abs().sqrt()
        } else {
            op.speed_rad_s
        };
        let w2 = omega * omega.abs();
        let thrust = kt * w2;
        let torque = kq * w2;
        let v_h = inflow::hover_induced_velocity(thrust, rho, disc.area_m2);
        AxialLoads {
            thrust_n: thrust,
            torque_nm: torque,
            power_w: torque * omega,
            induced_velocity_m_s: if thrust < 0.0 { -v_h } else { v_h },
            speed_rad_s: omega,
        }
    }
}

impl CoefficientTable {
    /// Records the out-of-range parameters under `key` in `p`.
    pub fn validate(&self, key: &str, p: &mut Problems) {
        p.increasing(&format!("{key}.j"), &self.j, 2);
        p.same_length(&format!("{key}.ct"), "ct", self.ct.len(), self.j.len());
        p.same_length(&format!("{key}.cp"), "cp", self.cp.len(), self.j.len());
        p.all_finite(&format!("{key}.ct"), &self.ct);
        p.all_finite(&format!("{key}.cp"), &self.cp);
    }

    pub(crate) fn prepare(&self, disc: Disc) -> PreparedTable {
        let d = 2.0 * disc.radius_m;
        let (ct, cp) = (Pchip::new(&self.j, &self.ct), Pchip::new(&self.j, &self.cp));
        PreparedTable { same_knots: ct.x == cp.x, ct, cp, two_pi_over_diameter: 2.0 * PI / d, d4: d.powi(4), d5: d.powi(5) }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub(crate) struct PreparedTable {
    ct: Pchip,
    cp: Pchip,
    /// CT and CP on the same J knots (one interval search for both).
    same_knots: bool,
    /// 2π/D (1/m): J = V/(nD) = V·(2π/D)/|Ω|.
    two_pi_over_diameter: f64,
    d4: f64,
    d5: f64,
}

impl PreparedTable {
    /// Loads from the tables; with `INDUCED` = false the induced velocity (a diagnostic:
    /// thrust and torque come from the tables alone) is left at zero and not solved for.
    #[inline]
    pub(crate) fn evaluate_with<const INDUCED: bool>(&self, disc: &Disc, flow: &ElementFlow, op: &RotorOperating) -> AxialLoads {
        let omega = op.speed_rad_s;
        if omega == 0.0 {
            return AxialLoads { thrust_n: 0.0, torque_nm: 0.0, power_w: 0.0, induced_velocity_m_s: 0.0, speed_rad_s: 0.0 };
        }
        let rho = flow.air.density;
        let sgn = omega.signum();
        let n = omega.abs() * (0.5 / PI);
        // One division for J = V/(nD) = V·(2π/D)/|Ω| and Q = P/Ω.
        let inv_omega = 1.0 / omega;
        // Axial speed into the propeller; mirrored for reversed rotation.
        let v_in = -flow.velocity.z * sgn;
        let j = v_in * (self.two_pi_over_diameter * inv_omega.abs());
        let [ct, cp] = if self.same_knots { Pchip::eval_all([&self.ct, &self.cp], j) } else { [self.ct.eval(j), self.cp.eval(j)] };
        let rho_n2 = rho * n * n;
        let thrust = sgn * ct * rho_n2 * self.d4;
        let power = cp * rho_n2 * n * self.d5;
        let induced_velocity_m_s = if INDUCED {
            let vx = (flow.velocity.x * flow.velocity.x + flow.velocity.y * flow.velocity.y).sqrt();
            inflow::induced_velocity_for_thrust(thrust, rho, disc.area_m2, vx, flow.velocity.z)
        } else {
            0.0
        };
        AxialLoads { thrust_n: thrust, torque_nm: power * inv_omega, power_w: power, induced_velocity_m_s, speed_rad_s: omega }
    }
}

/// Monotone piecewise-cubic Hermite interpolant (see [`CoefficientTable`]).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Pchip {
    x: Vec<f64>,
    y: Vec<f64>,
    /// dy/dx at each knot.
    m: Vec<f64>,
    /// 1/(x[k+1] − x[k]) of each interval: the evaluation multiplies.
    inv_h: Vec<f64>,
}

impl Pchip {
    /// `x` strictly increasing, same length as `y`, at least 2 points (validated upstream;
    /// a degenerate table gives a constant or zero interpolant rather than a panic).
    pub(crate) fn new(x: &[f64], y: &[f64]) -> Self {
        let n = x.len().min(y.len());
        let (x, y) = (x[..n].to_vec(), y[..n].to_vec());
        let mut m = vec![0.0; n];
        if n >= 2 {
            let h: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
            let delta: Vec<f64> = (0..n - 1).map(|k| (y[k + 1] - y[k]) / h[k]).collect();
            if n == 2 {
                m[0] = delta[0];
                m[1] = delta[0];
            } else {
                for k in 1..n - 1 {
                    let (d0, d1) = (delta[k - 1], delta[k]);
                    if d0 * d1 > 0.0 {
                        let w1 = 2.0 * h[k] + h[k - 1];
                        let w2 = h[k] + 2.0 * h[k - 1];
                        m[k] = (w1 + w2) / (w1 / d0 + w2 / d1);
                    }
                }
                m[0] = end_slope(h[0], h[1], delta[0], delta[1]);
                m[n - 1] = end_slope(h[n - 2], h[n - 3], delta[n - 2], delta[n - 3]);
            }
        }
        let inv_h = x.windows(2).map(|w| 1.0 / (w[1] - w[0])).collect();
        Self { x, y, m, inv_h }
    }

    /// Value at `t`: constant below the first knot, linear (end slope) beyond the last.
    #[inline]
    pub(crate) fn eval(&self, t: f64) -> f64 {
        let [v] = Self::eval_all([self], t);
        v
    }

    /// [`Self::eval`] of K interpolants on the knots of the first (the CT and CP of one
    /// table): one interval search and one set of Hermite basis values, then per
    /// interpolant the same operations as alone.
    #[inline]
    fn eval_all<const K: usize>(p: [&Pchip; K], t: f64) -> [f64; K] {
        let x = &p[0].x;
        let n = x.len();
        if n == 0 {
            return [0.0; K];
        }
        if t.is_nan() {
            return [f64::NAN; K];
        }
        if t <= x[0] || n == 1 {
            return p.map(|p| p.y[0]);
        }
        let last = n - 1;
        if t >= x[last] {
            let dt = t - x[last];
            return p.map(|p| if dt.is_finite() { p.y[last] + p.m[last] * dt } else { p.y[last] });
        }
        // Interval i with x[i] ≤ t < x[i+1].
        let i = x[1..last].partition_point(|&k| k <= t);
        let h = x[i + 1] - x[i];
        let s = (t - x[i]) * p[0].inv_h[i];
        let s2 = s * s;
        let s3 = s2 * s;
        let (b0, b1, b2, b3) = (2.0 * s3 - 3.0 * s2 + 1.0, (s3 - 2.0 * s2 + s) * h, 3.0 * s2 - 2.0 * s3, (s3 - s2) * h);
        p.map(|p| b0 * p.y[i] + b1 * p.m[i] + b2 * p.y[i + 1] + b3 * p.m[i + 1])
    }
}

/// Shape-preserving three-point end slope (Fritsch & Carlson / Moler, "Numerical Computing
/// with MATLAB", `pchip`).
fn end_slope(h0: f64, h1: f64, d0: f64, d1: f64) -> f64 {
    let m = ((2.0 * h0 + h1) * d0 - h0 * d1) / (h0 + h1);
    if m.signum() != d0.signum() || d0 == 0.0 {
        0.0
    } else if d0.signum() != d1.signum() && m.abs() > 3.0 * d0.abs() {
        3.0 * d0
    } else {
        m
    }
}

/// Three columns of a UIUC file: (J or rpm, CT, CP).
pub type UiucColumns = (Vec<f64>, Vec<f64>, Vec<f64>);

/// A UIUC data file that could not be read.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum UiucParseError {
    /// A data line with the wrong number of columns.
    #[error("line {line}: expected {expected} columns, found {found}")]
    Columns {
        /// Line number (1-based).
        line: usize,
        /// Columns expected.
        expected: usize,
        /// Columns found.
        found: usize,
    },
    /// A field that is not a number.
    #[error("line {line}: `{text}` is not a number")]
    Number {
        /// Line number (1-based).
        line: usize,
        /// The field.
        text: String,
    },
    /// No data rows after the header line.
    #[error("no data rows after the header line")]
    Empty,
}

/// Parses a UIUC advance-ratio sweep `J CT CP eta` (one header line, whitespace-separated,
/// LF or CRLF, blank lines ignored) into (J, CT, CP). η is checked to be a number and dropped.
pub fn parse_uiuc_table(text: &str) -> Result<UiucColumns, UiucParseError> {
    parse_columns(text, 4)
}

/// Parses a UIUC static file `RPM CT CP` (J = 0) into (rpm, CT, CP).
pub fn parse_uiuc_static(text: &str) -> Result<UiucColumns, UiucParseError> {
    parse_columns(text, 3)
}

fn parse_columns(text: &str, expected: usize) -> Result<UiucColumns, UiucParseError> {
    let (mut a, mut b, mut c) = (Vec::new(), Vec::new(), Vec::new());
    for (index, raw) in text.lines().enumerate().skip(1) {
        let line = index + 1;
        let fields: Vec<&str> = raw.split_whitespace().collect();
        if fields.is_empty() {
            continue;
        }
        if fields.len() != expected {
            return Err(UiucParseError::Columns { line, expected, found: fields.len() });
        }
        let mut values = [0.0; 4];
        for (v, f) in values.iter_mut().zip(&fields) {
            *v = f.parse::<f64>().ok().filter(|v| v.is_finite()).ok_or_else(|| UiucParseError::Number { line, text: (*f).to_string() })?;
        }
        a.push(values[0]);
        b.push(values[1]);
        c.push(values[2]);
    }
    if a.is_empty() {
        return Err(UiucParseError::Empty);
    }
    Ok((a, b, c))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parser_reads_lf_and_crlf_and_names_bad_lines() {
        let lf = "J CT CP eta\n0.1 0.09 0.05 0.2\n\n0.2 0.08 0.05 0.3\n";
        let crlf = lf.replace('\n', "\r\n");
        let want = (vec![0.1, 0.2], vec![0.09, 0.08], vec![0.05, 0.05]);
        assert_eq!(parse_uiuc_table(lf).unwrap(), want);
        assert_eq!(parse_uiuc_table(&crlf).unwrap(), want);
        assert_eq!(parse_uiuc_table("J CT CP eta\n0.1 0.09 0.05\n"), Err(UiucParseError::Columns { line: 2, expected: 4, found: 3 }));
        let e = parse_uiuc_table("J CT CP eta\n0.1 0.09 0.05 0.2\n0.2 x 0.05 0.3\n").unwrap_err();
        assert_eq!(e, UiucParseError::Number { line: 3, text: "x".into() });
        assert_eq!(e.to_string(), "line 3: `x` is not a number");
        assert_eq!(parse_uiuc_table("J CT CP eta\n"), Err(UiucParseError::Empty));
        assert_eq!(parse_uiuc_static("RPM CT CP\r\n2000 0.1 0.05\r\n").unwrap().0, vec![2000.0]);
    }

    #[test]
    fn pchip_is_exact_at_knots_monotone_and_c1() {
        let x = [0.0, 0.2, 0.5, 0.6, 1.0, 1.4];
        let y = [1.0, 0.9, 0.4, 0.38, 0.1, -0.2];
        let p = Pchip::new(&x, &y);
        for (xi, yi) in x.iter().zip(&y) {
            assert_eq!(p.eval(*xi), *yi);
        }
        // Monotone data stays monotone (no overshoot) on a fine grid.
        let mut prev = p.eval(0.0);
        for k in 1..=14_000 {
            let v = p.eval(1e-4 * k as f64);
            assert!(v <= prev + 1e-15, "not monotone at {}", 1e-4 * k as f64);
            prev = v;
        }
        // C¹ at an interior knot: one-sided difference slopes agree to O(h).
        let h = 1e-7;
        let left = (p.eval(0.5) - p.eval(0.5 - h)) / h;
        let right = (p.eval(0.5 + h) - p.eval(0.5)) / h;
        assert!((left - right).abs() < 1e-5, "{left} {right}");
        // Outside: held below, linear above, never NaN.
        assert_eq!(p.eval(-3.0), 1.0);
        let m_end = (p.eval(1.4) - p.eval(1.4 - h)) / h;
        assert!((p.eval(2.4) - (-0.2 + m_end)).abs() < 1e-5);
        assert!(p.eval(f64::INFINITY).is_finite());
        assert_eq!(p.eval(f64::NEG_INFINITY), 1.0);
        assert!(p.eval(f64::NAN).is_nan());
        // Two points: linear.
        let l = Pchip::new(&[0.0, 2.0], &[1.0, 3.0]);
        assert!((l.eval(0.5) - 1.5).abs() < 1e-15);
    }
}
