//! The parts of the model: effectors with their actuators, and the elements of the tree
//! with their links and load models.

use glam::{DQuat, DVec3};

use super::pose::Pose;
use crate::aero::{AirframeDrag, ControlSurface, PreparedWing};
use crate::description::EffectorKind;
use crate::rotor::PreparedRotor;

/// Actuator dynamics in SI: x' = clamp((u − x)/τ, ±rate).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Actuator {
    /// First-order time constant τ, s.
    pub time_constant_s: f64,
    /// 1/τ (1/s): f multiplies by it (a division per effector per evaluation otherwise).
    pub inv_time_constant_per_s: f64,
    /// SI units per second; infinite when there is no rate limit.
    pub rate_limit: f64,
}

/// One effector, SI inside.
#[derive(Clone, Debug, PartialEq)]
pub struct Effector {
    /// The effector’s name.
    pub name: String,
    /// What the effector drives.
    pub kind: EffectorKind,
    /// The file's unit (`rpm`, `deg`, …) and its SI scale: SI = scale × file value.
    pub unit: String,
    /// SI = scale × file value.
    pub scale: f64,
    /// Lower limit (SI).
    pub min: f64,
    /// Upper limit (SI).
    pub max: f64,
    /// Trim reference (SI).
    pub reference: f64,
    /// Its actuator dynamics.
    pub actuator: Actuator,
}

impl Effector {
    /// From the file's unit to SI.
    pub fn to_si(&self, file_value: f64) -> f64 {
        file_value * self.scale
    }

    /// From SI to the file's unit.
    pub fn from_si(&self, si: f64) -> f64 {
        si / self.scale
    }

    /// The SI value held within `[min, max]`.
    pub fn clamp(&self, si: f64) -> f64 {
        si.clamp(self.min, self.max)
    }
}

/// How an element moves relative to its parent.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Link {
    /// Rigidly attached.
    Fixed,
    /// Rotation about a unit axis (parent axes) by gain × effector value.
    Rotation {
        /// Unit rotation axis, parent axes.
        axis: DVec3,
        /// Index of the effector giving the angle.
        effector: usize,
        /// Angle = gain × effector value.
        gain: f64,
    },
    /// Translation along a unit axis (parent axes) by gain × effector value.
    Translation {
        /// Unit translation axis, parent axes.
        axis: DVec3,
        /// Index of the effector giving the displacement.
        effector: usize,
        /// Displacement = gain × effector value.
        gain: f64,
    },
}

/// An element's load model with its effector bindings (indices into the effector table).
#[derive(Clone, Debug)]
pub enum ElementModel {
    /// Hinges, motors, bare booms: no loads of their own.
    None,
    /// Fuselage or boom drag (paper §5.1).
    Airframe(AirframeDrag),
    /// A wing with its precomputed strips (paper §5.2).
    Wing(PreparedWing),
    /// A flap driven by one effector.
    ControlSurface {
        /// The flap model.
        surface: ControlSurface,
        /// Index of the driving effector.
        effector: usize,
        /// Deflection = gain × effector value.
        gain: f64,
    },
    /// A rotor and its effectors (paper §5.3).
    Rotor(RotorBinding),
}

/// A rotor and what drives it.
#[derive(Clone, Debug)]
pub struct RotorBinding {
    /// The rotor model, prepared for evaluation.
    pub rotor: PreparedRotor,
    /// Effector of the rotor speed, if any.
    pub speed: Option<usize>,
    /// Effector of the collective pitch, if any.
    pub pitch: Option<usize>,
    /// Effector of the demanded thrust (thrust-controlled rotors, paper §5.4), if any.
    pub thrust: Option<usize>,
    /// Cyclic-pitch effectors θ_1c and θ_1s (BEMT rotors).
    pub cyclic_cos: Option<usize>,
    /// Effector of θ_1s, if any.
    pub cyclic_sin: Option<usize>,
    /// Index in [`Aircraft::rotors`](crate::model::Aircraft::rotors).
    pub rotor_index: usize,
}

/// One element of the tree.
#[derive(Clone, Debug)]
pub struct Element {
    /// The element’s name.
    pub name: String,
    /// Index of the parent element (earlier in the list), `None` for the body.
    pub parent: Option<usize>,
    /// Origin in the parent's axes, relative to the parent origin (for the body: to the CG).
    pub offset: DVec3,
    /// Element axes to parent axes, before the link's motion.
    pub rotation: DQuat,
    /// How it moves relative to its parent.
    pub link: Link,
    /// Its load model.
    pub model: ElementModel,
    /// True when this element or an ancestor has a moving link.
    pub articulated: bool,
    /// Pose in body axes relative to the CG, valid when not articulated.
    pub static_pose: Pose,
    /// This element's internal states (e.g. Pitt–Peters inflow), as offsets into the
    /// element-state block of the state vector ([`Aircraft::element_state_start`](crate::model::Aircraft::element_state_start)); empty
    /// for most elements.
    pub states: std::ops::Range<usize>,
}
