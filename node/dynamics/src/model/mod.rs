//! The engine's aircraft model: the description built into SI, topologically ordered
//! elements with prepared models, combined mass properties and the effector table.

mod build;
mod kinematics;
pub(crate) mod plan;

pub use build::BuildError;
pub use kinematics::Pose;

use glam::{DMat3, DQuat, DVec3};

use crate::aero::{AirframeDrag, ControlSurface, PreparedWing};
use crate::description::{AircraftDescription, AircraftHash, EffectorKind};
use crate::rotor::PreparedRotor;

/// Where effector dynamics run (DESIGN.md: "never both at once").
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ActuatorMode {
    /// The engine integrates each effector's actuator model; inputs are commands.
    #[default]
    Internal,
    /// Inputs are the achieved effector values (an actuator bridge runs the dynamics).
    External,
}

/// Actuator dynamics in SI: x' = clamp((u − x)/τ, ±rate).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Actuator {
    pub time_constant_s: f64,
    /// 1/τ (1/s): f multiplies by it (a division per effector per evaluation otherwise).
    pub inv_time_constant_per_s: f64,
    /// SI units per second; infinite when there is no rate limit.
    pub rate_limit: f64,
}

/// One effector, SI inside.
#[derive(Clone, Debug, PartialEq)]
pub struct Effector {
    pub name: String,
    pub kind: EffectorKind,
    /// The file's unit (`rpm`, `deg`, …) and its SI scale: SI = scale × file value.
    pub unit: String,
    pub scale: f64,
    pub min: f64,
    pub max: f64,
    /// Trim reference (SI).
    pub reference: f64,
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

    pub fn clamp(&self, si: f64) -> f64 {
        si.clamp(self.min, self.max)
    }
}

/// How an element moves relative to its parent.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Link {
    Fixed,
    /// Rotation about a unit axis (parent axes) by gain × effector value.
    Rotation {
        axis: DVec3,
        effector: usize,
        gain: f64,
    },
    /// Translation along a unit axis (parent axes) by gain × effector value.
    Translation {
        axis: DVec3,
        effector: usize,
        gain: f64,
    },
}

/// An element's load model with its effector bindings (indices into the effector table).
#[derive(Clone, Debug)]
pub enum ElementModel {
    /// Hinges, motors, bare booms: no loads of their own.
    None,
    Airframe(AirframeDrag),
    Wing(PreparedWing),
    ControlSurface {
        surface: ControlSurface,
        effector: usize,
        gain: f64,
    },
    Rotor(RotorBinding),
}

/// A rotor and what drives it.
#[derive(Clone, Debug)]
pub struct RotorBinding {
    pub rotor: PreparedRotor,
    pub speed: Option<usize>,
    pub pitch: Option<usize>,
    pub thrust: Option<usize>,
    /// Cyclic-pitch effectors θ_1c and θ_1s (BEMT rotors).
    pub cyclic_cos: Option<usize>,
    pub cyclic_sin: Option<usize>,
    /// Index in [`Aircraft::rotors`].
    pub rotor_index: usize,
}

/// One element of the tree.
#[derive(Clone, Debug)]
pub struct Element {
    pub name: String,
    /// Index of the parent element (earlier in the list), `None` for the body.
    pub parent: Option<usize>,
    /// Origin in the parent's axes, relative to the parent origin (for the body: to the CG).
    pub offset: DVec3,
    /// Element axes to parent axes, before the link's motion.
    pub rotation: DQuat,
    pub link: Link,
    pub model: ElementModel,
    /// True when this element or an ancestor has a moving link.
    pub articulated: bool,
    /// Pose in body axes relative to the CG, valid when not articulated.
    pub static_pose: Pose,
    /// This element's internal states (e.g. Pitt–Peters inflow), as offsets into the
    /// element-state block of the state vector ([`Aircraft::element_state_start`]); empty
    /// for most elements.
    pub states: std::ops::Range<usize>,
}

/// The built aircraft: everything `f(x, u)` needs, immutable during a run.
#[derive(Clone, Debug)]
pub struct Aircraft {
    pub name: String,
    pub hash: AircraftHash,
    pub description: AircraftDescription,
    pub mass_kg: f64,
    /// 1/m (1/kg): f multiplies the force by it.
    pub inv_mass_per_kg: f64,
    /// About the CG, body axes.
    pub inertia: DMat3,
    pub inertia_inv: DMat3,
    /// CG in the file's datum frame (FRD), m.
    pub cg_datum_m: DVec3,
    pub effectors: Vec<Effector>,
    /// Parents before children.
    pub elements: Vec<Element>,
    /// Element index of each rotor, in element order.
    pub rotors: Vec<usize>,
    pub actuator_mode: ActuatorMode,
    /// Total internal states of the element models (sum of [`Element::states`] lengths).
    pub n_element_states: usize,
    /// The RK4 element loop prepared from `elements` at build time ([`plan`]): like
    /// [`Element::static_pose`], derived data, so an aircraft whose elements are edited
    /// after [`Aircraft::build`] must be built again.
    pub(crate) kernels: Vec<plan::Kernel>,
    /// The effectors' limits and actuator constants four at a time (derived from
    /// `effectors` at build time, like `kernels`).
    pub(crate) actuator_lanes: Vec<plan::ActuatorLanes>,
}

impl Aircraft {
    /// Number of effectors (the length of every input vector).
    pub fn n_effectors(&self) -> usize {
        self.effectors.len()
    }

    /// Length of the state vector: rigid body, actuators, element states.
    pub fn n_states(&self) -> usize {
        crate::state::RIGID_STATES + self.n_actuator_states() + self.n_element_states
    }

    /// Index in the state vector of the first element state (after the actuator states).
    pub fn element_state_start(&self) -> usize {
        crate::state::RIGID_STATES + self.n_actuator_states()
    }

    /// Names of the element states, `<element>.<state>` (e.g. `main_rotor.v0`), in order.
    pub fn element_state_names(&self) -> Vec<String> {
        let mut names = Vec::with_capacity(self.n_element_states);
        for e in &self.elements {
            if let ElementModel::Rotor(b) = &e.model {
                names.extend(b.rotor.state_names().iter().map(|n| format!("{}.{n}", e.name)));
            }
        }
        names
    }

    /// Actuator states: one per effector when actuators run internally.
    pub fn n_actuator_states(&self) -> usize {
        match self.actuator_mode {
            ActuatorMode::Internal => self.effectors.len(),
            ActuatorMode::External => 0,
        }
    }

    /// Element index of the rotor named `name`.
    pub fn rotor_names(&self) -> impl Iterator<Item = &str> {
        self.rotors.iter().map(|&i| self.elements[i].name.as_str())
    }

    /// Index of the effector named `name`.
    pub fn effector_index(&self, name: &str) -> Option<usize> {
        self.effectors.iter().position(|e| e.name == name)
    }

    /// The same aircraft with the other actuator mode.
    pub fn with_actuator_mode(&self, mode: ActuatorMode) -> Aircraft {
        Aircraft { actuator_mode: mode, ..self.clone() }
    }
}
