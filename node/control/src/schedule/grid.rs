//! The trim points of a schedule's grid, where a value falls in it, and what building the
//! schedule cost.

use std::time::Instant;

use vtol_dynamics::dynamics::Environment;
use vtol_dynamics::model::Aircraft;
use vtol_dynamics::trim::{trim, trim_from, FlightCondition, TrimOptions, TrimResult};

use super::corridor::Corridor;
use super::options::ScheduleOptions;
use crate::error::ControlError;

/// Straight and level trims at each airspeed of a grid, one altitude.
#[derive(Clone, Debug)]
pub struct TrimGrid {
    /// Airspeeds, m/s, strictly increasing.
    pub airspeeds_m_s: Vec<f64>,
    /// The trim at each.
    pub points: Vec<TrimResult>,
    /// Wall-clock time the trims took, s.
    pub trim_s: f64,
    /// Allocation weight factors per grid point (`[schedule] effector_weights`).
    pub effector_weights: std::collections::BTreeMap<String, Vec<f64>>,
    /// Effectors held by the schedule at their trim values (the conversion corridor's
    /// tilts, `[schedule] tilt_deg`): the allocation does not move them.
    pub held_effectors: Vec<usize>,
    /// The speed axis's body-x force share at each point (`[schedule] speed_force_share`;
    /// empty: the FCS's default by airspeed).
    pub speed_force_share: Vec<f64>,
}

/// What a schedule cost to build (reported by the bridges at start).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ScheduleCost {
    /// Grid points.
    pub points: usize,
    /// Trimming them, s (wall clock).
    pub trim_s: f64,
    /// Designing at them (FCS loops or allocators), s.
    pub design_s: f64,
}

impl std::fmt::Display for ScheduleCost {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} points, trims {:.1} ms, designs {:.1} ms", self.points, self.trim_s * 1e3, self.design_s * 1e3)
    }
}

impl TrimGrid {
    /// Trims `ac` in straight and level flight at every airspeed of `options` at
    /// `altitude_m` (standard atmosphere, no wind: the environment the designs use), each
    /// from the default start as the node trims, else from the previous point's solution;
    /// with a conversion corridor (`tilt_deg`) along it instead (`schedule/corridor.rs`).
    /// The options are validated against the aircraft first; a point that does not trim
    /// is refused with its airspeed named.
    pub fn new(ac: &Aircraft, options: &ScheduleOptions, altitude_m: f64) -> Result<TrimGrid, ControlError> {
        options.validate(ac)?;
        let t0 = Instant::now();
        if let Some(corridor) = Corridor::new(ac, options) {
            return Ok(TrimGrid {
                airspeeds_m_s: options.airspeeds_m_s.clone(),
                points: corridor.trims(ac, &options.airspeeds_m_s, altitude_m)?,
                trim_s: t0.elapsed().as_secs_f64(),
                effector_weights: options.effector_weights.clone(),
                held_effectors: corridor.held(),
                speed_force_share: options.speed_force_share.clone(),
            });
        }
        let env = Environment::default();
        let trim_options = TrimOptions::default();
        let mut points: Vec<TrimResult> = Vec::with_capacity(options.airspeeds_m_s.len());
        for &v in &options.airspeeds_m_s {
            let fc = FlightCondition { altitude_m, ..FlightCondition::level(v) };
            let r = match trim(ac, &fc, &env, &trim_options) {
                Ok(r) => Ok(r),
                Err(e) => match points.last() {
                    Some(prev) => trim_from(ac, &fc, &env, &trim_options, prev).map_err(|_| e),
                    None => Err(e),
                },
            };
            points.push(r.map_err(|source| ControlError::ScheduleTrim { airspeed_m_s: v, source })?);
        }
        Ok(TrimGrid {
            airspeeds_m_s: options.airspeeds_m_s.clone(),
            points,
            trim_s: t0.elapsed().as_secs_f64(),
            effector_weights: options.effector_weights.clone(),
            held_effectors: Vec::new(),
            speed_force_share: options.speed_force_share.clone(),
        })
    }
}

/// Where `v` falls in the strictly increasing `grid` (at least two points): the index i of
/// the interval [gridᵢ, gridᵢ₊₁] and t in [0, 1] along it; below the first point (0, 0),
/// above the last (n − 2, 1), not finite (0, 0): the end points are held.
pub fn locate(grid: &[f64], v: f64) -> (usize, f64) {
    let n = grid.len();
    if n < 2 || !(v > grid[0]) {
        return (0, 0.0);
    }
    if v >= grid[n - 1] {
        return (n - 2, 1.0);
    }
    // The first point above v: grid[i] ≤ v < grid[i + 1].
    let i = grid.partition_point(|g| *g <= v) - 1;
    (i, (v - grid[i]) / (grid[i + 1] - grid[i]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn locate_holds_the_ends_and_is_continuous_at_grid_points() {
        let g = [0.0, 10.0, 20.0, 40.0];
        assert_eq!(locate(&g, -1.0), (0, 0.0));
        assert_eq!(locate(&g, f64::NAN), (0, 0.0));
        assert_eq!(locate(&g, 0.0), (0, 0.0));
        assert_eq!(locate(&g, 5.0), (0, 0.5));
        assert_eq!(locate(&g, 10.0), (1, 0.0));
        assert_eq!(locate(&g, 30.0), (2, 0.5));
        assert_eq!(locate(&g, 40.0), (2, 1.0));
        assert_eq!(locate(&g, 99.0), (2, 1.0));
        // Just below a grid point: the end of the interval before it.
        let (i, t) = locate(&g, 10.0 - 1e-12);
        assert_eq!(i, 0);
        assert!((t - 1.0).abs() < 1e-12);
    }

    #[test]
    fn a_point_that_does_not_trim_is_refused_with_its_airspeed() {
        let ac = crate::aircraft::example("lift_cruise.toml", vtol_dynamics::model::ActuatorMode::External).aircraft;
        // A pusher and lift rotors too weak for 60 m/s level flight: shrink their speed range.
        let mut weak = ac.clone();
        for e in weak.effectors.iter_mut() {
            e.max *= 0.3;
        }
        let o = ScheduleOptions {
            airspeeds_m_s: vec![0.0, 60.0],
            interpolation: Default::default(),
            effector_weights: Default::default(),
            tilt_deg: Default::default(),
            speed_force_share: Vec::new(),
        };
        let e = TrimGrid::new(&weak, &o, 50.0).unwrap_err().to_string();
        assert!(e.starts_with("schedule point at 0 m/s does not trim"), "{e}");
    }
}
