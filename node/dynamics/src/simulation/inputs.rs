//! Input histories of an open-loop response (paper section 8, "OLR"): base commands (usually
//! a trim solution) changed by [`InputProfile`]s (steps, ramps, time tables), evaluated at
//! the start of each step and held over it (zero-order hold).

use super::error::SimulationError;
use crate::model::Aircraft;

/// One input change. Profiles combine: a [`InputProfile::Table`] replaces the base inputs
/// while it is given (the last one listed wins), steps and ramps add their deltas on top.
#[derive(Clone, Debug, PartialEq)]
pub enum InputProfile {
    /// Keep the base inputs (the default when no profile is given).
    Hold,
    /// `effector` changes by `delta_si` at `time_s` and stays there.
    Step {
        /// Effector index.
        effector: usize,
        /// When, s.
        time_s: f64,
        /// Change, SI.
        delta_si: f64,
    },
    /// `effector` changes linearly by `delta_si` from `start_s` to `end_s`, then holds.
    Ramp {
        /// Effector index.
        effector: usize,
        /// Start of the ramp, s.
        start_s: f64,
        /// End of the ramp, s (not before `start_s`).
        end_s: f64,
        /// Change at the end, SI.
        delta_si: f64,
    },
    /// Absolute values of every effector (SI, effector order) at increasing times,
    /// interpolated linearly, held before the first and after the last time.
    Table {
        /// Times, s, strictly increasing.
        times_s: Vec<f64>,
        /// One row of every effector's value per time, SI.
        values_si: Vec<Vec<f64>>,
    },
}

/// The commands of an open-loop run over time: `base_si` changed by `profiles`.
#[derive(Clone, Debug, PartialEq)]
pub struct InputSchedule {
    /// Inputs before any profile (SI, effector order), usually a trim solution.
    pub base_si: Vec<f64>,
    /// The changes, applied in order (see [`InputProfile`]).
    pub profiles: Vec<InputProfile>,
}

/// Why a `--step` or `--ramp` specification (`EFFECTOR=DELTA@TIME`, `EFFECTOR=DELTA@T0..T1`)
/// was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ProfileSpecError {
    /// Not of the form.
    #[error("`{spec}`: expected {form}")]
    Form {
        /// The specification.
        spec: String,
        /// The expected form.
        form: &'static str,
    },
    /// No effector of that name.
    #[error("`{spec}`: no effector `{name}` (the aircraft has: {known})")]
    UnknownEffector {
        /// The specification.
        spec: String,
        /// The name given.
        name: String,
        /// The aircraft's effector names, comma-separated.
        known: String,
    },
    /// A field is not a number.
    #[error("{spec}: the {what} `{text}` is not a number")]
    Number {
        /// The specification.
        spec: String,
        /// Which field.
        what: String,
        /// Its text.
        text: String,
    },
    /// A field is not finite.
    #[error("{spec}: the {what} must be finite")]
    NotFinite {
        /// The specification.
        spec: String,
        /// Which field.
        what: String,
    },
    /// A ramp that ends before it starts.
    #[error("{spec}: the ramp ends ({end_s} s) before it starts ({start_s} s)")]
    Backwards {
        /// The specification.
        spec: String,
        /// Start, s.
        start_s: f64,
        /// End, s.
        end_s: f64,
    },
}

impl InputProfile {
    /// `EFFECTOR=DELTA@TIME`, DELTA in the effector's file unit: a [`InputProfile::Step`].
    pub fn parse_step(ac: &Aircraft, spec: &str) -> Result<Self, ProfileSpecError> {
        let (effector, delta_si, at) = split_change(ac, spec, "EFFECTOR=DELTA@TIME")?;
        Ok(Self::Step { effector, time_s: number(at, spec, "time")?, delta_si })
    }

    /// `EFFECTOR=DELTA@T0..T1`, DELTA in the effector's file unit: a [`InputProfile::Ramp`].
    pub fn parse_ramp(ac: &Aircraft, spec: &str) -> Result<Self, ProfileSpecError> {
        const FORM: &str = "EFFECTOR=DELTA@T0..T1 (e.g. motor_1=200@1..3)";
        let (effector, delta_si, at) = split_change(ac, spec, FORM)?;
        let (t0, t1) = at.split_once("..").ok_or_else(|| ProfileSpecError::Form { spec: spec.into(), form: FORM })?;
        let (start_s, end_s) = (number(t0, spec, "start time")?, number(t1, spec, "end time")?);
        if end_s < start_s {
            return Err(ProfileSpecError::Backwards { spec: spec.into(), start_s, end_s });
        }
        Ok(Self::Ramp { effector, start_s, end_s, delta_si })
    }
}

fn number(s: &str, spec: &str, what: &str) -> Result<f64, ProfileSpecError> {
    let text = s.trim();
    let v: f64 = text.parse().map_err(|_| ProfileSpecError::Number { spec: spec.into(), what: what.into(), text: text.into() })?;
    if !v.is_finite() {
        return Err(ProfileSpecError::NotFinite { spec: spec.into(), what: what.into() });
    }
    Ok(v)
}

/// `N,E,D`: a steady wind, the NED components of the air mass's velocity, m/s.
pub fn parse_wind_ned(spec: &str) -> Result<glam::DVec3, ProfileSpecError> {
    let parts: Vec<&str> = spec.split(',').collect();
    let [n, e, d] = parts.as_slice() else {
        return Err(ProfileSpecError::Form { spec: spec.into(), form: "three numbers N,E,D in m/s" });
    };
    Ok(glam::DVec3::new(number(n, spec, "north component")?, number(e, spec, "east component")?, number(d, spec, "down component")?))
}

