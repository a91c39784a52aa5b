//! The pilot's side without a bus: where its inputs come from (`[pilot]` of a session file),
//! the values of one instant ([`PilotValues`]) and pilot scripts ([`script`]). The pilot
//! bridge of `vtol-bridges` publishes them (and the keyboard and game-controller sources).

pub mod law_events;
pub mod law_select;
mod options;
pub mod script;

pub use law_select::LawSelector;
pub use options::{PilotOptions, PilotSource};
pub use script::{EventSchedule, PilotScript, PilotValues, ScriptEvent, ScriptUnits};
