//! The trim's control variables, shared by the trim and the optimal-trim analysis: effector
//! values at zero controls (the reference, or fixed values) and the effector change per unit
//! of each control (one column per free effector, or per mixer pilot control).

use nalgebra::DMatrix;

use super::types::{FlightCondition, TrimControls, TrimError, TrimOptions};
use crate::model::Aircraft;

/// Effector map of a trim's controls.
pub(crate) struct ControlMap {
    /// Effector values at zero controls, SI (reference or fixed values, within limits).
    pub base: Vec<f64>,
    /// Each effector's range (max − min), SI.
    pub range: Vec<f64>,
    /// SI effector change per unit of each control (n_effectors × n_controls).
    pub map: DMatrix<f64>,
    /// Name of each control (effector name, or `mode.control`).
    pub names: Vec<String>,
}

/// Every component of the flight condition finite, airspeed not negative.
pub(crate) fn validate_condition(c: &FlightCondition) -> Result<(), TrimError> {
    for (name, v) in [
        ("airspeed", c.airspeed_m_s),
        ("climb angle", c.climb_angle_rad),
        ("sideslip", c.sideslip_rad),
        ("turn rate", c.turn_rate_rad_s),
        ("altitude", c.altitude_m),
    ] {
        if !v.is_finite() {
            return Err(TrimError::NonFinite { what: format!("{name} in the flight condition ({v})") });
        }
    }
    if c.airspeed_m_s < 0.0 {
        return Err(TrimError::Invalid { what: format!("negative airspeed {} m/s", c.airspeed_m_s) });
    }
    Ok(())
}

/// The controls `options` asks for on `ac`, or why there are none.
pub(crate) fn control_map(ac: &Aircraft, options: &TrimOptions) -> Result<ControlMap, TrimError> {
    let n_eff = ac.effectors.len();
    let mut base: Vec<f64> = match &options.reference {
        Some(r) if r.len() != n_eff => {
            return Err(TrimError::Invalid { what: format!("reference has {} values, the aircraft has {n_eff} effectors", r.len()) })
        }
        Some(r) => {
            if let Some(i) = r.iter().position(|v| !v.is_finite()) {
                return Err(TrimError::NonFinite { what: format!("reference value of effector `{}`", ac.effectors[i].name) });
            }
            r.clone()
        }
        None => ac.effectors.iter().map(|e| e.reference).collect(),
    };
    for (b, e) in base.iter_mut().zip(&ac.effectors) {
        *b = e.clamp(*b);
    }
    let mut fixed = vec![false; n_eff];
    for &(i, v) in &options.fixed_effectors {
        if i >= n_eff {
            return Err(TrimError::Invalid { what: format!("fixed effector index {i} (the aircraft has {n_eff})") });
        }
        if !v.is_finite() {
            return Err(TrimError::NonFinite { what: format!("fixed value of effector `{}`", ac.effectors[i].name) });
        }
        fixed[i] = true;
        base[i] = v;
    }
    let range: Vec<f64> = ac.effectors.iter().map(|e| (e.max - e.min).max(0.0)).collect();

    // Controls: columns of the effector map.
    let mut columns: Vec<(String, Vec<f64>)> = Vec::new();
    match &options.controls {
        TrimControls::AllEffectors => {
            for (i, e) in ac.effectors.iter().enumerate() {
                if !fixed[i] && range[i] > 0.0 {
                    let mut col = vec![0.0; n_eff];
                    col[i] = range[i];
                    columns.push((e.name.clone(), col));
                }
            }
        }
        TrimControls::Mixers(modes) => {
            let mixers = &ac.description.mixers;
            for mode in modes {
                let Some(controls) = mixers.get(mode) else {
                    return Err(TrimError::UnknownMixer {
                        mode: mode.clone(),
                        known: mixers.keys().cloned().collect::<Vec<_>>().join(", "),
                    });
                };
                for (control, gains) in controls {
                    let mut col = vec![0.0; n_eff];
                    for (eff_name, gain) in gains {
                        let Some(i) = ac.effector_index(eff_name) else {
                            return Err(TrimError::Invalid { what: format!("mixer {mode}.{control} names unknown effector `{eff_name}`") });
                        };
                        if !fixed[i] {
                            col[i] += ac.effectors[i].to_si(*gain);
                        }
                    }
                    if col.iter().any(|g| *g != 0.0 && g.is_finite()) {
                        columns.push((format!("{mode}.{control}"), col));
                    }
                }
            }
        }
    }
    if columns.is_empty() {
        return Err(TrimError::NoControls);
    }
    let map = DMatrix::from_fn(n_eff, columns.len(), |r, k| columns[k].1[r]);
    let names = columns.into_iter().map(|(n, _)| n).collect();
    Ok(ControlMap { base, range, map, names })
}
