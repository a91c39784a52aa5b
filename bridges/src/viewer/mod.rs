//! The live viewer bridge (docs/viewer.md): a Foxglove WebSocket server (the Foxglove SDK,
//! protocol `foxglove.websocket.v1`) that shows a running session, or a replayed recording,
//! in a stock Foxglove client: a 3-D scene of the aircraft ([`scene`]) and every bus topic
//! as a plot-ready JSON channel ([`json`]).
//!
//! ## Channels (session `S`)
//! - `vtol/S/<suffix>` for every standard topic ([`vtol_messages::topics::ALL`]): the
//!   newest message, JSON with the `.msg` field names and SI units of the bus; schema
//!   encoding `jsonschema`, schema name `vtol_msgs/msg/<Type>` (the recorder's channel names
//!   and schema names, so that one Foxglove layout serves both); Health: the newest of
//!   every publisher;
//! - `vtol/S/foxglove/transform` (`foxglove.FrameTransform`, `world_enu` → `body_flu`) and
//!   `vtol/S/foxglove/pose` (`foxglove.PoseInFrame`): the recorder's pose channels;
//! - `vtol/S/foxglove/scene` (`foxglove.SceneUpdate`): the aircraft, its trail, a grid.
//!
//! ## Frames
//! Foxglove's 3-D world is z-up; ours is NED earth axes and FRD body axes (DESIGN.md). As in
//! the recorder ([`crate::recorder::foxglove`]): `world_enu` (east, north, up; origin = the
//! NED origin) and `body_flu` (forward, left, up; origin = the aircraft reference point);
//! `p_enu = (p_ned.y, p_ned.x, -p_ned.z)`, `q_enu_flu = q_enu_ned · q_ned_frd · q_frd_flu`.
//! The scene's aircraft entity is drawn in `body_flu`, its trail and grid in `world_enu`.
//!
//! ## Never in the loop's way
//! The viewer only subscribes: nothing waits for it, in lockstep neither (DESIGN.md
//! "Pacing": a lockstep step waits for its inputs only, and no loop process takes an input
//! from the viewer). It subscribes as an observer ([`vtol_bus::Bus::observer`]: over
//! iceoryx2 without a listener, so no send notifies it: a publisher pays only the sample in
//! the viewer's queue, not a wake-up call per message). It drains its queues in batches, as
//! the launcher's monitor does: what is queued, then a sleep of at most a frame that keeps a
//! batch under a quarter of the receive queue, instead of a wake-up per step; of a topic with a message per step it reads only the
//! newest ([`vtol_bus::Subscriber::newest`]: the older ones are released unread, never
//! copied out of shared memory nor verified), of the others every message; it sends to
//! the server at `rate_hz` of wall-clock time (default 30 Hz): a bus topic when a new message
//! came, the transform, pose and scene at every frame. The SDK's sends do not block
//! ([`server`]). The launcher places it on another core than the loop's
//! (`vtol_node::session::plan`).

pub mod json;
pub mod replayed;
pub mod server;

use std::collections::BTreeMap;
use std::net::SocketAddr;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

use serde_json::Value;
use vtol_bus::launcher::{ViewerOptions, ViewerPlan};
use vtol_bus::{Bus, TransportConfig};
use vtol_control::LoadedAircraft;
use vtol_messages::topics::{self, Topic};
use vtol_messages::*;

use crate::bridge_loop::Port;
use crate::context::BridgeContext;
use crate::error::BridgeError;
use crate::io::{HealthReporter, Input, InputCounters, Published};
use crate::recorder::foxglove as fx;
use crate::recorder::{POSE_SUFFIX, SCENE_SUFFIX, TRANSFORM_SUFFIX};

use self::json::MsgLayout;
use self::server::{JsonChannel, LiveServer};
use crate::recorder::scene::{self, Scene};

/// The first sleep between two batches (then adapted to the message rate).
const FIRST_BATCH_SLEEP: Duration = Duration::from_millis(1);

/// The channels a viewer of session `session` advertises, in order: every bus topic, then
/// the transform, pose and scene channels.
pub fn channel_topics(session: &str) -> Vec<String> {
    topics::ALL
        .iter()
        .map(|(s, _)| *s)
        .chain([TRANSFORM_SUFFIX, POSE_SUFFIX, SCENE_SUFFIX])
        .map(|s| format!("{}/{session}/{s}", topics::ROOT))
        .collect()
}

fn now_ns() -> u64 {
    SystemTime::now().duration_since(UNIX_EPOCH).map(|d| d.as_nanos() as u64).unwrap_or(0)
}

