//! What every element model consumes and produces: the flow it sees and the wrench it makes.
//!
//! Element axes follow the body convention (FRD): for an element mounted with zero
//! orientation on a level aircraft, x points forward, y right, z down. A rotor thrusts
//! along its own −z axis, so an unrotated rotor is a lifting rotor.

use glam::DVec3;

use crate::atmosphere::AirState;

/// Force and moment, both in one frame and about one point (stated where used).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Wrench {
    /// N
    pub force: DVec3,
    /// N·m
    pub moment: DVec3,
}

impl Wrench {
    /// No force and no moment.
    pub const ZERO: Wrench = Wrench { force: DVec3::ZERO, moment: DVec3::ZERO };

    /// A wrench from its force (N) and moment (N·m).
    pub fn new(force: DVec3, moment: DVec3) -> Self {
        Self { force, moment }
    }
}

impl std::ops::Add for Wrench {
    type Output = Wrench;
    fn add(self, rhs: Wrench) -> Wrench {
        Wrench { force: self.force + rhs.force, moment: self.moment + rhs.moment }
    }
}

impl std::ops::AddAssign for Wrench {
    fn add_assign(&mut self, rhs: Wrench) {
        self.force += rhs.force;
        self.moment += rhs.moment;
    }
}

/// The flow seen by an element, in element axes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ElementFlow {
    /// Velocity of the element origin relative to the air mass, in element axes (m/s).
    /// Includes the body rotation (ω × r) and wind.
    pub velocity: DVec3,
    /// Angular velocity of the element frame relative to the earth, in element axes (rad/s).
    pub angular_velocity: DVec3,
    /// Local air properties.
    pub air: AirState,
}

impl ElementFlow {
    /// Airspeed magnitude (m/s).
    pub fn airspeed(&self) -> f64 {
        self.velocity.length()
    }

    /// Dynamic pressure ½ρV² (Pa).
    pub fn dynamic_pressure(&self) -> f64 {
        0.5 * self.air.density * self.velocity.length_squared()
    }

    /// Angle of attack α = atan2(w, u) over the full circle (rad).
    pub fn angle_of_attack(&self) -> f64 {
        self.velocity.z.atan2(self.velocity.x)
    }

    /// Sideslip β = asin(v / V) (rad), zero at zero airspeed.
    pub fn sideslip(&self) -> f64 {
        let v = self.airspeed();
        if v > 0.0 {
            (self.velocity.y / v).clamp(-1.0, 1.0).asin()
        } else {
            0.0
        }
    }
}
