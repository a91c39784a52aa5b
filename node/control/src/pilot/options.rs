//! `[pilot]` of a session file: where the pilot's inputs come from.

use serde::{Deserialize, Serialize};

/// Where the pilot's inputs come from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum PilotSource {
    /// A pilot script (TOML): deterministic.
    #[default]
    Script,
    /// The terminal keyboard (realtime pacing only).
    Keyboard,
    /// A game controller (feature `gamepad`).
    Gamepad,
    /// The keyboard of the cockpit page in a browser (the `cockpit` bridge publishes the
    /// pilot input; realtime pacing only).
    Cockpit,
}

/// `[pilot]` of a session file.
#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct PilotOptions {
    /// Input source.
    pub input: PilotSource,
    /// The pilot script (relative to the session file); required for `script`.
    pub script: Option<std::path::PathBuf>,
}
