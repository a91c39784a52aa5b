//! Comparison of two `AircraftState` streams, field by field and bit for bit: the recorded
//! stream against its re-simulation (verification), or a what-if run against the baseline
//! re-simulation. The state groups are the `f64` fields of `AircraftState`.

use serde::Serialize;
use vtol_messages::AircraftState;

/// Accessor of one field of the state: its values.
type FieldFn = fn(&AircraftState) -> &[f64];

/// Every `f64` field of `AircraftState`, in declaration order: the state groups.
pub const FIELDS: [(&str, FieldFn); 14] = [
    ("position_ned", |s| &s.position_ned),
    ("velocity_ned", |s| &s.velocity_ned),
    ("velocity_body", |s| &s.velocity_body),
    ("quaternion", |s| &s.quaternion),
    ("euler", |s| &s.euler),
    ("body_rates", |s| &s.body_rates),
    ("acceleration_ned", |s| &s.acceleration_ned),
    ("angular_acceleration_body", |s| &s.angular_acceleration_body),
    ("specific_force_body", |s| &s.specific_force_body),
    ("wind_ned", |s| &s.wind_ned),
    ("airspeed", |s| std::slice::from_ref(&s.airspeed)),
    ("alpha", |s| std::slice::from_ref(&s.alpha)),
    ("beta", |s| std::slice::from_ref(&s.beta)),
    ("altitude", |s| std::slice::from_ref(&s.altitude)),
];

fn component(field: &str, n: usize, i: usize) -> String {
    if n == 1 {
        field.to_string()
    } else {
        format!("{field}[{i}]")
    }
}

/// How one field (state group) differs over the run.
#[derive(Clone, Debug, Default, Serialize)]
pub struct FieldDeviation {
    /// Field name (`position_ned`).
    pub field: String,
    /// Largest absolute deviation over its components and the steps, SI.
    pub max_abs: f64,
    /// Component where it occurred (`position_ned[2]`).
    pub worst_component: String,
    /// Step of it.
    pub worst_step: u64,
    /// Steps where some component differs in its bits.
    pub steps_differing: u64,
    /// Largest absolute deviation of its components at the last state compared, SI.
    pub final_abs: f64,
}

/// A point of divergence.
#[derive(Clone, Debug, Serialize)]
pub struct Divergence {
    /// Step.
    pub step: u64,
    /// Field component (`position_ned[2]`).
    pub field: String,
    /// Value of the reference stream (the recording, or the baseline run).
    pub recorded: f64,
    /// Value of the stream compared with it (the re-simulation, or the what-if run).
    pub recomputed: f64,
}

/// What a comparison found.
#[derive(Clone, Debug, Serialize)]
pub struct Comparison {
    /// States compared.
    pub compared: u64,
    /// Step of the last state compared.
    pub final_step: Option<u64>,
    /// The first component whose bits differ.
    pub first_difference: Option<Divergence>,
    /// The tolerance given, absolute, SI.
    pub tolerance: Option<f64>,
    /// The first deviation beyond the tolerance.
    pub first_exceeding: Option<Divergence>,
    /// Per field, in [`FIELDS`] order.
    pub fields: Vec<FieldDeviation>,
}

impl Comparison {
    /// An empty comparison.
    pub fn new(tolerance: Option<f64>) -> Self {
        let fields = FIELDS.iter().map(|(name, _)| FieldDeviation { field: name.to_string(), ..Default::default() }).collect();
        Comparison { compared: 0, final_step: None, first_difference: None, tolerance, first_exceeding: None, fields }
    }

    /// Compares `candidate` with `reference`, both of `step`.
    pub fn add(&mut self, step: u64, reference: &AircraftState, candidate: &AircraftState) {
        self.compared += 1;
        self.final_step = Some(step);
        for ((name, get), dev) in FIELDS.iter().zip(self.fields.iter_mut()) {
            let (a, b) = (get(reference), get(candidate));
            let mut differs = false;
            dev.final_abs = 0.0;
            for (i, (&r, &c)) in a.iter().zip(b).enumerate() {
                if r.to_bits() == c.to_bits() {
                    continue;
                }
                differs = true;
                // NaN on one side only is an infinite deviation.
                let d = (r - c).abs();
                let d = if d.is_nan() { f64::INFINITY } else { d };
                dev.final_abs = dev.final_abs.max(d);
                let at = || Divergence { step, field: component(name, a.len(), i), recorded: r, recomputed: c };
                if self.first_difference.is_none() {
                    self.first_difference = Some(at());
                }
                if d > dev.max_abs {
                    dev.max_abs = d;
                    dev.worst_component = component(name, a.len(), i);
                    dev.worst_step = step;
                }
                if self.tolerance.is_some_and(|t| d > t) && self.first_exceeding.is_none() {
                    self.first_exceeding = Some(at());
                }
            }
            if differs {
                dev.steps_differing += 1;
            }
        }
    }

    /// Bit for bit the same.
    pub fn identical(&self) -> bool {
        self.first_difference.is_none()
    }

    /// Within the tolerance if one was given, else bit for bit.
    pub fn within(&self) -> bool {
        match self.tolerance {
            Some(_) => self.first_exceeding.is_none(),
            None => self.identical(),
        }
    }

    /// The divergence that decides [`Comparison::within`]: beyond the tolerance, or the
    /// first difference.
    pub fn deciding(&self) -> Option<&Divergence> {
        match self.tolerance {
            Some(_) => self.first_exceeding.as_ref(),
            None => self.first_difference.as_ref(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn differences_are_located_and_measured_per_group() {
        let a = AircraftState::default();
        let mut b = a;
        let mut c = Comparison::new(Some(0.5));
        c.add(0, &a, &b);
        assert!(c.identical() && c.within());
        b.position_ned[2] = -0.25;
        c.add(1, &a, &b);
        assert!(!c.identical() && c.within(), "0.25 is within 0.5");
        b.position_ned[2] = -1.0;
        b.alpha = f64::NAN;
        c.add(2, &a, &b);
        assert!(!c.within());
        let d = c.first_difference.as_ref().unwrap();
        assert_eq!((d.step, d.field.as_str()), (1, "position_ned[2]"));
        assert_eq!(c.first_exceeding.as_ref().unwrap().step, 2);
        let pos = &c.fields[0];
        assert_eq!((pos.max_abs, pos.worst_step, pos.steps_differing, pos.final_abs), (1.0, 2, 2, 1.0));
        let alpha = c.fields.iter().find(|f| f.field == "alpha").unwrap();
        assert_eq!(alpha.max_abs, f64::INFINITY, "NaN against a number");
        assert_eq!(c.compared, 3);
        assert_eq!(c.final_step, Some(2));
    }
}
