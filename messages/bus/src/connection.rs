//! A process's connection to a session's bus ([`connect`], [`Bus`]) and its ports
//! ([`Publisher`], [`Subscriber`]) over whichever transport the configuration names.

use std::time::{Duration, Instant};

use vtol_messages::topics::{NameError, Session, Topic};
use vtol_messages::{Message, TransportKind};

use crate::auth::{Credentials, Signer, Verifier};
use crate::config::TransportConfig;
use crate::error::{ConnectError, PortError, PublishError, ReceiveError};
use crate::received::Received;
use crate::{inprocess, iox, zenoh_bus};

enum BusImpl {
    InProcess(inprocess::InProcessBus),
    Iceoryx2(iox::IoxBus),
    Zenoh(zenoh_bus::ZenohBus),
}

/// A connection of one process to one session's bus. Create ports with
/// [`Bus::publisher`] and [`Bus::subscriber`].
pub struct Bus {
    inner: BusImpl,
    session: Session,
    process: String,
    credentials: Option<Credentials>,
}

impl std::fmt::Debug for Bus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Bus")
            .field("transport", &self.transport())
            .field("session", &self.session.name())
            .field("process", &self.process)
            .finish()
    }
}

/// Connects process `process` (e.g. "node", "fcs"; 1 to 64 characters of `[A-Za-z0-9_-]`,
/// unique per session for iceoryx2) to `session` over the configured transport.
/// iceoryx2: also removes the shared-memory resources of dead processes (crash cleanup).
/// Credentials come from the environment ([`Credentials::from_env`]); without them the bus
/// is open: nothing is signed and everything is delivered.
pub fn connect(config: &TransportConfig, session: &Session, process: &str) -> Result<Bus, ConnectError> {
    let credentials = Credentials::from_env(session, process)?;
    connect_with_credentials(config, session, process, credentials)
}

/// [`connect`] with the given credentials (`None`: an open bus), whatever the environment.
/// With credentials, every message published is signed, and a subscriber delivers only the
/// messages of the publishers they allow on its topic, with a valid tag (crate::auth).
pub fn connect_with_credentials(
    config: &TransportConfig,
    session: &Session,
    process: &str,
    credentials: Option<Credentials>,
) -> Result<Bus, ConnectError> {
    vtol_messages::topics::Session::new(process).map_err(|e| match e {
        NameError::Invalid { name, .. } => NameError::Invalid { what: "process", name },
    })?;
    let inner = match config {
        TransportConfig::InProcess(c) => BusImpl::InProcess(inprocess::InProcessBus::connect(c, session)?),
        TransportConfig::Iceoryx2(c) => BusImpl::Iceoryx2(iox::IoxBus::connect(c, session, process)?),
        TransportConfig::Zenoh(c) => BusImpl::Zenoh(zenoh_bus::ZenohBus::connect(c)?),
    };
    Ok(Bus { inner, session: session.clone(), process: process.to_string(), credentials })
}

impl Bus {
    /// The session.
    pub fn session(&self) -> &Session {
        &self.session
    }

    /// The process name given to [`connect`].
    pub fn process(&self) -> &str {
        &self.process
    }

    /// The transport (for logs and reports only).
    pub fn transport(&self) -> TransportKind {
        match self.inner {
            BusImpl::InProcess(_) => TransportKind::InProcess,
            BusImpl::Iceoryx2(_) => TransportKind::Iceoryx2,
            BusImpl::Zenoh(_) => TransportKind::Zenoh,
        }
    }

    /// True when this bus signs and verifies (it has credentials).
    pub fn is_authenticated(&self) -> bool {
        self.credentials.is_some()
    }

    /// A publisher on `topic`.
    pub fn publisher<M: Message>(&self, topic: &Topic<M>) -> Result<Publisher<M>, PortError> {
        let inner = match &self.inner {
            BusImpl::InProcess(b) => PubImpl::InProcess(b.publisher(topic)?),
            BusImpl::Iceoryx2(b) => PubImpl::Iceoryx2(b.publisher(topic)?),
            BusImpl::Zenoh(b) => PubImpl::Zenoh(b.publisher(topic)?),
        };
        let signer = self.credentials.as_ref().map(Credentials::signer);
        Ok(Publisher { inner, topic: topic.name().to_string(), signer })
    }

