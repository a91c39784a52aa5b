//! A bus-free closed loop for tests and batch runs: the FCS core ([`crate::fcs::Fcs`]), an
//! allocation, and the engine with its actuators inside (`ActuatorMode::Internal`: the same
//! first-order models with rate and range limits the actuators bridge runs), stepped by the
//! engine's one stepper, [`vtol_dynamics::simulation::Simulation`], at the FCS step. One [`ClosedLoop::advance`] is one lockstep step of a session:
//! state k → pilot values k → wrench demand k → effector commands k → state k+1.
//!
//! The allocation is the allocation bridge's core, [`crate::allocation::Allocator`]
//! (weighted pseudo-inverse in Ω² for rotor speeds, saturation redistribution), about the
//! same trim point, every effector healthy unless a test says otherwise.

use glam::DVec3;
use vtol_dynamics::dynamics::state_derivative;
use vtol_dynamics::model::{ActuatorMode, Aircraft};
use vtol_dynamics::simulation::{Simulation, SimulationError};
use vtol_dynamics::state::{RigidBody, OMEGA, RIGID_STATES};
use vtol_dynamics::trim::FlightCondition;

use crate::allocation::{AllocationOptions, Allocator, EffectorState};
use crate::error::ControlError;
use crate::fcs::{decode_mode, Fcs, FcsOptions, References, WrenchDemand};
use crate::laws::LawSelection;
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
    /// The engine: aircraft (internal actuators), environment, state and clock.
    pub sim: Simulation,
    /// The FCS.
    pub fcs: Fcs,
    /// The allocation.
    pub alloc: Allocator,
    /// Health of each effector as the allocation sees it.
    pub health: Vec<EffectorState>,
    /// The laws the loop was built with: what a pilot mode without a law selection asks for.
    session_laws: LawSelection,
    dx: Vec<f64>,
}

impl ClosedLoop {
    /// Trims the aircraft `external` (built with external actuators, as in a session) in
    /// hover at `altitude_m` (as the node does) and builds the loop with the FCS `options` at
    /// step `dt`.
    pub fn hover(external: &Aircraft, altitude_m: f64, options: &FcsOptions, dt: f64) -> Result<ClosedLoop, ControlError> {
        ClosedLoop::level(external, 0.0, altitude_m, options, dt)
    }

    /// [`ClosedLoop::hover`] in straight and level flight at `airspeed_m_s` (the FCS and the
    /// allocation designed there, as the unscheduled bridges design at the node's trim).
    pub fn level(
        external: &Aircraft,
        airspeed_m_s: f64,
        altitude_m: f64,
        options: &FcsOptions,
        dt: f64,
    ) -> Result<ClosedLoop, ControlError> {
        let ac = external.with_actuator_mode(ActuatorMode::Internal);
        let n_states = ac.n_states();
        let mut sim = Simulation::new(ac, dt).map_err(engine("closed-loop engine"))?;
        let fc = FlightCondition { altitude_m, ..FlightCondition::level(airspeed_m_s) };
        let t = sim
            .trim(&fc)
            .map_err(|e| match e {
                SimulationError::Trim(source) => ControlError::Trim { what: "closed-loop trim", source },
                other => engine("closed-loop trim")(other),
            })?
            .clone();
        // The FCS sees the external-actuator model: rigid body, then element states.
        let internal = sim.aircraft();
        let mut x0 = vec![0.0; external.n_states()];
        x0[..RIGID_STATES].copy_from_slice(&t.state[..RIGID_STATES]);
        let n_el = external.n_element_states;
        if n_el > 0 {
            let from = internal.element_state_start();
            x0[external.element_state_start()..].copy_from_slice(&t.state[from..from + n_el]);
        }
        let fcs = Fcs::new(external, &x0, &t.effectors, options, dt)?;
        let alloc = Allocator::new(external, &x0, &t.effectors, &AllocationOptions::default())?;
        let health = vec![EffectorState::HEALTHY; internal.n_effectors()];
        Ok(ClosedLoop { dx: vec![0.0; n_states], sim, fcs, alloc, health, session_laws: options.laws })
    }

    /// Adds `dv` (NED, m/s) to the current velocity (a gust-like perturbation).
    pub fn perturb_velocity(&mut self, dv_ned: [f64; 3]) -> Result<(), ControlError> {
        let mut x = self.sim.state().to_vec();
        let mut rb = RigidBody::read(&x);
        rb.velocity_body += rb.attitude.inverse() * DVec3::from(dv_ned);
        rb.write(&mut x);
        let commands = self.sim.commands().to_vec();
        self.sim.set_state(&x, &commands).map_err(engine("closed-loop perturbation"))
    }

    /// The measured state the node would publish for the current state (`AircraftState`),
    /// its angular acceleration evaluated at the achieved effector values (the node of a
    /// session runs external actuators: it sees no actuator rates).
    pub fn measured(&mut self) -> MeasuredState {
        let (ac, x) = (self.sim.aircraft(), self.sim.state());
        let mut m = MeasuredState::from_state(x);
        let achieved = &x[RIGID_STATES..RIGID_STATES + ac.n_effectors()];
        state_derivative(ac, x, achieved, self.sim.environment(), &mut self.dx);
        m.angular_acceleration_body = [self.dx[OMEGA], self.dx[OMEGA + 1], self.dx[OMEGA + 2]];
        m
    }

    /// One step with the pilot's input; returns the sample of the state the FCS saw, or
    /// why the engine refused the allocation's commands or diverged.
    pub fn advance(&mut self, pilot: &PilotValues) -> Result<Sample, ControlError> {
        let t = self.sim.time_s();
        let s = self.measured();
        let dt = self.sim.dt();
        // The laws the pilot's mode asks for, engaged in flight as the fcs bridge does.
        let laws = decode_mode(pilot.mode, &self.session_laws)?;
        if laws != self.fcs.laws() {
            self.fcs.engage(laws)?;
        }
        let demand = self.fcs.step(&s, pilot, dt);
        let u = self.alloc.allocate(demand.force_body, demand.moment_body, &self.health);
        self.sim.set_commands(u).map_err(engine("closed-loop commands"))?;
        self.sim.step().map_err(engine("closed-loop step"))?;
        Ok(Sample {
            t,
            euler: s.euler,
            rates: s.body_rates,
            position_ned: s.position_ned,
            velocity_ned: s.velocity_ned,
            refs: *self.fcs.references(),
            demand,
        })
    }

    /// `steps` steps, the pilot a function of the simulation time; stops at the first
    /// refusal of the engine.
    pub fn run(&mut self, steps: u64, mut pilot: impl FnMut(f64) -> PilotValues) -> Result<Vec<Sample>, ControlError> {
        (0..steps)
            .map(|_| {
                let p = pilot(self.sim.time_s());
                self.advance(&p)
            })
            .collect()
    }
}

/// A refusal of the engine while doing `what`.
fn engine(what: &'static str) -> impl Fn(SimulationError) -> ControlError {
    move |source| ControlError::Engine { what, source: Box::new(source) }
}
