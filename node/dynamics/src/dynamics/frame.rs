//! What the element paths of the state derivative share: the per-evaluation frame every
//! element reads and the SIMD accumulator of their wrenches (one module below both the
//! general path in `dynamics.rs` and the grouped kernels in `groups.rs`).

use glam::DVec3;
use wide::f64x4;

use crate::ground::effect::RotorGround;
use crate::loads::{ElementFlow, Wrench};

/// Per-evaluation quantities every element reads.
pub(super) struct Frame {
    /// Velocity of the CG relative to the air, body axes.
    pub(super) v_air: DVec3,
    /// Body rates.
    pub(super) omega: DVec3,
    /// The flow handed to element models: the air of this evaluation, angular velocity
    /// zero (models that read it get their own), velocity set per element.
    pub(super) flow: ElementFlow,
    /// Ground-effect terms per rotor ([`Aircraft::rotors`](crate::model::Aircraft::rotors) order); empty in free air.
    pub(super) ground_effect: Vec<RotorGround>,
    /// Each rotor's thrust once evaluated ([`Aircraft::rotors`](crate::model::Aircraft::rotors) order), for the wings in
    /// their slipstreams; empty without such wings.
    pub(super) rotor_thrust: Vec<f64>,
}

#[derive(Clone, Copy)]
pub(super) struct WrenchSum {
    pub(super) a: f64x4,
    pub(super) b: f64x4,
}

impl WrenchSum {
    pub(super) const ZERO: WrenchSum = WrenchSum { a: f64x4::ZERO, b: f64x4::ZERO };

    #[inline(always)]
    pub(super) fn add(&mut self, w: Wrench) {
        self.a += f64x4::new([w.force.x, w.force.y, w.force.z, w.moment.x]);
        self.b += f64x4::new([w.moment.y, w.moment.z, 0.0, 0.0]);
    }

    pub(super) fn wrench(self) -> Wrench {
        let ([fx, fy, fz, mx], [my, mz, _, _]) = (self.a.to_array(), self.b.to_array());
        Wrench::new(DVec3::new(fx, fy, fz), DVec3::new(mx, my, mz))
    }
}
