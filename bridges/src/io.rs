//! The bus side every bridge shares: validated inputs ([`Input`], from the bus crate's
//! [`vtol_bus::validated`], which the launcher's monitor uses too), stamped outputs
//! ([`Output`]) and the 10 Hz [`Health`] report ([`HealthReporter`]), which carries the
//! inputs' refusals by reason.

use std::collections::BTreeMap;
use std::time::{Duration, Instant};

pub use vtol_bus::validated::{Input, InputCounters};
use vtol_bus::{Bus, Publisher};
use vtol_messages::topics::{self, publisher_id, Topic};
use vtol_messages::{new_epoch, Health, Message, Pacing, ProcessState, Session, Stamper, MAX_INPUTS};

use crate::error::BridgeError;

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
        self.due_after(Instant::now())
    }

    /// Time from `now` until the next report is due.
    pub fn due_after(&self, now: Instant) -> Duration {
        self.next.saturating_duration_since(now)
    }
}

/// The longest single wait of a bridge loop: a stop request and the Health period are
/// noticed within it.
pub const MAX_WAIT: Duration = Duration::from_millis(20);

/// The deadline of the next wait: now + [`MAX_WAIT`], earlier if Health is due.
pub fn next_deadline(health: &HealthReporter) -> Instant {
    // One clock read for both (the loop's turn reads the clock a few times a step, five
    // processes a step on the loop's one core).
    let now = Instant::now();
    now + MAX_WAIT.min(health.due_after(now)).max(Duration::from_micros(100))
}

/// The session of a context (re-exported for bridges' tests).
pub fn session_of(bus: &Bus) -> &Session {
    bus.session()
}
