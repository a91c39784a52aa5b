//! The flight-control-laws bridge: ACAH, ATT, SAS, TRC, ACVH, RCHH, VRC per axis, with
//! gains designed from the engine's linear model at the trim point. Publishes
//! `ControlDemand` (a body wrench demand).

use serde::Deserialize;

use crate::laws::{CommandScaling, LawSelection};

/// `[fcs]` of a session file.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FcsOptions {
    /// The law of each axis.
    pub laws: LawSelection,
    /// Full-stick authorities.
    pub scaling: CommandScaling,
}

/// What the fcs bridge did, printed when it stops.
#[derive(Clone, Debug, Default)]
pub struct FcsReport {
    /// Steps handled.
    pub steps: u64,
}

impl std::fmt::Display for FcsReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "fcs: {} steps", self.steps)
    }
}

/// Runs the fcs bridge of a session until `stop` is set.
pub fn run(
    ctx: &crate::BridgeContext,
    session: &crate::session::SessionFile,
    stop: &std::sync::atomic::AtomicBool,
) -> Result<FcsReport, crate::BridgeError> {
    let _ = (ctx, session, stop);
    Err(crate::BridgeError::Design { what: "fcs".into(), why: "not implemented yet".into() })
}
