//! The MCAP recorder bridge (docs/recording.md): subscribes to every standard topic of a session
//! ([`vtol_messages::topics::ALL`]) and writes one MCAP file that stock tools read (the
//! Python `mcap` reader with `mcap-ros2-support`, Foxglove). docs/recording.md is the user
//! guide.
//!
//! ## The file
//! - profile `ros2`; one schema per message type, named `vtol_msgs/msg/<Type>`, encoding
//!   `ros2msg`, text = [`vtol_messages::MessageKind::mcap_schema_text`] (the `.msg` text with
//!   its `MessageHeader` dependency); one channel per topic, topic = the bus topic name
//!   (`vtol/<session>/aircraft/state`), message encoding `cdr`, payload =
//!   [`vtol_messages::Message::encode_cdr`] (the bytes the zenoh transport carries), channel
//!   metadata `vtol.kind` = the type;
//! - two Foxglove pose channels, JSON ([`foxglove`]): `vtol/<session>/foxglove/transform`
//!   (`foxglove.FrameTransform` world_enu → body_flu) and `vtol/<session>/foxglove/pose`
//!   (`foxglove.PoseInFrame`), every `pose_every`-th AircraftState step; and the live
//!   viewer's 3-D scene, `vtol/<session>/foxglove/scene` (`foxglove.SceneUpdate`,
//!   [`scene`]), every `scene_every`-th step, so that the live layout opens a
//!   recording too;
//! - zstd chunks, closed when 4 MiB of messages are in them and at least every `flush_s` of
//!   wall-clock time (default 0.5 s), when the file is also written out to the operating
//!   system: a recorder killed with SIGKILL leaves every chunk closed before its last flush
//!   readable by a linear (non-indexed) reader, i.e. it loses at most `flush_s` plus the
//!   time to compress one chunk; `vtol recording repair` rewrites such a file complete;
//! - metadata `session` at the start (program and version, session name, file and text,
//!   aircraft file, text and hash, overrides, transport, pacing, dt, start time) and the
//!   aircraft file (and pilot script) as attachments; metadata `counts` at the end.
//!
//! ## Times
//! - `log_time` = wall-clock time the recorder received the message, ns since the Unix
//!   epoch, made strictly increasing over the file (a tie gets +1 ns), so log-time order is
//!   arrival order;
//! - `publish_time` = simulation time of the message's step, `header.step × dt` in integer
//!   ns (dt rounded to the ns): the same for every message of one step, so a reader can
//!   align the loop's messages by step; `header.time` (s) is in the payload too.
//! - The MCAP message `sequence` is the header's sequence number, truncated to 32 bits.
//!
//! ## Nothing dropped, and proof of it
//! One loop waits at most [`WAIT`] on the AircraftState subscriber (the session's clock),
//! then drains every subscriber; a second thread compresses and writes, so a slow chunk
//! never stalls the draining. Receive queues are deep ([`RecordingOptions::queue_depth`]
//! on zenoh and in-process; iceoryx2: the session's `[transport] queue_depth`, a property of
//! the shared service). Every message is accounted per (channel, publisher id, publisher
//! epoch) in [`Counts`]: messages, first sequence, gaps (sequence numbers never received),
//! skipped re-announced duplicates. The counts are printed and stored as metadata `counts`.
//!
//! [`RecordingOptions::queue_depth`]: vtol_bus::launcher::RecordingOptions::queue_depth

pub mod counts;
pub mod file;
pub mod foxglove;
pub mod reader;
pub mod replay;
pub mod scene;
mod summary_text;
pub mod writer;

use std::any::Any;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::mpsc;
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

use vtol_bus::{Bus, ReceiveError, Subscriber, TransportConfig};
use vtol_dynamics::description::{self, Override};
use vtol_messages::topics::Topic;
use vtol_messages::*;

pub use counts::{Counts, StreamCounts};
pub use writer::{RecordingWriter, WriterOptions, COUNTS_METADATA, SESSION_METADATA};

