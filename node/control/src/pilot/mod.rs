//! The pilot's side without a bus: where its inputs come from (`[pilot]` of a session file),
//! the values of one instant ([`PilotValues`]) and pilot scripts ([`script`]). The pilot
//! bridge of `vtol-bridges` publishes them (and the keyboard and game-controller sources).

use serde::Deserialize;

pub mod script;

pub use script::{EventSchedule, PilotScript, PilotValues, ScriptEvent, ScriptUnits};

/// Where the pilot's inputs come from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PilotSource {
    /// A pilot script (TOML): deterministic.
    #[default]
    Script,
    /// The terminal keyboard (realtime pacing only).
    Keyboard,
    /// A game controller (feature `gamepad`).
    Gamepad,
}

/// `[pilot]` of a session file.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PilotOptions {
    /// Input source.
    pub input: PilotSource,
    /// The pilot script (relative to the session file); required for `script`.
    pub script: Option<std::path::PathBuf>,
}
