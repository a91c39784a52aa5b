//! The monitor's validated inputs: a received message counts only if it passes
//! [`Message::validate`], comes from this session and aircraft and is newer than the last
//! one of its publisher ([`SequenceGate`]); refusals are counted by reason. The same rules
//! as a bridge's inputs (the bridges' `io` module), kept here because the launcher may not
//! depend on the bridges (DESIGN.md, Layout); the monitor needs only the receiving half.

use std::time::Instant;

use vtol_bus::{Bus, Subscriber};
use vtol_messages::topics::Topic;
use vtol_messages::{Message, RejectReason, SequenceGate};

use crate::session::error::SessionError;

/// Counters of the monitor's inputs.
#[derive(Clone, Debug, Default)]
pub struct InputCounters {
    /// Messages received (all inputs).
    pub received: u64,
    /// Messages accepted.
    pub accepted: u64,
    /// Refused messages by `RejectReason` code.
    pub rejected: [u64; vtol_messages::MAX_REJECT_REASONS],
    /// Re-sent copies of a message already taken (the node re-announces its last state
    /// while it waits in lockstep): part of the protocol, not a rejection.
    pub duplicates: u64,
}

/// A subscriber whose messages are validated before use.
pub(super) struct Input<M: Message> {
    sub: Subscriber<M>,
    gate: SequenceGate,
    session_id: u64,
    aircraft_hash: u64,
}

impl<M: Message> Input<M> {
    /// Subscribes to `topic`; messages must carry the bus's session id and `aircraft_hash`.
    pub(super) fn new(bus: &Bus, topic: &Topic<M>, aircraft_hash: u64) -> Result<Self, SessionError> {
        let sub = bus.subscriber(topic).map_err(|source| SessionError::Port { topic: topic.name().to_string(), source })?;
        Ok(Input { sub, gate: SequenceGate::new(), session_id: bus.session().id(), aircraft_hash })
    }

    fn check(&mut self, msg: &M) -> Result<(), RejectReason> {
        msg.validate()?;
        msg.header().check_origin(M::KIND, self.session_id, self.aircraft_hash)?;
        self.gate.accept(msg.header())
    }

    /// `Some(Some(m))`: accepted; `Some(None)`: refused (counted); `None`: nothing queued.
    fn take(
        &mut self,
        got: Result<Option<M>, vtol_bus::ReceiveError>,
        counters: &mut InputCounters,
    ) -> Result<Option<Option<M>>, SessionError> {
        match got {
            Ok(None) => Ok(None),
            Ok(Some(msg)) => {
                counters.received += 1;
                match self.check(&msg) {
                    Ok(()) => {
                        counters.accepted += 1;
                        Ok(Some(Some(msg)))
                    }
                    Err(RejectReason::DuplicateSequence) => {
                        counters.duplicates += 1;
                        Ok(Some(None))
                    }
                    Err(reason) => {
                        counters.rejected[reason as usize] += 1;
                        Ok(Some(None))
                    }
                }
            }
            Err(e) => match e.reject_reason() {
                Some(reason) => {
                    counters.received += 1;
                    counters.rejected[reason as usize] += 1;
                    Ok(Some(None))
                }
                None => Err(SessionError::Receive { topic: self.sub.topic().to_string(), source: e }),
            },
        }
    }

    /// The next valid queued message, without waiting.
    pub(super) fn try_next(&mut self, counters: &mut InputCounters) -> Result<Option<M>, SessionError> {
        loop {
            let got = self.sub.try_next();
            match self.take(got, counters)? {
                None => return Ok(None),
                Some(Some(m)) => return Ok(Some(m)),
                Some(None) => continue,
            }
        }
    }

    /// The next valid message, waiting at most until `deadline`.
    pub(super) fn wait_next_until(&mut self, deadline: Instant, counters: &mut InputCounters) -> Result<Option<M>, SessionError> {
        loop {
            let got = self.sub.wait_next_until(deadline);
            match self.take(got, counters)? {
                None => return Ok(None),
                Some(Some(m)) => return Ok(Some(m)),
                Some(None) if Instant::now() >= deadline => return Ok(None),
                Some(None) => continue,
            }
        }
    }
}
