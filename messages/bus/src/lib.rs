//! # vtol-bus: the bus of the VTOL co-simulation
//!
//! Publish, subscribe, wait for the next message with a timeout, typed by the message
//! contract (`vtol-messages`), over one of three transports chosen by configuration only
//! ([`TransportConfig`]); who the bus obeys ([`auth`]); a session name claimed on a machine
//! ([`claim`]); a process stopping with its launcher ([`launcher`]).
//!
//! ```no_run
//! use std::time::Duration;
//! use vtol_messages::{topics, AircraftState, Session};
//! use vtol_bus::TransportConfig;
//! let session = Session::new("demo").unwrap();
//! let bus = vtol_bus::connect(&TransportConfig::default(), &session, "fcs").unwrap();
//! let state = bus.subscriber(&topics::aircraft_state(&session)).unwrap();
//! if let Some(s) = state.wait_next(Duration::from_millis(100)).unwrap() {
//!     println!("{:?}", s.position_ned);
//! }
//! ```
//!
//! Semantics, identical on every transport:
//! - every subscriber has its own bounded FIFO of `queue_depth` messages (default 64); when
//!   it is full the *oldest* message is dropped and counted ([`Subscriber::dropped`], where
//!   the transport can tell);
//! - messages of one publisher arrive in order; nothing is delivered to a subscriber created
//!   after it was published (no history: republish what late joiners need, e.g. `TrimPoint`);
//! - [`Subscriber::wait_next`] blocks in the kernel (futex / eventfd / condvar), never spins:
//!   on this 2-vCPU machine a spinning waiter starves the process it waits for.
//! - `Bus`, `Publisher` and `Subscriber` are `Send`; move them into the thread that uses them.

#![warn(missing_docs)]

pub mod auth;
pub mod claim;
mod inprocess;
mod iox;
pub mod launcher;
mod zenoh_bus;

use std::path::PathBuf;
use std::time::{Duration, Instant};

use serde::Deserialize;

use crate::auth::{Credentials, CredentialsError, Signer, Verifier};
use vtol_messages::topics::{NameError, Session, Topic};
use vtol_messages::{DecodeError, Message, RejectReason};

pub use iox::{cleanup_dead_iceoryx2_nodes, iceoryx2_nodes_with_prefix, iceoryx2_services_with_prefix};
pub use zenoh_bus::{mesh_endpoints, mesh_endpoints_on, ZENOH_DEFAULT_BASE_PORT};

/// Default depth of every subscriber's receive queue.
pub const DEFAULT_QUEUE_DEPTH: usize = 64;

fn default_queue_depth() -> usize {
    DEFAULT_QUEUE_DEPTH
}

/// Which transport, and how to reach the others. Deserializable from a session file:
/// ```toml
/// [transport]
/// kind = "zenoh"
/// listen = ["tcp/127.0.0.1:7501"]
/// connect = ["tcp/127.0.0.1:7500"]
/// ```
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum TransportConfig {
    /// Local zero-copy shared memory (iceoryx2).
    Iceoryx2(Iceoryx2Config),
    /// zenoh, peer mode over TCP (across processes and machines, other languages).
    Zenoh(ZenohConfig),
    /// crossbeam channels between threads of one process.
    InProcess(InProcessConfig),
}

impl Default for TransportConfig {
    /// In-process: needs no other process and no port.
    fn default() -> Self {
        TransportConfig::InProcess(InProcessConfig::default())
    }
}

impl TransportConfig {
    /// Which transport this is.
    pub fn kind(&self) -> TransportKind {
        match self {
            TransportConfig::Iceoryx2(_) => TransportKind::Iceoryx2,
            TransportConfig::Zenoh(_) => TransportKind::Zenoh,
            TransportConfig::InProcess(_) => TransportKind::InProcess,
        }
    }
}

pub use vtol_messages::TransportKind;

/// iceoryx2 settings.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Iceoryx2Config {
    /// Depth of every subscriber's queue (oldest dropped when full).
    #[serde(default = "default_queue_depth")]
    pub queue_depth: usize,
    /// Most publishers per topic (many processes publish `health`).
    #[serde(default = "default_max_ports")]
    pub max_publishers: usize,
    /// Most subscribers per topic (the recorder subscribes to everything).
    #[serde(default = "default_max_ports")]
    pub max_subscribers: usize,
    /// An iceoryx2 TOML configuration file (e.g. another root path); default: iceoryx2's
    /// built-in defaults. Every process of a session must use the same.
    #[serde(default)]
    pub config_file: Option<PathBuf>,
}