    /// A subscriber on `topic`: receives what is published from now on.
    pub fn subscriber<M: Message>(&self, topic: &Topic<M>) -> Result<Subscriber<M>, PortError> {
        self.subscribe(topic, true)
    }

    /// A subscriber for an observer that drains its queue in batches and never waits for a
    /// single message (the live viewer): over iceoryx2 it has no listener, so no send
    /// notifies it and publishers pay nothing for it but the sample in its queue; its
    /// `wait_next_until` polls. Over zenoh and in-process it is a [`Bus::subscriber`].
    pub fn observer<M: Message>(&self, topic: &Topic<M>) -> Result<Subscriber<M>, PortError> {
        self.subscribe(topic, false)
    }

    fn subscribe<M: Message>(&self, topic: &Topic<M>, wake: bool) -> Result<Subscriber<M>, PortError> {
        let inner = match &self.inner {
            BusImpl::InProcess(b) => SubImpl::InProcess(b.subscriber(topic)?),
            BusImpl::Iceoryx2(b) => SubImpl::Iceoryx2(b.subscriber(topic, wake)?),
            BusImpl::Zenoh(b) => SubImpl::Zenoh(b.subscriber(topic)?),
        };
        let suffix = crate::auth::topic_suffix(&self.session, topic.name());
        let verifier = self.credentials.as_ref().map(|c| c.verifier(suffix));
        Ok(Subscriber { inner, topic: topic.name().to_string(), verifier })
    }
}

#[allow(clippy::large_enum_variant)]
enum PubImpl<M: Message> {
    InProcess(inprocess::InProcessPublisher<M>),
    Iceoryx2(iox::IoxPublisher<M>),
    Zenoh(zenoh_bus::ZenohPublisher<M>),
}

/// Publishes messages of type `M` on one topic.
pub struct Publisher<M: Message> {
    inner: PubImpl<M>,
    topic: String,
    signer: Option<Signer>,
}

impl<M: Message> std::fmt::Debug for Publisher<M> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Publisher").field("topic", &self.topic).finish()
    }
}

impl<M: Message> Publisher<M> {
    /// The topic name.
    pub fn topic(&self) -> &str {
        &self.topic
    }

    /// Publishes `msg` as is (the caller stamps the header, see [`vtol_messages::Stamper`]).
    /// Does not wait for slow subscribers: their oldest queued messages are dropped instead
    /// (zenoh: blocks only while the TCP link's own queue is full, congestion control
    /// `Block`, so nothing is lost on the wire).
    pub fn publish(&self, msg: &M) -> Result<(), PublishError> {
        match &self.inner {
            PubImpl::InProcess(p) => {
                p.publish(msg, self.signer.as_ref().map(|s| msg.with_cdr(|cdr| s.tag_parts(cdr))));
                Ok(())
            }
            PubImpl::Iceoryx2(p) => p.publish(msg, self.signer.as_ref().map(|s| msg.with_cdr(|cdr| s.tag_parts(cdr)))),
            PubImpl::Zenoh(p) => p.publish(msg, self.signer.as_ref()),
        }
    }

    /// True if at least one subscriber is connected (zenoh: a matching subscriber is known).
    pub fn has_subscribers(&self) -> bool {
        match &self.inner {
            PubImpl::InProcess(p) => p.has_subscribers(),
            PubImpl::Iceoryx2(p) => p.has_subscribers(),
            PubImpl::Zenoh(p) => p.has_subscribers(),
        }
    }

    /// Waits (sleeping in 1 ms steps) until [`Publisher::has_subscribers`] or `timeout`;
    /// returns whether a subscriber is there. For start-up handshakes and tests.
    pub fn wait_for_subscribers(&self, timeout: Duration) -> bool {
        let deadline = Instant::now() + timeout;
        loop {
            if self.has_subscribers() {
                return true;
            }
            if Instant::now() >= deadline {
                return false;
            }
            std::thread::sleep(Duration::from_millis(1));
        }
    }
}

#[allow(clippy::large_enum_variant)]
enum SubImpl<M: Message> {
    InProcess(inprocess::InProcessSubscriber<M>),
    Iceoryx2(iox::IoxSubscriber<M>),
    Zenoh(zenoh_bus::ZenohSubscriber<M>),
}

