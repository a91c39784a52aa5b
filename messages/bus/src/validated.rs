//! Validated inputs, the receiving half every process of a session shares (the bridges and
//! the launcher's monitor): a received message is used only if it passes
//! [`Message::validate`] (format, type, finiteness, counts, codes), comes from this session
//! and aircraft ([`vtol_messages::MessageHeader::check_origin`]) and is newer than the last
//! one of its publisher ([`SequenceGate`]: a re-announced duplicate or an old epoch is
//! refused, a restarted publisher is accepted from sequence 0). Every refusal is counted by
//! reason ([`InputCounters`], reported in a process's `Health.rejected`); nothing is
//! dropped silently.

use std::time::Instant;

use vtol_messages::topics::Topic;
use vtol_messages::{Message, RejectReason, SequenceGate};

use crate::{Bus, PortError, ReceiveError, Subscriber};

/// An input that cannot be opened or read.
#[derive(Debug, thiserror::Error)]
pub enum InputError {
    /// The transport refused the subscription.
    #[error("{process}: transport: cannot subscribe to {topic}: {source}")]
    Port {
        /// The subscribing process.
        process: String,
        /// The topic.
        topic: String,
        /// Why.
        #[source]
        source: PortError,
    },
    /// The transport failed while receiving (not a refused message: those are counted).
    #[error("cannot receive on {topic}: {source}")]
    Receive {
        /// The topic.
        topic: String,
        /// Why.
        #[source]
        source: ReceiveError,
    },
}

/// Counters of one process's inputs.
#[derive(Clone, Debug, Default)]
pub struct InputCounters {
    /// Messages received (all inputs).
    pub received: u64,
    /// Messages accepted.
    pub accepted: u64,
    /// Refused messages by `RejectReason` code.
    pub rejected: [u64; vtol_messages::MAX_REJECT_REASONS],
    /// Re-sent copies of a message already taken (same publisher, epoch and sequence: the
    /// node re-announces its last state while it waits in lockstep). Part of the protocol,
    /// so skipped without counting as a rejection.
    pub duplicates: u64,
}

impl InputCounters {
    /// Refused messages, all reasons.
    pub fn rejected_total(&self) -> u64 {
        self.rejected.iter().sum()
    }
}

/// A subscriber whose messages are validated before use (see the module doc).
pub struct Input<M: Message> {
    sub: Subscriber<M>,
    gate: SequenceGate,
    session_id: u64,
    aircraft_hash: u64,
    /// Simulation step of the last accepted message.
    pub last_step: Option<u64>,
    /// Wall-clock instant of the last accepted message.
    pub last_at: Option<Instant>,
}

impl<M: Message> Input<M> {
    /// Subscribes to `topic`; messages must carry the bus's session id and `aircraft_hash`
    /// (0 is also accepted for kinds that are not aircraft-specific).
    pub fn new(bus: &Bus, topic: &Topic<M>, aircraft_hash: u64) -> Result<Self, InputError> {
        let sub = bus.subscriber(topic).map_err(|source| port_error(bus, topic, source))?;
        Ok(Self::of(sub, bus, aircraft_hash))
    }

    /// [`Input::new`] for an observer that drains in batches ([`Bus::observer`]: over
    /// iceoryx2 no send notifies it).
    pub fn observer(bus: &Bus, topic: &Topic<M>, aircraft_hash: u64) -> Result<Self, InputError> {
        let sub = bus.observer(topic).map_err(|source| port_error(bus, topic, source))?;
        Ok(Self::of(sub, bus, aircraft_hash))
    }

    fn of(sub: Subscriber<M>, bus: &Bus, aircraft_hash: u64) -> Self {
        Input { sub, gate: SequenceGate::new(), session_id: bus.session().id(), aircraft_hash, last_step: None, last_at: None }
    }

    /// The topic name.
    pub fn topic(&self) -> &str {
        self.sub.topic()
    }

    fn check(&mut self, msg: &M, now: Instant) -> Result<(), RejectReason> {
        msg.validate()?;
        msg.header().check_origin(M::KIND, self.session_id, self.aircraft_hash)?;
        self.gate.accept_since(msg.header(), now)
    }

