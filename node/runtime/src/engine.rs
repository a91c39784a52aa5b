//! The node's physics, pure: the aircraft, its state, the integrator, the environment and
//! the injected effector failures. One [`Engine::step`] integrates one fixed `dt` with the
//! command held (zero-order hold) and refreshes the outputs of the new state.

use glam::DVec3;
use vtol_dynamics::description::{self, EffectorKind, LoadedDescription, Override};
use vtol_dynamics::dynamics::{evaluate, Diagnostics, Environment};
use vtol_dynamics::integrate::Rk4;
use vtol_dynamics::model::{ActuatorMode, Aircraft};
use vtol_dynamics::simulate::MAX_DT_OVER_TAU;
use vtol_dynamics::state::{RigidBody, ACTUATORS, RIGID_STATES};
use vtol_dynamics::trim::{self, FlightCondition, TrimOptions, TrimResult};

use crate::error::{CapacityError, NodeError};

/// Health of one effector as the node applies it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum EffectorHealth {
    #[default]
    Healthy,
    /// Gives nothing: rotor speed and thrust go to their minimum (and zero when in range),
    /// other effectors stay where they were (no actuator force).
    Failed,
    /// Frozen at the value it had when the failure was applied.
    Stuck,
}

/// Where a run starts.
#[derive(Clone, Debug, PartialEq)]
pub enum Initial {
    /// Trim at a flight condition.
    Trim(FlightCondition),
    /// A given rigid-body state and effector values (SI), no trim.
    State { rigid: RigidBody, effectors: Vec<f64> },
}

/// A trim point: the state and effector values the node started from or reset to.
#[derive(Clone, Debug, PartialEq)]
pub struct TrimPointData {
    pub condition: Option<FlightCondition>,
    pub state: Vec<f64>,
    pub effectors: Vec<f64>,
    pub residual_norm: f64,
}

/// Outputs of the current state, evaluated with the command that led to it.
#[derive(Clone, Debug, PartialEq)]
pub struct Outputs {
    pub rigid: RigidBody,
    pub euler: [f64; 3],
    pub velocity_ned: DVec3,
    /// Body-axis linear acceleration u̇, v̇, ẇ (m/s²).
    pub accel_body: DVec3,
    /// Body angular acceleration ṗ, q̇, ṙ (rad/s²).
    pub angular_accel_body: DVec3,
    pub diag: Diagnostics,
    /// Achieved effector values (SI).
    pub effectors: Vec<f64>,
}

/// Loads the aircraft file text and builds it.
pub fn load_aircraft(
    text: &str,
    source_name: &str,
    overrides: &[String],
    mode: ActuatorMode,
) -> Result<(LoadedDescription, Aircraft), NodeError> {
    let overrides = overrides
        .iter()
        .map(|s| Override::parse(s))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|source| NodeError::Description { path: source_name.into(), source })?;
    let loaded =
        description::parse(text, source_name, &overrides).map_err(|source| NodeError::Description { path: source_name.into(), source })?;
    let ac = Aircraft::build(&loaded, mode).map_err(|source| NodeError::Build { path: source_name.into(), source })?;
    Ok((loaded, ac))
}

/// Idle value of each effector: rotor speed and thrust at their minimum (0 when 0 is in
/// range), others at their trim reference.
pub fn idle_values(ac: &Aircraft) -> Vec<f64> {
    ac.effectors
        .iter()
        .map(|e| match e.kind {
            EffectorKind::RotorSpeed | EffectorKind::Thrust => e.clamp(0.0),
            _ => e.reference,
        })
        .collect()
}

/// The physics of one node.
pub struct Engine {
    pub ac: Aircraft,
    pub env: Environment,
    pub dt: f64,
    x: Vec<f64>,
    rk4: Rk4,
    dx: Vec<f64>,
    /// The command actually integrated (after failures), SI.
    applied: Vec<f64>,
    pub health: Vec<EffectorHealth>,
    /// Value a stuck or failed effector is held at.
    frozen: Vec<f64>,
    pub step: u64,
    pub outputs: Outputs,
    pub trim_point: TrimPointData,
}