use self::scene::{scene_update_schema, Scene, SCENE_UPDATE_SCHEMA};
use crate::bridge_loop;
use crate::context::BridgeContext;
use crate::error::BridgeError;
use crate::io::{HealthReporter, Published};
use vtol_bus::launcher::RecorderPlan;
use vtol_dynamics::model::{ActuatorMode, Aircraft};

/// Longest single wait of the drain loop: every other subscriber is drained at least this
/// often, and a stop request is noticed within it.
pub const WAIT: Duration = Duration::from_millis(5);

/// How long the recorder, asked to stop, goes on draining after the last message while it
/// has not seen the node's end (its last Health): a launcher that dies stops every process
/// at once, and the node's last states come after the recorder's stop.
pub const QUIET: Duration = Duration::from_millis(500);

/// Longest drain after a stop request.
pub const LINGER: Duration = Duration::from_secs(3);

/// The metadata record that says whether the file holds the whole session: `complete`
/// (`true`/`false`) and, when not, `reasons` (one per line).
pub const COMPLETENESS_METADATA: &str = "completeness";

/// How the recorder's report starts a line saying that its file is incomplete.
pub const INCOMPLETE_PREFIX: &str = "recorder: the recording is incomplete: ";

/// Suffix of the FrameTransform channel.
pub const TRANSFORM_SUFFIX: &str = "foxglove/transform";
/// Suffix of the PoseInFrame channel.
pub const POSE_SUFFIX: &str = "foxglove/pose";

/// Suffix of the scene channel.
pub const SCENE_SUFFIX: &str = "foxglove/scene";

/// What the recorder did, printed when it stops.
#[derive(Clone, Debug, Default)]
pub struct RecorderReport {
    /// The file.
    pub path: PathBuf,
    /// Per-stream counts.
    pub counts: Counts,
    /// Messages written (bus and pose channels).
    pub messages_written: u64,
    /// Payload bytes written, before compression.
    pub payload_bytes: u64,
    /// Size of the finished file, bytes.
    pub file_bytes: u64,
    /// Flushes.
    pub flushes: u64,
    /// Wall-clock time recording, s.
    pub wall_s: f64,
    /// Why the file does not hold the whole session (empty: it does).
    pub incomplete: Vec<String>,
    /// What it published, by topic (its Health).
    pub published: Published,
}

impl std::fmt::Display for RecorderReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "recorder: {} messages ({:.1} MB of payload, {:.1} MB on disk) in {:.1} s to {}, {} flushes",
            self.messages_written,
            self.payload_bytes as f64 * 1e-6,
            self.file_bytes as f64 * 1e-6,
            self.wall_s,
            self.path.display(),
            self.flushes
        )?;
        if !self.incomplete.is_empty() {
            writeln!(f, "{INCOMPLETE_PREFIX}{}", self.incomplete.join("; "))?;
        }
        write!(f, "{}", self.counts)
    }
}

/// The recording file of a session: its plan's `recording.path`, else `<session name>.mcap`
/// in the current directory.
pub fn recording_path(ctx: &BridgeContext, plan: &RecorderPlan) -> PathBuf {
    plan.recording.path.clone().unwrap_or_else(|| PathBuf::from(format!("{}.mcap", ctx.session.name())))
}

fn now_ns() -> u64 {
    SystemTime::now().duration_since(UNIX_EPOCH).map(|d| d.as_nanos() as u64).unwrap_or(0)
}

/// Strictly increasing receive times.
struct Clock {
    last: u64,
}

impl Clock {
    fn next(&mut self) -> u64 {
        self.last = now_ns().max(self.last + 1);
        self.last
    }
}

/// A message on its way to the writer thread.
enum ToWriter {
    Message {
        channel: u16,
        sequence: u32,
        log_time: u64,
        publish_time: u64,
        data: Vec<u8>,
    },
    /// The counts and completeness records, then the end of the file.
    Finish(BTreeMap<String, String>, BTreeMap<String, String>),
}

