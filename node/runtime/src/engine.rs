//! The node's physics: a [`Simulation`] (the engine's one stepper: aircraft, state,
//! integrator, environment, held commands and effector failures) and the outputs of its
//! current state as the node publishes them. One [`Engine::step`] integrates one fixed `dt`
//! with the command held (zero-order hold) and refreshes the outputs of the new state. What
//! is the node's own stays here: the echo mode of the I/O benchmark
//! ([`Engine::step_without_physics`]) and the capacity of the fixed-size messages
//! ([`check_capacity`]). The node may step the linear models of [`crate::linear`] instead
//! of the nonlinear engine ([`Engine::with_plant`]): the simulation then still trims, holds
//! the commands, the effectors' health, the wind and the clock, and the linear plant owns
//! the state.

use glam::DVec3;
use vtol_dynamics::description::LoadedDescription;
use vtol_dynamics::dynamics::{Diagnostics, Environment};
use vtol_dynamics::model::{ActuatorMode, Aircraft};
use vtol_dynamics::simulation::{self, Simulation, SimulationError, StartPoint};
use vtol_dynamics::state::{RigidBody, OMEGA, VEL};
use vtol_dynamics::trim::FlightCondition;

pub use vtol_dynamics::simulation::{idle_values, EffectorHealth};

use crate::error::{CapacityError, NodeError};
use crate::linear::{LinearPlant, LinearPlantError, Plant, PlantOptions, Schedule};

/// Where a run starts.
#[derive(Clone, Debug, PartialEq)]
pub enum Initial {
    /// Trim at a flight condition.
    Trim(FlightCondition),
    /// A given rigid-body state and effector values (SI), no trim.
    State {
        /// Position, velocity, attitude and rates.
        rigid: RigidBody,
        /// Every effector's value (SI, effector order): the actuator states and the
        /// commands held.
        effectors: Vec<f64>,
    },
    /// At rest on the ground plane on the gear, rotors stopped (rotor-speed effectors at
    /// their minimum), every other effector at its trim reference. The TrimPoint (the
    /// controllers' design point and the failsafe's hold) is the free-air hover trim at the
    /// ground's height.
    OnGround,
}

/// Outputs of the current state, evaluated with the command that led to it.
#[derive(Clone, Debug, PartialEq)]
pub struct Outputs {
    /// The rigid-body state.
    pub rigid: RigidBody,
    /// Roll, pitch, yaw (3-2-1), rad.
    pub euler: [f64; 3],
    /// Velocity of the CG relative to the earth, NED, m/s.
    pub velocity_ned: DVec3,
    /// Body-axis linear acceleration u̇, v̇, ẇ (m/s²).
    pub accel_body: DVec3,
    /// Body angular acceleration ṗ, q̇, ṙ (rad/s²).
    pub angular_accel_body: DVec3,
    /// Loads, air data and specific force of the evaluation.
    pub diag: Diagnostics,
    /// Achieved effector values (SI).
    pub effectors: Vec<f64>,
    /// Largest total normal load on the gear so far (touchdown loads), N; 0 without a
    /// ground plane or gear.
    pub peak_gear_load_n: f64,
}

/// Loads the aircraft file text with `--set`-style `overrides` and builds it: the front
/// door's loader, its errors placed in the node's terms.
pub fn load_aircraft(
    text: &str,
    source_name: &str,
    overrides: &[String],
    mode: ActuatorMode,
) -> Result<(LoadedDescription, Aircraft), NodeError> {
    simulation::parse_overrides(overrides).and_then(|overrides| simulation::load_aircraft(text, source_name, &overrides, mode)).map_err(
        |e| match e {
            SimulationError::Build { source, .. } => NodeError::Build { path: source_name.into(), source },
            SimulationError::Description(source) => NodeError::Description { path: source_name.into(), source },
            other => NodeError::Simulation(Box::new(other)),
        },
    )
}

