//! iceoryx2 transport: zero-copy shared memory. Each topic is two iceoryx2 services of the
//! same name: publish-subscribe of the `#[repr(C)]` message type (iceoryx2 checks type name,
//! size and alignment on open) and an event service the publisher notifies after every send,
//! so a waiting subscriber sleeps in the kernel instead of polling.

use std::marker::PhantomData;
use std::time::Instant;

use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher as IoxPort;
use iceoryx2::port::subscriber::Subscriber as IoxSubPort;
use iceoryx2::port::update_connections::UpdateConnections;
use iceoryx2::prelude::*;
use iceoryx2::service::port_factory::publish_subscribe::PortFactory as PubSubFactory;

use vtol_messages::topics::{Session, Topic};
use vtol_messages::{Message, TransportKind};

use crate::auth::Tag;
use crate::config::Iceoryx2Config;
use crate::error::{ConnectError, PortError, PublishError, ReceiveError, TransportSource};
use crate::received::Received;

/// Thread-safe flavour, so that ports are `Send` (a mutex per call, uncontended: ~20 ns).
type Svc = ipc_threadsafe::Service;

fn boxed<E: std::fmt::Debug>(e: E) -> TransportSource {
    format!("{e:?}").into()
}

fn service_name(topic: &str) -> Result<ServiceName, TransportSource> {
    ServiceName::new(topic).map_err(boxed)
}

/// iceoryx2's built-in defaults (root `/tmp/iceoryx2`, prefix `iox2_`), used unless the
/// configuration names a file: explicit, so that no process depends on which iceoryx2
/// config files happen to exist on the machine (and iceoryx2 does not warn about it).
fn default_iox_config() -> &'static Config {
    static DEFAULT: std::sync::OnceLock<Config> = std::sync::OnceLock::new();
    DEFAULT.get_or_init(Config::default)
}

/// Removes the shared-memory resources of every dead iceoryx2 node on this machine (a
/// process killed without cleanup), for the default iceoryx2 configuration.
/// [`super::connect`] does this on every iceoryx2 connect; tests call it after killing a
/// child. Returns (cleaned, failed).
pub fn cleanup_dead_iceoryx2_nodes() -> (u64, u64) {
    match NodeBuilder::new().config(default_iox_config()).signal_handling_mode(SignalHandlingMode::Disabled).create::<Svc>() {
        Ok(node) => {
            let s = node.try_cleanup_dead_nodes();
            (s.cleanups, s.failed_cleanups)
        }
        Err(_) => (0, 0),
    }
}

/// iceoryx2 nodes (default configuration) whose name starts with `prefix`, with their
/// state ("alive", "dead", "inaccessible", "undefined"): tests check that a killed process
/// leaves no dead node behind once cleaned up.
pub fn iceoryx2_nodes_with_prefix(prefix: &str) -> Vec<(String, &'static str)> {
    use iceoryx2::node::NodeView;
    let mut out = Vec::new();
    let _ = Node::<Svc>::list(default_iox_config(), |state| {
        let (details, what) = match &state {
            NodeState::Alive(v) => (v.details().clone(), "alive"),
            NodeState::Dead(v) => (v.details().clone(), "dead"),
            NodeState::Inaccessible(_) => (None, "inaccessible"),
            NodeState::Undefined(_) => (None, "undefined"),
        };
        if let Some(d) = details {
            if d.name().as_str().starts_with(prefix) {
                out.push((d.name().as_str().to_string(), what));
            }
        }
        CallbackProgression::Continue
    });
    out
}

/// Names of the iceoryx2 services (default configuration) whose name starts with `prefix`,
/// e.g. `vtol/<session>/`: tests check that they leave none behind.
pub fn iceoryx2_services_with_prefix(prefix: &str) -> Vec<String> {
    let mut out = Vec::new();
    let _ = <Svc as iceoryx2::service::Service>::list(default_iox_config(), |s| {
        let name = s.static_details.name().as_str();
        if name.starts_with(prefix) {
            out.push(name.to_string());
        }
        CallbackProgression::Continue
    });
    out.sort();
    out.dedup();
    out
}

pub(crate) struct IoxBus {
    node: Node<Svc>,
    config: Iceoryx2Config,
}

