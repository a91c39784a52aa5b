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
use crate::schedule::ScheduleOptions;

/// The cockpit page's address when a session or `--cockpit` gives none.
pub const DEFAULT_COCKPIT_ADDRESS: &str = "127.0.0.1:8780";

/// `[cockpit]` of a session file: the browser cockpit page (off unless `address` is set).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CockpitOptions {
    /// Where the page is served (`IP:PORT`, plain HTTP); none: no cockpit.
    pub address: Option<String>,
    /// Serve on an address that is not loopback (anyone who reaches it can fly the aircraft
    /// when `[pilot] input = "cockpit"`).
    pub allow_remote: bool,
    /// Frames per second sent to each open page.
    pub rate_hz: f64,
    /// Most pages (HTTP connections) served at once.
    pub max_connections: usize,
}

impl Default for CockpitOptions {
    fn default() -> Self {
        CockpitOptions { address: None, allow_remote: false, rate_hz: 30.0, max_connections: 8 }
    }
}

impl CockpitOptions {
    /// The socket address to serve on, if the cockpit is on; else (key, why) of the problem:
    /// not an `IP:PORT`, not loopback without `allow_remote`, a rate outside (0, 1000] Hz, no
    /// connection allowed.
    pub fn socket_address(&self) -> Result<Option<std::net::SocketAddr>, (&'static str, String)> {
        if !(self.rate_hz > 0.0 && self.rate_hz <= 1000.0) {
            return Err(("rate_hz", format!("{} is outside (0, 1000] Hz", self.rate_hz)));
        }
        if !(1..=256).contains(&self.max_connections) {
            return Err(("max_connections", format!("{} is outside [1, 256]", self.max_connections)));
        }
        let Some(text) = &self.address else { return Ok(None) };
        let addr: std::net::SocketAddr =
            text.parse().map_err(|_| ("address", format!("{text:?} is not IP:PORT (e.g. \"{DEFAULT_COCKPIT_ADDRESS}\")")))?;
        if !addr.ip().is_loopback() && !self.allow_remote {
            return Err((
                "address",
                format!(
                    "{addr} is not loopback: the page can fly the aircraft, so serving it beyond this machine needs allow_remote = true"
                ),
            ));
        }
        Ok(Some(addr))
    }
}

/// The cockpit bridge: where it serves, whether its page pilots, the laws it shows, and the
/// session's process names (to name each Health publisher).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CockpitPlan {
    /// `[cockpit]`.
    pub cockpit: CockpitOptions,
    /// `[pilot] input = "cockpit"`: the page's keys become the session's `PilotInput`.
    pub pilot: bool,
    /// The law of each axis (the session's `[fcs.laws]`).
    pub laws: LawSelection,
    /// The session's processes.
    pub processes: Vec<String>,
}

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
    /// `[schedule]`: the designs scheduled on airspeed (none: one design at the node's trim).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub schedule: Option<ScheduleOptions>,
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
    /// `[schedule]`: the allocators scheduled on airspeed (none: one at the node's trim).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub schedule: Option<ScheduleOptions>,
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
        FcsPlan { fcs: FcsOptions::default(), pilot_enabled: true, schedule: None }
    }
}

impl Default for AllocationPlan {
    fn default() -> Self {
        AllocationPlan { allocation: AllocationOptions::default(), actuators_enabled: true, schedule: None }
    }
}