/// Everything a tap needs to account for and forward a message.
struct Sink {
    counts: Counts,
    clock: Clock,
    dt_ns: u64,
    tx: mpsc::Sender<ToWriter>,
    pose_every: u64,
    pose_channels: Option<(u16, u16)>,
    scene: Option<RecordedScene>,
    last_step: u64,
    last_time: f64,
    writer_gone: bool,
    /// Who publishes the states (the node), and the last Health of every publisher:
    /// (state code, step).
    state_publisher: Option<u64>,
    last_health: BTreeMap<u64, (u32, u64)>,
}

/// The scene channel: the scene, the newest achieved effector values and rotor thrusts.
struct RecordedScene {
    channel: u16,
    every: u64,
    scene: Scene,
    effectors: Vec<f64>,
    thrust: Vec<f64>,
}

/// Most points of a recorded scene's trail (its messages stay small: a trail point per
/// scene message, i.e. 20 s at the default 10 Hz).
const RECORDED_TRAIL_POINTS: usize = 200;

impl Sink {
    fn send(&mut self, m: ToWriter) {
        if self.tx.send(m).is_err() {
            self.writer_gone = true;
        }
    }

    /// The node's last Health, when it says the node has ended (Stopping or Error).
    fn node_end(&self) -> Option<u64> {
        let (state, step) = *self.last_health.get(&self.state_publisher?)?;
        let ended = [ProcessState::Stopping.code(), ProcessState::Error.code()].contains(&state);
        ended.then_some(step)
    }

    /// Why the file does not hold the whole session, as far as the recorder can tell.
    fn incomplete(&self, state_every: u64) -> Vec<String> {
        let mut why = Vec::new();
        match (self.state_publisher, self.node_end()) {
            (Some(_), None) => why.push(format!("the node's end was not recorded (last state recorded: step {})", self.last_step)),
            (Some(_), Some(end)) if end >= self.last_step + state_every.max(1) => {
                why.push(format!("the node ran to step {end}, the last state recorded is step {}", self.last_step))
            }
            _ => {}
        }
        let gaps = self.counts.gaps();
        if gaps > 0 {
            why.push(format!("{gaps} message(s) never received (sequence gaps)"));
        }
        let dropped: u64 = self.counts.transport_dropped.values().sum();
        if dropped > 0 {
            why.push(format!("{dropped} message(s) dropped from full receive queues"));
        }
        why
    }

    fn take<M: Message + 'static>(&mut self, topic: &str, channel: u16, msg: &M) {
        let header = *msg.header();
        if self.counts.observe(topic, &header) == counts::Verdict::Duplicate {
            return;
        }
        let log_time = self.clock.next();
        let publish_time = header.step.saturating_mul(self.dt_ns);
        let data = msg.encode_cdr();
        self.send(ToWriter::Message { channel, sequence: header.sequence as u32, log_time, publish_time, data });
        if let Some(sc) = self.scene.as_mut() {
            if let Some(c) = (msg as &dyn Any).downcast_ref::<EffectorCommand>() {
                sc.effectors.clear();
                sc.effectors.extend_from_slice(c.values());
            } else if let Some(l) = (msg as &dyn Any).downcast_ref::<Loads>() {
                sc.thrust.clear();
                sc.thrust.extend_from_slice(&l.rotor_thrust[..(l.rotor_count as usize).min(l.rotor_thrust.len())]);
            }
        }
        if let Some(h) = (msg as &dyn Any).downcast_ref::<Health>() {
            self.last_health.insert(header.publisher_id, (h.state, h.step));
        }
        if let Some(state) = (msg as &dyn Any).downcast_ref::<AircraftState>() {
            self.state_publisher = Some(header.publisher_id);
            self.last_step = header.step;
            self.last_time = header.time;
            if let Some((tf, pose)) = self.pose_channels {
                if self.pose_every > 0 && header.step.is_multiple_of(self.pose_every) {
                    let t = self.clock.next();
                    let data = foxglove::frame_transform(state, t);
                    self.send(ToWriter::Message { channel: tf, sequence: header.sequence as u32, log_time: t, publish_time, data });
                    let t = self.clock.next();
                    let data = foxglove::pose_in_frame(state, t);
                    self.send(ToWriter::Message { channel: pose, sequence: header.sequence as u32, log_time: t, publish_time, data });
                }
            }
            if let Some(sc) = self.scene.as_mut().filter(|sc| sc.every > 0 && header.step.is_multiple_of(sc.every)) {
                let p = foxglove::ned_to_enu(state.position_ned);
                sc.scene.extend_trail(p);
                let t = self.clock.next();
                let data = serde_json::to_vec(&sc.scene.update(&sc.effectors, &sc.thrust, p, t)).expect("a JSON value serializes");
                let channel = sc.channel;
                self.send(ToWriter::Message { channel, sequence: header.sequence as u32, log_time: t, publish_time, data });
            }
        }
    }
}

