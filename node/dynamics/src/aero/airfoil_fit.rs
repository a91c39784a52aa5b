//! Least-squares fit of the 13 analytic-airfoil parameters to a table polar (paper 5.3:
//! models "fitted to reference data"), and readers for the full-range polar files of
//! `data/airfoils` (CACTUS multi-table files, OpenFOAM `(alpha cl cd)` lists).
//!
//! The fit minimises Σ (CL − CL_data)² + w² Σ (CD − CD_data)² over the tabulated points,
//! w = 4/3 (the ratio of the CL and CD error scales we accept, 0.08 and 0.06), with the
//! bounded Levenberg–Marquardt of [`crate::lsq`], from starting values read off the data
//! (slope near 0°, CL max and its angle, CD at 90°, minimum CD), and keeps the best of a
//! few starts of the blend exponent (the cost has local minima in the stall region).

use super::airfoil::{AnalyticAirfoil, N_PARAMS};
use crate::lsq::{levenberg_marquardt, LsqError, LsqOptions};

/// Weight of CD residuals relative to CL residuals.
pub const CD_WEIGHT: f64 = 4.0 / 3.0;

/// Why a fit failed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum AirfoilFitError {
    /// Fewer polar rows than the 13 parameters of the fit; the row count.
    #[error("the polar has {0} rows; the 13-parameter fit needs at least 13")]
    TooFewPoints(usize),
    /// A polar value is NaN or infinite.
    #[error("polar row {row}: {what} is not finite")]
    NonFinite {
        /// Row index in the polar.
        row: usize,
        /// Which value (`alpha`, `cl` or `cd`).
        what: &'static str,
    },
    /// The least-squares solver failed.
    #[error("least squares: {0}")]
    Lsq(#[from] LsqError),
}

/// A fitted airfoil and how well it matches.
#[derive(Clone, Debug, PartialEq)]
pub struct AirfoilFit {
    /// The fitted 13-parameter full-range analytical airfoil (paper §5.3).
    pub airfoil: AnalyticAirfoil,
    /// RMS error of CL over the points.
    pub rms_cl: f64,
    /// RMS error of CD over the points.
    pub rms_cd: f64,
    /// Largest |error| of CL and of CD.
    pub max_cl: f64,
    /// Largest drag-coefficient residual |Δcd| over the fitted rows.
    pub max_cd: f64,
    /// Number of polar rows fitted.
    pub points: usize,
}

/// The fit's data beside its model, angle of attack in degrees: the data points, and the
/// model on a 0.5° grid over the data's range.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FitCurves {
    /// (α, CL) of the data.
    pub cl_data: Vec<(f64, f64)>,
    /// (α, CL) of the model.
    pub cl_model: Vec<(f64, f64)>,
    /// (α, CD) of the data.
    pub cd_data: Vec<(f64, f64)>,
    /// (α, CD) of the model.
    pub cd_model: Vec<(f64, f64)>,
}

impl AirfoilFit {
    /// The parameters and the fit summary as the TOML file `vtol fit-airfoil` writes
    /// (`[airfoil]` is the aircraft file's airfoil table), `source` named in its comment.
    pub fn parameters_toml(&self, source: &str) -> String {
        use std::fmt::Write;
        let mut toml = format!("# 13-parameter analytic airfoil fitted by `vtol fit-airfoil` to {source}\n[airfoil]\n");
        for (k, v) in self.airfoil.named_parameters() {
            let _ = writeln!(toml, "{k} = {v:e}");
        }
        let _ = writeln!(
            toml,
            "\n[fit]\npoints = {}\nrms_cl = {:e}\nrms_cd = {:e}\nmax_abs_cl = {:e}\nmax_abs_cd = {:e}",
            self.points, self.rms_cl, self.rms_cd, self.max_cl, self.max_cd
        );
        toml
    }