/// The physics of one node: its simulation and the outputs of the current state.
pub struct Engine {
    sim: Simulation,
    /// The design point published as the TrimPoint when the run does not start from it:
    /// the free-air hover trim at the ground's height for a start on the ground.
    design: Option<StartPoint>,
    /// The outputs of the current state, refreshed after every change of it.
    pub outputs: Outputs,
    /// The linear plant, when the node steps it instead of the simulation.
    linear: Option<LinearPlant>,
    /// The linear plant's airspeed grid as configured (empty: the initial airspeed).
    linear_grid: Vec<f64>,
    /// The linear plant's inputs over the last step, after failures (SI).
    applied: Vec<f64>,
}

impl Engine {
    /// The engine of `ac` in `env` with step `dt` s, started at `initial`, stepping the
    /// nonlinear model.
    pub fn new(ac: Aircraft, env: Environment, dt: f64, initial: &Initial) -> Result<Engine, NodeError> {
        Self::with_plant(ac, env, dt, initial, &PlantOptions::default())
    }

    /// [`Engine::new`] stepping the model `plant` says: for the linear one, its grid is
    /// trimmed and linearised first, at the initial condition's altitude.
    pub fn with_plant(ac: Aircraft, env: Environment, dt: f64, initial: &Initial, plant: &PlantOptions) -> Result<Engine, NodeError> {
        let n_eff = ac.n_effectors();
        let outputs = Outputs {
            rigid: RigidBody::at_rest(),
            euler: [0.0; 3],
            velocity_ned: DVec3::ZERO,
            accel_body: DVec3::ZERO,
            angular_accel_body: DVec3::ZERO,
            diag: Diagnostics::new(&ac),
            effectors: vec![0.0; n_eff],
            peak_gear_load_n: 0.0,
        };
        let mut sim = Simulation::new(ac, dt).map_err(engine_error)?;
        sim.set_environment(env).map_err(engine_error)?;
        let linear = match plant.plant {
            Plant::Nonlinear => None,
            Plant::Linear => {
                let (altitude_m, speed) = match initial {
                    Initial::Trim(fc) => (fc.altitude_m, fc.airspeed_m_s),
                    Initial::State { rigid, .. } => (-rigid.position_ned.z, rigid.velocity_body.length()),
                    Initial::OnGround => return Err(LinearPlantError::Ground("a start on the ground").into()),
                };
                let grid = if plant.airspeeds_m_s.is_empty() { vec![speed] } else { plant.airspeeds_m_s.clone() };
                let schedule = Schedule::build(sim.aircraft(), sim.environment(), altitude_m, &grid)?;
                Some(LinearPlant::new(schedule, sim.state()))
            }
        };
        let applied = vec![0.0; n_eff];
        let linear_grid = plant.airspeeds_m_s.clone();
        let mut engine = Engine { sim, design: None, outputs, linear, linear_grid, applied };
        engine.reset(initial)?;
        Ok(engine)
    }

    /// The linear plant, when the engine steps it.
    pub fn linear_plant(&self) -> Option<&LinearPlant> {
        self.linear.as_ref()
    }

