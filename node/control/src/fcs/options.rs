//! `[fcs]` of a session file: the law of each axis and the full-stick authorities, or a
//! controller and the waypoints it flies.

use serde::{Deserialize, Serialize};

use crate::laws::{CommandScaling, LawSelection};

/// `[fcs]` of a session file.
#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct FcsOptions {
    /// The law of each axis.
    pub laws: LawSelection,
    /// Full-stick authorities.
    pub scaling: CommandScaling,
    /// Fly `waypoints` with this controller of the paper's section 8 instead of the pilot
    /// laws (`crate::controllers::law`).
    pub controller: Option<crate::controllers::ControllerKind>,
    /// The waypoint file the controller flies (absolute once the session is loaded).
    pub waypoints: Option<std::path::PathBuf>,
}
