//! zenoh transport: peer mode, multicast scouting off, explicit TCP endpoints, loopback only
//! unless a configuration file is given. Payloads are ROS 2 CDR ([`vtol_messages::cdr`]) with the
//! zenoh encoding `application/cdr;vtol_msgs/msg/<Type>`, so any zenoh client with a stock
//! CDR decoder and the `.msg` text reads them.
//!
//! Topology: every process listens on its own endpoint and connects to the listen endpoints
//! of all the other processes of the session (full mesh, [`mesh_endpoints`]); zenoh peers in
//! the default `peer_to_peer` routing mode do not forward for others, so the mesh is what
//! guarantees that two bridges talk directly and never through the node. Connecting to an
//! endpoint that is not up yet is retried in the background, so start order does not matter.

use std::marker::PhantomData;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::time::Instant;

use crossbeam_channel::{Receiver, TrySendError};
use zenoh::Wait;

use vtol_messages::topics::Topic;
use vtol_messages::{Message, TransportKind};

use crate::auth::{Signer, Tag};
use crate::config::ZenohConfig;
use crate::error::{ConnectError, PortError, PublishError, ReceiveError};
use crate::received::Received;

/// First port of [`mesh_endpoints`] when a launcher has no better idea.
pub const ZENOH_DEFAULT_BASE_PORT: u16 = 7450;

/// The full-mesh endpoints of process `index` among `count` processes listening on
/// consecutive loopback ports from `base_port`: (listen, connect-to-all-others).
pub fn mesh_endpoints(base_port: u16, index: usize, count: usize) -> (Vec<String>, Vec<String>) {
    mesh_endpoints_on(&vec!["127.0.0.1"; count], base_port, index)
}

/// [`mesh_endpoints`] of processes on several machines: process `i` listens on
/// `hosts[i]` (an IP address; IPv6 is bracketed), port `base_port + i`.
pub fn mesh_endpoints_on<S: AsRef<str>>(hosts: &[S], base_port: u16, index: usize) -> (Vec<String>, Vec<String>) {
    let ep = |i: usize| {
        let h = hosts[i].as_ref();
        let h = if h.contains(':') && !h.starts_with('[') { format!("[{h}]") } else { h.to_string() };
        format!("tcp/{h}:{}", base_port as usize + i)
    };
    let listen = vec![ep(index)];
    let connect = (0..hosts.len()).filter(|&i| i != index).map(ep).collect();
    (listen, connect)
}

fn is_loopback(endpoint: &str) -> bool {
    let Some(rest) = endpoint.strip_prefix("tcp/") else { return false };
    let host = rest.rsplit_once(':').map(|(h, _)| h).unwrap_or("");
    matches!(host, "127.0.0.1" | "[::1]" | "localhost")
}

pub(crate) struct ZenohBus {
    session: zenoh::Session,
    queue_depth: usize,
}

impl ZenohBus {
    pub(crate) fn connect(c: &ZenohConfig) -> Result<Self, ConnectError> {
        if c.queue_depth == 0 {
            return Err(ConnectError::InvalidConfig { transport: TransportKind::Zenoh, what: "queue_depth", value: "0".into() });
        }
        let mut config = match &c.config_file {
            Some(path) => zenoh::Config::from_file(path).map_err(|e| ConnectError::ZenohConfigFile { path: path.clone(), source: e })?,
            None => {
                if let Some(bad) = c.listen.iter().chain(&c.connect).find(|e| !is_loopback(e)) {
                    return Err(ConnectError::NonLoopbackEndpoint { endpoint: bad.clone() });
                }
                zenoh::Config::default()
            }
        };
        let listen = if c.listen.is_empty() && c.config_file.is_none() { vec!["tcp/127.0.0.1:0".to_string()] } else { c.listen.clone() };
        let json_list = |v: &[String]| format!("[{}]", v.iter().map(|s| format!("{s:?}")).collect::<Vec<_>>().join(","));
        let mut settings: Vec<(&str, String)> = Vec::new();
        if c.config_file.is_none() {
            settings.push(("mode", "\"peer\"".into()));
            settings.push(("scouting/multicast/enabled", "false".into()));
            // No gossip either: a peer that connects to one process is not told the others'
            // endpoints (it would otherwise link to the whole mesh). The launcher gives every
            // process all the endpoints it needs (docs/security.md).
            settings.push(("scouting/gossip/enabled", "false".into()));
        }
        if !listen.is_empty() {
            settings.push(("listen/endpoints", json_list(&listen)));
        }
        if !c.connect.is_empty() {
            settings.push(("connect/endpoints", json_list(&c.connect)));
        }
        for (key, value) in settings {
            config.insert_json5(key, &value).map_err(|e| ConnectError::ZenohConfig {
                key: key.to_string(),
                value: value.clone(),
                source: e,
            })?;
        }
        let session = zenoh::open(config).wait().map_err(|e| ConnectError::ZenohOpen { listen: listen.clone(), source: e })?;
        Ok(ZenohBus { session, queue_depth: c.queue_depth })
    }

    fn encoding<M: Message>() -> zenoh::bytes::Encoding {
        zenoh::bytes::Encoding::APPLICATION_CDR.with_schema(<M as vtol_messages::MsgDefinition>::ros_full_name())
    }