/// Receives messages of type `M` from one topic, in order, from a bounded queue.
pub struct Subscriber<M: Message> {
    inner: SubImpl<M>,
    topic: String,
    verifier: Option<Verifier>,
}

impl<M: Message> std::fmt::Debug for Subscriber<M> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Subscriber").field("topic", &self.topic).finish()
    }
}

impl<M: Message> Subscriber<M> {
    /// The topic name.
    pub fn topic(&self) -> &str {
        &self.topic
    }

    /// The next queued message, without waiting.
    pub fn try_next(&self) -> Result<Option<M>, ReceiveError> {
        let got = match &self.inner {
            SubImpl::InProcess(s) => s.try_next(),
            SubImpl::Iceoryx2(s) => s.try_next()?,
            SubImpl::Zenoh(s) => s.try_next()?,
        };
        self.verified(got)
    }

    /// Takes every queued message and returns only the newest, verified; the older ones are
    /// skipped unread (over iceoryx2 never copied out of shared memory, over zenoh never
    /// decoded) and counted. For an observer that shows the present, not the history (the
    /// live viewer): the cost of a turn is one message, not all that came since the last.
    pub fn newest(&self) -> Result<(Option<M>, u64), ReceiveError> {
        let (got, skipped) = match &self.inner {
            SubImpl::InProcess(s) => s.newest(),
            SubImpl::Iceoryx2(s) => s.newest()?,
            SubImpl::Zenoh(s) => s.newest()?,
        };
        Ok((self.verified(got)?, skipped))
    }

    /// The next message, waiting (blocked, not spinning) at most `timeout`; `Ok(None)` when
    /// nothing arrived in time.
    pub fn wait_next(&self, timeout: Duration) -> Result<Option<M>, ReceiveError> {
        self.wait_next_until(Instant::now() + timeout)
    }

    /// The next message, waiting at most until `deadline`; `Ok(None)` when nothing arrived.
    pub fn wait_next_until(&self, deadline: Instant) -> Result<Option<M>, ReceiveError> {
        let got = match &self.inner {
            SubImpl::InProcess(s) => s.wait_next_until(deadline),
            SubImpl::Iceoryx2(s) => s.wait_next_until(deadline)?,
            SubImpl::Zenoh(s) => s.wait_next_until(deadline)?,
        };
        self.verified(got)
    }

    /// Delivers `got` only if the credentials (if any) accept it.
    fn verified(&self, got: Option<Received<M>>) -> Result<Option<M>, ReceiveError> {
        let Some(r) = got else { return Ok(None) };
        if let Some(v) = &self.verifier {
            let tag = r.tag.as_ref().filter(|t| t.iter().any(|&b| b != 0)).map(|t| t.as_slice());
            let publisher = r.msg.header().publisher_id;
            // The bytes as received (zenoh), else the message's own CDR view (no encoding).
            match &r.cdr {
                Some(bytes) => v.check(publisher, bytes, tag),
                None => r.msg.with_cdr(|cdr| v.check_parts(publisher, cdr, tag)),
            }
            .map_err(|reason| ReceiveError::Refused { topic: self.topic.clone(), reason })?;
        }
        Ok(Some(r.msg))
    }

    /// The most recent queued message, discarding older ones (without waiting).
    pub fn latest(&self) -> Result<Option<M>, ReceiveError> {
        let mut last = None;
        while let Some(m) = self.try_next()? {
            last = Some(m);
        }
        Ok(last)
    }

    /// Messages dropped because this subscriber's queue was full (0 where the transport
    /// cannot tell: iceoryx2 drops silently).
    pub fn dropped(&self) -> u64 {
        match &self.inner {
            SubImpl::InProcess(s) => s.dropped(),
            SubImpl::Iceoryx2(_) => 0,
            SubImpl::Zenoh(s) => s.dropped(),
        }
    }
}

#[allow(dead_code)]
fn _assert_send() {
    fn is_send<T: Send>() {}
    is_send::<Bus>();
    is_send::<Publisher<vtol_messages::AircraftState>>();
    is_send::<Subscriber<vtol_messages::AircraftState>>();
}
