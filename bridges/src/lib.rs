//! # vtol-bridges: the ESSENCE loop as separate processes
//!
//! The paper's section 8 (ESSENCE, Figures 24 and 25) as bridge processes on the bus
//! (DESIGN.md "Data flow"):
//!
//! ```text
//! pilot --PilotInput--> fcs --ControlDemand--> allocation --EffectorDemand--> actuators
//!                        ^                         ^------- EffectorStatus -------+  |
//!                        +------------ AircraftState, TrimPoint ---- node <-------+--+ EffectorCommand
//! ```
//!
//! Each bridge is a pure core of `vtol-control` (unit-tested there, without a bus) and a
//! thin step on the one shared loop ([`bridge_loop`]: inputs, stale/resync, lockstep waits,
//! Health, stop), started by [`pilot::run`], [`fcs::run`], [`allocation::run`],
//! [`actuators::run`]; the recorder and the live viewer ([`recorder`], [`viewer`]) only
//! subscribe. Each runs the same in its own process (`vtol bridge NAME`) or as a thread of one process (in-process
//! transport). Under lockstep pacing every bridge handles the inputs of step k in order and
//! publishes its output stamped with step k, so a session is deterministic whatever the
//! transport and the machine load. Beside the loop, taking no part in it, the recorder
//! ([`recorder`]) writes every message to MCAP and the cockpit ([`cockpit`]) serves a browser
//! page of the latest values (and, when it pilots, the page's keys as `PilotInput`).
//! Each takes only its own options: a bridge process reads
//! them from the ONE plan file its launcher (`vtol_node::session`) wrote ([`launch`]).

#![warn(missing_docs)]
// Bus messages are large fixed-size structs (arrays of 64): filling a default one field by
// field is clearer than struct-update syntax with every array spelled out.
#![allow(clippy::field_reassign_with_default)]

pub mod actuators;
pub mod allocation;
pub mod bridge_loop;
pub mod cockpit;
pub mod context;
pub mod convert;
mod error;
pub mod fcs;
pub mod io;
pub mod launch;
pub mod pilot;
pub mod recorder;
pub mod testing;
pub mod viewer;

pub use context::BridgeContext;
pub use error::BridgeError;
