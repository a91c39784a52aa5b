//! Why connecting, creating a port, publishing or receiving failed, one enum per operation.

use std::path::PathBuf;

use vtol_messages::topics::NameError;
use vtol_messages::{DecodeError, RejectReason, TransportKind};

use crate::auth::CredentialsError;

/// Boxed error of a transport library.
pub type TransportSource = Box<dyn std::error::Error + Send + Sync + 'static>;

/// Why [`connect`](crate::connect) failed.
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
