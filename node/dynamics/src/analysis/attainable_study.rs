//! One attainable-set study as `vtol attainable` draws it: the set of the aircraft as given,
//! the baseline its authority is normalised by (the paper's Figure 23), and overlays of other
//! configurations on the same axes (several cants on one plot, Figures 21-22), each the
//! attainable set at the same trim condition.

use super::attainable::{axis_index, normalised, AttainableError, AttainableSet, Face};
use super::sweep::{parse_range, SweepError};

/// The sets of one study.
#[derive(Clone, Debug)]
pub struct Study {
    /// The aircraft as given.
    pub set: AttainableSet,
    /// The baseline of the normalised authority (the set itself when none is given).
    pub baseline: AttainableSet,
    /// Other configurations, each with the override that makes it.
    pub overlays: Vec<(String, AttainableSet)>,
}

/// A named curve of points.
pub type Curve = (String, Vec<(f64, f64)>);

impl Study {
    /// The study from `of(extra)`, the set of the aircraft with the overrides `extra` applied
    /// after its own: none (as given), `baseline` all together, and each of `overlays` alone,
    /// a range `PATH=FROM:TO:STEP` among them standing for one overlay per value (a cant
    /// sweep for Figure 23's bars: `lift_rotors.cant_deg=-10:-2:2`), see [`expand_overlays`].
    pub fn compute<E: From<SweepError>>(
        baseline: &[String],
        overlays: &[String],
        of: impl Fn(&[String]) -> Result<AttainableSet, E>,
    ) -> Result<Self, E> {
        let set = of(&[])?;
        let baseline = if baseline.is_empty() { set.clone() } else { of(baseline)? };
        let overlays = expand_overlays(overlays)?;
        let overlays = overlays.iter().map(|o| Ok((o.clone(), of(std::slice::from_ref(o))?))).collect::<Result<_, E>>()?;
        Ok(Study { set, baseline, overlays })
    }

    /// Figure 23's bars: per configuration (the file as given, then each overlay) the
    /// authority per axis over the baseline's ([`normalised`]).
    pub fn bars(&self) -> Vec<(String, [Option<f64>; 6])> {
        let configs = std::iter::once(("as given".to_string(), &self.set)).chain(self.overlays.iter().map(|(o, s)| (o.clone(), s)));
        configs.map(|(name, s)| (name, normalised(s, &self.baseline))).collect()
    }

    /// The 3-D sets on `axes` (the paper's Figure 22): the file's, then each overlay's, as
    /// named faces ([`AttainableSet::faces`]).
    pub fn solids(&self, axes: [usize; 3]) -> Result<Vec<(String, Vec<Face>)>, AttainableError> {
        let configs = std::iter::once(("as given".to_string(), &self.set)).chain(self.overlays.iter().map(|(o, s)| (o.clone(), s)));
        configs.map(|(name, s)| Ok((name, s.faces(axes)?))).collect()
    }

    /// The curves of the projection on axes (`i`, `j`): the nonlinear hull, the linearised
    /// zonogon when asked, each overlay's hull, and last the projected vertices.
    pub fn projection(&self, i: usize, j: usize, linearised: bool) -> Vec<Curve> {
        let mut curves = vec![("nonlinear hull".to_string(), self.set.hull(i, j))];
        if linearised {
            curves.push(("linearised zonogon".into(), self.set.zonogon(i, j)));
        }
        curves.extend(self.overlays.iter().map(|(o, s)| (format!("hull, {o}"), s.hull(i, j))));
        let vertices = self.set.vertices.iter().map(|v| (v[i], v[j])).collect();
        curves.push((format!("{} min/max vertices (nonlinear)", self.set.vertices.len()), vertices));
        curves
    }
}

/// The overlays with every range `PATH=FROM:TO:STEP` ([`parse_range`]) replaced by one
/// `PATH=VALUE` per value, in order; a single `PATH=VALUE` is kept as written.
pub fn expand_overlays(overlays: &[String]) -> Result<Vec<String>, SweepError> {
    let mut out = Vec::new();
    for o in overlays {
        if o.contains(':') {
            let (path, values) = parse_range(o)?;
            // Rounded to 1e-9 so that FROM + k·STEP prints as written (0.3, not 0.30000000000000004).
            out.extend(values.iter().map(|v| format!("{path}={}", (v * 1e9).round() / 1e9)));
        } else {
            out.push(o.clone());
        }
    }
    Ok(out)
}

/// `N` comma-separated axis names ([`axis_index`]) as indices, e.g. `roll,yaw`.
pub fn parse_axes<const N: usize>(spec: &str) -> Result<[usize; N], AttainableError> {
    let axes = spec.split(',').map(axis_index).collect::<Result<Vec<_>, _>>()?;
    axes.try_into().map_err(|_| AttainableError::AxisCount { spec: spec.to_string(), expected: N })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_of_overlays_expand_into_one_per_value() {
        let o = expand_overlays(&["lift_rotors.cant_deg=-10:-2:4".into(), "mass_kg=20".into(), "x=0.1:0.3:0.1".into()]).unwrap();
        assert_eq!(
            o,
            ["lift_rotors.cant_deg=-10", "lift_rotors.cant_deg=-6", "lift_rotors.cant_deg=-2", "mass_kg=20", "x=0.1", "x=0.2", "x=0.3"]
        );
        assert!(expand_overlays(&["a=0:1:0".into()]).is_err());
    }

    #[test]
    fn axes_by_name_and_count() {
        assert_eq!(parse_axes::<2>("roll,yaw").unwrap(), [3, 5]);
        assert_eq!(parse_axes::<3>("u, w ,pitch").unwrap(), [0, 2, 4]);
        assert!(matches!(parse_axes::<2>("roll"), Err(AttainableError::AxisCount { expected: 2, .. })));
        assert!(matches!(parse_axes::<2>("roll,spin"), Err(AttainableError::UnknownAxis(a)) if a == "spin"));
    }
}