    /// Trims (or takes the given state) and makes it the current state; the step counter
    /// and the effectors' health are kept so that steps stay monotonic over a session.
    pub fn reset(&mut self, initial: &Initial) -> Result<(), NodeError> {
        self.design = None;
        match initial {
            Initial::Trim(fc) => {
                self.sim.trim(fc).map_err(engine_error)?;
                self.rebuild_linear_at(fc)?;
            }
            Initial::OnGround if self.linear.is_some() => return Err(LinearPlantError::Ground("a start on the ground").into()),
            Initial::OnGround => {
                let env = *self.sim.environment();
                let Some(ground) = env.ground else {
                    return Err(engine_error(SimulationError::NoGround("no ground plane is set")));
                };
                self.sim.set_environment(vtol_dynamics::dynamics::Environment { ground: None, ..env }).map_err(engine_error)?;
                let hover = FlightCondition { altitude_m: ground.height_m, ..FlightCondition::level(0.0) };
                let trimmed = self.sim.trim(&hover).map(drop).map_err(engine_error);
                let restored = self.sim.set_environment(env).map_err(engine_error);
                trimmed?;
                restored?;
                self.design = Some(self.sim.start_point().clone());
                let effectors: Vec<f64> = self
                    .sim
                    .aircraft()
                    .effectors
                    .iter()
                    .map(|e| if e.kind == vtol_dynamics::description::EffectorKind::RotorSpeed { e.min } else { e.reference })
                    .collect();
                self.sim.rest_on_ground(&effectors).map_err(engine_error)?;
            }
            Initial::State { rigid, effectors } => {
                let expected = self.sim.aircraft().n_effectors();
                if effectors.len() != expected {
                    return Err(NodeError::InitialEffectors { given: effectors.len(), expected });
                }
                self.sim.set_rigid_state(rigid, effectors).map_err(|e| match e {
                    SimulationError::NonFiniteState { .. } | SimulationError::NonFiniteCommand { .. } => NodeError::NonFiniteInitialState,
                    other => engine_error(other),
                })?;
            }
        }
        self.refresh_nonlinear();
        if let Some(lin) = &mut self.linear {
            lin.set_state(self.sim.state());
            self.applied.copy_from_slice(self.sim.applied_commands());
        }
        self.refresh_linear();
        Ok(())
    }

    /// A reset of the linear plant at another altitude than its grid's: the grid is
    /// trimmed and linearised again there.
    fn rebuild_linear_at(&mut self, fc: &FlightCondition) -> Result<(), NodeError> {
        let Some(lin) = &mut self.linear else { return Ok(()) };
        if lin.schedule().altitude_m == fc.altitude_m {
            return Ok(());
        }
        let grid = if self.linear_grid.is_empty() { vec![fc.airspeed_m_s] } else { self.linear_grid.clone() };
        lin.set_schedule(Schedule::build(self.sim.aircraft(), self.sim.environment(), fc.altitude_m, &grid)?);
        Ok(())
    }

    /// Turns the current state (and the trim point) by `heading` rad about the earth
    /// vertical: the trim is computed at heading 0, any heading is the same trim.
    pub fn rotate_heading(&mut self, heading: f64) -> Result<(), NodeError> {
        self.sim.rotate_heading(heading).map_err(engine_error)?;
        if let Some(lin) = &mut self.linear {
            lin.rotate_heading(heading);
        }
        self.refresh();
        Ok(())
    }

    /// The simulation stepped (read-only: the node changes it through the engine).
    pub fn simulation(&self) -> &Simulation {
        &self.sim
    }

    /// The aircraft.
    pub fn aircraft(&self) -> &Aircraft {
        self.sim.aircraft()
    }

    /// The fixed step, s.
    pub fn dt(&self) -> f64 {
        self.sim.dt()
    }

    /// The step the state belongs to (monotonic over a session, kept over a reset).
    pub fn steps_done(&self) -> u64 {
        self.sim.steps_done()
    }

    /// Continues from step `step` (a re-simulation joining a recording late).
    pub fn set_steps_done(&mut self, step: u64) {
        self.sim.set_steps_done(step);
    }

    /// The steady wind, NED, m/s.
    pub fn wind_ned(&self) -> DVec3 {
        self.sim.environment().wind_ned
    }

    /// Sets the steady wind (NED, m/s) from the next step on and refreshes the outputs of
    /// the current state with it.
    pub fn set_wind_ned(&mut self, wind_ned: [f64; 3]) -> Result<(), NodeError> {
        self.sim.set_wind_ned(wind_ned).map_err(engine_error)?;
        self.refresh();
        Ok(())
    }

    /// The trim point (or given state) the node started from or reset to.
    pub fn trim_point(&self) -> &StartPoint {
        self.design.as_ref().unwrap_or_else(|| self.sim.start_point())
    }

    /// The full state vector.
    pub fn state(&self) -> &[f64] {
        match &self.linear {
            Some(lin) => lin.state(),
            None => self.sim.state(),
        }
    }

    /// Simulated time, s.
    pub fn time_s(&self) -> f64 {
        self.sim.time_s()
    }

