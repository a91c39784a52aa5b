//! `vtol-node`: the fixed-step flight-dynamics node (DESIGN.md "Pacing" and "Data flow").
//!
//! The node loads an aircraft file, trims at the requested condition (or starts from a
//! given state), publishes the `TrimPoint`, then steps at a fixed dt under `realtime`,
//! `lockstep` or `free` pacing, applying the effector commands it receives and publishing
//! `AircraftState`, `Loads` and `Health`. The decisions are pure and unit-tested apart from
//! the I/O: [`pacing`] (deadlines, catch-up and skips), [`gate`] (validation, command
//! holding, failsafe), [`control`] (SimControl scheduling and actions), [`engine`]
//! (physics, stepping the nonlinear engine or the linear models of [`linear`]); [`node`] is
//! the loop around them and the only module that touches the bus;
//! [`resim`] runs the same parts over a recorded session instead of the bus; [`session`]
//! launches and supervises a whole ESSENCE session (the node and its bridges).
//!
//! # The protocol, as a client sees it
//! - At start the node publishes `TrimPoint` (step 0) and the `AircraftState` of step 0,
//!   and re-publishes the same `TrimPoint` bytes every `announce_s` (0.1 s) until a valid
//!   command arrives, then every second: the bus keeps no history for late joiners.
//! - `EffectorCommand.header.step = k` means "apply these values from state k to k+1".
//!   **Lockstep**: the node integrates step k only once a valid command for step k has
//!   arrived, then publishes the state of k+1. While it waits it re-publishes the state of
//!   step k (same bytes, same sequence number) every `announce_s`, so a lost command or a
//!   late subscriber costs a re-send, not a deadlock. A command for a later step than the
//!   awaited one is rejected (`UnexpectedStep`); one for an earlier step is valid (it resets
//!   the timeout and ends a failsafe) but not held, so a re-sent duplicate cannot replace
//!   the command of the step being computed. Before the first valid command the node waits
//!   indefinitely (no failsafe: nobody is connected yet).
//! - **Realtime** and **free**: every step takes the newest valid command received.
//! - **Timeout**: valid commands older than `command_timeout_s` (wall clock, in lockstep
//!   too) engage the failsafe (`hold`, `idle` or `trim`): `Health.state = Failsafe` and
//!   `Health.failsafe` say which; in lockstep the node then steps on at realtime pace. The
//!   next valid command (e.g. a restarted publisher: new epoch, sequence from 0) ends it.
//! - **SimControl** requests are queued by `apply_at_step` (`u64::MAX`: the next step
//!   boundary; a past step: the next boundary too) and applied at that boundary before the
//!   step is integrated; each is acknowledged on `control/ack` with `effective_step` (or
//!   refused with `ack_result = 1 + RejectReason`). Controls are drained before every
//!   step, so a request published before the command of its step is applied
//!   deterministically. Failure injection is applied by the node only with internal
//!   actuators (DESIGN.md: by whoever runs the actuators); it then publishes
//!   `EffectorStatus`.
//! - Rejections of every input are counted in `Health.rejected` by `RejectReason`.

// Bus messages are large fixed-size structs (arrays of 64): filling a default one field by
// field is clearer than struct-update syntax with every array spelled out.
#![allow(clippy::field_reassign_with_default)]

pub mod check;
pub mod cli;
pub mod config;
pub mod control;
pub mod engine;
mod error;
pub mod gate;
pub mod linear;
pub mod node;
pub mod pacing;
pub mod resim;
pub mod resim_recording;
pub mod session;
mod standalone;
pub mod summary;
pub mod supervisor;

pub use config::NodeConfig;
pub use error::{CapacityError, ConfigError, NodeError};
pub use node::run_until;
pub use standalone::run;
pub use summary::{StopReason, Summary};