/// `EFFECTOR=DELTA@REST` → (effector index, SI delta, REST).
fn split_change<'a>(ac: &Aircraft, spec: &'a str, form: &'static str) -> Result<(usize, f64, &'a str), ProfileSpecError> {
    let bad_form = || ProfileSpecError::Form { spec: spec.into(), form };
    let (name, rest) = spec.split_once('=').ok_or_else(bad_form)?;
    let (delta, at) = rest.split_once('@').ok_or_else(bad_form)?;
    let name = name.trim();
    let Some(i) = ac.effector_index(name) else {
        let known = ac.effectors.iter().map(|e| e.name.as_str()).collect::<Vec<_>>().join(", ");
        return Err(ProfileSpecError::UnknownEffector { spec: spec.into(), name: name.into(), known });
    };
    let e = &ac.effectors[i];
    Ok((i, e.to_si(number(delta, spec, &format!("delta ({})", e.unit))?), at))
}

impl InputSchedule {
    /// The base inputs held, no profile.
    pub fn hold(base_si: Vec<f64>) -> Self {
        Self { base_si, profiles: Vec::new() }
    }

    /// The commanded inputs at time `t` (SI) of a run with step `dt_s`, written into `out`.
    pub fn at(&self, t: f64, dt_s: f64, out: &mut [f64]) {
        out.copy_from_slice(&self.base_si);
        // A little slack so a change at t = k·dt is seen at step k despite round-off.
        let reached = |at: f64| t + 1e-9 * dt_s.abs() >= at;
        for p in &self.profiles {
            if let InputProfile::Table { times_s, values_si } = p {
                table_at(times_s, values_si, t, out);
            }
        }
        for p in &self.profiles {
            match *p {
                InputProfile::Step { effector, time_s, delta_si } if reached(time_s) => {
                    out[effector] += delta_si;
                }
                InputProfile::Ramp { effector, start_s, end_s, delta_si } if reached(start_s) => {
                    let f = if end_s > start_s && !reached(end_s) { ((t - start_s) / (end_s - start_s)).clamp(0.0, 1.0) } else { 1.0 };
                    out[effector] += f * delta_si;
                }
                _ => {}
            }
        }
    }

    /// The schedule against the aircraft: lengths, effector indices, finite values, times
    /// in order; so that [`InputSchedule::at`] cannot index out of range.
    pub fn check(&self, ac: &Aircraft) -> Result<(), SimulationError> {
        let n = ac.n_effectors();
        if self.base_si.len() != n {
            return Err(SimulationError::Length { what: "the base inputs", got: self.base_si.len(), expected: n });
        }
        if let Some(i) = self.base_si.iter().position(|v| !v.is_finite()) {
            return Err(SimulationError::Profile { index: 0, why: format!("the base input of `{}` is not finite", ac.effectors[i].name) });
        }
        for (index, p) in self.profiles.iter().enumerate() {
            check_profile(p, n).map_err(|why| SimulationError::Profile { index, why })?;
        }
        Ok(())
    }
}

fn check_profile(p: &InputProfile, n: usize) -> Result<(), String> {
    let effector_ok = |e: usize| if e < n { Ok(()) } else { Err(format!("effector index {e} out of range (the aircraft has {n})")) };
    match p {
        InputProfile::Hold => {}
        InputProfile::Step { effector, time_s, delta_si } => {
            effector_ok(*effector)?;
            if !time_s.is_finite() || !delta_si.is_finite() {
                return Err("step time and size must be finite".into());
            }
        }
        InputProfile::Ramp { effector, start_s, end_s, delta_si } => {
            effector_ok(*effector)?;
            if !(start_s.is_finite() && end_s.is_finite() && delta_si.is_finite()) {
                return Err("ramp times and size must be finite".into());
            }
            if end_s < start_s {
                return Err(format!("the ramp ends ({end_s} s) before it starts ({start_s} s)"));
            }
        }
        InputProfile::Table { times_s, values_si } => {
            if times_s.is_empty() || times_s.len() != values_si.len() {
                return Err(format!("a table needs one row of values per time ({} times, {} rows)", times_s.len(), values_si.len()));
            }
            if let Some(i) = times_s.iter().position(|t| !t.is_finite()) {
                return Err(format!("table time {} is not finite (row {})", times_s[i], i + 1));
            }
            if let Some(i) = times_s.windows(2).position(|w| w[1] <= w[0]) {
                return Err(format!("table times must increase strictly (row {})", i + 2));
            }
            if let Some(i) = values_si.iter().position(|r| r.len() != n || r.iter().any(|v| !v.is_finite())) {
                return Err(format!("table row {} needs {n} finite values", i + 1));
            }
        }
    }
    Ok(())
}

fn table_at(times: &[f64], values: &[Vec<f64>], t: f64, out: &mut [f64]) {
    let Some(last) = times.len().checked_sub(1) else { return };
    let row = |i: usize, f: f64, out: &mut [f64]| {
        for (k, o) in out.iter_mut().enumerate() {
            let a = values[i][k];
            *o = if f == 0.0 { a } else { a + f * (values[i + 1][k] - a) };
        }
    };
    if t <= times[0] {
        row(0, 0.0, out);
    } else if t >= times[last] {
        row(last, 0.0, out);
    } else {
        let i = times.partition_point(|&x| x <= t) - 1;
        row(i, (t - times[i]) / (times[i + 1] - times[i]), out);
    }
}