    /// Achieved effector values (SI): actuator states (internal) or the applied command.
    pub fn achieved(&self) -> &[f64] {
        match &self.linear {
            Some(lin) if self.sim.aircraft().actuator_mode == ActuatorMode::Internal => {
                &lin.state()[vtol_dynamics::state::ACTUATORS..vtol_dynamics::state::ACTUATORS + self.applied.len()]
            }
            Some(_) => &self.applied,
            None => self.sim.effector_states(),
        }
    }

    /// Health of every effector.
    pub fn health(&self) -> &[EffectorHealth] {
        self.sim.effector_health()
    }

    /// Sets the health of effector `i`. A failed or stuck effector is held at `value` (SI,
    /// within its limits; `None`: a failed rotor at its idle value, anything else where it
    /// is now).
    pub fn set_health(&mut self, i: usize, h: EffectorHealth, value: Option<f64>) -> Result<(), NodeError> {
        // The simulation's own state is not stepped under the linear plant: "where it is now"
        // is the linear plant's value.
        let value = match (&self.linear, self.sim.aircraft().effectors.get(i)) {
            (Some(_), Some(e)) if value.is_none() && h != EffectorHealth::Healthy => {
                let rotor = matches!(
                    e.kind,
                    vtol_dynamics::description::EffectorKind::RotorSpeed | vtol_dynamics::description::EffectorKind::Thrust
                );
                (h == EffectorHealth::Stuck || !rotor).then(|| self.achieved()[i])
            }
            _ => value,
        };
        self.sim.fail_effector(i, h, value).map_err(|e| match e {
            SimulationError::EffectorIndex { index, count } => NodeError::EffectorIndex { index, count },
            other => engine_error(other),
        })
    }

    /// The value a failed or stuck effector is held at.
    pub fn frozen_value(&self, i: usize) -> f64 {
        self.sim.held_values()[i]
    }

    /// Integrates one step with `command` (SI, effector order) held.
    pub fn step(&mut self, command: &[f64]) -> Result<(), NodeError> {
        if self.linear.is_some() {
            return self.step_linear(command);
        }
        self.sim.set_commands(command).map_err(engine_error)?;
        self.sim.step().map_err(engine_error)?;
        self.refresh();
        Ok(())
    }

    /// Advances the step counter without physics (the I/O benchmark's echo mode).
    pub fn step_without_physics(&mut self) {
        self.sim.set_steps_done(self.sim.steps_done() + 1);
    }

    /// [`Engine::step`] of the linear plant: the commands checked and held by the
    /// simulation, failures applied as it applies them, the linear model integrated.
    fn step_linear(&mut self, command: &[f64]) -> Result<(), NodeError> {
        self.sim.set_commands(command).map_err(engine_error)?;
        let (health, held) = (self.sim.effector_health(), self.sim.held_values());
        for (((a, h), &c), &f) in self.applied.iter_mut().zip(health).zip(command).zip(held) {
            *a = if *h == EffectorHealth::Healthy { c } else { f };
        }
        let wind = self.sim.environment().wind_ned;
        let step = self.sim.steps_done() + 1;
        if let Some(lin) = &mut self.linear {
            lin.step(&self.applied, wind, self.sim.dt()).map_err(|index| NodeError::Diverged { step, index })?;
        }
        self.sim.set_steps_done(step);
        self.refresh();
        Ok(())
    }

    /// Recomputes the outputs at the current state with the applied command.
    pub fn refresh(&mut self) {
        if self.linear.is_some() {
            self.refresh_linear();
        } else {
            self.refresh_nonlinear();
        }
    }

