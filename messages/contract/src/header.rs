//! The header every bus message starts with, and the helpers that fill and check it.

use std::collections::HashMap;

#[cfg(feature = "zero-copy")]
use crate::__private::ZeroCopySend;
use crate::{bus_struct, Message, MessageKind, RejectReason, FORMAT_VERSION};

bus_struct! {
    /// Common header of every bus message (64 bytes). Identifies the session, the publishing
    /// process and its run (epoch), orders its messages (sequence) and ties them to the
    /// simulation step and the aircraft they belong to.
    pub struct MessageHeader {
        /// Version of the message contract, `vtol_messages::FORMAT_VERSION`; others are rejected.
        pub format_version: u32,
        /// Type id of the message (`vtol_messages::MessageKind`), guards against a wrong topic.
        pub type_id: u32,
        /// Session id: FNV-1a 64 hash of the session name (`vtol/<session>/...`).
        pub session_id: u64,
        /// Publisher id: FNV-1a 64 hash of the publishing process name (e.g. "node", "fcs").
        pub publisher_id: u64,
        /// Publisher epoch: new each time the publishing process starts (ns since the Unix
        /// epoch at start-up), so a restarted publisher is accepted from sequence 0 again.
        pub publisher_epoch: u64,
        /// Sequence number of this message within (publisher, epoch, topic), from 0.
        pub sequence: u64,
        /// Simulation step this message belongs to.
        pub step: u64,
        /// Simulation time of that step, s.
        pub time: f64,
        /// Aircraft hash (`AircraftHash::short()` of the aircraft file); 0 = not aircraft-specific.
        pub aircraft_hash: u64,
    }
}

/// 64-bit FNV-1a hash: session and publisher ids from their names (stable across builds,
/// languages and machines; a Python client computes it in three lines).
pub const fn fnv1a64(text: &str) -> u64 {
    let bytes = text.as_bytes();
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    let mut i = 0;
    while i < bytes.len() {
        hash ^= bytes[i] as u64;
        hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
        i += 1;
    }
    hash
}

/// A fresh publisher epoch: nanoseconds since the Unix epoch now (monotone across restarts
/// unless the wall clock steps back), never 0.
pub fn new_epoch() -> u64 {
    let ns = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map(|d| d.as_nanos() as u64).unwrap_or(1);
    ns.max(1)
}

impl MessageHeader {
    /// Checks session and aircraft: a foreign session id is always rejected; the aircraft hash
    /// must match, except that messages of kinds that are not aircraft-specific may carry 0.
    pub fn check_origin(&self, kind: MessageKind, session_id: u64, aircraft_hash: u64) -> Result<(), RejectReason> {
        if self.session_id != session_id {
            return Err(RejectReason::ForeignSession);
        }
        let hash_ok = self.aircraft_hash == aircraft_hash || (self.aircraft_hash == 0 && !kind.requires_aircraft_hash());
        if !hash_ok {
            return Err(RejectReason::ForeignAircraft);
        }
        Ok(())
    }
}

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

/// Per-publisher sequence check for one topic: accepts strictly increasing sequence numbers
/// within an epoch (gaps allowed, counted), a newer epoch from sequence 0 (a restarted
/// publisher), and rejects duplicates, older sequences and older epochs.
///
/// Forged headers must not lock a legitimate publisher out (docs/security.md), so the gate
/// records only values the publisher could really have sent: a sequence number further
/// ahead than [`MAX_SEQUENCE_RATE_HZ`] times the wall time since the publisher's last
/// accepted message (plus [`SEQUENCE_JUMP_SLACK`]), or an epoch (its start time, ns since the
/// Unix epoch) more than [`MAX_EPOCH_AHEAD_NS`] ahead of this receiver's clock, is refused
/// as `OutOfLimits` and not recorded; the publisher's next real message is accepted.
#[derive(Debug, Clone, Default)]
pub struct SequenceGate {
    /// publisher id → (epoch, last sequence, tick of the last acceptance, when).
    last: HashMap<u64, (u64, u64, u64, std::time::Instant)>,
    gaps: u64,
    tick: u64,
}

