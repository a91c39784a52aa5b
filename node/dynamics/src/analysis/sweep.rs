//! Stability sweeps over a design parameter (paper section 7, Figures 17-18): for each value
//! of one numeric field of the aircraft file (an [`Override`] path such as
//! `lift_rotors.cant_deg`), the description is re-parsed with the override, built with
//! external actuators, trimmed at the flight condition, linearized, and its eigenmodes
//! labelled; the total rotor power of the trim is kept for the power-versus-parameter plot.
//!
//! A value that cannot be trimmed is a result (its point carries the reason); a value the
//! file cannot take (bad path, invalid aircraft) is an error of the whole sweep.

use serde::Serialize;

use crate::description::{self, Override};
use crate::dynamics::Environment;
use crate::linearize::linearize;
use crate::model::{ActuatorMode, Aircraft};
use crate::modes::{modes, Mode};
use crate::trim::{trim, FlightCondition, TrimOptions, TrimResult};

/// Largest number of values a sweep accepts (a guard against a mistyped step).
pub const MAX_VALUES: usize = 10_000;

/// Why a parameter sweep cannot be run.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SweepError {
    /// A sweep range is malformed.
    #[error("sweep range `{spec}`: {why}")]
    Range {
        /// The range as written.
        spec: String,
        /// What is wrong with it.
        why: String,
    },
    /// The range has no values.
    #[error("sweep: no values to sweep")]
    Empty,
    /// The description is invalid at one sweep value.
    #[error("sweep: {param} = {value}: {why}")]
    Description {
        /// The swept key path.
        param: String,
        /// The value.
        value: f64,
        /// What is wrong.
        why: String,
    },
}

/// The trimmed and linearized aircraft at one parameter value.
#[derive(Clone, Debug, PartialEq)]
pub struct StabilityPoint {
    /// The trim at this value.
    pub trim: TrimResult,
    /// Eigenmodes of the rigid body (external actuators), increasing natural frequency.
    pub modes: Vec<Mode>,
    /// Number of eigenvalues (complex pairs counted twice): the state dimension.
    pub eigenvalue_count: usize,
    /// Sum of the rotor shaft powers at the trim, W.
    pub total_power_w: f64,
}

/// One value of a sweep and what it gave.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepPoint {
    /// The swept parameter’s value, in the file’s unit.
    pub value: f64,
    /// The point, or why it could not be trimmed.
    pub outcome: Result<StabilityPoint, String>,
}

/// Parses `PARAM=FROM:TO:STEP` (or `PARAM=VALUE`) into the path and the values, FROM and TO
/// included (TO when it falls on the grid within 1e-9 of a step). STEP > 0, FROM ≤ TO.
pub fn parse_range(spec: &str) -> Result<(String, Vec<f64>), SweepError> {
    let bad = |why: &str| SweepError::Range { spec: spec.to_string(), why: why.to_string() };
    let (path, range) = spec.split_once('=').ok_or_else(|| bad("expected PARAM=FROM:TO:STEP"))?;
    let path = path.trim();
    if path.is_empty() {
        return Err(bad("the parameter path is empty"));
    }
    let parts: Vec<&str> = range.split(':').map(str::trim).collect();
    let nums: Result<Vec<f64>, _> = parts.iter().map(|p| p.parse::<f64>()).collect();
    let nums = nums.map_err(|_| bad("FROM, TO and STEP must be numbers"))?;
    if nums.iter().any(|v| !v.is_finite()) {
        return Err(bad("FROM, TO and STEP must be finite"));
    }
    let values = match nums.as_slice() {
        [v] => vec![*v],
        [from, to, step] => {
            if *step <= 0.0 {
                return Err(bad("STEP must be > 0"));
            }
            if to < from {
                return Err(bad("TO must be ≥ FROM"));
            }
            let n = ((to - from) / step + 1e-9).floor();
            if n + 1.0 > MAX_VALUES as f64 {
                return Err(bad(&format!("more than {MAX_VALUES} values")));
            }
            (0..=n as usize).map(|i| from + i as f64 * step).collect()
        }
        _ => return Err(bad("expected FROM:TO:STEP or a single value")),
    };
    Ok((path.to_string(), values))
}