/// One subscriber, whatever its type.
trait Tap {
    /// Takes every queued message (at most `max`); returns how many.
    fn drain(&mut self, sink: &mut Sink, max: usize) -> Result<usize, BridgeError>;
    /// Waits for one message until `deadline`; returns how many were taken (0 or 1).
    fn wait(&mut self, sink: &mut Sink, deadline: Instant) -> Result<usize, BridgeError>;
    /// Messages the transport dropped from this subscriber's queue.
    fn dropped(&self) -> u64;
    /// The topic.
    fn topic(&self) -> &str;
}

struct TypedTap<M: Message> {
    sub: Subscriber<M>,
    channel: u16,
    topic: String,
}

impl<M: Message + 'static> TypedTap<M> {
    fn handle(&mut self, got: Result<Option<M>, ReceiveError>, sink: &mut Sink) -> Result<Option<bool>, BridgeError> {
        match got {
            Ok(None) => Ok(None),
            Ok(Some(m)) => {
                sink.take(&self.topic, self.channel, &m);
                Ok(Some(true))
            }
            Err(e) if e.reject_reason().is_some() => {
                *sink.counts.undecodable.entry(self.topic.clone()).or_insert(0) += 1;
                Ok(Some(false))
            }
            Err(e) => Err(BridgeError::Receive { topic: self.topic.clone(), source: e }),
        }
    }
}

impl<M: Message + 'static> Tap for TypedTap<M> {
    fn drain(&mut self, sink: &mut Sink, max: usize) -> Result<usize, BridgeError> {
        let mut n = 0;
        while n < max {
            let got = self.sub.try_next();
            match self.handle(got, sink)? {
                None => break,
                Some(_) => n += 1,
            }
        }
        Ok(n)
    }

    fn wait(&mut self, sink: &mut Sink, deadline: Instant) -> Result<usize, BridgeError> {
        // A SIGINT/SIGTERM wake-up is `Ok(None)` (the bus's iceoryx2 subscriber): the loop then sees `stop`.
        let got = self.sub.wait_next_until(deadline);
        Ok(usize::from(self.handle(got, sink)?.is_some()))
    }

    fn dropped(&self) -> u64 {
        self.sub.dropped()
    }

    fn topic(&self) -> &str {
        &self.topic
    }
}

fn tap<M: Message + 'static>(bus: &Bus, suffix: &str, channel: u16) -> Result<Box<dyn Tap>, BridgeError> {
    let topic =
        Topic::<M>::custom(bus.session(), suffix).map_err(|source| BridgeError::Topic { process: bus.process().to_string(), source })?;
    let sub = bus.subscriber(&topic).map_err(|source| BridgeError::Port { process: bus.process().to_string(), source })?;
    Ok(Box::new(TypedTap { sub, channel, topic: topic.name().to_string() }))
}