    /// Per row `[alpha_deg, cl, cd, cm]`: data, model and residual of CL and CD (CSV).
    pub fn residuals_csv(&self, rows: &[[f64; 4]]) -> String {
        use std::fmt::Write;
        let model = self.airfoil.prepare();
        let mut csv = String::from("alpha_deg,cl,cl_model,cl_residual,cd,cd_model,cd_residual\n");
        for r in rows {
            let m = model.coefficients(r[0].to_radians());
            let _ = writeln!(csv, "{},{},{},{},{},{},{}", r[0], r[1], m.cl, m.cl - r[1], r[2], m.cd, m.cd - r[2]);
        }
        csv
    }

    /// What `vtol fit-airfoil` prints: points, RMS and largest errors, then each parameter.
    pub fn summary(&self, source: &str) -> String {
        use std::fmt::Write;
        let mut s = format!(
            "{source}: {} points, RMS CL {:.4}, RMS CD {:.4} (max |error| {:.3}, {:.3})\n",
            self.points, self.rms_cl, self.rms_cd, self.max_cl, self.max_cd
        );
        for (k, v) in self.airfoil.named_parameters() {
            let _ = writeln!(s, "  {k:28} {v:.6}");
        }
        s
    }

    /// Data and model curves for a plot of the fit.
    pub fn curves(&self, rows: &[[f64; 4]]) -> FitCurves {
        let model = self.airfoil.prepare();
        let mut c = FitCurves {
            cl_data: rows.iter().map(|r| (r[0], r[1])).collect(),
            cd_data: rows.iter().map(|r| (r[0], r[2])).collect(),
            ..FitCurves::default()
        };
        let (lo, hi) = rows.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), r| (l.min(r[0]), h.max(r[0])));
        let n = ((hi - lo) / 0.5).ceil().max(1.0) as usize;
        for k in 0..=n {
            let a = lo + (hi - lo) * k as f64 / n as f64;
            let m = model.coefficients(a.to_radians());
            c.cl_model.push((a, m.cl));
            c.cd_model.push((a, m.cd));
        }
        c
    }
}

impl FitCurves {
    /// The four curves with their legend names (CL data, CL model, CD data, CD model).
    pub fn named(self) -> [(String, Vec<(f64, f64)>); 4] {
        [
            ("CL data".into(), self.cl_data),
            ("CL model".into(), self.cl_model),
            ("CD data".into(), self.cd_data),
            ("CD model".into(), self.cd_model),
        ]
    }
}

/// Fits the 13 parameters to rows `[alpha_deg, cl, cd, cm]` (any angular range; the
/// extended-range parameters are only well determined when the data cover it).
pub fn fit_airfoil(rows: &[[f64; 4]]) -> Result<AirfoilFit, AirfoilFitError> {
    if rows.len() < N_PARAMS {
        return Err(AirfoilFitError::TooFewPoints(rows.len()));
    }
    for (i, r) in rows.iter().enumerate() {
        for (k, what) in [(0, "alpha"), (1, "cl"), (2, "cd")] {
            if !r[k].is_finite() {
                return Err(AirfoilFitError::NonFinite { row: i, what });
            }
        }
    }
    let start = initial_guess(rows);
    let (lo, hi) = AnalyticAirfoil::bounds();
    let scale = [0.1, 0.1, 1.0, 0.1, 0.1, 1.0, 0.01, 0.05, 1.0, 0.1, 0.01, 1.0, 0.05];
    let m = 2 * rows.len();
    let residuals = |p: &[f64], r: &mut [f64]| {
        let mut v = [0.0; N_PARAMS];
        v.copy_from_slice(p);
        let a = AnalyticAirfoil::from_vector(&v).prepare();
        for (i, row) in rows.iter().enumerate() {
            let c = a.coefficients(row[0].to_radians());
            r[2 * i] = c.cl - row[1];
            r[2 * i + 1] = CD_WEIGHT * (c.cd - row[2]);
        }
    };
    let options = LsqOptions { max_iterations: 300, relative_cost_tolerance: 1e-12 };
    let mut best: Option<(f64, [f64; N_PARAMS])> = None;
    for k in [3.0, 6.0, 12.0] {
        let mut s = start.to_vector();
        s[11] = k;
        let rep = levenberg_marquardt(residuals, &s, &lo, &hi, &scale, m, &options)?;
        if best.as_ref().is_none_or(|(c, _)| rep.cost < *c) {
            let mut v = [0.0; N_PARAMS];
            v.copy_from_slice(&rep.params);
            best = Some((rep.cost, v));
        }
    }
    let (_, v) = best.expect("at least one start ran");
    Ok(report(AnalyticAirfoil::from_vector(&v), rows))
}

