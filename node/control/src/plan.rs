//! What each bridge of a session is given by its launcher: its own options and the few facts
//! about the rest of the session its loop needs (which neighbours run), one struct per bridge.
//!
//! These live here, beside the options they carry, because both sides of the launch protocol
//! see this crate: the launcher and supervisor (`vtol-node`) write them into each process's
//! plan (`vtol_bus::launcher::ProcessPlan`), and the bridges (`vtol-bridges`) read them back,
//! and neither of those two crates may depend on the other (DESIGN.md, Layout). The
//! recorder's plan holds no control types: it lives with the launch protocol in `vtol-bus`.

use serde::{Deserialize, Serialize};

use crate::actuators::ActuatorOptions;
use crate::allocation::AllocationOptions;
use crate::fcs::FcsOptions;
use crate::laws::{CommandScaling, LawSelection};
use crate::pilot::PilotOptions;

/// The pilot bridge: its input source and script, and the laws and scaling the script's
/// commands are read against (the session's `[fcs]`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PilotPlan {
    /// `[pilot]`, its script path absolute.
    pub pilot: PilotOptions,
    /// The law of each axis.
    pub laws: LawSelection,
    /// Full-stick authorities.
    pub scaling: CommandScaling,
}

/// The flight-control-laws bridge.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FcsPlan {
    /// `[fcs]`.
    pub fcs: FcsOptions,
    /// A pilot bridge runs in the session: under lockstep the FCS waits for its input.
    pub pilot_enabled: bool,
}

/// The control-allocation bridge.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AllocationPlan {
    /// `[allocation]`.
    pub allocation: AllocationOptions,
    /// An actuators bridge runs in the session: under lockstep allocation waits for its
    /// `EffectorStatus`.
    pub actuators_enabled: bool,
}

/// The actuators bridge.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActuatorsPlan {
    /// `[actuators]`.
    pub actuators: ActuatorOptions,
}

impl Default for FcsPlan {
    fn default() -> Self {
        FcsPlan { fcs: FcsOptions::default(), pilot_enabled: true }
    }
}

impl Default for AllocationPlan {
    fn default() -> Self {
        AllocationPlan { allocation: AllocationOptions::default(), actuators_enabled: true }
    }
}
