//! The publisher's side of the header: [`Stamper`] fills it for every message sent.

use super::layout::{MessageHeader, FORMAT_VERSION};
use crate::message::Message;

/// Fills the header of every message one publisher sends on one topic: ids, epoch, and the
/// next sequence number.
#[derive(Debug, Clone)]
pub struct Stamper {
    /// Session id written into every header.
    pub session_id: u64,
    /// Publisher id written into every header.
    pub publisher_id: u64,
    /// Epoch written into every header.
    pub publisher_epoch: u64,
    /// Aircraft hash written into every header (0 if not aircraft-specific).
    pub aircraft_hash: u64,
    next_sequence: u64,
}

impl Stamper {
    /// A stamper whose first message gets sequence 0.
    pub fn new(session_id: u64, publisher_id: u64, publisher_epoch: u64, aircraft_hash: u64) -> Self {
        Stamper { session_id, publisher_id, publisher_epoch, aircraft_hash, next_sequence: 0 }
    }

    /// Sequence number the next stamped message will get.
    pub fn next_sequence(&self) -> u64 {
        self.next_sequence
    }

    /// Writes the full header of `msg` for `step` at simulation time `time` (s) and advances
    /// the sequence number.
    pub fn stamp<M: Message>(&mut self, msg: &mut M, step: u64, time: f64) {
        *msg.header_mut() = MessageHeader {
            format_version: FORMAT_VERSION,
            type_id: M::KIND as u32,
            session_id: self.session_id,
            publisher_id: self.publisher_id,
            publisher_epoch: self.publisher_epoch,
            sequence: self.next_sequence,
            step,
            time,
            aircraft_hash: self.aircraft_hash,
        };
        self.next_sequence += 1;
    }
}
