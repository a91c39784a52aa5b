//! `[schedule]` of a session file: the airspeeds of the grid and the interpolation between
//! them, and their checks (alone and against the aircraft's envelope).

use serde::{Deserialize, Serialize};
use vtol_dynamics::description::EffectorKind;
use vtol_dynamics::model::Aircraft;

use crate::error::ControlError;

/// Most points of a grid (each costs a trim and two designs at start).
pub const MAX_POINTS: usize = 64;

/// How scheduled quantities are found between grid points.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Interpolation {
    /// Linear in airspeed between the two neighbouring points, the end points held
    /// outside the grid (module doc of [`crate::schedule`]).
    #[default]
    Linear,
}

/// `[schedule]` of a session file.
///
/// ```toml
/// [schedule]
/// airspeeds_m_s = [0, 10, 20, 30, 40]   # strictly increasing, within the envelope
/// interpolation = "linear"              # the default and only one
/// # optional: allocation weight factors per grid point (multiplying `[allocation]
/// # effector_weight`), interpolated geometrically between points: parks the lift rotors
/// effector_weights = { lift_1 = [1, 1, 1, 100, 10000] }
/// # optional: a conversion corridor, the tilt of named tilt effectors at each grid point
/// # (deg from the hover position), held there by the trims and the allocation
/// tilt_deg = { tilt_1 = [0, 30, 60, 90, 90] }
/// ```
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ScheduleOptions {
    /// Airspeeds of the grid, m/s: at least two, finite, ≥ 0, strictly increasing.
    pub airspeeds_m_s: Vec<f64>,
    /// Interpolation between grid points.
    #[serde(default)]
    pub interpolation: Interpolation,
    /// Allocation weight factors of named effectors at each grid point (one per airspeed,
    /// finite, > 0), multiplying `[allocation] effector_weight`; an effector not named keeps
    /// its weight at every point. Between points the weight is interpolated geometrically
    /// (linear in its logarithm: a factor of 10000 is passed through by decades, not
    /// halved at once). Empty: the allocation weights are not scheduled.
    #[serde(default, skip_serializing_if = "std::collections::BTreeMap::is_empty")]
    pub effector_weights: std::collections::BTreeMap<String, Vec<f64>>,
    /// The conversion corridor: the angle of named tilt effectors at each grid point (one
    /// per airspeed, deg, finite, within the effector's limits), tilt = f(V). Each point is
    /// trimmed with these tilts held, and the allocation does not move them: the schedule
    /// commands them, interpolated linearly on airspeed (`schedule/corridor.rs`). Empty: every
    /// effector is trimmed and allocated as before.
    #[serde(default, skip_serializing_if = "std::collections::BTreeMap::is_empty")]
    pub tilt_deg: std::collections::BTreeMap<String, Vec<f64>>,
    /// The speed axis's share flown by the body-x force at each grid point (one per
    /// airspeed, 0 to 1; the rest by the pitch attitude), interpolated linearly. A
    /// tilt-rotor's tilted rotors push from low speed, where pitching the nose down to
    /// accelerate would unload its wing. Empty: the FCS's share by airspeed, made for the
    /// Lift+Cruise's pusher (`fcs::wingborne::pusher_share`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub speed_force_share: Vec<f64>,
}

