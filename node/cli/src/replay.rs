//! `vtol replay FILE`: republishes a recording on the bus (issue 6, "Replay").
//!
//! - **What**: every message of the recording's bus channels (the Foxglove JSON channels are
//!   left out), decoded from its CDR payload by the channel's message kind and published as
//!   the typed message on the same topic suffix under `--session-name` (default: the
//!   recorded session). The headers are kept as recorded: a subscriber sees the original
//!   session id, publisher ids and epochs, sequence numbers and steps (so the replay of a
//!   replay is the same stream, and the recorder's gap counts stay meaningful). A bridge's
//!   `io::Input` checks the session id, so it refuses a replay under another session name:
//!   replay is for monitors, plotters, the recorder and other tools, not for driving a loop.
//! - **Timing** (default, `--speed X`): message i is published at the absolute deadline
//!   `t0 + (log_time_i − log_time_first) / X` (log_time: when the recorder received it, see
//!   docs/recording.md), so sleep overshoot never accumulates (no drift). Its lateness is
//!   measured and reported (p50, p99, max).
//! - **As fast as possible without loss** (`--as-fast-as-possible`): the bus has no flow
//!   control and a full subscriber queue drops its oldest message, so the replay waits
//!   for the consumer's acknowledgements: every consumer publishes, on
//!   `vtol/<session>/replay/ack`, a `SimControl` with `command = Acknowledge` and
//!   `step_count` = the number of replayed messages it has received so far (all topics
//!   together), e.g. every few messages. The replay keeps at most `--window` messages
//!   published and not yet acknowledged by each of the `--consumers` consumers. With the
//!   window at most the depth of the consumer's receive queue (default: 64, the bus
//!   default; iceoryx2 queues are a property of the service, `--queue-depth`), no queue can
//!   ever hold more than it can take, so nothing is dropped. Before the first message it
//!   waits until every replayed topic has a subscriber (`--wait-subscribers-s`).
//!   `--window 0` disables the acknowledgements (publish as fast as possible; loss then
//!   depends on the consumer keeping up).
//! - `--topics a/*,health`: only the topics whose suffix (or full name) matches one of the
//!   patterns (`*` matches any run of characters); `--seek-s T`: start T s of log time
//!   after the first message; `--loop`: start again after the last message until SIGINT.

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::atomic::Ordering;
use std::time::{Duration, Instant};

use anyhow::{anyhow, bail, Context, Result};
use serde::Serialize;
use vtol_bridges::launch::signal_flag;
use vtol_bus::{self as bus, Bus, Publisher, Subscriber, TransportConfig};
use vtol_messages::topics::Topic;
use vtol_messages::*;

use crate::recorded::Recording;

/// Topic suffix of the consumers' acknowledgements.
pub const ACK_SUFFIX: &str = "replay/ack";

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The MCAP recording.
    pub file: PathBuf,
    /// Speed factor of the original timing (2 = twice as fast).
    #[arg(long, default_value_t = 1.0)]
    pub speed: f64,
    /// Publish as fast as the consumers acknowledge, without loss (see --window).
    #[arg(long, conflicts_with = "speed")]
    pub as_fast_as_possible: bool,
    /// Only these topics: suffixes or full names, `*` as a wildcard, comma-separated.
    #[arg(long, value_delimiter = ',')]
    pub topics: Vec<String>,
    /// Start again after the last message, until SIGINT/SIGTERM.
    #[arg(long = "loop")]
    pub repeat: bool,
    /// Start this many seconds (of log time) after the first message.
    #[arg(long, default_value_t = 0.0)]
    pub seek_s: f64,
    /// Publish under this session's topics (default: the recorded session).
    #[arg(long)]
    pub session_name: Option<String>,
    /// Transport: iceoryx2, zenoh or inprocess.
    #[arg(long, default_value = "iceoryx2")]
    pub transport: String,
    /// zenoh: endpoint to listen on (repeatable).
    #[arg(long)]
    pub listen: Vec<String>,
    /// zenoh: endpoint to connect to (repeatable).
    #[arg(long)]
    pub connect: Vec<String>,
    /// Receive-queue depth (iceoryx2: the service's, every process must agree; zenoh and
    /// in-process: of the replay's own acknowledgement subscriber).
    #[arg(long)]
    pub queue_depth: Option<usize>,
    /// Process name on the bus.
    #[arg(long, default_value = "replay")]
    pub process: String,
    /// Wait at most this long for subscribers before the first message, s (as fast as
    /// possible: every replayed topic must have one).
    #[arg(long, default_value_t = 10.0)]
    pub wait_subscribers_s: f64,
    /// As fast as possible: most messages published and not yet acknowledged (0: no
    /// acknowledgements); at most the consumers' receive-queue depth.
    #[arg(long, default_value_t = bus::DEFAULT_QUEUE_DEPTH)]
    pub window: usize,
    /// As fast as possible: how many consumers acknowledge.
    #[arg(long, default_value_t = 1)]
    pub consumers: usize,
    /// As fast as possible: give up when no acknowledgement comes for this long, s.
    #[arg(long, default_value_t = 10.0)]
    pub ack_timeout_s: f64,
    /// Print the report as JSON.
    #[arg(long)]
    pub json: bool,
}

