//! The header every bus message starts with, and the helpers that fill and check it.

mod check;
pub(crate) mod layout;
mod stamper;

pub use check::{SequenceGate, MAX_EPOCH_AHEAD_NS, MAX_SEQUENCE_RATE_HZ, SEQUENCE_GATE_CAPACITY, SEQUENCE_JUMP_SLACK};
pub use layout::{fnv1a64, new_epoch, MessageHeader};
pub use stamper::Stamper;