fn tap_of_kind(bus: &Bus, suffix: &str, kind: MessageKind, channel: u16) -> Result<Box<dyn Tap>, BridgeError> {
    match kind {
        MessageKind::EffectorCommand => tap::<EffectorCommand>(bus, suffix, channel),
        MessageKind::EffectorStatus => tap::<EffectorStatus>(bus, suffix, channel),
        MessageKind::PilotInput => tap::<PilotInput>(bus, suffix, channel),
        MessageKind::ControlDemand => tap::<ControlDemand>(bus, suffix, channel),
        MessageKind::EffectorDemand => tap::<EffectorDemand>(bus, suffix, channel),
        MessageKind::AircraftState => tap::<AircraftState>(bus, suffix, channel),
        MessageKind::TrimPoint => tap::<TrimPoint>(bus, suffix, channel),
        MessageKind::Loads => tap::<Loads>(bus, suffix, channel),
        MessageKind::Health => tap::<Health>(bus, suffix, channel),
        MessageKind::SimControl => tap::<SimControl>(bus, suffix, channel),
    }
}

/// The `session` metadata record.
fn session_metadata(ctx: &BridgeContext, plan: &RecorderPlan, aircraft_text: &str, hash: &str, start_ns: u64) -> BTreeMap<String, String> {
    let dt_ns = (ctx.dt_s * 1e9).round() as u64;
    BTreeMap::from([
        ("program".into(), "vtol recorder".into()),
        ("version".into(), env!("CARGO_PKG_VERSION").into()),
        ("format_version".into(), FORMAT_VERSION.to_string()),
        ("session_name".into(), ctx.session.name().to_string()),
        ("session_file".into(), plan.session_file.display().to_string()),
        ("session_text".into(), plan.session_text.clone()),
        ("aircraft_file".into(), ctx.aircraft_path.display().to_string()),
        ("aircraft_text".into(), aircraft_text.to_string()),
        ("aircraft_hash".into(), hash.to_string()),
        ("aircraft_set".into(), ctx.aircraft_set.join(" ")),
        ("transport".into(), ctx.transport.kind().to_string()),
        ("pacing".into(), ctx.pacing.name().to_string()),
        ("dt_s".into(), format!("{:e}", ctx.dt_s)),
        ("dt_ns".into(), dt_ns.to_string()),
        ("duration_s".into(), plan.duration_s.to_string()),
        ("start_time_ns".into(), start_ns.to_string()),
        ("log_time".into(), "receive wall-clock time, ns since the Unix epoch, strictly increasing".into()),
        ("publish_time".into(), "simulation time of the message's step, header.step * dt_ns, ns".into()),
    ])
}

fn with_queue_depth(t: &TransportConfig, depth: usize) -> TransportConfig {
    let mut t = t.clone();
    match &mut t {
        TransportConfig::Zenoh(z) => z.queue_depth = z.queue_depth.max(depth),
        TransportConfig::InProcess(c) => c.queue_depth = c.queue_depth.max(depth),
        // A property of the shared service: every process must ask for the same.
        TransportConfig::Iceoryx2(_) => {}
    }
    t
}

fn file_name(p: &Path) -> String {
    p.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| p.display().to_string())
}

