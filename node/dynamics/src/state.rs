//! The state vector: a flat `[f64]` so trim, linearization and integrators share it.
//!
//! Layout: NED position (m), FRD body velocity (m/s), attitude quaternion body→NED
//! (scalar first), FRD body rates (rad/s), then one achieved value per effector (SI) when
//! the engine runs its actuators internally.

use glam::{DQuat, DVec3};

/// Offset of the NED position (m), 3 entries.
pub const POS: usize = 0;
/// Offset of the FRD body velocity (m/s), 3 entries.
pub const VEL: usize = 3;
/// Offset of the attitude quaternion body→NED (scalar first), 4 entries.
pub const QUAT: usize = 6;
/// Offset of the FRD body rates (rad/s), 3 entries.
pub const OMEGA: usize = 10;
/// Offset of the first actuator state (SI), one per effector.
pub const ACTUATORS: usize = 13;
/// States of the rigid body (13 with the 4-component quaternion).
pub const RIGID_STATES: usize = 13;

/// Typed view of the rigid-body part of a state vector.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigidBody {
    /// Position in NED earth axes, m.
    pub position_ned: DVec3,
    /// Velocity in FRD body axes, m/s.
    pub velocity_body: DVec3,
    /// Rotation from body to NED axes.
    pub attitude: DQuat,
    /// Angular rates p, q, r in FRD body axes, rad/s.
    pub rates_body: DVec3,
}

impl RigidBody {
    /// At the origin, at rest, level and facing north.
    pub fn at_rest() -> Self {
        Self { position_ned: DVec3::ZERO, velocity_body: DVec3::ZERO, attitude: DQuat::IDENTITY, rates_body: DVec3::ZERO }
    }

    /// Reads the rigid-body part of a state vector.
    #[inline]
    pub fn read(x: &[f64]) -> Self {
        // One length check for the 13 reads.
        let x = &x[..RIGID_STATES];
        Self {
            position_ned: DVec3::new(x[POS], x[POS + 1], x[POS + 2]),
            velocity_body: DVec3::new(x[VEL], x[VEL + 1], x[VEL + 2]),
            // glam stores (x, y, z, w); the state is scalar first.
            attitude: DQuat::from_xyzw(x[QUAT + 1], x[QUAT + 2], x[QUAT + 3], x[QUAT]),
            rates_body: DVec3::new(x[OMEGA], x[OMEGA + 1], x[OMEGA + 2]),
        }
    }

    /// Writes the rigid-body part into a state vector.
    pub fn write(&self, x: &mut [f64]) {
        x[POS..POS + 3].copy_from_slice(&self.position_ned.to_array());
        x[VEL..VEL + 3].copy_from_slice(&self.velocity_body.to_array());
        let q = self.attitude;
        x[QUAT..QUAT + 4].copy_from_slice(&[q.w, q.x, q.y, q.z]);
        x[OMEGA..OMEGA + 3].copy_from_slice(&self.rates_body.to_array());
    }

    /// Roll, pitch, yaw (3-2-1 Euler angles), rad.
    pub fn euler(&self) -> [f64; 3] {
        let (yaw, pitch, roll) = self.attitude.to_euler(glam::EulerRot::ZYX);
        [roll, pitch, yaw]
    }

    /// Attitude from roll, pitch, yaw (3-2-1), rad.
    pub fn attitude_from_euler(roll: f64, pitch: f64, yaw: f64) -> DQuat {
        DQuat::from_euler(glam::EulerRot::ZYX, yaw, pitch, roll)
    }

    /// Velocity in NED axes.
    pub fn velocity_ned(&self) -> DVec3 {
        self.attitude * self.velocity_body
    }
}