/// A publisher of one topic, whatever its type: decodes the recorded CDR and publishes.
trait Out {
    /// Publishes one recorded payload; `Ok(false)` if it does not decode.
    fn publish(&self, data: &[u8]) -> Result<bool>;
    fn has_subscribers(&self) -> bool;
}

struct Typed<M: Message>(Publisher<M>);

impl<M: Message> Out for Typed<M> {
    fn publish(&self, data: &[u8]) -> Result<bool> {
        match M::decode_cdr(data) {
            Ok(m) => {
                self.0.publish(&m).map_err(|e| anyhow!("{e}"))?;
                Ok(true)
            }
            Err(_) => Ok(false),
        }
    }

    fn has_subscribers(&self) -> bool {
        self.0.has_subscribers()
    }
}

fn typed<M: Message + 'static>(bus: &Bus, suffix: &str) -> Result<Box<dyn Out>> {
    let topic = Topic::<M>::custom(bus.session(), suffix)?;
    Ok(Box::new(Typed(bus.publisher(&topic)?)))
}

fn publisher_of_kind(bus: &Bus, suffix: &str, kind: MessageKind) -> Result<Box<dyn Out>> {
    match kind {
        MessageKind::EffectorCommand => typed::<EffectorCommand>(bus, suffix),
        MessageKind::EffectorStatus => typed::<EffectorStatus>(bus, suffix),
        MessageKind::PilotInput => typed::<PilotInput>(bus, suffix),
        MessageKind::ControlDemand => typed::<ControlDemand>(bus, suffix),
        MessageKind::EffectorDemand => typed::<EffectorDemand>(bus, suffix),
        MessageKind::AircraftState => typed::<AircraftState>(bus, suffix),
        MessageKind::TrimPoint => typed::<TrimPoint>(bus, suffix),
        MessageKind::Loads => typed::<Loads>(bus, suffix),
        MessageKind::Health => typed::<Health>(bus, suffix),
        MessageKind::SimControl => typed::<SimControl>(bus, suffix),
    }
}

/// `*` matches any run of characters (including `/`), everything else itself.
pub fn glob(pattern: &str, text: &str) -> bool {
    match pattern.split_once('*') {
        None => pattern == text,
        Some((head, rest)) => {
            let Some(tail) = text.strip_prefix(head) else { return false };
            (0..=tail.len()).filter(|&i| tail.is_char_boundary(i)).any(|i| glob(rest, &tail[i..]))
        }
    }
}

/// What the replay did.
#[derive(Clone, Debug, Default, Serialize)]
pub struct ReplayReport {
    pub file: String,
    pub session: String,
    pub transport: String,
    pub mode: String,
    pub loops: u64,
    pub published: u64,
    pub undecodable: u64,
    pub per_topic: BTreeMap<String, u64>,
    pub wall_s: f64,
    pub messages_per_s: f64,
    /// Timed mode: lateness of the publications against their deadlines, s.
    pub lateness_p50_s: f64,
    pub lateness_p99_s: f64,
    pub lateness_max_s: f64,
    /// As fast as possible: waits for an acknowledgement.
    pub ack_waits: u64,
}

