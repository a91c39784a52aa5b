//! A bus-free closed loop for tests and batch runs: the FCS core ([`crate::fcs::Fcs`]), an
//! allocation, and the engine with its actuators inside (`ActuatorMode::Internal`: the same
//! first-order models with rate and range limits the actuators bridge runs), integrated by
//! RK4 at the FCS step. One [`ClosedLoop::advance`] is one lockstep step of a session:
//! state k → pilot values k → wrench demand k → effector commands k → state k+1.
//!
//! The allocation is the allocation bridge's core, [`crate::allocation::Allocator`]
//! (weighted pseudo-inverse in Ω² for rotor speeds, saturation redistribution), about the
//! same trim point, every effector healthy unless a test says otherwise.

use glam::DVec3;
use vtol_dynamics::dynamics::{state_derivative, Environment};
use vtol_dynamics::integrate::Rk4;
use vtol_dynamics::model::{ActuatorMode, Aircraft};
use vtol_dynamics::state::{RigidBody, RIGID_STATES};
use vtol_dynamics::trim::{self, FlightCondition, TrimOptions};

use crate::allocation::{AllocationOptions, Allocator, EffectorState};
use crate::error::ControlError;
use crate::fcs::{Fcs, FcsOptions, References, WrenchDemand};
use crate::pilot::PilotValues;
use crate::state::MeasuredState;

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
    /// Trims the aircraft `external` (built with external actuators, as in a session) in
    /// hover at `altitude_m` (as the node does) and builds the loop with the FCS `options` at
    /// step `dt`.
    pub fn hover(external: &Aircraft, altitude_m: f64, options: &FcsOptions, dt: f64) -> Result<ClosedLoop, ControlError> {
        let ac = external.with_actuator_mode(ActuatorMode::Internal);
        let env = Environment::default();
        let fc = FlightCondition { altitude_m, ..FlightCondition::level(0.0) };
        let t = trim::trim(&ac, &fc, &env, &TrimOptions::default())
            .map_err(|source| ControlError::Trim { what: "closed-loop trim", source })?;
        // The FCS sees the external-actuator model: rigid body, then element states.
        let mut x0 = vec![0.0; external.n_states()];
        x0[..RIGID_STATES].copy_from_slice(&t.state[..RIGID_STATES]);
        let n_el = external.n_element_states;
        if n_el > 0 {
            x0[external.element_state_start()..].copy_from_slice(&t.state[ac.element_state_start()..ac.element_state_start() + n_el]);
        }
        let fcs = Fcs::new(external, &x0, &t.effectors, options, dt)?;
        let alloc = Allocator::new(external, &x0, &t.effectors, &AllocationOptions::default())?;
        let health = vec![EffectorState::HEALTHY; ac.n_effectors()];
        Ok(ClosedLoop { rk4: Rk4::for_aircraft(&ac), dx: vec![0.0; ac.n_states()], x: t.state, ac, env, fcs, alloc, health, step: 0, dt })
    }

    /// Adds `dv` (NED, m/s) to the current velocity (a gust-like perturbation).
    pub fn perturb_velocity(&mut self, dv_ned: [f64; 3]) {
        let mut rb = RigidBody::read(&self.x);
        rb.velocity_body += rb.attitude.inverse() * DVec3::from(dv_ned);
        rb.write(&mut self.x);
    }

    /// The measured state the node would publish for the current state (`AircraftState`).
    pub fn measured(&mut self) -> MeasuredState {
        let mut m = MeasuredState::from_state(&self.x);
        let u: Vec<f64> = self.x[RIGID_STATES..RIGID_STATES + self.ac.n_effectors()].to_vec();
        state_derivative(&self.ac, &self.x, &u, &self.env, &mut self.dx);
        m.angular_acceleration_body = [self.dx[10], self.dx[11], self.dx[12]];
        m
    }

    /// One step with the pilot's input; returns the sample of the state the FCS saw.
    pub fn advance(&mut self, pilot: &PilotValues) -> Sample {
        let s = self.measured();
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
    pub fn run(&mut self, steps: u64, mut pilot: impl FnMut(f64) -> PilotValues) -> Vec<Sample> {
        (0..steps)
            .map(|_| {
                let p = pilot(self.step as f64 * self.dt);
                self.advance(&p)
            })
            .collect()
    }
}