    /// The outputs of the linear plant's state: kinematics exact, accelerations and loads
    /// the linear model's (the module doc of [`crate::linear`] lists them). The fields no
    /// linear output stands for (rotor wrenches in rotor axes, the CG offset) keep their
    /// values at the trim the plant started from.
    fn refresh_linear(&mut self) {
        let Some(lin) = &mut self.linear else { return };
        let env = self.sim.environment();
        lin.refresh(&self.applied, env.wind_ned);
        let (x, dx) = (lin.state(), lin.derivative());
        let o = &mut self.outputs;
        o.rigid = RigidBody::read(x);
        o.euler = o.rigid.euler();
        o.velocity_ned = o.rigid.velocity_ned();
        o.accel_body = DVec3::new(dx[VEL], dx[VEL + 1], dx[VEL + 2]);
        o.angular_accel_body = DVec3::new(dx[OMEGA], dx[OMEGA + 1], dx[OMEGA + 2]);
        crate::linear::schedule::write_outputs(lin.outputs(), &mut o.diag);
        let rb = &o.rigid;
        o.diag.air = env.atmosphere.at(-rb.position_ned.z);
        o.diag.airspeed_body = rb.velocity_body - rb.attitude.conjugate() * env.wind_ned;
        // What an accelerometer reads: v̇ + ω × v − g (body axes).
        let g_body = rb.attitude.conjugate() * DVec3::new(0.0, 0.0, env.gravity);
        o.diag.specific_force = o.accel_body + rb.rates_body.cross(rb.velocity_body) - g_body;
        let achieved = match self.sim.aircraft().actuator_mode {
            ActuatorMode::Internal => &x[vtol_dynamics::state::ACTUATORS..vtol_dynamics::state::ACTUATORS + self.applied.len()],
            ActuatorMode::External => &self.applied,
        };
        o.effectors.copy_from_slice(achieved);
    }

    /// The outputs of the simulation's current state.
    fn refresh_nonlinear(&mut self) {
        let o = &mut self.outputs;
        let sim = &mut self.sim;
        let d = sim.diagnostics();
        o.diag.elements.copy_from_slice(&d.elements);
        o.diag.rotors.copy_from_slice(&d.rotors);
        o.diag.total = d.total;
        o.diag.air = d.air;
        o.diag.airspeed_body = d.airspeed_body;
        o.diag.specific_force = d.specific_force;
        o.diag.contacts.copy_from_slice(&d.contacts);
        o.diag.contact_total = d.contact_total;
        o.diag.cg_offset_body = d.cg_offset_body;
        let gear_load: f64 = d.contacts.iter().map(|c| c.normal_force_n).sum();
        o.peak_gear_load_n = o.peak_gear_load_n.max(gear_load);
        let dx = sim.state_derivative();
        o.accel_body = DVec3::new(dx[VEL], dx[VEL + 1], dx[VEL + 2]);
        o.angular_accel_body = DVec3::new(dx[OMEGA], dx[OMEGA + 1], dx[OMEGA + 2]);
        o.rigid = sim.rigid_body();
        o.euler = o.rigid.euler();
        o.velocity_ned = o.rigid.velocity_ned();
        o.effectors.copy_from_slice(sim.effector_states());
    }
}

/// A refusal of the simulation in the node's terms: the trim and a divergence keep their
/// own variants (their messages are what the node has always said), the rest is carried.
fn engine_error(e: SimulationError) -> NodeError {
    match e {
        SimulationError::Trim(source) => NodeError::Trim(source),
        SimulationError::NonFiniteTrim { .. } => NodeError::NonFiniteInitialState,
        SimulationError::Diverged { step, index, .. } => NodeError::Diverged { step, index },
        other => NodeError::Simulation(Box::new(other)),
    }
}

