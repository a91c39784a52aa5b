//! `[allocation]` of a session file: the method, the weights and priorities, and their
//! checks (alone and against the aircraft).

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};
use vtol_dynamics::model::Aircraft;

use crate::error::ControlError;

/// Default axis priorities of (Fx, Fy, Fz, L, M, N) for unattainable demands.
pub const DEFAULT_AXIS_PRIORITY: [f64; 6] = [0.01, 0.01, 1.0, 1.0, 1.0, 1.0];

/// How demands become effector values.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum AllocationMethod {
    /// Weighted pseudo-inverse of the effectiveness matrix with redistribution of
    /// saturated effectors.
    #[default]
    PseudoInverse,
    /// The aircraft file's pilot-control mixers (`[mixers.<mixer_mode>]`).
    Mixer,
}

/// `[allocation]` of a session file.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct AllocationOptions {
    /// `pseudo_inverse` (default) or `mixer`.
    pub method: AllocationMethod,
    /// Mixer mode of the aircraft file for `method = "mixer"` (default `hover`).
    pub mixer_mode: String,
    /// Per-effector weight multipliers (name → factor > 0) on the default weight
    /// 1/range² (in Ω² for rotor speeds): 2 makes an effector twice as dear to move.
    pub effector_weight: BTreeMap<String, f64>,
    /// Priorities of (Fx, Fy, Fz, L, M, N) when a demand is unattainable, each axis in
    /// units of its full authority (default 0.01, 0.01, 1, 1, 1, 1: attitude and height
    /// before translation). A `ControlDemand` with non-zero `axis_weight` overrides them.
    pub axis_priority: [f64; 6],
    /// Allocate rotor speeds in Ω² (default true; see [`allocator`](super::allocator)).
    pub rotor_speed_squared: bool,
    /// Lockstep: longest wall-clock wait for the `EffectorStatus` of step k−1 before
    /// allocating step k, s (default 0.5); then the latest status is used and the wait counted.
    pub status_wait_s: f64,
}

impl Default for AllocationOptions {
    fn default() -> Self {
        AllocationOptions {
            method: AllocationMethod::PseudoInverse,
            mixer_mode: "hover".into(),
            effector_weight: BTreeMap::new(),
            axis_priority: DEFAULT_AXIS_PRIORITY,
            rotor_speed_squared: true,
            status_wait_s: 0.5,
        }
    }
}

impl AllocationOptions {
    /// Checks what needs no aircraft (priorities, wait, weights' values); the error names
    /// the key. The session file calls it at load time.
    pub fn check(&self) -> Result<(), (&'static str, String)> {
        for (name, w) in &self.effector_weight {
            if !(w.is_finite() && *w > 0.0) {
                return Err(("effector_weight", format!("{name} = {w}: must be finite and > 0")));
            }
        }
        if self.axis_priority.iter().any(|p| !(p.is_finite() && *p >= 0.0)) || self.axis_priority.iter().all(|p| *p == 0.0) {
            return Err(("axis_priority", format!("{:?}: finite, >= 0, not all 0", self.axis_priority)));
        }
        if !(self.status_wait_s.is_finite() && (0.0..=60.0).contains(&self.status_wait_s)) {
            return Err(("status_wait_s", format!("{} must be 0 to 60 s", self.status_wait_s)));
        }
        if self.mixer_mode.is_empty() {
            return Err(("mixer_mode", "must name a mixer mode of the aircraft file".into()));
        }
        Ok(())
    }

    /// [`AllocationOptions::check`] and the checks against the aircraft (weights name
    /// existing effectors; the mixer mode exists when the method is `mixer`).
    pub fn validate(&self, ac: &Aircraft) -> Result<(), ControlError> {
        let bad = |why: String| ControlError::Design { what: "allocation options".into(), why };
        self.check().map_err(|(key, why)| bad(format!("{key}: {why}")))?;
        for name in self.effector_weight.keys() {
            if ac.effector_index(name).is_none() {
                return Err(bad(format!("effector_weight: no effector `{name}`")));
            }
        }
        if self.method == AllocationMethod::Mixer && !ac.description.mixers.contains_key(&self.mixer_mode) {
            let known: Vec<&str> = ac.description.mixers.keys().map(String::as_str).collect();
            return Err(bad(format!("mixer_mode `{}` is not in the aircraft file (it has: {})", self.mixer_mode, known.join(", "))));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn options_check_names_the_key() {
        let mut o = AllocationOptions::default();
        assert!(o.check().is_ok());
        o.axis_priority = [0.0; 6];
        assert_eq!(o.check().unwrap_err().0, "axis_priority");
        o = AllocationOptions::default();
        o.status_wait_s = f64::NAN;
        assert_eq!(o.check().unwrap_err().0, "status_wait_s");
        let parsed: AllocationOptions = toml::from_str("method = \"mixer\"\nmixer_mode = \"hover\"\n").unwrap();
        assert_eq!(parsed.method, AllocationMethod::Mixer);
        assert!(toml::from_str::<AllocationOptions>("methd = \"mixer\"").is_err());
    }
}
