//! The engine's front door: one [`Simulation`] owns an aircraft, its environment (wind),
//! its state and clock, the held effector commands and the effectors' health, and steps
//! them by one fixed `dt` at a time with the classical RK4 of [`crate::integrate`], the
//! commands held over the step (zero-order hold, as a sampled controller gives them).
//!
//! The state is explicit and owned (no globals, no lifetimes: in the spirit of rapier's
//! `PhysicsPipeline::step`, DESIGN.md "How the code should feel"), read through typed views
//! ([`Simulation::position_ned`], [`Simulation::air_data`], [`Simulation::rotor_loads`], …)
//! or as the flat state vector with its names. Every input is checked here: wrong lengths,
//! non-finite commands or states, unknown effectors, a bad `dt` and a diverged step are
//! [`SimulationError`]s, never panics.
//!
//! Every stepper of the workspace is this one: the node's engine, the bus-free closed loop
//! of vtol-control, and the open-loop response of `vtol simulate`
//! ([`Simulation::run_history`] with an [`InputSchedule`] of steps, ramps and effector
//! tables, recorded as [`Sample`]s and written as CSV text by [`History::to_csv`]).
//!
//! ```
//! use vtol_dynamics::prelude::*;
//!
//! let text = include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/../../aircraft/quadrotor.toml"));
//! let mut sim = Simulation::from_toml(text, "quadrotor.toml", &[], 0.004)?;
//! sim.trim(&FlightCondition::level(0.0))?;
//! let hover = sim.position_ned();
//! sim.step_n(250)?; // 1 s with the trim commands held
//! let drift = (0..3).map(|i| (sim.position_ned()[i] - hover[i]).abs()).fold(0.0, f64::max);
//! assert!(drift < 1e-6, "a trimmed hover stays put: {drift} m");
//! sim.set_command("motor_1", sim.commands()[0] + 50.0)?; // rad/s
//! sim.step()?;
//! assert!(sim.rotor_loads()[0].thrust_n > 0.0);
//! assert!(sim.set_command("motor_9", 1.0).is_err());
//! # Ok::<(), SimulationError>(())
//! ```

mod commands;
mod error;
mod health;
mod history;
mod inputs;
mod load;
mod open_loop;
mod state_names;
mod step_rule;
mod stepper;
mod table;
mod views;

pub use error::SimulationError;
pub use health::{idle_values, EffectorHealth, EffectorId};
pub use history::{csv_header, exact, BodySummary, History, Sample};
pub use inputs::{parse_wind_ned, InputProfile, InputSchedule, ProfileSpecError};
pub use load::{load_aircraft, parse_overrides};
pub use open_loop::{open_loop_schedule, run_open_loop, OpenLoopInputError, OpenLoopReport, OpenLoopStart};
pub use state_names::state_name;
pub use step_rule::{fastest_actuator, MAX_DT_OVER_TAU};
pub use stepper::{Simulation, StartPoint, QUATERNION_TOLERANCE};
pub use table::{parse_effector_table, EffectorTable, TableError};
pub use views::{Accelerations, AirData, STILL_AIR_M_S};