impl IoxBus {
    pub(crate) fn connect(config: &Iceoryx2Config, session: &Session, process: &str) -> Result<Self, ConnectError> {
        for (what, v) in
            [("queue_depth", config.queue_depth), ("max_publishers", config.max_publishers), ("max_subscribers", config.max_subscribers)]
        {
            if v == 0 {
                return Err(ConnectError::InvalidConfig { transport: TransportKind::Iceoryx2, what, value: "0".into() });
            }
        }
        let node_name = format!("vtol/{}/{}", session.name(), process);
        let err = |e: TransportSource| ConnectError::Iceoryx2 { node: node_name.clone(), source: e };
        let name = NodeName::new(&node_name).map_err(|e| err(boxed(e)))?;
        // Signals stay with the application (the node handles SIGINT/SIGTERM and drops the bus).
        let loaded;
        let iox_config = match &config.config_file {
            Some(path) => {
                let file = FilePath::new(path.to_string_lossy().as_bytes()).map_err(|e| err(boxed(e)))?;
                loaded = Config::from_file(&file).map_err(|e| err(boxed(e)))?;
                &loaded
            }
            None => default_iox_config(),
        };
        let node = NodeBuilder::new()
            .config(iox_config)
            .name(&name)
            .signal_handling_mode(SignalHandlingMode::Disabled)
            .create::<Svc>()
            .map_err(|e| err(boxed(e)))?;
        let _ = node.try_cleanup_dead_nodes();
        Ok(IoxBus { node, config: config.clone() })
    }

    fn pubsub<M: Message>(&self, topic: &str) -> Result<PubSubFactory<Svc, M, Tag>, PortError> {
        let err = |what, e| PortError::Iceoryx2 { what, topic: topic.to_string(), source: e };
        let name = service_name(topic).map_err(|e| err("service", e))?;
        self.node
            .service_builder(&name)
            .publish_subscribe::<M>()
            // The message's tag (crate::auth) travels in the user header; zeros = unsigned.
            .user_header::<Tag>()
            .max_publishers(self.config.max_publishers)
            .max_subscribers(self.config.max_subscribers)
            .max_nodes(self.config.max_publishers + self.config.max_subscribers)
            .subscriber_max_buffer_size(self.config.queue_depth)
            .history_size(0)
            .enable_safe_overflow(true)
            .open_or_create()
            .map_err(|e| {
                let text = format!("{e:?}");
                if text.contains("IncompatibleTypes") || text.contains("Incompatible") {
                    PortError::TypeMismatch { transport: TransportKind::Iceoryx2, topic: topic.to_string(), requested: M::KIND.ros_name() }
                } else {
                    err("service", text.into())
                }
            })
    }

    fn event(&self, topic: &str) -> Result<iceoryx2::service::port_factory::event::PortFactory<Svc>, PortError> {
        let err = |e| PortError::Iceoryx2 { what: "event service", topic: topic.to_string(), source: e };
        let name = service_name(topic).map_err(err)?;
        self.node
            .service_builder(&name)
            .event()
            .max_notifiers(self.config.max_publishers)
            .max_listeners(self.config.max_subscribers)
            .max_nodes(self.config.max_publishers + self.config.max_subscribers)
            .open_or_create()
            .map_err(|e| err(boxed(e)))
    }

    pub(crate) fn publisher<M: Message>(&self, topic: &Topic<M>) -> Result<IoxPublisher<M>, PortError> {
        let t = topic.name();
        let service = self.pubsub::<M>(t)?;
        let port = service.publisher_builder().create().map_err(|e| PortError::Iceoryx2 {
            what: "publisher",
            topic: t.to_string(),
            source: boxed(e),
        })?;
        let event = self.event(t)?;
        let notifier = event.notifier_builder().create().map_err(|e| PortError::Iceoryx2 {
            what: "notifier",
            topic: t.to_string(),
            source: boxed(e),
        })?;
        Ok(IoxPublisher { port, notifier, service, topic: t.to_string() })
    }

    /// A subscriber; `wake` gives it a listener that every send notifies (an observer that
    /// only polls has none, so it costs the publishers no notification).
    pub(crate) fn subscriber<M: Message>(&self, topic: &Topic<M>, wake: bool) -> Result<IoxSubscriber<M>, PortError> {
        let t = topic.name();
        let service = self.pubsub::<M>(t)?;
        // Listener before subscriber: a sample sent in between still finds a listener to wake.
        let listener = if wake {
            let event = self.event(t)?;
            Some(event.listener_builder().create().map_err(|e| PortError::Iceoryx2 {
                what: "listener",
                topic: t.to_string(),
                source: boxed(e),
            })?)
        } else {
            None
        };
        let port = service.subscriber_builder().buffer_size(self.config.queue_depth).create().map_err(|e| PortError::Iceoryx2 {
            what: "subscriber",
            topic: t.to_string(),
            source: boxed(e),
        })?;
        Ok(IoxSubscriber { port, listener, topic: t.to_string(), _m: PhantomData })
    }
}

