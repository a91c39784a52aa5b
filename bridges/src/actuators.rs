//! The actuators bridge: per effector, the aircraft file's actuator model (motor lag, servo
//! rate and position limits); failure injection from `SimControl`. Publishes the
//! `EffectorCommand` the node applies and `EffectorStatus`.

use serde::Deserialize;

/// `[actuators]` of a session file.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ActuatorOptions {}

/// What the actuators bridge did, printed when it stops.
#[derive(Clone, Debug, Default)]
pub struct ActuatorsReport {
    /// Steps handled.
    pub steps: u64,
}

impl std::fmt::Display for ActuatorsReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "actuators: {} steps", self.steps)
    }
}

/// Runs the actuators bridge of a session until `stop` is set.
pub fn run(
    ctx: &crate::BridgeContext,
    session: &crate::session::SessionFile,
    stop: &std::sync::atomic::AtomicBool,
) -> Result<ActuatorsReport, crate::BridgeError> {
    let _ = (ctx, session, stop);
    Err(crate::BridgeError::Design { what: "actuators".into(), why: "not implemented yet".into() })
}