/// Errors of `airfoil` against `rows`.
pub fn report(airfoil: AnalyticAirfoil, rows: &[[f64; 4]]) -> AirfoilFit {
    let a = airfoil.prepare();
    let (mut s_cl, mut s_cd, mut max_cl, mut max_cd) = (0.0, 0.0, 0.0_f64, 0.0_f64);
    for row in rows {
        let c = a.coefficients(row[0].to_radians());
        let (e_cl, e_cd) = (c.cl - row[1], c.cd - row[2]);
        s_cl += e_cl * e_cl;
        s_cd += e_cd * e_cd;
        max_cl = max_cl.max(e_cl.abs());
        max_cd = max_cd.max(e_cd.abs());
    }
    let n = rows.len() as f64;
    AirfoilFit { airfoil, rms_cl: (s_cl / n).sqrt(), rms_cd: (s_cd / n).sqrt(), max_cl, max_cd, points: rows.len() }
}

/// Starting values read off the data.
fn initial_guess(rows: &[[f64; 4]]) -> AnalyticAirfoil {
    let mut a = AnalyticAirfoil::symmetric(0.12);
    // Lift slope and zero-lift angle: line through the points with |α| ≤ 5°.
    let near: Vec<&[f64; 4]> = rows.iter().filter(|r| r[0].abs() <= 5.0).collect();
    if near.len() >= 2 {
        let n = near.len() as f64;
        let mx = near.iter().map(|r| r[0]).sum::<f64>() / n;
        let my = near.iter().map(|r| r[1]).sum::<f64>() / n;
        let sxx: f64 = near.iter().map(|r| (r[0] - mx).powi(2)).sum();
        let sxy: f64 = near.iter().map(|r| (r[0] - mx) * (r[1] - my)).sum();
        if sxx > 0.0 {
            let slope_deg = sxy / sxx;
            if slope_deg > 0.0 {
                a.lift_slope_per_rad = (slope_deg.to_degrees()).clamp(2.0, 7.5);
                a.angle_of_attack_no_lift_deg = (mx - my / slope_deg).clamp(-10.0, 10.0);
            }
        }
        a.friction_drag = near.iter().map(|r| r[2]).fold(f64::INFINITY, f64::min).clamp(0.002, 0.05);
    }
    // Stall: the angle of CL max within 0…30°.
    if let Some(r) = rows.iter().filter(|r| r[0] > 0.0 && r[0] < 30.0).max_by(|a, b| a[1].total_cmp(&b[1])) {
        a.linear_lift_range_deg = (r[0] + 2.0).clamp(4.0, 30.0);
    }
    if let Some(r) = rows.iter().min_by(|a, b| (a[0] - 90.0).abs().total_cmp(&(b[0] - 90.0).abs())) {
        if (r[0] - 90.0).abs() < 10.0 {
            a.drag_at_90 = r[2].clamp(0.8, 2.5);
        }
    }
    a
}

