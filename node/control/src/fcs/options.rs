//! `[fcs]` of a session file: the law of each axis and the full-stick authorities.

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
}
