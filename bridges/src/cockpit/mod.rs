//! The cockpit bridge: a browser page with a primary flight display, the active control
//! laws, effector bars with saturation, failures and the health of every process, served on
//! loopback over plain HTTP (docs/cockpit.md); with `[pilot] input = "cockpit"` the page's
//! keys fly the session through the terminal pilot's key map ([`keys`]).
//!
//! It is no loop participant: it reads its inputs on a timer of its own (never waiting on the
//! states: a process woken by each of the node's states costs the lockstep ring a cross-core
//! wake-up per step, DESIGN.md "Transports"), keeps only the latest message of each kind it
//! shows ([`frame::Snapshot`]), and never blocks the loop:
//! the HTTP side ([`http`]) runs in threads of its own, reads the snapshot under a short
//! lock, and hands key presses over through a queue. When it pilots it publishes
//! `PilotInput` when a new state has come, stamped with the newest state's step, as the pilot
//! bridge does under realtime pacing (the only pacing a person can fly: lockstep is refused).

pub mod frame;
pub mod http;
pub mod keys;

use std::net::TcpListener;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use vtol_control::plan::CockpitPlan;
use vtol_messages::topics;
use vtol_messages::{
    AircraftState, ControlDemand, EffectorCommand, EffectorDemand, EffectorStatus, Health, Message, MessageKind, Pacing, PilotInput,
    ProcessState,
};

use self::frame::{Snapshot, View};
use self::http::{ServeOptions, Server, Shared};
use crate::bridge_loop;
use crate::context::BridgeContext;
use crate::convert;
use crate::error::BridgeError;
use crate::io::{HealthReporter, Input, InputCounters, Output, Published};
use crate::pilot::keyboard::KeyboardPilot;

/// Message kinds this bridge reads (Health.input_kind order).
pub const INPUT_KINDS: [MessageKind; 7] = [
    MessageKind::AircraftState,
    MessageKind::EffectorCommand,
    MessageKind::EffectorDemand,
    MessageKind::EffectorStatus,
    MessageKind::ControlDemand,
    MessageKind::PilotInput,
    MessageKind::Health,
];

/// How often the inputs and the keys are read when the page pilots: the pilot input follows
/// a key within this (and the FCS takes the newest under realtime pacing).
const POLL_PILOTING: Duration = Duration::from_millis(2);
/// How often the inputs are read when the page only shows (a 30 Hz page).
const POLL_SHOWING: Duration = Duration::from_millis(5);

/// How often the pages' copy of the latest values is refreshed (a 1 kHz loop's values are
/// not copied a thousand times a second for a 30 Hz page).
const SHARE_EVERY: Duration = Duration::from_millis(5);

/// What the cockpit did, printed when it stops.
#[derive(Clone, Debug, Default)]
pub struct CockpitReport {
    /// The address it served on.
    pub address: String,
    /// States received.
    pub states: u64,
    /// PilotInput published (when the page pilots).
    pub pilot_inputs: u64,
    /// HTTP connections (served or refused as too many).
    pub connections: usize,
    /// Of which refused.
    pub refused: usize,
    /// Frames sent to pages.
    pub frames: usize,
    /// Key presses taken.
    pub keys: usize,
    /// Key presses dropped (queue full).
    pub keys_dropped: usize,
    /// Messages refused at the inputs.
    pub rejected: u64,
    /// What it published, by topic (Health included).
    pub published: Published,
}

impl std::fmt::Display for CockpitReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "cockpit: served http://{}/ ({} connections, {} refused, {} frames), {} states, {} keys ({} dropped), {} pilot inputs, {} messages rejected",
            self.address,
            self.connections,
            self.refused,
            self.frames,
            self.states,
            self.keys,
            self.keys_dropped,
            self.pilot_inputs,
            self.rejected
        )
    }
}

fn refuse(why: String) -> BridgeError {
    BridgeError::Design { what: "cockpit".into(), why }
}

/// The bus side: an input per kind shown.
struct Inputs {
    state: Input<AircraftState>,
    command: Input<EffectorCommand>,
    demand: Input<EffectorDemand>,
    status: Input<EffectorStatus>,
    control: Input<ControlDemand>,
    /// None when the cockpit itself publishes the pilot input.
    pilot: Option<Input<PilotInput>>,
    health: Input<Health>,
}

impl Inputs {
    fn dropped(&self) -> u64 {
        self.state.dropped()
            + self.command.dropped()
            + self.demand.dropped()
            + self.status.dropped()
            + self.control.dropped()
            + self.pilot.as_ref().map_or(0, |p| p.dropped())
            + self.health.dropped()
    }
}

fn latest_into<M: Message>(input: &mut Input<M>, c: &mut InputCounters, slot: &mut Option<M>) -> Result<(), BridgeError> {
    if let Some(m) = input.latest(c)? {
        *slot = Some(m);
    }
    Ok(())
}