impl std::fmt::Display for ReplayReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "replay of {} on {} (session {}), {}: {} messages in {:.3} s ({:.0}/s), {} loop(s), {} undecodable",
            self.file, self.transport, self.session, self.mode, self.published, self.wall_s, self.messages_per_s, self.loops, self.undecodable
        )?;
        for (t, n) in &self.per_topic {
            writeln!(f, "  {t:<24} {n:>9}")?;
        }
        if self.mode.starts_with("speed") {
            write!(
                f,
                "lateness against the deadlines: p50 {:.1} us, p99 {:.1} us, max {:.1} us",
                self.lateness_p50_s * 1e6,
                self.lateness_p99_s * 1e6,
                self.lateness_max_s * 1e6
            )
        } else {
            write!(f, "waits for acknowledgements: {}", self.ack_waits)
        }
    }
}

fn transport(a: &Args) -> Result<TransportConfig> {
    let depth = a.queue_depth.unwrap_or(bus::DEFAULT_QUEUE_DEPTH);
    Ok(match vtol_bridges::launch::transport_name(&a.transport).map_err(|e| anyhow!("--transport: {e}"))? {
        vtol_bridges::session::TransportName::Iceoryx2 => {
            TransportConfig::Iceoryx2(bus::Iceoryx2Config { queue_depth: depth, ..Default::default() })
        }
        vtol_bridges::session::TransportName::Zenoh => TransportConfig::Zenoh(bus::ZenohConfig {
            listen: a.listen.clone(),
            connect: a.connect.clone(),
            config_file: None,
            queue_depth: a.queue_depth.unwrap_or(1024),
        }),
        vtol_bridges::session::TransportName::InProcess => {
            TransportConfig::InProcess(bus::InProcessConfig { queue_depth: a.queue_depth.unwrap_or(1024) })
        }
    })
}

fn quantile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return 0.0;
    }
    sorted[((sorted.len() - 1) as f64 * q).round() as usize]
}

/// Acknowledgements of the consumers: the fewest messages any of them has confirmed.
struct Acks {
    sub: Subscriber<SimControl>,
    consumers: usize,
    received: BTreeMap<u64, u64>,
}

impl Acks {
    fn poll(&mut self, deadline: Instant) -> Result<()> {
        let first = self.sub.wait_next_until(deadline).map_err(|e| anyhow!("{e}"))?;
        let mut next = first;
        while let Some(a) = next {
            if a.command() == Some(SimCommand::Acknowledge) {
                let n = self.received.entry(a.header.publisher_id).or_insert(0);
                *n = (*n).max(a.step_count);
            }
            next = self.sub.try_next().map_err(|e| anyhow!("{e}"))?;
        }
        Ok(())
    }

    fn confirmed(&self) -> u64 {
        if self.received.len() < self.consumers {
            return 0;
        }
        self.received.values().copied().min().unwrap_or(0)
    }
}

