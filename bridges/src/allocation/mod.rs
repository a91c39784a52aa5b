//! The control-allocation bridge: `ControlDemand` → `EffectorDemand`, by the aircraft
//! file's mixers or a weighted pseudo-inverse of the control-effectiveness matrix with
//! saturation handling; failed effectors (from `EffectorStatus`) are excluded.

use serde::Deserialize;

/// `[allocation]` of a session file.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AllocationOptions {}

/// What the allocation bridge did, printed when it stops.
#[derive(Clone, Debug, Default)]
pub struct AllocationReport {
    /// Steps handled.
    pub steps: u64,
}

impl std::fmt::Display for AllocationReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "allocation: {} steps", self.steps)
    }
}

/// Runs the allocation bridge of a session until `stop` is set.
pub fn run(
    ctx: &crate::BridgeContext,
    session: &crate::session::SessionFile,
    stop: &std::sync::atomic::AtomicBool,
) -> Result<AllocationReport, crate::BridgeError> {
    let _ = (ctx, session, stop);
    Err(crate::BridgeError::Design { what: "allocation".into(), why: "not implemented yet".into() })
}
