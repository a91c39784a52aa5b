//! Typed views of the current state and of the model evaluated at it: kinematics read
//! from the state vector; accelerations, air data and loads from one evaluation of
//! f(x, u) with the commands that led to the state (the node's outputs), made when first
//! asked for after a change and reused until the next.

use glam::DVec3;

use super::error::SimulationError;
use super::state_names::state_name;
use super::stepper::Simulation;
use crate::dynamics::Diagnostics;
use crate::loads::Wrench;
use crate::rotor::RotorOutput;
use crate::state::{RigidBody, OMEGA, POS, QUAT, VEL};

/// Accelerations at the current state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Accelerations {
    /// Body-axis linear acceleration u̇, v̇, ẇ (m/s²): the derivative of the body velocity.
    pub linear_body: [f64; 3],
    /// Acceleration of the CG in NED axes (m/s²): R·(v̇ + ω × v).
    pub linear_ned: [f64; 3],
    /// Body angular acceleration ṗ, q̇, ṙ (rad/s²).
    pub angular_body: [f64; 3],
    /// Aerodynamic and propulsive force over mass, body axes (m/s²): what an
    /// accelerometer at the CG reads.
    pub specific_force_body: [f64; 3],
}

/// Below this airspeed (m/s) the flow direction is round-off (a trimmed hover leaves some
/// 1e-15 m/s): angle of attack and sideslip are reported as 0 rather than its arbitrary angle.
pub const STILL_AIR_M_S: f64 = 1e-6;

/// Air data at the CG.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AirData {
    /// Speed relative to the air mass, m/s.
    pub airspeed_m_s: f64,
    /// Angle of attack atan2(w, u) of the air-relative velocity, rad (0 below [`STILL_AIR_M_S`]).
    pub alpha_rad: f64,
    /// Sideslip asin(v / V), rad (0 below [`STILL_AIR_M_S`]).
    pub beta_rad: f64,
    /// Air-relative velocity in body axes, m/s.
    pub velocity_body: [f64; 3],
    /// Dynamic pressure ½ρV², Pa.
    pub dynamic_pressure_pa: f64,
    /// Air density at the aircraft's altitude, kg/m³.
    pub density_kg_m3: f64,
    /// Static pressure, Pa.
    pub pressure_pa: f64,
    /// Static temperature, K.
    pub temperature_k: f64,
}

impl Simulation {
    /// The full state vector ([`Simulation::state_names`] order).
    pub fn state(&self) -> &[f64] {
        &self.x
    }

    /// Name of every entry of the state vector: `north_m` … `r_rad_s`, then the actuator
    /// states (``actuator `<effector>` ``) and element states (`<element>.<state>`).
    pub fn state_names(&self) -> Vec<String> {
        (0..self.x.len()).map(|i| state_name(&self.ac, i)).collect()
    }

    /// The rigid-body part of the state.
    pub fn rigid_body(&self) -> RigidBody {
        RigidBody::read(&self.x)
    }

    /// Position of the CG, NED earth axes, m (down is minus the altitude).
    pub fn position_ned(&self) -> [f64; 3] {
        [self.x[POS], self.x[POS + 1], self.x[POS + 2]]
    }

    /// Velocity of the CG relative to the earth in body axes (u, v, w), m/s.
    pub fn velocity_body(&self) -> [f64; 3] {
        [self.x[VEL], self.x[VEL + 1], self.x[VEL + 2]]
    }

    /// Velocity of the CG relative to the earth in NED axes, m/s.
    pub fn velocity_ned(&self) -> [f64; 3] {
        self.rigid_body().velocity_ned().to_array()
    }

    /// Attitude quaternion body → NED, scalar first (w, x, y, z).
    pub fn quaternion(&self) -> [f64; 4] {
        [self.x[QUAT], self.x[QUAT + 1], self.x[QUAT + 2], self.x[QUAT + 3]]
    }

    /// Roll, pitch, yaw (3-2-1 Euler angles), rad.
    pub fn euler(&self) -> [f64; 3] {
        self.rigid_body().euler()
    }

    /// Body rates p, q, r (FRD), rad/s.
    pub fn rates_body(&self) -> [f64; 3] {
        [self.x[OMEGA], self.x[OMEGA + 1], self.x[OMEGA + 2]]
    }