    /// `None`: nothing queued; `Some(Ok(m))`: accepted; `Some(Err(reason))`: refused and
    /// counted (a duplicate counted as such, not as a rejection).
    fn take(
        &mut self,
        got: Result<Option<M>, ReceiveError>,
        counters: &mut InputCounters,
    ) -> Result<Option<Result<M, RejectReason>>, InputError> {
        match got {
            Ok(None) => Ok(None),
            Ok(Some(msg)) => {
                counters.received += 1;
                // One clock read per message, for the sequence gate and the arrival time.
                let now = Instant::now();
                match self.check(&msg, now) {
                    Ok(()) => {
                        counters.accepted += 1;
                        self.last_step = Some(msg.header().step);
                        self.last_at = Some(now);
                        Ok(Some(Ok(msg)))
                    }
                    Err(RejectReason::DuplicateSequence) => {
                        counters.duplicates += 1;
                        Ok(Some(Err(RejectReason::DuplicateSequence)))
                    }
                    Err(reason) => {
                        counters.rejected[reason as usize] += 1;
                        Ok(Some(Err(reason)))
                    }
                }
            }
            Err(e) => match e.reject_reason() {
                Some(reason) => {
                    counters.received += 1;
                    counters.rejected[reason as usize] += 1;
                    Ok(Some(Err(reason)))
                }
                None => Err(InputError::Receive { topic: self.sub.topic().to_string(), source: e }),
            },
        }
    }

    /// The next valid queued message, without waiting (refused ones are counted and skipped).
    pub fn try_next(&mut self, counters: &mut InputCounters) -> Result<Option<M>, InputError> {
        loop {
            let got = self.sub.try_next();
            match self.take(got, counters)? {
                None => return Ok(None),
                Some(Ok(m)) => return Ok(Some(m)),
                Some(Err(_)) => continue,
            }
        }
    }

    /// The newest queued message if it is valid, the older ones skipped unread
    /// ([`Subscriber::newest`]); and how many were skipped.
    pub fn newest(&mut self, counters: &mut InputCounters) -> Result<(Option<M>, u64), InputError> {
        let (got, skipped) = match self.sub.newest() {
            Ok((m, skipped)) => (Ok(m), skipped),
            Err(e) => (Err(e), 0),
        };
        Ok((self.take(got, counters)?.and_then(Result::ok), skipped))
    }

    /// The next valid message, waiting at most until `deadline` (blocked, not spinning).
    pub fn wait_next_until(&mut self, deadline: Instant, counters: &mut InputCounters) -> Result<Option<M>, InputError> {
        loop {
            let got = self.sub.wait_next_until(deadline);
            match self.take(got, counters)? {
                None => return Ok(None),
                Some(Ok(m)) => return Ok(Some(m)),
                Some(Err(_)) if Instant::now() >= deadline => return Ok(None),
                Some(Err(_)) => continue,
            }
        }
    }

    /// The newest valid queued message, discarding older ones, without waiting.
    pub fn latest(&mut self, counters: &mut InputCounters) -> Result<Option<M>, InputError> {
        let mut last = None;
        while let Some(m) = self.try_next(counters)? {
            last = Some(m);
        }
        Ok(last)
    }

    /// The next primary input of a bridge loop: lockstep takes every message in order
    /// (waiting until `deadline`); realtime and free take the newest queued one, waiting
    /// until `deadline` only when none is queued.
    pub fn next_primary(&mut self, lockstep: bool, deadline: Instant, counters: &mut InputCounters) -> Result<Option<M>, InputError> {
        if !lockstep {
            if let Some(m) = self.latest(counters)? {
                return Ok(Some(m));
            }
        }
        self.wait_next_until(deadline, counters)
    }

    /// Messages the transport dropped from this input's full queue.
    pub fn dropped(&self) -> u64 {
        self.sub.dropped()
    }
}

fn port_error<M: Message>(bus: &Bus, topic: &Topic<M>, source: PortError) -> InputError {
    InputError::Port { process: bus.process().to_string(), topic: topic.name().to_string(), source }
}
