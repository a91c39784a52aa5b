//! The pilot bridge: scripted stick profiles (deterministic functions of simulation time),
//! keyboard input (realtime only) and a game controller (feature `gamepad`).
//! Publishes `PilotInput` stamped with the step.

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

/// What the pilot bridge did, printed when it stops.
#[derive(Clone, Debug, Default)]
pub struct PilotReport {
    /// Steps handled.
    pub steps: u64,
}

impl std::fmt::Display for PilotReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "pilot: {} steps", self.steps)
    }
}

/// Runs the pilot bridge of a session until `stop` is set.
pub fn run(
    ctx: &crate::BridgeContext,
    session: &crate::session::SessionFile,
    stop: &std::sync::atomic::AtomicBool,
) -> Result<PilotReport, crate::BridgeError> {
    let _ = (ctx, session, stop);
    Err(crate::BridgeError::Design { what: "pilot".into(), why: "not implemented yet".into() })
}