/// Whether the aircraft fits the fixed-size messages (effectors, rotors, elements); else
/// why not. The node refuses such a file, so `vtol check` does too.
pub fn check_capacity(ac: &Aircraft) -> Result<(), CapacityError> {
    use vtol_messages::{MAX_EFFECTORS, MAX_ELEMENTS, MAX_ROTORS};
    if ac.n_effectors() > MAX_EFFECTORS || ac.rotors.len() > MAX_ROTORS || ac.elements.len() > MAX_ELEMENTS {
        return Err(CapacityError { effectors: ac.n_effectors(), rotors: ac.rotors.len(), elements: ac.elements.len() });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quad(mode: ActuatorMode) -> Aircraft {
        let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../aircraft/quadrotor.toml")).unwrap();
        load_aircraft(&text, "quadrotor.toml", &[], mode).unwrap().1
    }

    /// The quadrotor on four legs, started on the ground: at rest on its gear, it lifts
    /// off at 1.1 × hover thrust, falls back with its rotors stopped, and the outputs keep
    /// the touchdown load (the peak of the gear's normal loads), above the weight.
    #[test]
    fn starts_on_the_ground_lifts_off_and_reports_the_touchdown_load() {
        let mut text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../aircraft/quadrotor.toml")).unwrap();
        for (x, y) in [(0.12, 0.12), (0.12, -0.12), (-0.12, 0.12), (-0.12, -0.12)] {
            text += &format!(
                "\n[[gear]]\nname = \"leg_{x}_{y}\"\nposition_m = [{x}, {y}, 0.15]\nspring_n_per_m = 2000.0\ndamping_n_s_per_m = 40.0\n"
            );
        }
        let ac = load_aircraft(&text, "quadrotor+gear", &[], ActuatorMode::Internal).unwrap().1;
        let weight = ac.mass_kg * vtol_dynamics::atmosphere::G0;
        let hover = (weight / (4.0 * 1.2451e-5)).sqrt();
        let env = Environment { ground: Some(vtol_dynamics::ground::GroundPlane::at(0.0)), ..Environment::default() };
        let mut e = Engine::new(ac, env, 2e-3, &Initial::OnGround).unwrap();
        let carried: f64 = e.outputs.diag.contacts.iter().map(|c| c.normal_force_n).sum();
        assert!((carried - weight).abs() < 0.01 * weight, "{carried} N on the gear, weight {weight} N");
        // The design point is the free-air hover trim at the ground's height.
        let design = e.trim_point();
        assert!(design.condition.is_some() && design.residual_norm < 1e-8);
        assert!(design.effectors.iter().all(|&w| (w - hover).abs() < 1e-6 * hover), "{:?} against {hover}", design.effectors);
        let z0 = e.outputs.rigid.position_ned.z;
        for _ in 0..500 {
            e.step(&[1.1f64.sqrt() * hover; 4]).unwrap();
        }
        assert!(e.outputs.rigid.position_ned.z < z0 - 0.1, "lifted off: {}", e.outputs.rigid.position_ned.z - z0);
        assert!(e.outputs.diag.contacts.iter().all(|c| c.normal_force_n == 0.0));
        for _ in 0..2000 {
            e.step(&[0.0; 4]).unwrap();
        }
        assert!(e.outputs.velocity_ned.length() < 1e-3, "at rest again: {}", e.outputs.velocity_ned);
        assert!(e.outputs.peak_gear_load_n > 1.5 * weight, "touchdown load {} N", e.outputs.peak_gear_load_n);
    }

    #[test]
    fn trimmed_hover_stays_put() {
        for mode in [ActuatorMode::Internal, ActuatorMode::External] {
            let mut e = Engine::new(quad(mode), Environment::default(), 1e-3, &Initial::Trim(FlightCondition::level(0.0))).unwrap();
            let u = e.trim_point().effectors.clone();
            let p0 = e.outputs.rigid.position_ned;
            for _ in 0..10_000 {
                e.step(&u).unwrap();
            }
            let drift = (e.outputs.rigid.position_ned - p0).length();
            assert!(drift < 1e-3, "{mode:?}: drift {drift} m");
            assert_eq!(e.steps_done(), 10_000);
        }
    }

    #[test]
    fn stuck_and_failed_effectors() {
        let mut e =
            Engine::new(quad(ActuatorMode::External), Environment::default(), 1e-3, &Initial::Trim(FlightCondition::level(0.0))).unwrap();
        let trim = e.trim_point().effectors.clone();
        e.set_health(0, EffectorHealth::Failed, None).unwrap();
        e.set_health(1, EffectorHealth::Stuck, None).unwrap();
        let mut u = trim.clone();
        u[1] += 50.0;
        e.step(&u).unwrap();
        assert_eq!(e.achieved()[0], 0.0);
        assert_eq!(e.achieved()[1], trim[1]);
        assert!(e.set_health(9, EffectorHealth::Failed, None).is_err());
    }
}
