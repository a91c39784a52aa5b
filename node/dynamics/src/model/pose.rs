//! Element frames in body axes and the 3-2-1 Euler rotation of the file's element axes.

use glam::{DMat3, DQuat, DVec3};

/// An element frame in body axes: `rotation` maps element axes to body axes, `position` is
/// the element origin relative to the CG.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    /// Element axes to body axes.
    pub rotation: DMat3,
    /// Element origin relative to the CG, body axes, m.
    pub position: DVec3,
}

impl Pose {
    /// The body frame itself.
    pub const BODY: Pose = Pose { rotation: DMat3::IDENTITY, position: DVec3::ZERO };

    /// The child frame at `offset`, turned by `rotation` (both in this frame's axes).
    pub fn then(&self, offset: DVec3, rotation: DMat3) -> Pose {
        Pose { rotation: self.rotation * rotation, position: self.position + self.rotation * offset }
    }
}

/// Rotation from element to parent axes for roll, pitch, yaw (3-2-1) in radians.
pub fn euler_321(roll: f64, pitch: f64, yaw: f64) -> DQuat {
    DQuat::from_euler(glam::EulerRot::ZYX, yaw, pitch, roll)
}