/// Parses `text` with `base_overrides` and `param_path = value` (applied last) and builds it.
pub fn build_with(
    text: &str,
    source_name: &str,
    base_overrides: &[Override],
    param_path: &str,
    value: f64,
    mode: ActuatorMode,
) -> Result<Aircraft, SweepError> {
    let err = |why: String| SweepError::Description { param: param_path.to_string(), value, why };
    let mut o = base_overrides.to_vec();
    o.push(Override { path: param_path.to_string(), value });
    let loaded = description::parse(text, source_name, &o).map_err(|e| err(e.to_string()))?;
    Aircraft::build(&loaded, mode).map_err(|e| err(e.to_string()))
}

/// Trim, linearize (external actuators) and modes of one built aircraft.
pub fn stability_point(
    ac: &Aircraft,
    condition: &FlightCondition,
    env: &Environment,
    options: &TrimOptions,
) -> Result<StabilityPoint, String> {
    let t = trim(ac, condition, env, options).map_err(|e| e.to_string())?;
    let lm = linearize(ac, &t.state, &t.effectors, env);
    let ms = modes(&lm);
    if ms.is_empty() {
        return Err("the linear model has non-finite entries".to_string());
    }
    let eigenvalue_count = ms.iter().map(|m| if m.eigenvalue_im > 0.0 { 2 } else { 1 }).sum();
    Ok(StabilityPoint { total_power_w: t.total_power_w, trim: t, modes: ms, eigenvalue_count })
}

/// The sweep: one [`SweepPoint`] per value, in order. `condition` is applied to every value
/// (its altitude included); `options` are the trim options (e.g. `TrimOptions::default()`).
#[allow(clippy::too_many_arguments)]
pub fn sweep(
    text: &str,
    source_name: &str,
    base_overrides: &[Override],
    param_path: &str,
    values: &[f64],
    condition: &FlightCondition,
    env: &Environment,
    options: &TrimOptions,
) -> Result<Vec<SweepPoint>, SweepError> {
    if values.is_empty() {
        return Err(SweepError::Empty);
    }
    let mut out = Vec::with_capacity(values.len());
    for &value in values {
        if !value.is_finite() {
            return Err(SweepError::Description { param: param_path.to_string(), value, why: "not a finite value".into() });
        }
        let ac = build_with(text, source_name, base_overrides, param_path, value, ActuatorMode::External)?;
        out.push(SweepPoint { value, outcome: stability_point(&ac, condition, env, options) });
    }
    Ok(out)
}

/// The reference power of a sweep: the total power at the value 0 if it was swept and
/// trimmed, else at the first value, W (the P/P_ref of the paper's Figure 18).
pub fn reference_power(points: &[SweepPoint]) -> Option<f64> {
    reference(points).and_then(|p| p.outcome.as_ref().ok()).map(|s| s.total_power_w)
}

/// The swept value of [`reference_power`]: 0 if it was swept, else the first value.
pub fn reference_value(points: &[SweepPoint]) -> Option<f64> {
    reference(points).map(|p| p.value)
}

fn reference(points: &[SweepPoint]) -> Option<&SweepPoint> {
    points.iter().find(|p| p.value == 0.0).or(points.first())
}

/// The root locus of a sweep (the paper's Figure 18): the eigenvalues (Re, Im) of each
/// trimmed value, named `<param> = <value>`.
pub fn root_locus(points: &[SweepPoint], param: &str) -> Vec<(String, Vec<(f64, f64)>)> {
    let name = |v: f64| format!("{param} = {}", crate::text::num(v, 4));
    points.iter().filter_map(|p| p.outcome.as_ref().ok().map(|s| (name(p.value), s.eigenvalues()))).collect()
}

/// The relative power change ΔP/P0 (%) against the swept value where it trims, P0 the
/// [`reference_power`] (the paper's Figure 17: the hover power's increase with the cant
/// over the uncanted aircraft's). Empty when the reference does not trim.
pub fn power_change_curve(points: &[SweepPoint]) -> Vec<(f64, f64)> {
    let Some(p0) = reference_power(points) else { return Vec::new() };
    points.iter().filter_map(|p| p.outcome.as_ref().ok().map(|s| (p.value, 100.0 * (s.total_power_w / p0 - 1.0)))).collect()
}