/// Why a polar file could not be read.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PolarFileError {
    /// No table for the asked Reynolds number; the asked one and those found.
    #[error("no table with `Reynolds Number: {0}` in the file (found: {1})")]
    NoSuchReynolds(String, String),
    /// A data line is not `alpha cl cd ...` numbers.
    #[error("line {line}: expected `alpha cl cd ...` numbers, got `{text}`")]
    BadRow {
        /// Line number in the file (1-based).
        line: usize,
        /// The offending line.
        text: String,
    },
    /// The table has no data rows.
    #[error("the table has no data rows")]
    NoData,
    /// A CACTUS file without a `Reynolds Number:` block that reads.
    #[error("no readable `Reynolds Number:` block")]
    NoReynoldsBlock,
    /// A CACTUS block that does not read.
    #[error("Reynolds number {reynolds}")]
    Cactus {
        /// The block's Reynolds number.
        reynolds: f64,
        /// What is wrong in it.
        #[source]
        source: Box<PolarFileError>,
    },
    /// An OpenFOAM `(alpha cl cd)` polar that does not read.
    #[error("OpenFOAM polar")]
    Foam(#[source] Box<PolarFileError>),
    /// No format recognised.
    #[error("no rows `alpha cl cd` found (formats: OpenFOAM `(alpha cl cd)`, CACTUS table, whitespace columns)")]
    NoColumns,
}

/// Rows `[alpha_deg, cl, cd, cm]` of a polar file in any of the supported formats, detected:
/// a CACTUS multi-Reynolds table (the block of `reynolds`, default the first), an
/// OpenFOAM/turbinesFoam `(alpha cl cd [cm])` list, or whitespace columns `alpha cl cd [...]`
/// (XFOIL-like; non-numeric lines skipped). Angles in degrees.
pub fn parse_polar(text: &str, reynolds: Option<f64>) -> Result<Vec<[f64; 4]>, PolarFileError> {
    if text.contains("Reynolds Number:") {
        let re = match reynolds {
            Some(r) => r,
            None => text
                .lines()
                .find_map(|l| l.trim().strip_prefix("Reynolds Number:").and_then(|r| r.trim().parse::<f64>().ok()))
                .ok_or(PolarFileError::NoReynoldsBlock)?,
        };
        return parse_cactus_table(text, re).map_err(|e| PolarFileError::Cactus { reynolds: re, source: Box::new(e) });
    }
    if text.lines().any(|l| l.trim_start().starts_with('(')) {
        return parse_foam_polar(text).map_err(|e| PolarFileError::Foam(Box::new(e)));
    }
    let mut rows = Vec::new();
    for line in text.lines() {
        let v: Vec<f64> = line.split_whitespace().map_while(|x| x.parse::<f64>().ok()).collect();
        if v.len() >= 3 && line.split_whitespace().count() >= 3 && v.iter().all(|x| x.is_finite()) {
            rows.push([v[0], v[1], v[2], v.get(3).copied().unwrap_or(0.0)]);
        }
    }
    if rows.is_empty() {
        return Err(PolarFileError::NoColumns);
    }
    Ok(rows)
}

impl AnalyticAirfoil {
    /// The 13 parameters, in the paper's order (section 5.3), with their aircraft-file keys.
    pub fn named_parameters(&self) -> [(&'static str, f64); 13] {
        [
            ("cn1", self.cn1),
            ("cn2", self.cn2),
            ("cn3", self.cn3),
            ("cn4", self.cn4),
            ("relative_thickness", self.relative_thickness),
            ("drag_at_90", self.drag_at_90),
            ("friction_drag", self.friction_drag),
            ("angle_of_attack_no_lift_deg", self.angle_of_attack_no_lift_deg),
            ("lift_slope_per_rad", self.lift_slope_per_rad),
            ("linear_lift_range_deg", self.linear_lift_range_deg),
            ("drag_bucket_drop", self.drag_bucket_drop),
            ("linear_range_flatness", self.linear_range_flatness),
            ("linear_range_center_deg", self.linear_range_center_deg),
        ]
    }
}

/// Rows `[alpha_deg, cl, cd, cm]` of the table of a CACTUS airfoil file (Sandia CACTUS
/// format: blocks headed by `Reynolds Number: <Re>`, then `AOA CL CD Cm25` rows) whose
/// Reynolds number equals `reynolds` (compared as numbers).
pub fn parse_cactus_table(text: &str, reynolds: f64) -> Result<Vec<[f64; 4]>, PolarFileError> {
    let mut found = Vec::new();
    let mut inside = false;
    let mut rows = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let t = line.trim();
        if let Some(re) = t.strip_prefix("Reynolds Number:") {
            let re = re.trim();
            found.push(re.to_string());
            if inside {
                break;
            }
            inside = re.parse::<f64>().is_ok_and(|v| (v - reynolds).abs() <= 1e-9 * reynolds.abs());
            continue;
        }
        if !inside {
            continue;
        }
        let first = t.split_whitespace().next().unwrap_or("");
        if first.parse::<f64>().is_err() {
            continue; // header lines of the block
        }
        let v: Vec<f64> = t.split_whitespace().filter_map(|x| x.parse().ok()).collect();
        if v.len() < 3 || v.iter().any(|x| !x.is_finite()) {
            return Err(PolarFileError::BadRow { line: i + 1, text: t.to_string() });
        }
        rows.push([v[0], v[1], v[2], v.get(3).copied().unwrap_or(0.0)]);
    }
    if !found.iter().any(|re| re.parse::<f64>().is_ok_and(|v| (v - reynolds).abs() <= 1e-9 * reynolds.abs())) {
        return Err(PolarFileError::NoSuchReynolds(format!("{reynolds:e}"), found.join(", ")));
    }
    if rows.is_empty() {
        return Err(PolarFileError::NoData);
    }
    Ok(rows)
}