/// How often an observer without a listener looks for a message while it waits.
const OBSERVER_POLL: std::time::Duration = std::time::Duration::from_millis(1);

pub(crate) struct IoxPublisher<M: Message> {
    port: IoxPort<Svc, M, Tag>,
    notifier: Notifier<Svc>,
    service: PubSubFactory<Svc, M, Tag>,
    topic: String,
}

impl<M: Message> IoxPublisher<M> {
    pub(crate) fn publish(&self, msg: &M, tag: Option<Tag>) -> Result<(), PublishError> {
        let mut sample =
            self.port.loan_uninit().map_err(|e| PublishError::Iceoryx2 { what: "loan", topic: self.topic.clone(), source: boxed(e) })?;
        *sample.user_header_mut() = tag.unwrap_or_default();
        sample.write_payload(*msg).send().map_err(|e| PublishError::Iceoryx2 {
            what: "send",
            topic: self.topic.clone(),
            source: boxed(e),
        })?;
        self.notifier.notify().map_err(|e| PublishError::Iceoryx2 { what: "notify", topic: self.topic.clone(), source: boxed(e) })?;
        Ok(())
    }

    pub(crate) fn has_subscribers(&self) -> bool {
        let _ = self.port.update_connections();
        self.service.dynamic_config().number_of_subscribers() > 0
    }
}

pub(crate) struct IoxSubscriber<M: Message> {
    port: IoxSubPort<Svc, M, Tag>,
    listener: Option<Listener<Svc>>,
    topic: String,
    _m: PhantomData<M>,
}

impl<M: Message> IoxSubscriber<M> {
    pub(crate) fn try_next(&self) -> Result<Option<Received<M>>, ReceiveError> {
        match self.port.receive() {
            Ok(Some(sample)) => Ok(Some(Received { msg: *sample.payload(), tag: Some(*sample.user_header()), cdr: None })),
            Ok(None) => Ok(None),
            Err(e) => Err(ReceiveError::Iceoryx2 { what: "receive", topic: self.topic.clone(), source: boxed(e) }),
        }
    }

    /// Takes every queued sample and copies only the newest out of shared memory; how many
    /// older ones were released unread.
    pub(crate) fn newest(&self) -> Result<(Option<Received<M>>, u64), ReceiveError> {
        let mut last = None;
        let mut skipped = 0;
        loop {
            match self.port.receive() {
                Ok(Some(sample)) => {
                    if last.replace(sample).is_some() {
                        skipped += 1;
                    }
                }
                Ok(None) => break,
                Err(e) => return Err(ReceiveError::Iceoryx2 { what: "receive", topic: self.topic.clone(), source: boxed(e) }),
            }
        }
        Ok((last.map(|s| Received { msg: *s.payload(), tag: Some(*s.user_header()), cdr: None }), skipped))
    }

    pub(crate) fn wait_next_until(&self, deadline: Instant) -> Result<Option<Received<M>>, ReceiveError> {
        loop {
            if let Some(m) = self.try_next()? {
                return Ok(Some(m));
            }
            let now = Instant::now();
            if now >= deadline {
                return Ok(None);
            }
            let Some(listener) = &self.listener else {
                // An observer without a listener polls.
                std::thread::sleep((deadline - now).min(OBSERVER_POLL));
                continue;
            };
            // Every send is followed by a notification; notifications coalesce, so after a
            // wake-up we loop to receive, and stale wake-ups only cost one more turn.
            match listener.timed_wait(|_| {}, deadline - now) {
                Ok(_) => {}
                // A signal (SIGINT/SIGTERM) woke the wait: nothing arrived. The caller sees its
                // stop flag; it is not a transport failure.
                Err(iceoryx2::port::listener::ListenerWaitError::InterruptSignal) => return Ok(None),
                Err(e) => return Err(ReceiveError::Iceoryx2 { what: "wait", topic: self.topic.clone(), source: boxed(e) }),
            }
        }
    }
}
