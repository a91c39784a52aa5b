//! A bus-free closed loop for tests and batch runs: the FCS core ([`crate::fcs::Fcs`]), an
//! allocation, and the engine with its actuators inside (`ActuatorMode::Internal`: the same
//! first-order models with rate and range limits the actuators bridge runs), integrated by
//! RK4 at the FCS step. One [`ClosedLoop::advance`] is one lockstep step of a session:
//! state k → PilotInput k → ControlDemand k → effector commands k → state k+1.
//!
//! The allocation is the allocation bridge's core, [`crate::allocation::Allocator`]
//! (weighted pseudo-inverse in Ω² for rotor speeds, saturation redistribution), about the
//! same trim point, every effector healthy unless a test says otherwise.

use std::path::Path;

use glam::{DQuat, DVec3};
use vtol_dynamics::dynamics::{state_derivative, Environment};
use vtol_dynamics::integrate::Rk4;
use vtol_dynamics::model::{ActuatorMode, Aircraft};
use vtol_dynamics::state::{RigidBody, RIGID_STATES};
use vtol_dynamics::trim::{self, FlightCondition, TrimOptions, TrimResult};
use vtol_messages::{AircraftState, PilotInput, TrimPoint};

use crate::allocation::{AllocationOptions, Allocator, EffectorState};
use crate::fcs::{Fcs, FcsOptions, References, WrenchDemand};
use crate::BridgeError;

/// One step of a closed-loop run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// Time of the state, s.
    pub t: f64,
    /// Roll, pitch, yaw, rad.
    pub euler: [f64; 3],
    /// Body rates, rad/s.
    pub rates: [f64; 3],
    /// NED position, m.
    pub position_ned: [f64; 3],
    /// NED velocity, m/s.
    pub velocity_ned: [f64; 3],
    /// The FCS's references at this step.
    pub refs: References,
    /// The FCS's demand at this step.
    pub demand: WrenchDemand,
}

/// FCS + allocation + engine (internal actuators), see the module doc.
pub struct ClosedLoop {
    /// The engine's aircraft (internal actuators).
    pub ac: Aircraft,
    /// Atmosphere and wind.
    pub env: Environment,
    /// The engine's full state.
    pub x: Vec<f64>,
    /// The FCS.
    pub fcs: Fcs,
    /// The allocation.
    pub alloc: Allocator,
    /// Health of each effector as the allocation sees it.
    pub health: Vec<EffectorState>,
    rk4: Rk4,
    dx: Vec<f64>,
    /// Steps done.
    pub step: u64,
    /// Step, s.
    pub dt: f64,
}

impl ClosedLoop {
    /// Trims the aircraft file `path` in hover at `altitude_m` (as the node does) and builds
    /// the loop with the FCS `options` at step `dt`.
    pub fn hover(path: &Path, altitude_m: f64, options: &FcsOptions, dt: f64) -> Result<ClosedLoop, BridgeError> {
        let loaded = crate::context::load_aircraft(path, &[], ActuatorMode::External)?;
        let external = loaded.aircraft;
        let ac = external.with_actuator_mode(ActuatorMode::Internal);
        let env = Environment::default();
        let fc = FlightCondition { altitude_m, ..FlightCondition::level(0.0) };
        let t = trim::trim(&ac, &fc, &env, &TrimOptions::default())
            .map_err(|e| BridgeError::Design { what: "closed-loop trim".into(), why: e.to_string() })?;
        // The FCS sees the external-actuator model: rigid body, then element states.
        let mut x0 = vec![0.0; external.n_states()];
        x0[..RIGID_STATES].copy_from_slice(&t.state[..RIGID_STATES]);
        let n_el = external.n_element_states;
        if n_el > 0 {
            x0[external.element_state_start()..].copy_from_slice(&t.state[ac.element_state_start()..ac.element_state_start() + n_el]);
        }
        let fcs = Fcs::new(&external, &x0, &t.effectors, options, dt)?;
        let alloc = Allocator::new(&external, &x0, &t.effectors, &AllocationOptions::default())?;
        let health = vec![EffectorState::HEALTHY; ac.n_effectors()];
        Ok(ClosedLoop { rk4: Rk4::for_aircraft(&ac), dx: vec![0.0; ac.n_states()], x: t.state, ac, env, fcs, alloc, health, step: 0, dt })
    }