/// Runs the recorder of a session until `stop` is set; the file is then complete.
pub fn run(ctx: &BridgeContext, plan: &RecorderPlan, stop: &AtomicBool) -> Result<RecorderReport, BridgeError> {
    let opts = &plan.recording;
    let started = Instant::now();
    let start_ns = now_ns();
    let path = recording_path(ctx, plan);

    let aircraft_name = ctx.aircraft_path.display().to_string();
    let aircraft_text =
        vtol_messages::files::read_text(&ctx.aircraft_path).map_err(|source| BridgeError::Io { path: aircraft_name.clone(), source })?;
    let overrides = ctx.aircraft_set.iter().map(|s| Override::parse(s)).collect::<Result<Vec<_>, _>>()?;
    let loaded = description::parse(&aircraft_text, &aircraft_name, &overrides)?;
    let hash = loaded.hash.hex();

    let mut w = RecordingWriter::create(
        &path,
        &WriterOptions { flush_every: Duration::from_secs_f64(opts.flush_s), zstd_level: opts.zstd_level, ..Default::default() },
    )?;
    w.metadata(SESSION_METADATA, session_metadata(ctx, plan, &aircraft_text, &hash, start_ns))?;
    w.attach(&file_name(&ctx.aircraft_path), "application/toml", start_ns, aircraft_text.as_bytes())?;
    if let Some(script) = &plan.pilot_script {
        if let Ok(text) = std::fs::read(script) {
            w.attach(&file_name(script), "application/toml", start_ns, &text)?;
        }
    }

    let bus = vtol_bus::connect(&with_queue_depth(&ctx.transport, opts.queue_depth), &ctx.session, &ctx.process)
        .map_err(|e| BridgeError::Connect { process: ctx.process.clone(), source: Box::new(e) })?;
    let mut taps: Vec<Box<dyn Tap>> = Vec::new();
    let mut primary = 0;
    for &(suffix, kind) in topics::ALL {
        let name = format!("{}/{}/{suffix}", topics::ROOT, ctx.session.name());
        let channel = w.add_bus_channel(&name, kind)?;
        if kind == MessageKind::AircraftState {
            primary = taps.len();
        }
        taps.push(tap_of_kind(&bus, suffix, kind, channel)?);
    }
    let root = format!("{}/{}", topics::ROOT, ctx.session.name());
    let scene = if opts.scene_every > 0 {
        let aircraft = Aircraft::build(&loaded, ActuatorMode::External)
            .map_err(|source| BridgeError::Build { path: ctx.aircraft_path.display().to_string(), source })?;
        let channel = w.add_json_channel(&format!("{root}/{SCENE_SUFFIX}"), SCENE_UPDATE_SCHEMA, &scene_update_schema())?;
        let scene = Scene::new(&aircraft, RECORDED_TRAIL_POINTS);
        Some(RecordedScene { channel, every: opts.scene_every, scene, effectors: Vec::new(), thrust: Vec::new() })
    } else {
        None
    };
    let pose_channels = if opts.pose_every > 0 {
        let tf = w.add_json_channel(
            &format!("{root}/{TRANSFORM_SUFFIX}"),
            foxglove::FRAME_TRANSFORM_SCHEMA,
            &foxglove::frame_transform_schema(),
        )?;
        let pose =
            w.add_json_channel(&format!("{root}/{POSE_SUFFIX}"), foxglove::POSE_IN_FRAME_SCHEMA, &foxglove::pose_in_frame_schema())?;
        Some((tf, pose))
    } else {
        None
    };
    // Header, session metadata, attachments and channels on disk before the first message.
    w.flush()?;

    let (tx, rx) = mpsc::channel::<ToWriter>();
    let writer = std::thread::Builder::new()
        .name("recorder-writer".into())
        .spawn(move || write_loop(w, rx))
        .map_err(|e| BridgeError::Write { path: path.display().to_string(), source: e.into() })?;

    let kinds: Vec<MessageKind> = topics::ALL.iter().map(|&(_, k)| k).collect();
    let mut health = HealthReporter::new(&bus, ctx.pacing, &kinds)?;
    let mut sink = Sink {
        counts: Counts::default(),
        clock: Clock { last: 0 },
        dt_ns: (ctx.dt_s * 1e9).round() as u64,
        tx,
        pose_every: opts.pose_every,
        pose_channels,
        scene,
        last_step: 0,
        last_time: 0.0,
        writer_gone: false,
        state_publisher: None,
        last_health: BTreeMap::new(),
    };
    health.set_state(ProcessState::Running);
    health.publish_now(0, 0.0)?;
    let max = opts.queue_depth.max(1);
    let result = (|| -> Result<(), BridgeError> {
        // The shared loop's stop, with a turn of its own: the session's clock (the states)
        // waited for, then every topic drained.
        bridge_loop::until_stopped(stop, || {
            let deadline = Instant::now() + WAIT.min(health.due_in()).max(Duration::from_micros(100));
            taps[primary].wait(&mut sink, deadline)?;
            for t in taps.iter_mut() {
                t.drain(&mut sink, max)?;
            }
            update_health(&mut health, &sink, &taps);
            health.tick(sink.last_step, sink.last_time)?;
            Ok(!sink.writer_gone)
        })?;
        // Whatever is still queued, and what publishers still running send: until the
        // node's end is in and nothing more comes, or nothing has come for `QUIET`, at most
        // `LINGER`.
        let until = Instant::now() + LINGER;
        let mut last_message = Instant::now();
        while Instant::now() < until {
            let mut n = 0;
            for t in taps.iter_mut() {
                n += t.drain(&mut sink, max)?;
            }
            if n > 0 {
                last_message = Instant::now();
                continue;
            }
            let quiet = if sink.node_end().is_some() { Duration::from_millis(20) } else { QUIET };
            if last_message.elapsed() >= quiet {
                break;
            }
            std::thread::sleep(Duration::from_millis(2));
        }
        Ok(())
    })();
    for t in &taps {
        let d = t.dropped();
        if d > 0 {
            sink.counts.transport_dropped.insert(t.topic().to_string(), d);
        }
    }
    health.set_state(ProcessState::Stopping);
    update_health(&mut health, &sink, &taps);
    let _ = health.publish_now(sink.last_step, sink.last_time);
    // This last Health too (its own tap has it at once: local delivery), so the file holds
    // everything this process published as well.
    if result.is_ok() {
        for t in taps.iter_mut() {
            let _ = t.drain(&mut sink, max);
        }
    }
    let counts = sink.counts.clone();
    let incomplete = sink.incomplete(plan.state_every);
    let completeness =
        BTreeMap::from([("complete".to_string(), incomplete.is_empty().to_string()), ("reasons".to_string(), incomplete.join("\n"))]);
    sink.send(ToWriter::Finish(counts.to_metadata(), completeness));
    drop(sink);
    let written = writer.join().map_err(|_| BridgeError::Write {
        path: recording_path(ctx, plan).display().to_string(),
        source: crate::error::WriteError::Panicked,
    })??;
    result?;
    let path = recording_path(ctx, plan);
    let file_bytes = std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0);
    let mut published = Published::new();
    health.count_into(&mut published);
    Ok(RecorderReport {
        published,
        path,
        counts,
        messages_written: written.0,
        payload_bytes: written.1,
        file_bytes,
        flushes: written.2,
        wall_s: started.elapsed().as_secs_f64(),
        incomplete,
    })
}

