//! Which transport, and its settings: the `[transport]` table of a session file.

use std::path::PathBuf;

use serde::Deserialize;
use vtol_messages::TransportKind;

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

/// Receive-queue depth where the queue is the subscriber's own (zenoh, in-process) and
/// none is given.
pub const LOCAL_QUEUE_DEPTH: usize = 1024;

impl TransportConfig {
    /// The configuration of `kind` with these zenoh endpoints and configuration file (ignored
    /// by the others) and this receive-queue depth (default: [`DEFAULT_QUEUE_DEPTH`] for
    /// iceoryx2's shared queues, [`LOCAL_QUEUE_DEPTH`] for the local ones).
    pub fn new(
        kind: TransportKind,
        listen: &[String],
        connect: &[String],
        config_file: Option<PathBuf>,
        queue_depth: Option<usize>,
    ) -> Self {
        match kind {
            TransportKind::Iceoryx2 => {
                TransportConfig::Iceoryx2(Iceoryx2Config { queue_depth: queue_depth.unwrap_or(DEFAULT_QUEUE_DEPTH), ..Default::default() })
            }
            TransportKind::Zenoh => TransportConfig::Zenoh(ZenohConfig {
                listen: listen.to_vec(),
                connect: connect.to_vec(),
                config_file,
                queue_depth: queue_depth.unwrap_or(LOCAL_QUEUE_DEPTH),
            }),
            TransportKind::InProcess => {
                TransportConfig::InProcess(InProcessConfig { queue_depth: queue_depth.unwrap_or(LOCAL_QUEUE_DEPTH) })
            }
        }
    }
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
/// see [`mesh_endpoints`](crate::mesh_endpoints)), so that messages between two bridges never depend on the node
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