/// One eigenmode, as a sweep reports it.
#[derive(Clone, Debug, Serialize)]
pub struct ModeReport {
    /// Real part of the eigenvalue, 1/s.
    pub eigenvalue_re: f64,
    /// Imaginary part, rad/s.
    pub eigenvalue_im: f64,
    /// The mode's name (e.g. `phugoid`, `roll subsidence`).
    pub label: String,
    /// Damping ratio ζ.
    pub damping_ratio: f64,
    /// Natural frequency ωn, rad/s.
    pub natural_frequency_rad_s: f64,
}

/// One value of a sweep; serializes as the `points` entries of `vtol sweep --json`.
#[derive(Clone, Debug, Serialize)]
pub struct SweepPointReport {
    /// The swept parameter's value, in its file unit.
    pub value: f64,
    /// Whether the aircraft trims at it.
    pub trimmed: bool,
    #[serde(flatten)]
    /// The trimmed point, when trimmed (its fields flattened into the point).
    pub result: Option<StabilityReport>,
    /// Why the value did not trim.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
}

/// The trimmed point of a sweep value.
#[derive(Clone, Debug, Serialize)]
pub struct StabilityReport {
    /// Total shaft power, W.
    pub total_power_w: f64,
    /// Over [`reference_power`].
    pub power_ratio: Option<f64>,
    /// Pitch attitude, deg.
    pub pitch_deg: f64,
    /// Roll attitude, deg.
    pub roll_deg: f64,
    /// Number of eigenvalues of the linearised model.
    pub eigenvalue_count: usize,
    /// The eigenmodes.
    pub modes: Vec<ModeReport>,
}

impl StabilityPoint {
    /// Every eigenvalue as (Re, Im), complex pairs as both conjugates: a root-locus point set.
    pub fn eigenvalues(&self) -> Vec<(f64, f64)> {
        let mut out = Vec::with_capacity(self.eigenvalue_count);
        for m in &self.modes {
            out.push((m.eigenvalue_re, m.eigenvalue_im));
            if m.eigenvalue_im > 0.0 {
                out.push((m.eigenvalue_re, -m.eigenvalue_im));
            }
        }
        out
    }
}

impl SweepPoint {
    /// This point, its power over `reference_w` ([`reference_power`]).
    pub fn report(&self, reference_w: Option<f64>) -> SweepPointReport {
        let result = self.outcome.as_ref().ok().map(|s| StabilityReport {
            total_power_w: s.total_power_w,
            power_ratio: reference_w.map(|p0| s.total_power_w / p0),
            pitch_deg: s.trim.pitch_rad.to_degrees(),
            roll_deg: s.trim.roll_rad.to_degrees(),
            eigenvalue_count: s.eigenvalue_count,
            modes: s
                .modes
                .iter()
                .map(|m| ModeReport {
                    eigenvalue_re: m.eigenvalue_re,
                    eigenvalue_im: m.eigenvalue_im,
                    label: m.label.clone(),
                    damping_ratio: m.damping_ratio,
                    natural_frequency_rad_s: m.natural_frequency_rad_s,
                })
                .collect(),
        });
        SweepPointReport { value: self.value, trimmed: result.is_some(), result, error: self.outcome.as_ref().err().cloned() }
    }
}

#[cfg(test)]
mod tests {
    use super::parse_range;

    #[test]
    fn ranges() {
        let (p, v) = parse_range("lift_rotors.cant_deg=-10:10:5").unwrap();
        assert_eq!(p, "lift_rotors.cant_deg");
        assert_eq!(v, vec![-10.0, -5.0, 0.0, 5.0, 10.0]);
        assert_eq!(parse_range("a=0:1:0.1").unwrap().1.len(), 11);
        assert_eq!(parse_range("a=3").unwrap().1, vec![3.0]);
        for bad in ["a", "=1:2:1", "a=1:0:1", "a=0:1:0", "a=0:1", "a=x:1:1", "a=0:1e9:1e-9"] {
            assert!(parse_range(bad).is_err(), "{bad}");
        }
    }
}