/// One bus topic: its validated input, the newest message of each publisher not yet sent,
/// its JSON channel.
struct Feed<M: Message> {
    input: Input<M>,
    layout: MsgLayout,
    channel: JsonChannel,
    /// The newest message, by publisher (one publisher but for Health).
    fresh: BTreeMap<u64, M>,
    /// The newest message of any publisher (kept after sending: the scene uses it).
    last: Option<M>,
    /// Only the newest queued message is read (one publisher, a message per step); else
    /// every one (Health of every process, the rare trim points and session controls).
    newest_only: bool,
    /// Messages skipped unread.
    skipped: u64,
}

impl<M: Message> Feed<M> {
    fn new(bus: &Bus, server: &LiveServer, topic: &Topic<M>, aircraft_hash: u64) -> Result<Feed<M>, BridgeError> {
        let layout = MsgLayout::of(M::KIND)?;
        let schema = layout.json_schema();
        let name = schema["title"].as_str().unwrap_or_default().to_string();
        let meta = BTreeMap::from([("vtol.kind".to_string(), M::KIND.ros_name().to_string())]);
        let channel = server.channel(topic.name(), &name, schema.to_string(), meta)?;
        let newest_only = !matches!(M::KIND, MessageKind::Health | MessageKind::TrimPoint | MessageKind::SimControl);
        Ok(Feed {
            input: Input::observer(bus, topic, aircraft_hash)?,
            layout,
            channel,
            fresh: BTreeMap::new(),
            last: None,
            newest_only,
            skipped: 0,
        })
    }
}

/// A feed whatever its type.
trait AnyFeed {
    /// Takes every queued message; how many.
    fn drain(&mut self, counters: &mut InputCounters) -> Result<usize, BridgeError>;
    /// Sends what is fresh.
    fn send(&mut self, stamp_ns: u64) -> Result<(), BridgeError>;
    fn port(&self) -> &dyn Port;
    fn channel(&self) -> &JsonChannel;
    /// Messages skipped unread.
    fn skipped(&self) -> u64;
}

impl<M: Message> AnyFeed for Feed<M> {
    fn drain(&mut self, counters: &mut InputCounters) -> Result<usize, BridgeError> {
        if self.newest_only {
            let (m, skipped) = self.input.newest(counters)?;
            self.skipped += skipped;
            if let Some(m) = m {
                self.fresh.insert(0, m);
                self.last = Some(m);
            }
            return Ok(usize::try_from(skipped).unwrap_or(usize::MAX).saturating_add(usize::from(m.is_some())));
        }
        let mut n = 0;
        while let Some(m) = self.input.try_next(counters)? {
            let key = if M::KIND == MessageKind::Health { m.header().publisher_id } else { 0 };
            self.fresh.insert(key, m);
            self.last = Some(m);
            n += 1;
        }
        Ok(n)
    }

    fn send(&mut self, stamp_ns: u64) -> Result<(), BridgeError> {
        let fresh = std::mem::take(&mut self.fresh);
        if !self.channel.wanted() {
            return Ok(());
        }
        for m in fresh.values() {
            let v =
                self.layout.to_json(m).map_err(|source| BridgeError::ViewerEncode { topic: self.channel.topic().to_string(), source })?;
            self.channel.send(&v, stamp_ns);
        }
        Ok(())
    }

    fn port(&self) -> &dyn Port {
        &self.input
    }

    fn channel(&self) -> &JsonChannel {
        &self.channel
    }

    fn skipped(&self) -> u64 {
        self.skipped
    }
}

/// What the viewer did, printed when it stops.
#[derive(Clone, Debug, Default)]
pub struct ViewerReport {
    /// The address it served.
    pub address: Option<SocketAddr>,
    /// Frames sent (each: the fresh messages, the transform, the pose and the scene).
    pub frames: u64,
    /// Most clients connected at once.
    pub clients_max: usize,
    /// Messages sent by channel (to at least one client).
    pub sent: BTreeMap<String, u64>,
    /// Bus messages taken and read.
    pub received: u64,
    /// Bus messages taken and skipped unread (older than the newest of their topic).
    pub skipped: u64,
    /// Bus messages the transport dropped from the viewer's full queues (it keeps the newest
    /// only: a drop costs nothing shown).
    pub dropped: u64,
    /// Wall-clock time served, s.
    pub wall_s: f64,
    /// What it published on the bus, by topic (its Health).
    pub published: Published,
}

impl std::fmt::Display for ViewerReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let addr = self.address.map_or_else(|| "-".into(), |a| format!("ws://{a}"));
        let sent: u64 = self.sent.values().sum();
        write!(
            f,
            "viewer: {} frames in {:.1} s on {addr} ({:.1}/s), {sent} messages to clients (at most {} at once), {} bus messages read, {} skipped unread, {} dropped from full queues",
            self.frames,
            self.wall_s,
            self.frames as f64 / self.wall_s.max(1e-9),
            self.clients_max,
            self.received,
            self.skipped,
            self.dropped
        )
    }
}

