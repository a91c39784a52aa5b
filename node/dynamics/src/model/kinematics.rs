//! Element frames: where each element is and how it is turned, given the effector values.

use glam::{DMat3, DVec3};

use super::aircraft::Aircraft;
use super::element::{Element, Link};
use super::pose::Pose;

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