impl Engine {
    pub fn new(ac: Aircraft, env: Environment, dt: f64, initial: &Initial) -> Result<Engine, NodeError> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(NodeError::invalid(format!("dt {dt} s must be a positive finite number")));
        }
        if ac.actuator_mode == ActuatorMode::Internal {
            for e in &ac.effectors {
                if dt > MAX_DT_OVER_TAU * e.actuator.time_constant_s {
                    return Err(NodeError::invalid(format!(
                        "dt {dt} s is too large for the actuator of `{}` (τ = {} s; dt ≤ {MAX_DT_OVER_TAU}·τ)",
                        e.name, e.actuator.time_constant_s
                    )));
                }
            }
        }
        let n_eff = ac.n_effectors();
        let diag = Diagnostics::new(&ac);
        let outputs = Outputs {
            rigid: RigidBody::at_rest(),
            euler: [0.0; 3],
            velocity_ned: DVec3::ZERO,
            accel_body: DVec3::ZERO,
            angular_accel_body: DVec3::ZERO,
            diag,
            effectors: vec![0.0; n_eff],
        };
        let mut engine = Engine {
            rk4: Rk4::for_aircraft(&ac),
            dx: vec![0.0; ac.n_states()],
            x: vec![0.0; ac.n_states()],
            applied: vec![0.0; n_eff],
            health: vec![EffectorHealth::Healthy; n_eff],
            frozen: vec![0.0; n_eff],
            step: 0,
            outputs,
            trim_point: TrimPointData { condition: None, state: vec![], effectors: vec![], residual_norm: 0.0 },
            ac,
            env,
            dt,
        };
        engine.reset(initial)?;
        Ok(engine)
    }

    /// Trims (or takes the given state) and makes it the current state; the step counter
    /// is kept so that steps stay monotonic over a session.
    pub fn reset(&mut self, initial: &Initial) -> Result<(), NodeError> {
        let tp = match initial {
            Initial::Trim(fc) => {
                let r: TrimResult = trim::trim(&self.ac, fc, &self.env, &TrimOptions::default()).map_err(NodeError::Trim)?;
                TrimPointData { condition: Some(*fc), state: r.state, effectors: r.effectors, residual_norm: r.residual_norm }
            }
            Initial::State { rigid, effectors } => {
                if effectors.len() != self.ac.n_effectors() {
                    return Err(NodeError::InitialEffectors { given: effectors.len(), expected: self.ac.n_effectors() });
                }
                let mut x = vec![0.0; self.ac.n_states()];
                rigid.write(&mut x);
                if self.ac.actuator_mode == ActuatorMode::Internal {
                    x[ACTUATORS..ACTUATORS + effectors.len()].copy_from_slice(effectors);
                }
                TrimPointData { condition: None, state: x, effectors: effectors.clone(), residual_norm: f64::NAN }
            }
        };
        if tp.state.iter().chain(&tp.effectors).any(|v| !v.is_finite()) {
            return Err(NodeError::NonFiniteInitialState);
        }
        self.x.copy_from_slice(&tp.state);
        self.applied.copy_from_slice(&tp.effectors);
        self.trim_point = tp;
        self.refresh();
        Ok(())
    }

    /// Turns the current state (and the trim point) by `heading` rad about the earth
    /// vertical: the trim is computed at heading 0, any heading is the same trim.
    pub fn rotate_heading(&mut self, heading: f64) {
        let yaw = glam::DQuat::from_rotation_z(heading);
        for x in [&mut self.x, &mut self.trim_point.state] {
            let mut rb = RigidBody::read(x);
            rb.attitude = (yaw * rb.attitude).normalize();
            rb.position_ned = yaw * rb.position_ned;
            rb.write(x);
        }
        self.refresh();
    }

    pub fn state(&self) -> &[f64] {
        &self.x
    }

    pub fn time_s(&self) -> f64 {
        self.step as f64 * self.dt
    }

    /// Achieved effector values (SI): actuator states (internal) or the applied command.
    pub fn achieved(&self) -> &[f64] {
        match self.ac.actuator_mode {
            // Only the actuator block: element states (dynamic inflow) follow it.
            ActuatorMode::Internal => &self.x[ACTUATORS..ACTUATORS + self.ac.n_effectors()],
            ActuatorMode::External => &self.applied,
        }
    }

    /// Sets the health of effector `i`. A failed or stuck effector is held at `value` (SI;
    /// `None`: a failed rotor at its idle value, anything else where it is now).
    pub fn set_health(&mut self, i: usize, h: EffectorHealth, value: Option<f64>) -> Result<(), NodeError> {
        if i >= self.health.len() {
            return Err(NodeError::EffectorIndex { index: i, count: self.health.len() });
        }
        let e = &self.ac.effectors[i];
        self.frozen[i] = match (value, h, e.kind) {
            (Some(v), _, _) => v,
            (None, EffectorHealth::Failed, EffectorKind::RotorSpeed | EffectorKind::Thrust) => e.clamp(0.0),
            _ => self.achieved()[i],
        };
        self.health[i] = h;
        Ok(())
    }

    /// The value a failed or stuck effector is held at.
    pub fn frozen_value(&self, i: usize) -> f64 {
        self.frozen[i]
    }

    /// The command after failures.
    fn apply_failures(&mut self, command: &[f64]) {
        for (((a, h), &c), &f) in self.applied.iter_mut().zip(&self.health).zip(command).zip(&self.frozen) {
            *a = match h {
                EffectorHealth::Healthy => c,
                _ => f,
            };
        }
    }

    /// Integrates one step with `command` (SI, effector order) held.
    pub fn step(&mut self, command: &[f64]) -> Result<(), NodeError> {
        self.apply_failures(command);
        self.rk4.step(&self.ac, &mut self.x, &self.applied, &self.env, self.dt);
        self.step += 1;
        if let Some(i) = self.x.iter().position(|v| !v.is_finite()) {
            return Err(NodeError::Diverged { step: self.step, index: i });
        }
        self.refresh();
        Ok(())
    }

    /// Advances the step counter without physics (the I/O benchmark's echo mode).
    pub fn step_without_physics(&mut self) {
        self.step += 1;
    }

    /// Recomputes the outputs at the current state with the applied command.
    pub fn refresh(&mut self) {
        let o = &mut self.outputs;
        evaluate(&self.ac, &self.x, &self.applied, &self.env, &mut self.dx, &mut o.diag);
        o.rigid = RigidBody::read(&self.x);
        o.euler = o.rigid.euler();
        o.velocity_ned = o.rigid.velocity_ned();
        o.accel_body = DVec3::new(self.dx[3], self.dx[4], self.dx[5]);
        o.angular_accel_body = DVec3::new(self.dx[10], self.dx[11], self.dx[12]);
        let n = self.ac.n_effectors();
        match self.ac.actuator_mode {
            ActuatorMode::Internal => o.effectors.copy_from_slice(&self.x[RIGID_STATES..RIGID_STATES + n]),
            ActuatorMode::External => o.effectors.copy_from_slice(&self.applied),
        }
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

    #[test]
    fn trimmed_hover_stays_put() {
        for mode in [ActuatorMode::Internal, ActuatorMode::External] {
            let mut e = Engine::new(quad(mode), Environment::default(), 1e-3, &Initial::Trim(FlightCondition::level(0.0))).unwrap();
            let u = e.trim_point.effectors.clone();
            let p0 = e.outputs.rigid.position_ned;
            for _ in 0..10_000 {
                e.step(&u).unwrap();
            }
            let drift = (e.outputs.rigid.position_ned - p0).length();
            assert!(drift < 1e-3, "{mode:?}: drift {drift} m");
            assert_eq!(e.step, 10_000);
        }
    }

    #[test]
    fn stuck_and_failed_effectors() {
        let mut e =
            Engine::new(quad(ActuatorMode::External), Environment::default(), 1e-3, &Initial::Trim(FlightCondition::level(0.0))).unwrap();
        let trim = e.trim_point.effectors.clone();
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