pub fn run(a: &Args) -> Result<()> {
    if !(a.speed.is_finite() && a.speed > 0.0) {
        bail!("--speed {} must be a positive number", a.speed);
    }
    if !(a.seek_s.is_finite() && a.seek_s >= 0.0) {
        bail!("--seek-s {} must be 0 or positive", a.seek_s);
    }
    let stop = signal_flag()?;
    let rec = Recording::load(&a.file)?;
    let name = match &a.session_name {
        Some(n) => n.clone(),
        None => rec.session_meta("session_name").map(String::from).ok_or_else(|| anyhow!("{}: no session name in the recording; give --session-name", a.file.display()))?,
    };
    let session = Session::new(&name).map_err(|e| anyhow!("--session-name: {e}"))?;
    let cfg = transport(a)?;
    let bus = bus::connect(&cfg, &session, &a.process).with_context(|| format!("connecting to session {name}"))?;

    // The channels to replay and their messages from the seek point.
    let wanted = |suffix: &str, topic: &str| a.topics.is_empty() || a.topics.iter().any(|p| glob(p, suffix) || glob(p, topic));
    let first_log = rec.messages.first().map(|m| m.log_time).unwrap_or(0);
    let from = first_log.saturating_add((a.seek_s * 1e9) as u64);
    let messages: Vec<_> = rec.messages.iter().filter(|m| m.log_time >= from && { let c = rec.channel(m); wanted(&c.suffix, &c.topic) }).collect();
    if messages.is_empty() {
        bail!("{}: nothing to replay (topic filter or seek past the end)", a.file.display());
    }
    let mut outs: BTreeMap<u16, Box<dyn Out>> = BTreeMap::new();
    for m in &messages {
        if let std::collections::btree_map::Entry::Vacant(v) = outs.entry(m.channel) {
            let c = rec.channel(m);
            v.insert(publisher_of_kind(&bus, &c.suffix, c.kind).with_context(|| format!("publisher on {}", c.suffix))?);
        }
    }
    let mut acks = if a.as_fast_as_possible && a.window > 0 {
        let topic = Topic::<SimControl>::custom(&session, ACK_SUFFIX)?;
        Some(Acks { sub: bus.subscriber(&topic)?, consumers: a.consumers.max(1), received: BTreeMap::new() })
    } else {
        None
    };

    // Subscribers first.
    let wait_until = Instant::now() + Duration::from_secs_f64(a.wait_subscribers_s.max(0.0));
    while !outs.values().all(|o| o.has_subscribers()) && Instant::now() < wait_until && !stop.load(Ordering::SeqCst) {
        std::thread::sleep(Duration::from_millis(1));
    }
    if a.as_fast_as_possible {
        let missing: Vec<&str> = outs.iter().filter(|(_, o)| !o.has_subscribers()).map(|(c, _)| rec.channels[c].suffix.as_str()).collect();
        if !missing.is_empty() {
            bail!("no subscriber on {} after {} s: as fast as possible would lose their messages (restrict with --topics)", missing.join(", "), a.wait_subscribers_s);
        }
    }

    let mut report = ReplayReport {
        file: a.file.display().to_string(),
        session: name.clone(),
        transport: bus.transport().to_string(),
        mode: if a.as_fast_as_possible { format!("as fast as possible, window {}", a.window) } else { format!("speed {}x", a.speed) },
        ..Default::default()
    };
    let mut lateness = Vec::with_capacity(messages.len());
    let started = Instant::now();
    let first = messages[0].log_time;
    let ack_timeout = Duration::from_secs_f64(a.ack_timeout_s.max(0.001));
    'outer: loop {
        let t0 = Instant::now();
        for m in &messages {
            if stop.load(Ordering::SeqCst) {
                break 'outer;
            }
            if let Some(acks) = acks.as_mut() {
                let mut since = Instant::now();
                let mut last_confirmed = acks.confirmed();
                while report.published - acks.confirmed() >= a.window as u64 {
                    report.ack_waits += 1;
                    acks.poll(Instant::now() + Duration::from_millis(20))?;
                    if acks.confirmed() != last_confirmed {
                        last_confirmed = acks.confirmed();
                        since = Instant::now();
                    } else if since.elapsed() > ack_timeout || stop.load(Ordering::SeqCst) {
                        bail!(
                            "no acknowledgement on {ACK_SUFFIX} for {} s after {} messages ({} confirmed): is the consumer acknowledging?",
                            a.ack_timeout_s,
                            report.published,
                            acks.confirmed()
                        );
                    }
                }
            } else if !a.as_fast_as_possible {
                // Absolute deadline: no drift.
                let deadline = t0 + Duration::from_nanos(((m.log_time - first) as f64 / a.speed) as u64);
                loop {
                    let now = Instant::now();
                    if now >= deadline || stop.load(Ordering::SeqCst) {
                        break;
                    }
                    std::thread::sleep((deadline - now).min(Duration::from_millis(50)));
                }
                lateness.push(Instant::now().saturating_duration_since(deadline).as_secs_f64());
            }
            if outs[&m.channel].publish(&m.data)? {
                report.published += 1;
                *report.per_topic.entry(rec.channel(m).suffix.clone()).or_insert(0) += 1;
            } else {
                report.undecodable += 1;
            }
        }
        report.loops += 1;
        if !a.repeat {
            break;
        }
    }
    report.wall_s = started.elapsed().as_secs_f64();
    report.messages_per_s = report.published as f64 / report.wall_s.max(1e-9);
    lateness.sort_by(f64::total_cmp);
    report.lateness_p50_s = quantile(&lateness, 0.5);
    report.lateness_p99_s = quantile(&lateness, 0.99);
    report.lateness_max_s = lateness.last().copied().unwrap_or(0.0);
    if a.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        println!("{report}");
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::glob;

    #[test]
    fn patterns() {
        assert!(glob("aircraft/*", "aircraft/state"));
        assert!(glob("*", "control/ack"));
        assert!(glob("health", "health"));
        assert!(!glob("health", "healthy"));
        assert!(glob("*/state", "aircraft/state"));
        assert!(!glob("aircraft/*", "effector/command"));
        assert!(glob("vtol/*/aircraft/state", "vtol/s/aircraft/state"));
    }
}