/// Rows of an OpenFOAM list polar: lines `(alpha_deg cl cd)`, `//` comments.
pub fn parse_foam_polar(text: &str) -> Result<Vec<[f64; 4]>, PolarFileError> {
    let mut rows = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let t = line.split("//").next().unwrap_or("").trim();
        let Some(inner) = t.strip_prefix('(').and_then(|x| x.strip_suffix(')')) else {
            continue;
        };
        let v: Vec<f64> = inner.split_whitespace().filter_map(|x| x.parse().ok()).collect();
        if v.len() < 3 || v.iter().any(|x| !x.is_finite()) {
            return Err(PolarFileError::BadRow { line: i + 1, text: t.to_string() });
        }
        rows.push([v[0], v[1], v[2], v.get(3).copied().unwrap_or(0.0)]);
    }
    if rows.is_empty() {
        return Err(PolarFileError::NoData);
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_its_own_parameters() {
        // Data made by the model itself (every 2°): the fit must reproduce it to 1e-4 RMS.
        let truth = AnalyticAirfoil { cn1: 0.05, cn2: -0.1, angle_of_attack_no_lift_deg: -2.0, ..AnalyticAirfoil::symmetric(0.15) };
        let a = truth.prepare();
        let rows: Vec<[f64; 4]> = (-90..=90)
            .map(|k| {
                let x = 2.0 * k as f64;
                let c = a.coefficients(x.to_radians());
                [x, c.cl, c.cd, 0.0]
            })
            .collect();
        let fit = fit_airfoil(&rows).unwrap();
        assert!(fit.rms_cl < 1e-4 && fit.rms_cd < 1e-4, "{fit:?}");
    }

    #[test]
    fn parsers_report_what_and_where() {
        assert!(matches!(parse_foam_polar("// only comments\n"), Err(PolarFileError::NoData)));
        assert_eq!(parse_foam_polar("(1 0.1 0.01)\n(2 x 0.02)\n"), Err(PolarFileError::BadRow { line: 2, text: "(2 x 0.02)".into() }));
        let cactus = "Reynolds Number: 1e4\nAOA CL CD Cm\n0 0 0.01 0\n1 0.1 0.01 0\nReynolds Number: 2e4\n0 0 0.02 0\n";
        assert_eq!(parse_cactus_table(cactus, 2e4).unwrap(), vec![[0.0, 0.0, 0.02, 0.0]]);
        assert_eq!(parse_cactus_table(cactus, 1e4).unwrap().len(), 2);
        assert!(matches!(parse_cactus_table(cactus, 3e4), Err(PolarFileError::NoSuchReynolds(..))));
        assert!(matches!(fit_airfoil(&[[0.0, 0.0, 0.01, 0.0]; 5]), Err(AirfoilFitError::TooFewPoints(5))));
    }
}
