//! Effectors by name or index, their health (stuck, failed) and how a failure changes what
//! an effector is given.

use super::error::SimulationError;
use crate::description::EffectorKind;
use crate::model::Aircraft;

/// Health of one effector.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum EffectorHealth {
    /// Follows its command.
    #[default]
    Healthy,
    /// Gives nothing: a rotor's speed or thrust goes to its minimum (zero when zero is in
    /// range); any other effector stays where it was (no actuator force).
    Failed,
    /// Frozen at the value it had when the failure was applied.
    Stuck,
}

/// An effector named by its index in the aircraft's effector table or by its name.
pub trait EffectorId {
    /// The index of this effector in `aircraft`, or why there is none.
    fn index_in(&self, aircraft: &Aircraft) -> Result<usize, SimulationError>;
}

impl EffectorId for usize {
    fn index_in(&self, aircraft: &Aircraft) -> Result<usize, SimulationError> {
        let count = aircraft.n_effectors();
        if *self < count {
            Ok(*self)
        } else {
            Err(SimulationError::EffectorIndex { index: *self, count })
        }
    }
}

impl EffectorId for &str {
    fn index_in(&self, aircraft: &Aircraft) -> Result<usize, SimulationError> {
        aircraft.effector_index(self).ok_or_else(|| SimulationError::UnknownEffector {
            name: (*self).to_string(),
            known: aircraft.effectors.iter().map(|e| e.name.as_str()).collect::<Vec<_>>().join(", "),
        })
    }
}

impl EffectorId for String {
    fn index_in(&self, aircraft: &Aircraft) -> Result<usize, SimulationError> {
        self.as_str().index_in(aircraft)
    }
}

/// Idle value of each effector (SI): rotor speed and thrust at their minimum (zero when
/// zero is in range), others at their trim reference.
pub fn idle_values(aircraft: &Aircraft) -> Vec<f64> {
    aircraft
        .effectors
        .iter()
        .map(|e| match e.kind {
            EffectorKind::RotorSpeed | EffectorKind::Thrust => e.clamp(0.0),
            _ => e.reference,
        })
        .collect()
}

/// The commands after failures: a failed or stuck effector gets its held value.
pub(super) fn apply_failures(applied: &mut [f64], commands: &[f64], health: &[EffectorHealth], frozen: &[f64]) {
    for (((a, h), &c), &f) in applied.iter_mut().zip(health).zip(commands).zip(frozen) {
        *a = match h {
            EffectorHealth::Healthy => c,
            _ => f,
        };
    }
}
