//! The conversion corridor of a tilting aircraft (`[schedule] tilt_deg`): the tilt held at
//! a set angle at each airspeed of the grid, tilt = f(V), and the trims along it.
//!
//! # Why a corridor
//! Left free, the tilts are trim unknowns like every other effector, and the
//! over-actuated trim (minimum effector deviation from the file's references,
//! [`vtol_dynamics::trim`]) of the 21-effector tandem tilt-rotor jumps from one airspeed to
//! the next: the tilts between 31° and 90°, the front and rear tip rotors unequal, some at
//! their limits, 11° of pitch at 6 m/s. A conversion corridor (the band of tilt against
//! airspeed in which a tilt-rotor converts: e.g. the XV-15's, Maisel, Giulianetti & Dugan,
//! *The History of the XV-15 Tilt Rotor Research Aircraft*, NASA SP-2000-4517, Fig. 37)
//! is how a tilt-rotor is flown: the tilt follows the airspeed and the pilot or the FCS
//! flies the rest. So the schedule stays one-dimensional in airspeed, and the tilt is
//! commanded by it, not allocated (the effectiveness of a tilt is the thrust of its rotor,
//! which changes by two orders of magnitude along the corridor).
//!
//! # The trims along it
//! Each point is trimmed with the corridor's tilts held, for the minimum deviation from a
//! reference that moves along the corridor (continuation):
//! 1. the first point from the trim of the file's `hover` mixer (every rotor on the pilot's
//!    collective: the load shared as the pilot shares it; the file's references without
//!    such a mixer). Referenced to the file's 0 rpm, the minimum-norm hover trim puts the
//!    weight on the rotors with the largest thrust per rpm (the wing-tip rotors, at their
//!    limit), since Σ(Ω/range)² at a given Σ k·Ω² is least on the largest k;
//! 2. every next point from the previous point's trim, started there, except the rotors on
//!    no tilting hinge (the lift rotors), whose reference is their first-point speed times
//!    cos τ̄, τ̄ the mean corridor tilt of the point (0 = thrust up): they are unloaded as
//!    the tilting rotors turn forward and the wing takes the weight, and stopped where the
//!    rotors are forward (then parked by `effector_weights`, as the Lift+Cruise's in
//!    cruise). Referenced to their previous speed they keep turning at cruise, carrying the
//!    weight the wing should, at twice the power.
//!
//! Pitch is a trim unknown; on the tandem tilt-rotor's corridor it stays within 10°
//! (`the_corridors_trims_are_smooth_and_inside_the_limits`, `schedule/tests.rs`).

use vtol_dynamics::dynamics::Environment;
use vtol_dynamics::model::{Aircraft, ElementModel, Link};
use vtol_dynamics::trim::{trim, trim_from, FlightCondition, TrimControls, TrimOptions, TrimResult};

use super::options::ScheduleOptions;
use crate::error::ControlError;

/// The allocation weight factor of a held tilt (on `[allocation] effector_weight`): its
/// allocation variable is then 10¹² times dearer than a free one's, so the allocator leaves
/// it at the scheduled trim value (to round-off).
pub const HELD_WEIGHT: f64 = 1e12;

/// The corridor of a schedule: the held tilts and the rotors on no tilting hinge.
#[derive(Clone, Debug)]
pub(super) struct Corridor {
    /// (effector index, SI angle at each grid point).
    held: Vec<(usize, Vec<f64>)>,
    /// Rotor-speed effectors of rotors below none of the held hinges.
    fixed_rotors: Vec<usize>,
}

impl Corridor {
    /// The corridor of validated `options` (None without `tilt_deg`).
    pub fn new(ac: &Aircraft, options: &ScheduleOptions) -> Option<Corridor> {
        if options.tilt_deg.is_empty() {
            return None;
        }
        let held: Vec<(usize, Vec<f64>)> = options
            .tilt_deg
            .iter()
            .filter_map(|(name, t)| Some((ac.effector_index(name)?, t.iter().map(|a| a.to_radians()).collect())))
            .collect();
        let tilts = |mut e: usize| loop {
            if let Link::Rotation { effector, .. } = ac.elements[e].link {
                if held.iter().any(|(j, _)| *j == effector) {
                    return true;
                }
            }
            match ac.elements[e].parent {
                Some(p) => e = p,
                None => return false,
            }
        };
        let fixed_rotors = ac
            .rotors
            .iter()
            .filter_map(|&e| match &ac.elements[e].model {
                ElementModel::Rotor(b) if !tilts(e) => b.speed,
                _ => None,
            })
            .collect();
        Some(Corridor { held, fixed_rotors })
    }

    /// The held effectors.
    pub fn held(&self) -> Vec<usize> {
        self.held.iter().map(|(j, _)| *j).collect()
    }

    /// The trims at every airspeed of the grid at `altitude_m` along the corridor (module
    /// doc); a point that does not trim is refused with its airspeed named.
    pub fn trims(&self, ac: &Aircraft, airspeeds_m_s: &[f64], altitude_m: f64) -> Result<Vec<TrimResult>, ControlError> {
        let env = Environment::default();
        let mut points: Vec<TrimResult> = Vec::with_capacity(airspeeds_m_s.len());
        for (k, &v) in airspeeds_m_s.iter().enumerate() {
            let fc = FlightCondition { altitude_m, ..FlightCondition::level(v) };
            let held = TrimOptions { fixed_effectors: self.held.iter().map(|(j, a)| (*j, a[k])).collect(), ..TrimOptions::default() };
            let refused = |source| ControlError::ScheduleTrim { airspeed_m_s: v, source };
            let r = match (points.first(), points.last()) {
                (Some(first), Some(prev)) => {
                    let mean = self.held.iter().map(|(_, a)| a[k]).sum::<f64>() / self.held.len() as f64;
                    let unload = mean.cos().clamp(0.0, 1.0);
                    let mut reference = prev.effectors.clone();
                    for &j in &self.fixed_rotors {
                        reference[j] = first.effectors[j] * unload;
                    }
                    let o = TrimOptions { reference: Some(reference), ..held };
                    trim_from(ac, &fc, &env, &o, prev).or_else(|e| trim(ac, &fc, &env, &o).map_err(|_| e))
                }
                _ => {
                    let hover = TrimOptions { controls: TrimControls::Mixers(vec!["hover".into()]), ..held.clone() };
                    let reference = ac.description.mixers.contains_key("hover").then(|| trim(ac, &fc, &env, &hover).ok()).flatten();
                    let o = TrimOptions { reference: reference.map(|r| r.effectors), ..held };
                    trim(ac, &fc, &env, &o)
                }
            };
            points.push(r.map_err(refused)?);
        }
        Ok(points)
    }
}
