//! The viewer's Foxglove WebSocket server (the Foxglove SDK's `foxglove::WebSocketServer`,
//! protocol `foxglove.websocket.v1`) and its JSON channels.
//!
//! Sending never blocks the caller: [`foxglove::RawChannel::log`] hands the message to
//! each subscribed client's bounded queue (the SDK's `message_backlog_size`) and, when a
//! slow client's queue is full, drops its oldest message; the socket writes happen on the
//! SDK's own tokio threads. A channel nobody subscribes to costs nothing: its message is
//! not even encoded ([`JsonChannel::wanted`]).

use std::collections::BTreeMap;
use std::net::SocketAddr;
use std::sync::Arc;

use foxglove::{Context, PartialMetadata, RawChannel, Schema, WebSocketServer, WebSocketServerHandle};
use serde_json::Value;

use crate::error::BridgeError;

/// Messages a client may fall behind by, per client, before its oldest are dropped: a few
/// seconds of every channel at the default rate.
pub const BACKLOG: usize = 1024;

/// One channel of JSON messages with a JSON schema.
pub struct JsonChannel {
    channel: Arc<RawChannel>,
    /// Messages sent to at least one client.
    pub sent: u64,
}

impl JsonChannel {
    /// True when a client subscribes to it.
    pub fn wanted(&self) -> bool {
        self.channel.has_sinks()
    }

    /// The topic.
    pub fn topic(&self) -> &str {
        self.channel.topic()
    }

    /// Sends a message already encoded as JSON, if a client wants it.
    pub fn send_bytes(&mut self, json: &[u8], log_time_ns: u64) {
        if self.wanted() {
            self.channel.log_with_meta(json, PartialMetadata { log_time: Some(log_time_ns) });
            self.sent += 1;
        }
    }

    /// Sends `v` stamped with `log_time_ns` (ns since the Unix epoch) if a client wants it.
    pub fn send(&mut self, v: &Value, log_time_ns: u64) {
        if !self.wanted() {
            return;
        }
        let bytes = serde_json::to_vec(v).expect("a JSON value serializes");
        self.send_bytes(&bytes, log_time_ns);
    }
}

/// The running server and its context (its own, not the SDK's global one: two viewers in
/// one process, as in tests, never share channels).
pub struct LiveServer {
    context: Arc<Context>,
    handle: Option<WebSocketServerHandle>,
    address: SocketAddr,
}

impl LiveServer {
    /// Serves `address` (port 0: any free port), advertised as `name`.
    pub fn start(address: SocketAddr, name: &str) -> Result<LiveServer, BridgeError> {
        let context = Context::new();
        let handle = WebSocketServer::new()
            .name(name)
            .bind(address.ip().to_string(), address.port())
            .message_backlog_size(BACKLOG)
            .context(&context)
            .start_blocking()
            .map_err(|source| BridgeError::Viewer { address: address.to_string(), source })?;
        let address = SocketAddr::new(address.ip(), handle.port());
        Ok(LiveServer { context, handle: Some(handle), address })
    }

    /// The address served (with the port chosen).
    pub fn address(&self) -> SocketAddr {
        self.address
    }

    /// Clients connected now.
    pub fn clients(&self) -> usize {
        self.handle.as_ref().map_or(0, |h| h.client_count())
    }

    /// Advertises a JSON channel on `topic` with the JSON schema `schema` named
    /// `schema_name`.
    pub fn channel(
        &self,
        topic: &str,
        schema_name: &str,
        schema: String,
        metadata: BTreeMap<String, String>,
    ) -> Result<JsonChannel, BridgeError> {
        let channel = self
            .context
            .channel_builder(topic)
            .message_encoding("json")
            .schema(Schema::new(schema_name, "jsonschema", schema.into_bytes()))
            .metadata(metadata)
            .build_raw()
            .map_err(|source| BridgeError::Viewer { address: self.address.to_string(), source })?;
        Ok(JsonChannel { channel, sent: 0 })
    }

    /// Stops the server: clients are disconnected, its tasks end.
    pub fn stop(&mut self) {
        if let Some(h) = self.handle.take() {
            h.stop().wait_blocking();
        }
    }
}

impl Drop for LiveServer {
    fn drop(&mut self) {
        self.stop();
    }
}