    /// The element states (e.g. Pitt–Peters inflow), [`crate::model::Aircraft::element_state_names`] order.
    pub fn element_states(&self) -> &[f64] {
        &self.x[self.ac.element_state_start()..]
    }

    /// Effector names, effector order.
    pub fn effector_names(&self) -> Vec<&str> {
        self.ac.effectors.iter().map(|e| e.name.as_str()).collect()
    }

    /// Rotor names, [`Simulation::rotor_loads`] order.
    pub fn rotor_names(&self) -> Vec<&str> {
        self.ac.rotor_names().collect()
    }

    /// Element names, [`Simulation::element_loads`] order.
    pub fn element_names(&self) -> Vec<&str> {
        self.ac.elements.iter().map(|e| e.name.as_str()).collect()
    }

    /// Everything one evaluation of the model at the current state computes besides the
    /// derivative: element and rotor loads, totals, air, specific force.
    pub fn diagnostics(&mut self) -> &Diagnostics {
        &self.evaluated().diag
    }

    /// The state derivative f(x, u) at the current state ([`Simulation::state_names`] order).
    pub fn state_derivative(&mut self) -> &[f64] {
        &self.evaluated().dx
    }

    /// Linear and angular accelerations at the current state.
    pub fn accelerations(&mut self) -> Accelerations {
        let rb = self.rigid_body();
        let e = self.evaluated();
        let dx = &e.dx;
        let v_dot = DVec3::new(dx[VEL], dx[VEL + 1], dx[VEL + 2]);
        Accelerations {
            linear_body: v_dot.to_array(),
            linear_ned: (rb.attitude * (v_dot + rb.rates_body.cross(rb.velocity_body))).to_array(),
            angular_body: [dx[OMEGA], dx[OMEGA + 1], dx[OMEGA + 2]],
            specific_force_body: e.diag.specific_force.to_array(),
        }
    }

    /// Airspeed, angle of attack, sideslip and the air at the current state (wind
    /// included).
    pub fn air_data(&mut self) -> AirData {
        let d = &self.evaluated().diag;
        let v = d.airspeed_body;
        let airspeed = v.length();
        let (alpha, beta) = if airspeed > STILL_AIR_M_S { (v.z.atan2(v.x), (v.y / airspeed).clamp(-1.0, 1.0).asin()) } else { (0.0, 0.0) };
        AirData {
            airspeed_m_s: airspeed,
            alpha_rad: alpha,
            beta_rad: beta,
            velocity_body: v.to_array(),
            dynamic_pressure_pa: 0.5 * d.air.density * airspeed * airspeed,
            density_kg_m3: d.air.density,
            pressure_pa: d.air.pressure,
            temperature_k: d.air.temperature,
        }
    }

    /// Wrench of each element, body axes, about the CG (element order).
    pub fn element_loads(&mut self) -> &[Wrench] {
        &self.evaluated().diag.elements
    }

    /// Wrench of element `index`, body axes, about the CG.
    pub fn element_load(&mut self, index: usize) -> Result<Wrench, SimulationError> {
        let count = self.ac.elements.len();
        self.element_loads().get(index).copied().ok_or(SimulationError::Index { what: "element", index, count })
    }

    /// Sum of every element wrench and the gyroscopic moments, body axes, about the CG.
    pub fn total_load(&mut self) -> Wrench {
        self.evaluated().diag.total
    }

    /// Thrust, torque, power, induced velocity (inflow) and speed of each rotor, in rotor
    /// axes ([`Simulation::rotor_names`] order).
    pub fn rotor_loads(&mut self) -> &[RotorOutput] {
        &self.evaluated().diag.rotors
    }

    /// [`Simulation::rotor_loads`] of rotor `index`.
    pub fn rotor_load(&mut self, index: usize) -> Result<RotorOutput, SimulationError> {
        let count = self.ac.rotors.len();
        self.rotor_loads().get(index).copied().ok_or(SimulationError::Index { what: "rotor", index, count })
    }

    /// Sum of the rotor shaft powers, W.
    pub fn total_power_w(&mut self) -> f64 {
        self.evaluated().diag.total_power()
    }
}
