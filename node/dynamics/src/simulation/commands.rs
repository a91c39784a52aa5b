//! What the caller feeds in between steps: effector commands (by name or index, held over
//! each step), and effector failures (stuck, failed) as the node injects them.

use super::error::SimulationError;
use super::health::{EffectorHealth, EffectorId};
use super::stepper::Simulation;
use crate::description::EffectorKind;
use crate::model::ActuatorMode;
use crate::state::ACTUATORS;

impl Simulation {
    /// The index of an effector given by index or name.
    pub fn effector_index(&self, id: impl EffectorId) -> Result<usize, SimulationError> {
        id.index_in(&self.ac)
    }

    /// Sets the command of one effector (SI: rad/s, rad, m, N as its kind), held from the
    /// next step until changed. Refuses a non-finite value and an unknown effector.
    pub fn set_command(&mut self, id: impl EffectorId, value: f64) -> Result<(), SimulationError> {
        let i = id.index_in(&self.ac)?;
        self.check_value("the command", i, value)?;
        self.commands[i] = value;
        Ok(())
    }

    /// Sets every command at once (SI, effector order); refuses a slice of another length
    /// or with a non-finite value, leaving the commands as they were.
    pub fn set_commands(&mut self, commands: &[f64]) -> Result<(), SimulationError> {
        self.check_commands(commands)?;
        self.commands.copy_from_slice(commands);
        Ok(())
    }

    /// The held commands (SI, effector order), as set.
    pub fn commands(&self) -> &[f64] {
        &self.commands
    }

    /// The commands integrated over the last step, after failures (SI): what the loads of
    /// the current state are evaluated with.
    pub fn applied_commands(&self) -> &[f64] {
        &self.applied
    }

    /// Fails effector `id` from the next step on. A failed or stuck effector is held at
    /// `value` (SI, within the effector's limits) or, with `None`, a failed rotor at its
    /// idle value and anything else where it is now. [`EffectorHealth::Healthy`] clears a
    /// failure.
    pub fn fail_effector(&mut self, id: impl EffectorId, health: EffectorHealth, value: Option<f64>) -> Result<(), SimulationError> {
        let i = id.index_in(&self.ac)?;
        let e = &self.ac.effectors[i];
        if let Some(v) = value {
            self.check_value("the held value", i, v)?;
            if v < e.min || v > e.max {
                return Err(SimulationError::OutOfLimits { effector: e.name.clone(), value: v, min: e.min, max: e.max });
            }
        }
        let held = match (value, health, e.kind) {
            (Some(v), _, _) => v,
            (None, EffectorHealth::Failed, EffectorKind::RotorSpeed | EffectorKind::Thrust) => e.clamp(0.0),
            _ => self.effector_states()[i],
        };
        self.frozen[i] = held;
        self.health[i] = health;
        Ok(())
    }

    /// Makes effector `id` healthy again: it follows its command from the next step.
    pub fn clear_failure(&mut self, id: impl EffectorId) -> Result<(), SimulationError> {
        self.fail_effector(id, EffectorHealth::Healthy, None)
    }

    /// Health of every effector (effector order).
    pub fn effector_health(&self) -> &[EffectorHealth] {
        &self.health
    }

    /// The value each failed or stuck effector is held at (SI; meaningless for a healthy
    /// one).
    pub fn held_values(&self) -> &[f64] {
        &self.frozen
    }

    /// Achieved effector values (SI, effector order): the actuator states when the engine
    /// runs the actuators, else the commands applied over the last step.
    pub fn effector_states(&self) -> &[f64] {
        match self.ac.actuator_mode {
            // Only the actuator block: element states (dynamic inflow) follow it.
            ActuatorMode::Internal => &self.x[ACTUATORS..ACTUATORS + self.ac.n_effectors()],
            ActuatorMode::External => &self.applied,
        }
    }

    pub(super) fn check_commands(&self, commands: &[f64]) -> Result<(), SimulationError> {
        let expected = self.ac.n_effectors();
        if commands.len() != expected {
            return Err(SimulationError::Length { what: "the commands", got: commands.len(), expected });
        }
        commands.iter().enumerate().try_for_each(|(i, &v)| self.check_value("the command", i, v))
    }

    fn check_value(&self, what: &'static str, index: usize, value: f64) -> Result<(), SimulationError> {
        if value.is_finite() {
            Ok(())
        } else {
            Err(SimulationError::NonFiniteCommand { what, effector: self.ac.effectors[index].name.clone(), index, value })
        }
    }
}