impl ScheduleOptions {
    /// Checks what needs no aircraft; the error names the key. The session file calls it
    /// at load time.
    pub fn check(&self) -> Result<(), (&'static str, String)> {
        let v = &self.airspeeds_m_s;
        if v.len() < 2 || v.len() > MAX_POINTS {
            return Err(("airspeeds_m_s", format!("{} points: give 2 to {MAX_POINTS} airspeeds", v.len())));
        }
        if let Some(bad) = v.iter().find(|s| !(s.is_finite() && **s >= 0.0)) {
            return Err(("airspeeds_m_s", format!("{bad} m/s: every airspeed must be finite and >= 0")));
        }
        if let Some(w) = v.windows(2).find(|w| w[1] <= w[0]) {
            return Err(("airspeeds_m_s", format!("{} m/s after {} m/s: the airspeeds must be strictly increasing", w[1], w[0])));
        }
        for (name, w) in &self.effector_weights {
            if w.len() != v.len() {
                return Err(("effector_weights", format!("{name}: {} factors for {} airspeeds (one per grid point)", w.len(), v.len())));
            }
            if let Some(bad) = w.iter().find(|x| !(x.is_finite() && **x > 0.0)) {
                return Err(("effector_weights", format!("{name}: {bad}: every factor must be finite and > 0")));
            }
        }
        let s = &self.speed_force_share;
        if !s.is_empty() && s.len() != v.len() {
            return Err(("speed_force_share", format!("{} shares for {} airspeeds (one per grid point)", s.len(), v.len())));
        }
        if let Some(bad) = s.iter().find(|x| !(0.0..=1.0).contains(*x)) {
            return Err(("speed_force_share", format!("{bad}: every share must be 0 to 1")));
        }
        for (name, t) in &self.tilt_deg {
            if t.len() != v.len() {
                return Err(("tilt_deg", format!("{name}: {} angles for {} airspeeds (one per grid point)", t.len(), v.len())));
            }
            if let Some(bad) = t.iter().find(|x| !x.is_finite()) {
                return Err(("tilt_deg", format!("{name}: {bad}: every angle must be finite")));
            }
        }
        Ok(())
    }