/// The bus topics the viewer takes, in `Health.input_kind` order (SimControl twice: the
/// commands and their acknowledgements).
const INPUTS: [MessageKind; 11] = [
    MessageKind::AircraftState,
    MessageKind::Loads,
    MessageKind::EffectorCommand,
    MessageKind::EffectorStatus,
    MessageKind::EffectorDemand,
    MessageKind::ControlDemand,
    MessageKind::PilotInput,
    MessageKind::TrimPoint,
    MessageKind::Health,
    MessageKind::SimControl,
    MessageKind::SimControl,
];

/// Runs the viewer of a session until `stop` is set (the aircraft from the context).
pub fn run(ctx: &BridgeContext, plan: &ViewerPlan, stop: &AtomicBool) -> Result<ViewerReport, BridgeError> {
    let loaded = ctx.load_aircraft()?;
    let name = ctx.session.name().to_string();
    run_with(ctx, &loaded, &plan.viewer, stop, &mut |addr| {
        // On stderr: a viewer thread of `vtol run --json` (in-process transport) must leave
        // the summary alone on stdout; a child process's stderr goes to its log.
        eprintln!("viewer: serving session {name} on ws://{addr} (Foxglove: Open connection, Foxglove WebSocket)");
    })
}

/// Runs the viewer of `loaded` until `stop` is set; `started` is told the address served
/// once the server listens (a replay prints it).
pub fn run_with(
    ctx: &BridgeContext,
    loaded: &LoadedAircraft,
    options: &ViewerOptions,
    stop: &AtomicBool,
    started: &mut dyn FnMut(SocketAddr),
) -> Result<ViewerReport, BridgeError> {
    let addr = options.socket_address().map_err(|(key, why)| BridgeError::ViewerAddress { key, why })?;
    let t0 = Instant::now();
    let server = LiveServer::start(addr, &format!("vtol session {}", ctx.session.name()))?;
    let addr = server.address();
    started(addr);
    let bus = ctx.connect()?;
    let s = &ctx.session;
    let h = loaded.hash;
    let mut state = Feed::new(&bus, &server, &topics::aircraft_state(s), h)?;
    let mut loads = Feed::new(&bus, &server, &topics::loads(s), h)?;
    let mut command = Feed::new(&bus, &server, &topics::effector_command(s), h)?;
    let mut others: Vec<Box<dyn AnyFeed>> = vec![
        Box::new(Feed::new(&bus, &server, &topics::effector_status(s), h)?),
        Box::new(Feed::new(&bus, &server, &topics::effector_demand(s), h)?),
        Box::new(Feed::new(&bus, &server, &topics::control_demand(s), h)?),
        Box::new(Feed::new(&bus, &server, &topics::pilot_input(s), h)?),
        Box::new(Feed::new(&bus, &server, &topics::trim_point(s), h)?),
        Box::new(Feed::new(&bus, &server, &topics::health(s), h)?),
        Box::new(Feed::new(&bus, &server, &topics::sim_control(s), h)?),
        Box::new(Feed::new(&bus, &server, &topics::sim_control_ack(s), h)?),
    ];
    let custom = |suffix: &str| format!("{}/{}/{suffix}", topics::ROOT, s.name());
    let mut transform =
        server.channel(&custom(TRANSFORM_SUFFIX), fx::FRAME_TRANSFORM_SCHEMA, fx::frame_transform_schema(), BTreeMap::new())?;
    let mut pose = server.channel(&custom(POSE_SUFFIX), fx::POSE_IN_FRAME_SCHEMA, fx::pose_in_frame_schema(), BTreeMap::new())?;
    let mut scene_channel =
        server.channel(&custom(SCENE_SUFFIX), scene::SCENE_UPDATE_SCHEMA, scene::scene_update_schema(), BTreeMap::new())?;
    let mut scene = Scene::new(&loaded.aircraft, options.trail_points);

    let mut health = HealthReporter::new(&bus, ctx.pacing, &INPUTS)?;
    health.set_state(ProcessState::Running);
    let mut counters = InputCounters::default();
    let depth = match &ctx.transport {
        TransportConfig::Iceoryx2(c) => c.queue_depth,
        TransportConfig::Zenoh(c) => c.queue_depth,
        TransportConfig::InProcess(c) => c.queue_depth,
    }
    .max(4);
    let period = Duration::from_secs_f64(1.0 / options.rate_hz);
    let mut next = Instant::now();
    let mut batch_sleep = FIRST_BATCH_SLEEP;
    let mut report = ViewerReport { address: Some(addr), ..Default::default() };
    let mut state_sent_step = None;
    let result = (|| -> Result<(), BridgeError> {
        while !stop.load(Ordering::Relaxed) {
            let mut most = state.drain(&mut counters)?;
            most = most.max(loads.drain(&mut counters)?).max(command.drain(&mut counters)?);
            for f in others.iter_mut() {
                most = most.max(f.drain(&mut counters)?);
            }
            let now = Instant::now();
            if now >= next {
                let stamp = now_ns();
                // The frames and the scene at every frame once a state came, stamped now: a
                // client's 3-D view keeps its rate (and finds its transform) while the node
                // stalls; the trail grows with new states only.
                if let Some(st) = state.last {
                    let p = fx::ned_to_enu(st.position_ned);
                    if state_sent_step != Some(st.header.step) {
                        state_sent_step = Some(st.header.step);
                        scene.extend_trail(p);
                    }
                    transform.send_bytes(&fx::frame_transform(&st, stamp), stamp);
                    pose.send_bytes(&fx::pose_in_frame(&st, stamp), stamp);
                    if scene_channel.wanted() {
                        let u = command.last.as_ref().map_or(&[][..], |c| c.values());
                        let thrust = loads.last.as_ref().map_or(&[][..], |l| &l.rotor_thrust[..(l.rotor_count as usize).min(32)]);
                        let v: Value = scene.update(u, thrust, p, stamp);
                        scene_channel.send(&v, stamp);
                    }
                }
                state.send(stamp)?;
                loads.send(stamp)?;
                command.send(stamp)?;
                for f in others.iter_mut() {
                    f.send(stamp)?;
                }
                report.frames += 1;
                report.clients_max = report.clients_max.max(server.clients());
                next += period;
                if next < now {
                    // Late (a stalled machine): the next frame one period from now, not a burst.
                    next = now + period;
                }
            }
            if health.is_due() {
                health.update_counters(&counters);
                let ports: Vec<&dyn Port> =
                    [state.port(), loads.port(), command.port()].into_iter().chain(others.iter().map(|f| f.port())).collect();
                let at = Instant::now();
                for (age, p) in health.health.input_age.iter_mut().zip(&ports) {
                    *age = p.last_at().map_or(-1.0, |t| at.duration_since(t).as_secs_f64());
                }
                health.health.dropped = ports.iter().map(|p| p.dropped()).sum();
                let (step, time) = state.last.map_or((0, 0.0), |s| (s.header.step, s.header.time));
                health.publish_now(step, time)?;
            }
            // A batch under a quarter of the queue (as the launcher's monitor), and at most a
            // frame: older messages are skipped unread, so one turn per frame is enough
            // until the queues would overflow.
            if most * 4 > depth {
                batch_sleep /= 2;
            } else if most * 16 < depth {
                batch_sleep = (batch_sleep * 2).clamp(Duration::from_micros(100), period.max(Duration::from_micros(100)));
            }
            let until_frame = next.saturating_duration_since(Instant::now());
            std::thread::sleep(batch_sleep.min(until_frame).min(health.due_in()).max(Duration::from_micros(50)));
        }
        Ok(())
    })();
    let ports: Vec<&dyn Port> = [state.port(), loads.port(), command.port()].into_iter().chain(others.iter().map(|f| f.port())).collect();
    report.dropped = ports.iter().map(|p| p.dropped()).sum();
    report.received = counters.accepted;
    report.skipped = [state.skipped(), loads.skipped(), command.skipped()].into_iter().chain(others.iter().map(|f| f.skipped())).sum();
    let (step, time) = state.last.map_or((0, 0.0), |s| (s.header.step, s.header.time));
    let finished = health.finish(result, &counters, report.dropped, step, time);
    for c in [state.channel(), loads.channel(), command.channel()].into_iter().chain(others.iter().map(|f| f.channel())) {
        report.sent.insert(c.topic().to_string(), c.sent);
    }
    for c in [&transform, &pose, &scene_channel] {
        report.sent.insert(c.topic().to_string(), c.sent);
    }
    health.count_into(&mut report.published);
    report.wall_s = t0.elapsed().as_secs_f64();
    finished.map(|()| report)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_channels_are_the_recorders_names_and_the_scene() {
        let t = channel_topics("s1");
        assert_eq!(t.len(), topics::ALL.len() + 3);
        assert!(t.contains(&"vtol/s1/aircraft/state".to_string()));
        assert!(t.contains(&"vtol/s1/foxglove/transform".to_string()));
        assert_eq!(t.last().unwrap(), "vtol/s1/foxglove/scene");
        assert_eq!(INPUTS.len(), topics::ALL.len(), "one input per bus topic");
    }
}
