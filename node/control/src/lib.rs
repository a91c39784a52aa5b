//! # vtol-control: the controllers of the ESSENCE loop, without a bus
//!
//! The bus-free cores of the paper's section 8 (ESSENCE, Figures 24 and 25): the flight
//! control laws and their design from the engine's linear model ([`fcs`], [`laws`]), the
//! control allocation ([`allocation`]), the actuator models ([`actuators`]), pilot scripts
//! ([`pilot`]) and a closed loop of them around the engine ([`closed_loop`]); and the
//! paper's generic controllers for controlled time simulation along waypoints (JPI, DJPI,
//! LQR, MPC, LMI: [`controllers`]). They take and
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
pub mod controllers;
mod error;
pub mod fcs;
pub mod law_mode;
pub mod laws;
pub mod pilot;
pub mod plan;
pub mod schedule;
pub mod state;

pub use aircraft::{parse_aircraft, LoadedAircraft};
pub use error::{at_line, line_of_offset, ControlError};
pub use pilot::PilotValues;
pub use state::{EffectorHealth, MeasuredState, TrimReference};