/// Runs the cockpit of a session until `stop` is set: serves the page on the plan's address
/// and, when the page pilots, publishes its `PilotInput`.
pub fn run(ctx: &BridgeContext, plan: &CockpitPlan, stop: &AtomicBool) -> Result<CockpitReport, BridgeError> {
    if plan.pilot && ctx.pacing != Pacing::Realtime {
        return Err(refuse(format!(
            "[pilot] input = \"cockpit\" needs pacing = \"realtime\" (this session is {}): a person at a browser cannot keep a lockstep or free-running loop",
            ctx.pacing.name()
        )));
    }
    let address = plan
        .cockpit
        .socket_address()
        .map_err(|(key, why)| refuse(format!("cockpit.{key}: {why}")))?
        .ok_or_else(|| refuse("no [cockpit] address to serve on".into()))?;
    let loaded = ctx.load_aircraft()?;
    let hash = loaded.hash;
    let view = View::new(&loaded.aircraft, plan.laws, &plan.processes, plan.pilot);
    let bus = ctx.connect()?;
    let s = &ctx.session;
    let mut inputs = Inputs {
        state: Input::new(&bus, &topics::aircraft_state(s), hash)?,
        command: Input::new(&bus, &topics::effector_command(s), hash)?,
        demand: Input::new(&bus, &topics::effector_demand(s), hash)?,
        status: Input::new(&bus, &topics::effector_status(s), hash)?,
        control: Input::new(&bus, &topics::control_demand(s), hash)?,
        pilot: if plan.pilot { None } else { Some(Input::new(&bus, &topics::pilot_input(s), hash)?) },
        // Health is not aircraft-specific: its publishers stamp hash 0.
        health: Input::new(&bus, &topics::health(s), hash)?,
    };
    let mut pilot_out = if plan.pilot { Some(Output::new(&bus, &topics::pilot_input(s), hash)?) } else { None };
    let mut health = HealthReporter::new(&bus, ctx.pacing, &INPUT_KINDS)?;
    let listener = TcpListener::bind(address).map_err(|source| BridgeError::Serve { address: address.to_string(), source })?;
    let shared =
        Arc::new(Shared { view, snapshot: Mutex::new(Snapshot::default()), keys: Mutex::new(Vec::new()), stats: Default::default() });
    let options = ServeOptions { rate_hz: plan.cockpit.rate_hz, max_connections: plan.cockpit.max_connections };
    let server =
        Server::start(listener, shared.clone(), options).map_err(|source| BridgeError::Serve { address: address.to_string(), source })?;
    eprintln!("cockpit: serving http://{}/ (keys {})", server.address, if plan.pilot { "fly the session" } else { "shown only" });
    let mut report = CockpitReport { address: server.address.to_string(), ..Default::default() };
    health.set_state(ProcessState::Running);
    health.publish_now(0, 0.0)?;

    let mut counters = InputCounters::default();
    let mut snap = Snapshot::default();
    let mut sticks = KeyboardPilot::with_laws(plan.laws);
    let t0 = Instant::now();
    let (mut last_step, mut last_time) = (0, 0.0);
    let mut shared_at: Option<Instant> = None;
    let poll = if plan.pilot { POLL_PILOTING } else { POLL_SHOWING };
    let mut next = Instant::now();
    let result = bridge_loop::until_stopped(stop, || {
        next += poll;
        let now = Instant::now();
        match next.checked_duration_since(now) {
            Some(d) => std::thread::sleep(d),
            None => next = now,
        }
        let state = inputs.state.latest(&mut counters)?;
        latest_into(&mut inputs.command, &mut counters, &mut snap.command)?;
        latest_into(&mut inputs.demand, &mut counters, &mut snap.demand)?;
        latest_into(&mut inputs.status, &mut counters, &mut snap.status)?;
        latest_into(&mut inputs.control, &mut counters, &mut snap.control)?;
        if let Some(p) = &mut inputs.pilot {
            latest_into(p, &mut counters, &mut snap.pilot)?;
        }
        while let Some(h) = inputs.health.try_next(&mut counters)? {
            snap.health.insert(h.header.publisher_id, (h, Instant::now()));
        }
        let now = t0.elapsed().as_secs_f64();
        for a in shared.take_keys() {
            sticks.apply(a, now);
        }
        sticks.advance(now);
        if let Some(st) = state {
            report.states += 1;
            (last_step, last_time) = (st.header.step, st.header.time);
            if let Some(out) = &mut pilot_out {
                let mut m = PilotInput::default();
                convert::write_pilot_input(&sticks.values(), &mut m);
                out.publish(&mut m, st.header.step, st.header.time)?;
                report.pilot_inputs += 1;
                snap.pilot = Some(m);
            }
            snap.state = Some(st);
        }
        if shared_at.is_none_or(|t| t.elapsed() >= SHARE_EVERY) {
            shared.snapshot.lock().unwrap_or_else(|e| e.into_inner()).clone_from(&snap);
            shared_at = Some(Instant::now());
        }
        health.update_counters(&counters);
        health.tick(last_step, last_time)?;
        Ok(true)
    });
    server.stop();
    let st = &shared.stats;
    report.connections = st.connections.load(Ordering::Relaxed);
    report.refused = st.refused.load(Ordering::Relaxed);
    report.frames = st.frames.load(Ordering::Relaxed);
    report.keys = st.keys.load(Ordering::Relaxed);
    report.keys_dropped = st.keys_dropped.load(Ordering::Relaxed);
    report.rejected = counters.rejected_total();
    health.finish(result, &counters, inputs.dropped(), last_step, last_time)?;
    health.count_into(&mut report.published);
    if let Some(out) = &pilot_out {
        out.count_into(&mut report.published);
    }
    Ok(report)
}