/// Most messages per second one publisher can send on one topic: far above any loop here
/// (crossbeam threads reach ~89,000 steps/s, DESIGN.md), far below what a forged sequence
/// jump of 2^63 would need (~290,000 years).
pub const MAX_SEQUENCE_RATE_HZ: f64 = 1.0e6;
/// A sequence jump always allowed (a burst of drops between two messages close in time).
pub const SEQUENCE_JUMP_SLACK: u64 = 4096;
/// How far ahead of the receiver's clock a publisher's epoch (its start time) may be: the
/// clock offset tolerated between two machines of a session (5 min).
pub const MAX_EPOCH_AHEAD_NS: u64 = 300_000_000_000;

/// Publishers a gate remembers. A flood of forged publisher ids must not grow memory
/// without bound: past this many, the publisher heard from least recently is forgotten
/// (its next message is then taken as a new publisher's).
pub const SEQUENCE_GATE_CAPACITY: usize = 256;

impl SequenceGate {
    /// An empty gate (accepts the first message of every publisher).
    pub fn new() -> Self {
        Self::default()
    }

    /// Checks `header` and, if accepted, records it as the publisher's latest.
    pub fn accept(&mut self, header: &MessageHeader) -> Result<(), RejectReason> {
        self.accept_at(header, std::time::Instant::now(), new_epoch())
    }

    /// [`SequenceGate::accept`] at wall time `now`, with the receiver's clock at `now_ns`
    /// (ns since the Unix epoch), for tests that control time.
    pub fn accept_at(&mut self, header: &MessageHeader, now: std::time::Instant, now_ns: u64) -> Result<(), RejectReason> {
        if header.publisher_epoch > now_ns.saturating_add(MAX_EPOCH_AHEAD_NS) {
            return Err(RejectReason::OutOfLimits);
        }
        match self.last.get(&header.publisher_id) {
            Some(&(epoch, seq, _, when)) if header.publisher_epoch == epoch => {
                if header.sequence == seq {
                    return Err(RejectReason::DuplicateSequence);
                }
                if header.sequence < seq {
                    return Err(RejectReason::OldSequence);
                }
                let elapsed = now.saturating_duration_since(when).as_secs_f64();
                let possible = SEQUENCE_JUMP_SLACK as f64 + MAX_SEQUENCE_RATE_HZ * elapsed;
                if (header.sequence - seq) as f64 > possible {
                    return Err(RejectReason::OutOfLimits);
                }
                self.gaps += header.sequence - seq - 1;
            }
            Some(&(epoch, ..)) if header.publisher_epoch < epoch => {
                return Err(RejectReason::StaleEpoch);
            }
            Some(_) => {}
            None if self.last.len() >= SEQUENCE_GATE_CAPACITY => {
                let oldest = self.last.iter().min_by_key(|(_, v)| v.2).map(|(k, _)| *k);
                if let Some(k) = oldest {
                    self.last.remove(&k);
                }
            }
            None => {}
        }
        self.tick += 1;
        self.last.insert(header.publisher_id, (header.publisher_epoch, header.sequence, self.tick, now));
        Ok(())
    }

    /// Publishers currently remembered (at most [`SEQUENCE_GATE_CAPACITY`]).
    pub fn len(&self) -> usize {
        self.last.len()
    }

    /// True when no publisher has been heard from (or after [`SequenceGate::clear`]).
    pub fn is_empty(&self) -> bool {
        self.last.is_empty()
    }

    /// Messages skipped (sequence gaps) within accepted epochs so far.
    pub fn gaps(&self) -> u64 {
        self.gaps
    }

    /// Forgets every publisher (e.g. after a reset).
    pub fn clear(&mut self) {
        self.last.clear();
    }
}