    /// [`ScheduleOptions::check`] and every airspeed within the aircraft's envelope
    /// (`[envelope] min_speed_m_s` to the largest speed). Whether each point trims is
    /// checked when the grid is trimmed ([`super::TrimGrid::new`]).
    pub fn validate(&self, ac: &Aircraft) -> Result<(), ControlError> {
        let bad = |why: String| ControlError::Design { what: "schedule".into(), why };
        self.check().map_err(|(key, why)| bad(format!("{key}: {why}")))?;
        let env = &ac.description.envelope;
        let (lo, hi) = (env.min_speed_m_s, env.max_speed());
        if let Some(s) = self.airspeeds_m_s.iter().find(|s| **s < lo || **s > hi) {
            return Err(bad(format!("airspeeds_m_s: {s} m/s is outside the aircraft's envelope [{lo}, {hi}] m/s")));
        }
        if let Some(name) = self.effector_weights.keys().find(|n| ac.effector_index(n).is_none()) {
            return Err(bad(format!("effector_weights: no effector `{name}`")));
        }
        for (name, t) in &self.tilt_deg {
            let Some(e) = ac.effector_index(name).map(|j| &ac.effectors[j]) else {
                return Err(bad(format!("tilt_deg: no effector `{name}`")));
            };
            if e.kind != EffectorKind::Tilt {
                return Err(bad(format!("tilt_deg: `{name}` is not a tilt effector")));
            }
            let (lo, hi) = (e.min.to_degrees(), e.max.to_degrees());
            if let Some(a) = t.iter().find(|a| a.to_radians() < e.min - 1e-12 || a.to_radians() > e.max + 1e-12) {
                return Err(bad(format!("tilt_deg: {name} = {a} deg is outside its limits [{lo:.6}, {hi:.6}] deg")));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn with(v: &[f64]) -> ScheduleOptions {
        ScheduleOptions {
            airspeeds_m_s: v.to_vec(),
            interpolation: Interpolation::Linear,
            effector_weights: Default::default(),
            tilt_deg: Default::default(),
            speed_force_share: Vec::new(),
        }
    }

    #[test]
    fn check_refuses_unsorted_non_finite_and_short_grids() {
        assert!(with(&[0.0, 10.0, 20.0]).check().is_ok());
        let cases: [(&[f64], &str); 5] = [
            (&[10.0], "1 points"),
            (&[0.0, 20.0, 10.0], "10 m/s after 20 m/s"),
            (&[0.0, 0.0], "strictly increasing"),
            (&[0.0, f64::NAN], "finite"),
            (&[-5.0, 10.0], "-5 m/s"),
        ];
        for (v, needle) in cases {
            let (key, why) = with(v).check().unwrap_err();
            assert_eq!(key, "airspeeds_m_s");
            assert!(why.contains(needle), "{v:?}: {why}");
        }
        let parsed: ScheduleOptions = toml::from_str("airspeeds_m_s = [0, 10.5]\ninterpolation = \"linear\"\n").unwrap();
        assert_eq!(parsed.airspeeds_m_s, [0.0, 10.5]);
        assert!(toml::from_str::<ScheduleOptions>("airspeeds_m_s = [0, 1]\ninterpolation = \"cubic\"\n").is_err());
        assert!(toml::from_str::<ScheduleOptions>("airspeed = [0, 1]\n").is_err());
        let weighted: ScheduleOptions = toml::from_str("airspeeds_m_s = [0, 10]\neffector_weights = { lift_1 = [1, 1e4] }\n").unwrap();
        assert!(weighted.check().is_ok());
        for (text, needle) in [("[1]", "1 factors for 2 airspeeds"), ("[1, 0]", "0: every factor")] {
            let o: ScheduleOptions =
                toml::from_str(&format!("airspeeds_m_s = [0, 10]\neffector_weights = {{ lift_1 = {text} }}\n")).unwrap();
            let (key, why) = o.check().unwrap_err();
            assert!(key == "effector_weights" && why.contains(needle), "{why}");
        }
    }

    #[test]
    fn the_corridor_and_the_force_share_are_checked_point_by_point() {
        let ac = crate::aircraft::example("tandem_tilt.toml", vtol_dynamics::model::ActuatorMode::External).aircraft;
        let with_tilt = |name: &str, t: &[f64]| {
            let mut o = with(&[0.0, 24.0]);
            o.tilt_deg.insert(name.into(), t.to_vec());
            o
        };
        assert!(with_tilt("tilt_1", &[0.0, 90.0]).validate(&ac).is_ok());
        for (o, needle) in [
            (with_tilt("tilt_1", &[0.0]), "1 angles for 2 airspeeds"),
            (with_tilt("tilt_1", &[0.0, f64::NAN]), "finite"),
            (with_tilt("tilt_1", &[0.0, 100.0]), "tilt_1 = 100 deg is outside its limits [0.000000, 95.000000] deg"),
            (with_tilt("lift_1", &[0.0, 90.0]), "`lift_1` is not a tilt effector"),
            (with_tilt("tilt_9", &[0.0, 90.0]), "no effector `tilt_9`"),
        ] {
            let e = o.validate(&ac).unwrap_err().to_string();
            assert!(e.contains(needle), "{e}");
        }
        let mut o = with(&[0.0, 24.0]);
        o.speed_force_share = vec![0.0, 1.0];
        assert!(o.check().is_ok());
        for (share, needle) in [(vec![1.0], "1 shares for 2 airspeeds"), (vec![0.0, 1.5], "1.5: every share must be 0 to 1")] {
            o.speed_force_share = share;
            let (key, why) = o.check().unwrap_err();
            assert!(key == "speed_force_share" && why.contains(needle), "{why}");
        }
    }

    #[test]
    fn validate_refuses_airspeeds_outside_the_envelope() {
        let ac = crate::aircraft::example("lift_cruise.toml", vtol_dynamics::model::ActuatorMode::External).aircraft;
        assert!(with(&[0.0, 40.0]).validate(&ac).is_ok());
        let e = with(&[0.0, 100.0]).validate(&ac).unwrap_err().to_string();
        assert!(e.contains("100 m/s is outside the aircraft's envelope [0, 67] m/s"), "{e}");
        let mut o = with(&[0.0, 40.0]);
        o.effector_weights.insert("lift_99".into(), vec![1.0, 2.0]);
        assert!(o.validate(&ac).unwrap_err().to_string().contains("no effector `lift_99`"));
    }
}