fn update_health(health: &mut HealthReporter, sink: &Sink, taps: &[Box<dyn Tap>]) {
    let messages = sink.counts.messages();
    health.health.received = messages + sink.counts.streams.values().map(|c| c.duplicates).sum::<u64>();
    health.health.accepted = messages;
    health.health.dropped = sink.counts.gaps() + taps.iter().map(|t| t.dropped()).sum::<u64>();
    health.health.step = sink.last_step;
}

/// The writer thread: writes what arrives, flushes when due even if nothing arrives, and
/// finishes the file on `Finish` (or when the drain loop is gone). Returns (messages,
/// payload bytes, flushes).
fn write_loop(mut w: RecordingWriter, rx: mpsc::Receiver<ToWriter>) -> Result<(u64, u64, u64), BridgeError> {
    loop {
        match rx.recv_timeout(w.flush_due_in().max(Duration::from_millis(1))) {
            Ok(ToWriter::Message { channel, sequence, log_time, publish_time, data }) => {
                w.write(channel, sequence, log_time, publish_time, &data)?;
            }
            Ok(ToWriter::Finish(counts, completeness)) => {
                w.metadata(COUNTS_METADATA, counts)?;
                w.metadata(COMPLETENESS_METADATA, completeness)?;
                let stats = (w.messages, w.payload_bytes, w.flushes);
                w.finish()?;
                return Ok(stats);
            }
            Err(mpsc::RecvTimeoutError::Timeout) => w.flush_if_due()?,
            Err(mpsc::RecvTimeoutError::Disconnected) => {
                let stats = (w.messages, w.payload_bytes, w.flushes);
                w.finish()?;
                return Ok(stats);
            }
        }
    }
}