    /// Adds `dv` (NED, m/s) to the current velocity (a gust-like perturbation).
    pub fn perturb_velocity(&mut self, dv_ned: [f64; 3]) {
        let mut rb = RigidBody::read(&self.x);
        rb.velocity_body += rb.attitude.inverse() * DVec3::from(dv_ned);
        rb.write(&mut self.x);
    }

    /// The AircraftState message the node would publish for the current state.
    pub fn state_message(&mut self) -> AircraftState {
        let mut m = aircraft_state(&self.x);
        m.header.step = self.step;
        m.header.time = self.step as f64 * self.dt;
        let u: Vec<f64> = self.x[RIGID_STATES..RIGID_STATES + self.ac.n_effectors()].to_vec();
        state_derivative(&self.ac, &self.x, &u, &self.env, &mut self.dx);
        m.angular_acceleration_body = [self.dx[10], self.dx[11], self.dx[12]];
        m
    }

    /// One step with the pilot's input; returns the sample of the state the FCS saw.
    pub fn advance(&mut self, pilot: &PilotInput) -> Sample {
        let s = self.state_message();
        let demand = self.fcs.step(&s, pilot, self.dt);
        let u = self.alloc.allocate(demand.force_body, demand.moment_body, &self.health).to_vec();
        self.rk4.step(&self.ac, &mut self.x, &u, &self.env, self.dt);
        let sample = Sample {
            t: self.step as f64 * self.dt,
            euler: s.euler,
            rates: s.body_rates,
            position_ned: s.position_ned,
            velocity_ned: s.velocity_ned,
            refs: *self.fcs.references(),
            demand,
        };
        self.step += 1;
        sample
    }

    /// `steps` steps, the pilot a function of the simulation time.
    pub fn run(&mut self, steps: u64, mut pilot: impl FnMut(f64) -> PilotInput) -> Vec<Sample> {
        (0..steps)
            .map(|_| {
                let p = pilot(self.step as f64 * self.dt);
                self.advance(&p)
            })
            .collect()
    }
}

/// The rigid-body fields of an `AircraftState` (position, velocities, attitude, rates,
/// altitude) for the state vector `x` (header and accelerations left at zero).
pub fn aircraft_state(x: &[f64]) -> AircraftState {
    let rb = RigidBody::read(x);
    let mut m = AircraftState::default();
    m.position_ned = rb.position_ned.to_array();
    m.velocity_body = rb.velocity_body.to_array();
    m.velocity_ned = rb.velocity_ned().to_array();
    let q: DQuat = rb.attitude;
    m.quaternion = [q.w, q.x, q.y, q.z];
    m.euler = rb.euler();
    m.body_rates = rb.rates_body.to_array();
    m.altitude = -rb.position_ned.z;
    m
}

/// The `TrimPoint` the node would announce for a trim (state and effector values; header
/// and requested condition left at zero).
pub fn trim_point(t: &TrimResult) -> TrimPoint {
    let s = aircraft_state(&t.state);
    let mut m = TrimPoint::default();
    m.converged = 1;
    m.position_ned = s.position_ned;
    m.velocity_body = s.velocity_body;
    m.quaternion = s.quaternion;
    m.body_rates = s.body_rates;
    m.velocity_ned = s.velocity_ned;
    m.euler = s.euler;
    m.effector_count = t.effectors.len() as u32;
    m.effector_value[..t.effectors.len()].copy_from_slice(&t.effectors);
    m
}

/// A centred pilot input (throttle 0.5).
pub fn centred_pilot() -> PilotInput {
    let mut p = PilotInput::default();
    p.throttle = 0.5;
    p
}
