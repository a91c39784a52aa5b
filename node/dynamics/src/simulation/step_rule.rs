//! The step-size rule of the front door: when the engine integrates the actuators, the
//! fixed step must resolve the fastest of them (RK4's stability on a first-order lag).

use crate::model::Effector;

/// Largest dt/τ accepted for a first-order actuator the engine integrates: RK4 on
/// x' = −x/τ is stable for dt/τ < 2.785 (its real-axis stability limit); the margin keeps
/// the response free of numerical ringing.
pub const MAX_DT_OVER_TAU: f64 = 2.5;

/// The effector whose actuator has the smallest time constant.
pub fn fastest_actuator(effectors: &[Effector]) -> Option<&Effector> {
    effectors.iter().min_by(|a, b| a.actuator.time_constant_s.total_cmp(&b.actuator.time_constant_s))
}