fn default_max_ports() -> usize {
    16
}

impl Default for Iceoryx2Config {
    fn default() -> Self {
        Iceoryx2Config {
            queue_depth: DEFAULT_QUEUE_DEPTH,
            max_publishers: default_max_ports(),
            max_subscribers: default_max_ports(),
            config_file: None,
        }
    }
}

/// zenoh settings. Topology (decided, see the crate docs): peer mode, multicast scouting off;
/// every process *listens* on its own loopback endpoint and *connects* to the listen
/// endpoints of all the other processes of the session (a full mesh, given by the launcher,
/// see [`mesh_endpoints`]), so that messages between two bridges never depend on the node
/// relaying them. Without `config_file`, every endpoint must be on loopback.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ZenohConfig {
    /// Endpoints to listen on, e.g. `tcp/127.0.0.1:7501`; empty = an ephemeral loopback port.
    #[serde(default)]
    pub listen: Vec<String>,
    /// Endpoints of the other processes to connect to (retried until they are up).
    #[serde(default)]
    pub connect: Vec<String>,
    /// A zenoh JSON5 configuration file: loaded first, then `listen`/`connect` (if non-empty)
    /// override it; non-loopback endpoints are then allowed.
    #[serde(default)]
    pub config_file: Option<PathBuf>,
    /// Depth of every subscriber's queue (oldest dropped when full).
    #[serde(default = "default_queue_depth")]
    pub queue_depth: usize,
}

impl Default for ZenohConfig {
    fn default() -> Self {
        ZenohConfig { listen: Vec::new(), connect: Vec::new(), config_file: None, queue_depth: DEFAULT_QUEUE_DEPTH }
    }
}

/// In-process settings. All `Bus`es connected in one process with the same session share
/// the channels (a process-wide registry keyed by session name).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InProcessConfig {
    /// Depth of every subscriber's queue (oldest dropped when full).
    #[serde(default = "default_queue_depth")]
    pub queue_depth: usize,
}

impl Default for InProcessConfig {
    fn default() -> Self {
        InProcessConfig { queue_depth: DEFAULT_QUEUE_DEPTH }
    }
}

/// Boxed error of a transport library.
pub type TransportSource = Box<dyn std::error::Error + Send + Sync + 'static>;

/// Why [`connect`] failed.
#[derive(Debug, thiserror::Error)]
pub enum ConnectError {
    /// The process name is not a valid name.
    #[error(transparent)]
    Name(#[from] NameError),
    /// A queue depth of 0 or a port count of 0.
    #[error("invalid {what} in the {transport} transport configuration: {value}")]
    InvalidConfig {
        /// Transport.
        transport: TransportKind,
        /// Setting.
        what: &'static str,
        /// Its value.
        value: String,
    },
    /// The iceoryx2 node could not be created.
    #[error("iceoryx2: cannot create node {node:?}: {source}")]
    Iceoryx2 {
        /// Node name.
        node: String,
        /// iceoryx2 error.
        source: TransportSource,
    },
    /// The zenoh configuration file could not be read.
    #[error("zenoh: cannot load configuration file {path}: {source}")]
    ZenohConfigFile {
        /// File.
        path: PathBuf,
        /// zenoh error.
        source: TransportSource,
    },
    /// A zenoh configuration key was refused.
    #[error("zenoh: configuration {key} = {value} refused: {source}")]
    ZenohConfig {
        /// Key.
        key: String,
        /// Value (JSON5).
        value: String,
        /// zenoh error.
        source: TransportSource,
    },
    /// An endpoint is not on loopback and no configuration file allows it.
    #[error(
        "zenoh: endpoint {endpoint:?} is not tcp on loopback (127.0.0.1, [::1], localhost); give a config_file to use other endpoints"
    )]
    NonLoopbackEndpoint {
        /// Endpoint.
        endpoint: String,
    },
    /// The credentials file could not be read or is not this process's.
    #[error(transparent)]
    Credentials(#[from] CredentialsError),
    /// The zenoh session could not be opened (e.g. the listen port is taken).
    #[error("zenoh: cannot open session (listen {listen:?}): {source}")]
    ZenohOpen {
        /// Listen endpoints.
        listen: Vec<String>,
        /// zenoh error.
        source: TransportSource,
    },
}

