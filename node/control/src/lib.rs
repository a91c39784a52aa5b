//! # vtol-control: the controllers of the ESSENCE loop, without a bus
//!
//! The bus-free cores of the paper's section 8 (ESSENCE, Figures 24 and 25): the flight
//! control laws and their design from the engine's linear model ([`fcs`], [`laws`]), the
//! control allocation ([`allocation`]), the actuator models ([`actuators`]), pilot scripts
//! ([`pilot`]) and a closed loop of them around the engine ([`closed_loop`]). They take and
//! give plain types of their own ([`MeasuredState`], [`TrimReference`], [`PilotValues`],
//! [`EffectorHealth`]); the bridges (`vtol-bridges`) convert bus messages to and from them
//! at their edge, so this crate depends on the engine only (DESIGN.md, "Layout").
//!
//! The option types (`[fcs]`, `[allocation]`, `[actuators]`, `[pilot]` of a session file)
//! are the cores' configuration and live here; the session file deserializes them.

#![warn(missing_docs)]

pub mod actuators;
pub mod aircraft;
pub mod allocation;
pub mod closed_loop;
pub mod fcs;
pub mod laws;
pub mod pilot;
pub mod state;

pub use aircraft::{parse_aircraft, LoadedAircraft};
pub use pilot::PilotValues;
pub use state::{EffectorHealth, MeasuredState, TrimReference};

/// `:line`, or nothing for a problem not tied to a line (never "line 0").
fn at_line(line: usize) -> String {
    if line == 0 {
        String::new()
    } else {
        format!(":{line}")
    }
}

/// Why a controller could not be built or a file it reads was refused.
#[derive(Debug, thiserror::Error)]
pub enum ControlError {
    /// The aircraft description (or an override of it) could not be parsed.
    #[error("aircraft file {path}: {source}")]
    Description {
        /// File.
        path: String,
        /// The parser's report.
        #[source]
        source: vtol_dynamics::description::DescriptionError,
    },
    /// The parsed aircraft description could not be built into a model.
    #[error("aircraft file {path}: {source}")]
    Build {
        /// File.
        path: String,
        /// Why the model could not be built.
        #[source]
        source: vtol_dynamics::model::BuildError,
    },
    /// The trim point a bus-free loop starts from could not be found.
    #[error("{what}: {source}")]
    Trim {
        /// Which trim (e.g. "closed-loop trim").
        what: &'static str,
        /// Why the trim failed.
        #[source]
        source: vtol_dynamics::trim::TrimError,
    },
    /// A pilot script is malformed: file, line and reason.
    #[error("{path}{}: {why}", at_line(*line))]
    File {
        /// File.
        path: String,
        /// 1-based line (0 when the problem is not tied to a line).
        line: usize,
        /// What is wrong.
        why: String,
    },
    /// The model at the trim point is unusable for this controller (e.g. an uncontrollable
    /// axis, a singular effectiveness matrix).
    #[error("{what}: {why}")]
    Design {
        /// Which design (e.g. "fcs pitch axis").
        what: String,
        /// Why.
        why: String,
    },
}

/// The 1-based line of byte `offset` in `text`.
pub fn line_of_offset(text: &str, offset: usize) -> usize {
    text[..offset.min(text.len())].matches('\n').count() + 1
}
