//! The attitude datum of the attitude-command laws (ACAH, ACVH): the attitude a centred
//! stick holds.
//!
//! The laws command the stick's attitude *about the trim attitude* of the flight condition
//! ([`crate::fcs::Fcs::step`]: the reference is θ₀ + command, with θ₀ the design's trim
//! pitch, interpolated on airspeed when the design is scheduled): a pilot expects a centred
//! stick to hold the trimmed attitude, and a Lift+Cruise trims 7.5° nose up at 40 m/s
//! (the wing's angle of attack), about 0° in hover. So a stick command of −5° under ACAH
//! means 5° below trim, whatever the airspeed; what the command is measured against (the
//! session monitor, a plot) must take the same datum. [`AttitudeDatum`] is that datum
//! computed as the FCS computes it: the Euler angles of the trim state at one point, or
//! the same linear interpolation on airspeed between the grid's trims
//! ([`crate::schedule`], "Interpolation"), bit for bit.

use vtol_dynamics::state::RigidBody;

use super::grid::{locate, TrimGrid};

/// The trim roll and pitch the attitude laws hold with the stick centred, as a function of
/// airspeed (module doc).
#[derive(Clone, Debug, PartialEq)]
pub struct AttitudeDatum {
    /// Grid airspeeds, m/s (one point: the same datum at every airspeed).
    airspeeds: Vec<f64>,
    /// Trim (roll, pitch) at each, rad.
    attitudes: Vec<[f64; 2]>,
}

impl AttitudeDatum {
    /// One datum at every airspeed: the roll and pitch of `euler` (rad; a trim point's
    /// Euler angles, as the unscheduled FCS designs at the node's trim point).
    pub fn fixed(euler: [f64; 3]) -> AttitudeDatum {
        AttitudeDatum { airspeeds: vec![0.0], attitudes: vec![[euler[0], euler[1]]] }
    }

    /// The datum of the FCS scheduled over `grid`: the trim attitude at each point,
    /// interpolated on airspeed.
    pub fn scheduled(grid: &TrimGrid) -> AttitudeDatum {
        let attitudes = grid
            .points
            .iter()
            .map(|p| {
                // As the design reads its trim state (quaternion normalised first).
                let mut x = p.state.clone();
                vtol_dynamics::integrate::normalize_quaternion(&mut x);
                let e = RigidBody::read(&x).euler();
                [e[0], e[1]]
            })
            .collect();
        AttitudeDatum { airspeeds: grid.airspeeds_m_s.clone(), attitudes }
    }

    /// The trim (roll, pitch) at `airspeed_m_s`, rad: the end points held outside the grid.
    pub fn at(&self, airspeed_m_s: f64) -> [f64; 2] {
        if self.attitudes.len() < 2 {
            return self.attitudes.first().copied().unwrap_or([0.0; 2]);
        }
        let (i, t) = locate(&self.airspeeds, airspeed_m_s);
        let (a, b) = (self.attitudes[i], self.attitudes[i + 1]);
        // The same form as the schedule's interpolation of the design's trim attitude.
        [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fcs::FcsOptions;
    use crate::schedule::{ScheduleOptions, ScheduledFcs};
    use vtol_dynamics::model::ActuatorMode;

    /// The datum is the scheduled FCS's own trim attitude at every airspeed, bit for bit,
    /// and the Lift+Cruise's trim pitch grows from hover to cruise (7.5° at 40 m/s).
    #[test]
    fn the_datum_is_the_scheduled_designs_trim_attitude() {
        let ac = crate::aircraft::example("lift_cruise.toml", ActuatorMode::External).aircraft;
        let o = ScheduleOptions {
            airspeeds_m_s: vec![0.0, 20.0, 40.0],
            interpolation: Default::default(),
            effector_weights: Default::default(),
            tilt_deg: Default::default(),
            speed_force_share: Vec::new(),
        };
        let grid = TrimGrid::new(&ac, &o, 50.0).unwrap();
        let datum = AttitudeDatum::scheduled(&grid);
        let mut fcs = ScheduledFcs::new(&ac, &grid, &FcsOptions::default(), 1e-3).unwrap();
        for v in [-1.0, 0.0, 7.0, 20.0, 31.5, 40.0, 55.0] {
            fcs.schedule_at(v);
            let e0 = fcs.fcs().design().euler0;
            assert_eq!(datum.at(v), [e0[0], e0[1]], "at {v} m/s");
        }
        let cruise = datum.at(40.0)[1].to_degrees();
        assert!((cruise - 7.5).abs() < 0.5, "trim pitch at 40 m/s {cruise}°");
        assert_eq!(AttitudeDatum::fixed([0.1, 0.2, 0.3]).at(33.0), [0.1, 0.2]);
    }
}
