//! # vtol-messages: the contract of the VTOL co-simulation bus
//!
//! Message types, topic names, schemas and encodings, validation. Depends on no physics
//! crate and on no transport (DESIGN.md, Layout): the transports are `vtol-bus`'s; with the
//! `zero-copy` feature (which `vtol-bus` turns on) every type derives iceoryx2's
//! `ZeroCopySend`.
//!
//! ## Messages
//! Ten fixed-size `#[repr(C)]` types ([`EffectorCommand`], [`EffectorStatus`],
//! [`PilotInput`], [`ControlDemand`], [`EffectorDemand`], [`AircraftState`], [`TrimPoint`],
//! [`Loads`], [`Health`], [`SimControl`]), each starting with a [`MessageHeader`] (format
//! version, type id, session id, publisher id and epoch, sequence, simulation step and time,
//! aircraft hash). With `zero-copy` they derive iceoryx2's `ZeroCopySend` and travel as they
//! are in shared memory. Values are `f64` SI (unit in the field name otherwise), NED/FRD axes, quaternion
//! body→NED scalar first, effector arrays in the aircraft file's `[[effectors]]` order with a
//! count. Fixed capacities: **64 effectors, 32 rotors, 64 elements, 16 health inputs** (see
//! [`types`]); a count above capacity is rejected by [`Message::validate`].
//!
//! ## Encoding: ROS 2 `.msg` + CDR, and why
//! zenoh payloads and recordings use ROS 2 CDR (XCDR1 little endian, [`cdr`]) described by
//! ROS 2 `.msg` text ([`schema`], [`write_msg_files`]), not protobuf:
//! - the `.msg` text *is* the schema: MCAP stores it as `ros2msg` and the stock decoders
//!   (`mcap-ros2-support`, `rosbags`, Foxglove) decode CDR with it at run time, with no code
//!   generation and no binary descriptor to build (protobuf needs a compiled
//!   `FileDescriptorSet` and a protobuf toolchain or crate to produce it);
//! - `.msg` has fixed-size arrays (`float64[64]`) and CDR lays them out with no length
//!   prefix, mirroring our `#[repr(C)]` layout; protobuf has only variable-length `repeated`;
//! - CDR writes every `f64` as its 8 IEEE-754 bytes: bit-exact, NaN payloads and `-0.0`
//!   included (protobuf's `double` is too, but its canonical JSON forms are not);
//! - encoding is a fixed walk over the fields: no allocation beyond the output buffer.
//!
//! One declaration per type ([`bus_struct!`]) generates the struct, its `.msg` text (with the
//! field docs as comments) and its CDR codec: there is no per-field duplication to drift.
//!
//! ## Transports
//! `vtol-bus` carries these types over iceoryx2, zenoh or in-process channels behind one
//! small API; code that only reads, writes or checks messages (a recording reader, a
//! plug-in) needs none of it.

#![warn(missing_docs)]

pub mod cdr;
pub mod digest;
pub mod files;
pub mod header;
mod kind;
mod message;
pub mod modes;
mod package;
mod reject;
pub mod schema;
pub mod topics;
pub mod types;

pub use cdr::DecodeError;
pub use digest::Digest;
pub use header::layout::FORMAT_VERSION;
pub use header::{
    fnv1a64, new_epoch, MessageHeader, SequenceGate, Stamper, MAX_EPOCH_AHEAD_NS, MAX_SEQUENCE_RATE_HZ, SEQUENCE_GATE_CAPACITY,
    SEQUENCE_JUMP_SLACK,
};
pub use message::{Message, MessageKind, ZeroCopy};
pub use modes::{Failsafe, TransportKind};
pub use package::{msg_files, write_msg_files};
pub use reject::RejectReason;
pub use schema::{Field, MsgConstants, MsgDefinition};
pub use topics::{Session, Topic};
pub use types::*;

#[doc(hidden)]
pub mod __private {
    #[cfg(feature = "zero-copy")]
    pub use iceoryx2::prelude::ZeroCopySend;
    pub use zerocopy;
}
