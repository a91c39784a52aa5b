//! Element frames: where each element is and how it is turned, given the effector values.

use glam::{DMat3, DQuat, DVec3};

use super::{Aircraft, Element, Link};

/// An element frame in body axes: `rotation` maps element axes to body axes, `position` is
/// the element origin relative to the CG.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    pub rotation: DMat3,
    pub position: DVec3,
}

impl Pose {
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

impl Element {
    /// Offset and rotation relative to the parent, with the link moved by the effectors.
    fn local(&self, effectors: &[f64]) -> (DVec3, DMat3) {
        let base = DMat3::from_quat(self.rotation);
        match self.link {
            Link::Fixed => (self.offset, base),
            Link::Rotation { axis, effector, gain } => (self.offset, DMat3::from_axis_angle(axis, gain * effectors[effector]) * base),
            Link::Translation { axis, effector, gain } => (self.offset + axis * (gain * effectors[effector]), base),
        }
    }
}

impl Aircraft {
    /// Pose of element `i` for the given effector values (SI). Static elements return their
    /// precomputed pose; articulated ones walk up to the first static ancestor.
    #[inline]
    pub fn pose(&self, i: usize, effectors: &[f64]) -> Pose {
        let e = &self.elements[i];
        if e.articulated {
            self.articulated_pose(e, effectors)
        } else {
            e.static_pose
        }
    }

    /// [`Self::pose`] without copying a static pose: a reference to it, or to `scratch`
    /// holding the articulated pose (left `None`, i.e. not written, for a static one).
    #[inline(always)]
    pub(crate) fn pose_ref<'a>(&'a self, i: usize, effectors: &[f64], scratch: &'a mut Option<Pose>) -> &'a Pose {
        let e = &self.elements[i];
        if e.articulated {
            scratch.insert(self.articulated_pose(e, effectors))
        } else {
            &e.static_pose
        }
    }

    fn articulated_pose(&self, e: &Element, effectors: &[f64]) -> Pose {
        let parent = match e.parent {
            Some(p) => self.pose(p, effectors),
            None => Pose::BODY,
        };
        let (offset, rotation) = e.local(effectors);
        parent.then(offset, rotation)
    }
}
