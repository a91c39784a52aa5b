//! The bus side every bridge shares: validated inputs ([`Input`]), stamped outputs
//! ([`Output`]) and the 10 Hz [`Health`] report ([`HealthReporter`]).
//!
//! A received message is used only if it passes [`Message::validate`] (format, type,
//! finiteness, counts, codes), comes from this session and aircraft
//! ([`vtol_messages::MessageHeader::check_origin`]) and is newer than the last one of its
//! publisher ([`SequenceGate`]: a re-announced duplicate or an old epoch is refused, a
//! restarted publisher is accepted from sequence 0). Every refusal is counted by reason in
//! the process's `Health.rejected`; nothing is dropped silently.

use std::collections::BTreeMap;
use std::time::{Duration, Instant};

use vtol_bus::{Bus, Publisher, Subscriber};
use vtol_messages::topics::{self, publisher_id, Topic};
use vtol_messages::{new_epoch, Health, Message, Pacing, ProcessState, RejectReason, SequenceGate, Session, Stamper, MAX_INPUTS};

use crate::error::BridgeError;

/// Counters of one process's inputs, reported in `Health`.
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
    /// Subscribes to `topic`; messages must carry `session`'s id and `aircraft_hash` (0 is
    /// also accepted for kinds that are not aircraft-specific).
    pub fn new(bus: &Bus, topic: &Topic<M>, aircraft_hash: u64) -> Result<Self, BridgeError> {
        let sub = bus.subscriber(topic).map_err(|source| BridgeError::Port { process: bus.process().to_string(), source })?;
        Ok(Self::of(sub, bus, aircraft_hash))
    }

    /// [`Input::new`] for an observer that drains in batches ([`Bus::observer`]: over
    /// iceoryx2 no send notifies it).
    pub fn observer(bus: &Bus, topic: &Topic<M>, aircraft_hash: u64) -> Result<Self, BridgeError> {
        let sub = bus.observer(topic).map_err(|source| BridgeError::Port { process: bus.process().to_string(), source })?;
        Ok(Self::of(sub, bus, aircraft_hash))
    }

    fn of(sub: Subscriber<M>, bus: &Bus, aircraft_hash: u64) -> Self {
        Input { sub, gate: SequenceGate::new(), session_id: bus.session().id(), aircraft_hash, last_step: None, last_at: None }
    }

    /// The topic name.
    pub fn topic(&self) -> &str {
        self.sub.topic()
    }

    fn check(&mut self, msg: &M) -> Result<(), RejectReason> {
        msg.validate()?;
        msg.header().check_origin(M::KIND, self.session_id, self.aircraft_hash)?;
        self.gate.accept(msg.header())
    }

    fn take(
        &mut self,
        got: Result<Option<M>, vtol_bus::ReceiveError>,
        counters: &mut InputCounters,
    ) -> Result<Option<Result<M, RejectReason>>, BridgeError> {
        match got {
            Ok(None) => Ok(None),
            Ok(Some(msg)) => {
                counters.received += 1;
                match self.check(&msg) {
                    Ok(()) => {
                        counters.accepted += 1;
                        self.last_step = Some(msg.header().step);
                        self.last_at = Some(Instant::now());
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
                None => Err(BridgeError::Receive { topic: self.sub.topic().to_string(), source: e }),
            },
        }
    }

    /// The next valid queued message, without waiting (refused ones are counted and skipped).
    pub fn try_next(&mut self, counters: &mut InputCounters) -> Result<Option<M>, BridgeError> {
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
    pub fn newest(&mut self, counters: &mut InputCounters) -> Result<(Option<M>, u64), BridgeError> {
        let (got, skipped) = match self.sub.newest() {
            Ok((m, skipped)) => (Ok(m), skipped),
            Err(e) => (Err(e), 0),
        };
        Ok((self.take(got, counters)?.and_then(Result::ok), skipped))
    }

    /// The next valid message, waiting at most until `deadline` (blocked, not spinning).
    pub fn wait_next_until(&mut self, deadline: Instant, counters: &mut InputCounters) -> Result<Option<M>, BridgeError> {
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
    pub fn latest(&mut self, counters: &mut InputCounters) -> Result<Option<M>, BridgeError> {
        let mut last = None;
        while let Some(m) = self.try_next(counters)? {
            last = Some(m);
        }
        Ok(last)
    }

    /// The next primary input of a bridge loop: lockstep takes every message in order
    /// (waiting until `deadline`); realtime and free take the newest queued one, waiting
    /// until `deadline` only when none is queued.
    pub fn next_primary(&mut self, lockstep: bool, deadline: Instant, counters: &mut InputCounters) -> Result<Option<M>, BridgeError> {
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

/// What a process published, by topic: each [`Output`] counts its own sends and adds them
/// here at the end of a run ([`Output::count_into`]); the bridge loop returns it for the
/// process's result (`ProcessResult::published`), so that the launcher, and a test, can
/// compare a recording with what was published.
pub type Published = BTreeMap<String, u64>;

/// A publisher with its own [`Stamper`] (ids, epoch, sequence).
pub struct Output<M: Message> {
    publisher: Publisher<M>,
    stamper: Stamper,
    /// Messages published.
    pub published: u64,
}

impl<M: Message> Output<M> {
    /// A publisher on `topic` for process `bus.process()` with a fresh epoch.
    pub fn new(bus: &Bus, topic: &Topic<M>, aircraft_hash: u64) -> Result<Self, BridgeError> {
        let publisher = bus.publisher(topic).map_err(|source| BridgeError::Port { process: bus.process().to_string(), source })?;
        let stamper = Stamper::new(bus.session().id(), publisher_id(bus.process()), new_epoch(), aircraft_hash);
        Ok(Output { publisher, stamper, published: 0 })
    }

    /// Stamps `msg` for `step` at simulation time `time_s` and publishes it.
    pub fn publish(&mut self, msg: &mut M, step: u64, time_s: f64) -> Result<(), BridgeError> {
        self.stamper.stamp(msg, step, time_s);
        self.publisher.publish(msg).map_err(|source| BridgeError::Publish { topic: self.publisher.topic().to_string(), source })?;
        self.published += 1;
        Ok(())
    }

    /// The topic name.
    pub fn topic(&self) -> &str {
        self.publisher.topic()
    }

    /// Adds this output's count to `published`.
    pub fn count_into(&self, published: &mut Published) {
        *published.entry(self.topic().to_string()).or_default() += self.published;
    }

    /// True if a subscriber is connected.
    pub fn has_subscribers(&self) -> bool {
        self.publisher.has_subscribers()
    }
}

/// Publishes this process's `Health` at 10 Hz of wall-clock time.
pub struct HealthReporter {
    out: Output<Health>,
    period: Duration,
    next: Instant,
    /// The message sent (state, pacing and input kinds are set by the bridge).
    pub health: Health,
}

impl HealthReporter {
    /// A reporter for a process with pacing `pacing`; `inputs` are the kinds of its inputs
    /// (at most 16), reported in `Health.input_kind`.
    pub fn new(bus: &Bus, pacing: Pacing, inputs: &[vtol_messages::MessageKind]) -> Result<Self, BridgeError> {
        let out = Output::new(bus, &topics::health(bus.session()), 0)?;
        let mut health = Health::default();
        health.state = ProcessState::Starting.code();
        health.pacing = pacing.code();
        health.input_count = inputs.len().min(MAX_INPUTS) as u32;
        for (i, k) in inputs.iter().take(MAX_INPUTS).enumerate() {
            health.input_kind[i] = *k as u32;
            health.input_age[i] = -1.0;
        }
        Ok(HealthReporter { out, period: Duration::from_millis(100), next: Instant::now(), health })
    }

    /// Sets the process state (published at the next report).
    pub fn set_state(&mut self, state: ProcessState) {
        self.health.state = state.code();
    }

    /// Copies the input counters into the report.
    pub fn update_counters(&mut self, c: &InputCounters) {
        self.health.received = c.received;
        self.health.accepted = c.accepted;
        self.health.rejected = c.rejected;
    }

    /// Publishes now if the 10 Hz period is due (call it every loop iteration).
    pub fn tick(&mut self, step: u64, time_s: f64) -> Result<(), BridgeError> {
        if Instant::now() >= self.next {
            self.publish_now(step, time_s)?;
        }
        Ok(())
    }

    /// The end of a bridge's run: the final counters (`dropped`: lost to full queues over
    /// all inputs), state Stopping (or Error if the run failed), one last Health at once.
    /// Returns the run's error first, else the final Health's.
    pub fn finish(
        &mut self,
        run: Result<(), BridgeError>,
        counters: &InputCounters,
        dropped: u64,
        step: u64,
        time_s: f64,
    ) -> Result<(), BridgeError> {
        self.health.dropped = dropped;
        self.update_counters(counters);
        self.set_state(if run.is_ok() { ProcessState::Stopping } else { ProcessState::Error });
        let last = self.publish_now(step, time_s);
        run.and(last)
    }

    /// Publishes now.
    pub fn publish_now(&mut self, step: u64, time_s: f64) -> Result<(), BridgeError> {
        self.health.step = step;
        let mut h = self.health;
        self.out.publish(&mut h, step, time_s)?;
        self.next = Instant::now() + self.period;
        Ok(())
    }

    /// True when the 10 Hz period is due.
    pub fn is_due(&self) -> bool {
        Instant::now() >= self.next
    }

    /// Adds the Health messages sent to `published`.
    pub fn count_into(&self, published: &mut Published) {
        self.out.count_into(published);
    }

    /// Time until the next report is due (bounds a bridge's waits).
    pub fn due_in(&self) -> Duration {
        self.next.saturating_duration_since(Instant::now())
    }
}

/// The longest single wait of a bridge loop: a stop request and the Health period are
/// noticed within it.
pub const MAX_WAIT: Duration = Duration::from_millis(20);

/// The deadline of the next wait: now + [`MAX_WAIT`], earlier if Health is due.
pub fn next_deadline(health: &HealthReporter) -> Instant {
    Instant::now() + MAX_WAIT.min(health.due_in()).max(Duration::from_micros(100))
}

/// The session of a context (re-exported for bridges' tests).
pub fn session_of(bus: &Bus) -> &Session {
    bus.session()
}