    pub(crate) fn publisher<M: Message>(&self, topic: &Topic<M>) -> Result<ZenohPublisher<M>, PortError> {
        let publisher = self
            .session
            .declare_publisher(topic.name().to_string())
            .encoding(Self::encoding::<M>())
            .congestion_control(zenoh::qos::CongestionControl::Block)
            .express(true)
            .wait()
            .map_err(|e| PortError::Zenoh { what: "publisher", topic: topic.name().to_string(), source: e })?;
        Ok(ZenohPublisher { publisher, topic: topic.name().to_string(), _m: PhantomData })
    }

    pub(crate) fn subscriber<M: Message>(&self, topic: &Topic<M>) -> Result<ZenohSubscriber<M>, PortError> {
        let (tx, rx) = crossbeam_channel::bounded::<(Vec<u8>, Option<Tag>)>(self.queue_depth);
        let dropped = Arc::new(AtomicU64::new(0));
        let (rx_cb, dropped_cb) = (rx.clone(), dropped.clone());
        let subscriber = self
            .session
            .declare_subscriber(topic.name().to_string())
            .callback(move |sample: zenoh::sample::Sample| {
                // Runs on a zenoh thread: copy the bytes out, never block (drop the oldest).
                let tag = sample.attachment().and_then(|a| <Tag>::try_from(a.to_bytes().as_ref()).ok());
                let mut bytes = (sample.payload().to_bytes().into_owned(), tag);
                loop {
                    match tx.try_send(bytes) {
                        Ok(()) => break,
                        Err(TrySendError::Full(b)) => {
                            if rx_cb.try_recv().is_ok() {
                                dropped_cb.fetch_add(1, Ordering::Relaxed);
                            }
                            bytes = b;
                        }
                        Err(TrySendError::Disconnected(_)) => break,
                    }
                }
            })
            .wait()
            .map_err(|e| PortError::Zenoh { what: "subscriber", topic: topic.name().to_string(), source: e })?;
        Ok(ZenohSubscriber { _subscriber: subscriber, rx, dropped, topic: topic.name().to_string(), _m: PhantomData })
    }
}

pub(crate) struct ZenohPublisher<M> {
    publisher: zenoh::pubsub::Publisher<'static>,
    topic: String,
    _m: PhantomData<fn(M)>,
}

impl<M: Message> ZenohPublisher<M> {
    pub(crate) fn publish(&self, msg: &M, signer: Option<&Signer>) -> Result<(), PublishError> {
        let bytes = msg.encode_cdr();
        let tag = signer.map(|s| s.tag(&bytes).to_vec());
        self.publisher.put(bytes).attachment(tag).wait().map_err(|e| PublishError::Zenoh { topic: self.topic.clone(), source: e })
    }

    pub(crate) fn has_subscribers(&self) -> bool {
        self.publisher.matching_status().wait().map(|s| s.matching()).unwrap_or(false)
    }
}

pub(crate) struct ZenohSubscriber<M> {
    _subscriber: zenoh::pubsub::Subscriber<()>,
    rx: Receiver<(Vec<u8>, Option<Tag>)>,
    dropped: Arc<AtomicU64>,
    topic: String,
    _m: PhantomData<fn() -> M>,
}

impl<M: Message> ZenohSubscriber<M> {
    fn decode(&self, (bytes, tag): (Vec<u8>, Option<Tag>)) -> Result<Option<Received<M>>, ReceiveError> {
        let msg = M::decode_cdr(&bytes).map_err(|source| ReceiveError::Decode { topic: self.topic.clone(), source })?;
        Ok(Some(Received { msg, tag, cdr: Some(bytes) }))
    }

    pub(crate) fn try_next(&self) -> Result<Option<Received<M>>, ReceiveError> {
        match self.rx.try_recv() {
            Ok(item) => self.decode(item),
            Err(_) => Ok(None),
        }
    }

    /// Takes every queued message and decodes only the newest; how many were skipped.
    pub(crate) fn newest(&self) -> Result<(Option<Received<M>>, u64), ReceiveError> {
        let mut last = None;
        let mut skipped = 0;
        while let Ok(item) = self.rx.try_recv() {
            if last.replace(item).is_some() {
                skipped += 1;
            }
        }
        Ok((
            match last {
                Some(item) => self.decode(item)?,
                None => None,
            },
            skipped,
        ))
    }

    pub(crate) fn wait_next_until(&self, deadline: Instant) -> Result<Option<Received<M>>, ReceiveError> {
        match self.rx.recv_deadline(deadline) {
            Ok(item) => self.decode(item),
            Err(_) => Ok(None),
        }
    }

    pub(crate) fn dropped(&self) -> u64 {
        self.dropped.load(Ordering::Relaxed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mesh_on_several_hosts_uses_each_process_address_and_brackets_ipv6() {
        let (listen, connect) = mesh_endpoints_on(&["10.0.0.1", "10.0.0.2", "::1"], 7600, 1);
        assert_eq!(listen, ["tcp/10.0.0.2:7601"]);
        assert_eq!(connect, ["tcp/10.0.0.1:7600", "tcp/[::1]:7602"]);
        assert_eq!(mesh_endpoints(7600, 0, 2), (vec!["tcp/127.0.0.1:7600".to_string()], vec!["tcp/127.0.0.1:7601".to_string()]));
    }
}
