//! In-process transport: crossbeam channels between threads of one process. Buses connected
//! with the same session name in one process meet in a process-wide registry (the only
//! global of the crate: an in-process "bus" has no address other than its name).

use std::any::Any;
use std::collections::HashMap;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex, OnceLock, RwLock, Weak};
use std::time::Instant;

use crossbeam_channel::{Receiver, Sender, TrySendError};

use vtol_messages::topics::{Session, Topic};
use vtol_messages::{Message, TransportKind};

use crate::auth::Tag;
use crate::config::InProcessConfig;
use crate::error::{ConnectError, PortError};
use crate::received::Received;

type Registry = Mutex<HashMap<String, Weak<Hub>>>;

fn registry() -> &'static Registry {
    static REGISTRY: OnceLock<Registry> = OnceLock::new();
    REGISTRY.get_or_init(|| Mutex::new(HashMap::new()))
}

#[derive(Default)]
struct Hub {
    topics: Mutex<HashMap<String, Arc<dyn Any + Send + Sync>>>,
}

/// A message and its tag, if its publisher signs.
type Item<M> = (M, Option<Tag>);

struct Slot<M> {
    id: u64,
    tx: Sender<Item<M>>,
    /// A clone of the subscriber's receiver, to drop the oldest message when full.
    rx: Receiver<Item<M>>,
    dropped: Arc<AtomicU64>,
}

struct Channels<M> {
    slots: RwLock<Vec<Slot<M>>>,
    next_id: AtomicU64,
}

pub(crate) struct InProcessBus {
    hub: Arc<Hub>,
    queue_depth: usize,
}

impl InProcessBus {
    pub(crate) fn connect(config: &InProcessConfig, session: &Session) -> Result<Self, ConnectError> {
        if config.queue_depth == 0 {
            return Err(ConnectError::InvalidConfig { transport: TransportKind::InProcess, what: "queue_depth", value: "0".into() });
        }
        let mut reg = registry().lock().unwrap_or_else(|e| e.into_inner());
        reg.retain(|_, hub| hub.strong_count() > 0);
        let hub = match reg.get(session.name()).and_then(Weak::upgrade) {
            Some(hub) => hub,
            None => {
                let hub = Arc::new(Hub::default());
                reg.insert(session.name().to_string(), Arc::downgrade(&hub));
                hub
            }
        };
        Ok(InProcessBus { hub, queue_depth: config.queue_depth })
    }

    fn channels<M: Message>(&self, topic: &Topic<M>) -> Result<Arc<Channels<M>>, PortError> {
        let mut topics = self.hub.topics.lock().unwrap_or_else(|e| e.into_inner());
        let entry = topics
            .entry(topic.name().to_string())
            .or_insert_with(|| Arc::new(Channels::<M> { slots: RwLock::new(Vec::new()), next_id: AtomicU64::new(0) }))
            .clone();
        entry.downcast::<Channels<M>>().map_err(|_| PortError::TypeMismatch {
            transport: TransportKind::InProcess,
            topic: topic.name().to_string(),
            requested: M::KIND.ros_name(),
        })
    }

    pub(crate) fn publisher<M: Message>(&self, topic: &Topic<M>) -> Result<InProcessPublisher<M>, PortError> {
        Ok(InProcessPublisher { channels: self.channels(topic)? })
    }

    pub(crate) fn subscriber<M: Message>(&self, topic: &Topic<M>) -> Result<InProcessSubscriber<M>, PortError> {
        let channels = self.channels(topic)?;
        let (tx, rx) = crossbeam_channel::bounded(self.queue_depth);
        let id = channels.next_id.fetch_add(1, Ordering::Relaxed);
        let dropped = Arc::new(AtomicU64::new(0));
        channels.slots.write().unwrap_or_else(|e| e.into_inner()).push(Slot { id, tx, rx: rx.clone(), dropped: dropped.clone() });
        Ok(InProcessSubscriber { channels, id, rx, dropped })
    }
}

pub(crate) struct InProcessPublisher<M> {
    channels: Arc<Channels<M>>,
}

impl<M: Message> InProcessPublisher<M> {
    pub(crate) fn publish(&self, msg: &M, tag: Option<Tag>) {
        let slots = self.channels.slots.read().unwrap_or_else(|e| e.into_inner());
        for slot in slots.iter() {
            let mut value = (*msg, tag);
            loop {
                match slot.tx.try_send(value) {
                    Ok(()) => break,
                    Err(TrySendError::Full(v)) => {
                        // Drop the oldest, count it, retry (a racing receiver may have made room).
                        if slot.rx.try_recv().is_ok() {
                            slot.dropped.fetch_add(1, Ordering::Relaxed);
                        }
                        value = v;
                    }
                    Err(TrySendError::Disconnected(_)) => break,
                }
            }
        }
    }

    pub(crate) fn has_subscribers(&self) -> bool {
        !self.channels.slots.read().unwrap_or_else(|e| e.into_inner()).is_empty()
    }
}

pub(crate) struct InProcessSubscriber<M> {
    channels: Arc<Channels<M>>,
    id: u64,
    rx: Receiver<Item<M>>,
    dropped: Arc<AtomicU64>,
}

impl<M: Message> InProcessSubscriber<M> {
    pub(crate) fn try_next(&self) -> Option<Received<M>> {
        self.rx.try_recv().ok().map(|(msg, tag)| Received { msg, tag, cdr: None })
    }

    /// Takes every queued message, returns the newest; how many were skipped.
    pub(crate) fn newest(&self) -> (Option<Received<M>>, u64) {
        let mut last = None;
        let mut skipped = 0;
        while let Ok(item) = self.rx.try_recv() {
            if last.replace(item).is_some() {
                skipped += 1;
            }
        }
        (last.map(|(msg, tag)| Received { msg, tag, cdr: None }), skipped)
    }

    pub(crate) fn wait_next_until(&self, deadline: Instant) -> Option<Received<M>> {
        self.rx.recv_deadline(deadline).ok().map(|(msg, tag)| Received { msg, tag, cdr: None })
    }

    pub(crate) fn dropped(&self) -> u64 {
        self.dropped.load(Ordering::Relaxed)
    }
}

impl<M> Drop for InProcessSubscriber<M> {
    fn drop(&mut self) {
        let mut slots = self.channels.slots.write().unwrap_or_else(|e| e.into_inner());
        slots.retain(|s| s.id != self.id);
    }
}
