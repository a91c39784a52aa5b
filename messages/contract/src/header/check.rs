//! The receiver's side of the header: its origin (session, aircraft) and the sequence of
//! each publisher ([`SequenceGate`]).

use std::collections::HashMap;

use super::layout::{new_epoch, MessageHeader};
use crate::kind::MessageKind;
use crate::reject::RejectReason;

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
        self.accept_since(header, std::time::Instant::now())
    }

    /// [`SequenceGate::accept`] at `now`, a clock read the receiver shares with what else
    /// needs one for this message (an input's arrival time): on a lockstep loop every
    /// process reads a few messages a step, and each read of the clock counts there.
    pub fn accept_since(&mut self, header: &MessageHeader, now: std::time::Instant) -> Result<(), RejectReason> {
        self.accept_with(header, now, new_epoch)
    }

    /// [`SequenceGate::accept`] at wall time `now`, with the receiver's clock at `now_ns`
    /// (ns since the Unix epoch), for tests that control time.
    pub fn accept_at(&mut self, header: &MessageHeader, now: std::time::Instant, now_ns: u64) -> Result<(), RejectReason> {
        self.accept_with(header, now, || now_ns)
    }

    /// The check, with the receiver's wall clock (ns since the Unix epoch) read only for an
    /// epoch not yet accepted from this publisher: the epoch of its latest accepted message
    /// was checked against the clock when it was first seen, and the clock only advances.
    fn accept_with(&mut self, header: &MessageHeader, now: std::time::Instant, now_ns: impl FnOnce() -> u64) -> Result<(), RejectReason> {
        let last = self.last.get(&header.publisher_id);
        let known_epoch = last.is_some_and(|&(epoch, ..)| epoch == header.publisher_epoch);
        if !known_epoch && header.publisher_epoch > now_ns().saturating_add(MAX_EPOCH_AHEAD_NS) {
            return Err(RejectReason::OutOfLimits);
        }
        match last {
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
