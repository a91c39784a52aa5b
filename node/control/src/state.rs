//! The plain types the controllers read: what is measured of the aircraft, the trim point
//! they are designed about and the health of each effector. The bridges fill them from the
//! bus messages (`AircraftState`, `TrimPoint`, `EffectorStatus`) field for field.

use glam::DQuat;
use vtol_dynamics::state::{RigidBody, RIGID_STATES};

/// The measured rigid-body state (NED earth axes, FRD body axes, SI).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MeasuredState {
    /// Position, NED, m.
    pub position_ned: [f64; 3],
    /// Velocity in body axes, m/s.
    pub velocity_body: [f64; 3],
    /// Velocity in earth axes, m/s.
    pub velocity_ned: [f64; 3],
    /// Attitude quaternion body → NED, [w, x, y, z].
    pub quaternion: [f64; 4],
    /// Roll, pitch, yaw, rad.
    pub euler: [f64; 3],
    /// Body rates p, q, r, rad/s.
    pub body_rates: [f64; 3],
    /// Altitude above the NED origin, m.
    pub altitude: f64,
    /// Angular acceleration in body axes, rad/s² (0 when not measured).
    pub angular_acceleration_body: [f64; 3],
}

impl MeasuredState {
    /// The rigid-body part of the engine's state vector `x` (angular acceleration left at 0).
    pub fn from_state(x: &[f64]) -> MeasuredState {
        let rb = RigidBody::read(x);
        let q: DQuat = rb.attitude;
        MeasuredState {
            position_ned: rb.position_ned.to_array(),
            velocity_body: rb.velocity_body.to_array(),
            velocity_ned: rb.velocity_ned().to_array(),
            quaternion: [q.w, q.x, q.y, q.z],
            euler: rb.euler(),
            body_rates: rb.rates_body.to_array(),
            altitude: -rb.position_ned.z,
            angular_acceleration_body: [0.0; 3],
        }
    }
}

/// The trim point a controller is designed about: the rigid-body state and the effector
/// values (SI, aircraft order).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TrimReference {
    /// Position, NED, m.
    pub position_ned: [f64; 3],
    /// Velocity in body axes, m/s.
    pub velocity_body: [f64; 3],
    /// Attitude quaternion body → NED, [w, x, y, z].
    pub quaternion: [f64; 4],
    /// Body rates, rad/s.
    pub body_rates: [f64; 3],
    /// Effector values, SI.
    pub effectors: Vec<f64>,
}

impl TrimReference {
    /// The 13 rigid-body states (`vtol_dynamics::state` layout).
    pub fn rigid_state(&self) -> [f64; RIGID_STATES] {
        let mut x = [0.0; RIGID_STATES];
        x[0..3].copy_from_slice(&self.position_ned);
        x[3..6].copy_from_slice(&self.velocity_body);
        x[6..10].copy_from_slice(&self.quaternion);
        x[10..13].copy_from_slice(&self.body_rates);
        x
    }
}

/// Health of one effector.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum EffectorHealth {
    /// Works normally.
    #[default]
    Healthy,
    /// Produces nothing: its value goes to the failed value (e.g. a stopped rotor).
    Failed,
    /// Stuck at a value.
    Stuck,
}