/// Why a publisher or subscriber could not be created.
#[derive(Debug, thiserror::Error)]
pub enum PortError {
    /// The topic exists with another message type (in-process, iceoryx2).
    #[error("{transport}: topic {topic} carries another message type than {requested}")]
    TypeMismatch {
        /// Transport.
        transport: TransportKind,
        /// Topic.
        topic: String,
        /// Requested message type.
        requested: &'static str,
    },
    /// iceoryx2 refused the service or the port.
    #[error("iceoryx2: cannot create {what} on {topic}: {source}")]
    Iceoryx2 {
        /// "service", "publisher", "subscriber", "event service", "notifier", "listener".
        what: &'static str,
        /// Topic.
        topic: String,
        /// iceoryx2 error.
        source: TransportSource,
    },
    /// zenoh refused the declaration.
    #[error("zenoh: cannot declare {what} on {topic}: {source}")]
    Zenoh {
        /// "publisher" or "subscriber".
        what: &'static str,
        /// Topic.
        topic: String,
        /// zenoh error.
        source: TransportSource,
    },
}

/// Why a message could not be published.
#[derive(Debug, thiserror::Error)]
pub enum PublishError {
    /// iceoryx2 failed to loan, send or notify.
    #[error("iceoryx2: cannot {what} on {topic}: {source}")]
    Iceoryx2 {
        /// "send" or "notify".
        what: &'static str,
        /// Topic.
        topic: String,
        /// iceoryx2 error.
        source: TransportSource,
    },
    /// zenoh failed to put.
    #[error("zenoh: cannot put on {topic}: {source}")]
    Zenoh {
        /// Topic.
        topic: String,
        /// zenoh error.
        source: TransportSource,
    },
}

/// Why receiving failed. A `Decode` error means a message *arrived* but is unusable: count it
/// ([`DecodeError::reject_reason`]) and keep going.
#[derive(Debug, thiserror::Error)]
pub enum ReceiveError {
    /// A payload arrived that does not decode as the topic's type (zenoh).
    #[error("{topic}: undecodable message: {source}")]
    Decode {
        /// Topic.
        topic: String,
        /// Why.
        source: DecodeError,
    },
    /// iceoryx2 failed to receive or wait.
    #[error("iceoryx2: cannot {what} on {topic}: {source}")]
    Iceoryx2 {
        /// "receive" or "wait".
        what: &'static str,
        /// Topic.
        topic: String,
        /// iceoryx2 error.
        source: TransportSource,
    },
    /// A message arrived that the subscriber's credentials refuse (unauthenticated or
    /// unauthorized publisher): never delivered, to be counted.
    #[error("{topic}: message refused: {reason}")]
    Refused {
        /// Topic.
        topic: String,
        /// [`RejectReason::Unauthenticated`] or [`RejectReason::Unauthorized`].
        reason: RejectReason,
    },
    /// The transport is gone (zenoh session closed).
    #[error("{transport}: {topic} disconnected")]
    Disconnected {
        /// Transport.
        transport: TransportKind,
        /// Topic.
        topic: String,
    },
}

impl ReceiveError {
    /// For a message that arrived but is unusable, the reason to count it under.
    pub fn reject_reason(&self) -> Option<vtol_messages::RejectReason> {
        match self {
            ReceiveError::Decode { source, .. } => Some(source.reject_reason()),
            ReceiveError::Refused { reason, .. } => Some(*reason),
            _ => None,
        }
    }
}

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
        let inner = match &self.inner {
            BusImpl::InProcess(b) => SubImpl::InProcess(b.subscriber(topic)?),
            BusImpl::Iceoryx2(b) => SubImpl::Iceoryx2(b.subscriber(topic)?),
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
                p.publish(msg, self.signer.as_ref().map(|s| s.tag(&msg.encode_cdr())));
                Ok(())
            }
            PubImpl::Iceoryx2(p) => p.publish(msg, self.signer.as_ref().map(|s| s.tag(&msg.encode_cdr()))),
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

/// What a transport received: the message, its tag if one came with it, and its CDR
/// encoding when the transport had it (zenoh), so that it is not encoded again to verify.
pub(crate) struct Received<M> {
    pub(crate) msg: M,
    pub(crate) tag: Option<crate::auth::Tag>,
    pub(crate) cdr: Option<Vec<u8>>,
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
            let bytes = match r.cdr {
                Some(b) => b,
                None => r.msg.encode_cdr(),
            };
            let tag = r.tag.as_ref().filter(|t| t.iter().any(|&b| b != 0)).map(|t| t.as_slice());
            v.check(r.msg.header().publisher_id, &bytes, tag)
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
