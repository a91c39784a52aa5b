//! The node's I/O loop: the bus ports, the clock and the pacing around the pure parts
//! ([`crate::gate`], [`crate::pacing`], [`crate::control`], [`crate::engine`]).
//!
//! One step, whatever the pacing: drain `SimControl` (queued by step), apply the requests
//! due at this step boundary (acknowledged with this step), take the effector command
//! (lockstep: wait for the one of this step; realtime: wait for the deadline, receiving
//! meanwhile; free: what is there), integrate, publish. Every wait is bounded (at most
//! [`MAX_WAIT`]) so that a signal, the Health period and the failsafe timeout are noticed.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use vtol_bus::{self as bus, Bus, Publisher, Subscriber};
use vtol_dynamics::limits::{self, OutOfRange};
use vtol_dynamics::model::ActuatorMode;
use vtol_dynamics::state::RigidBody;
use vtol_dynamics::trim::FlightCondition;
use vtol_messages::{
    new_epoch, topics, topics::publisher_id, AircraftState, Digest, EffectorCommand, EffectorStatus, FailsafeMode, Health, Loads, Message,
    MessageKind, ProcessState, RejectReason, SequenceGate, Session, SimCommand, SimControl, Stamper, TrimPoint, TrimReason,
};

use crate::config::{Actuators, NodeConfig};
use crate::control::{action_of, apply_to_engine, Action, Applied, ControlQueue, Request, RunState};
use crate::engine::{idle_values, load_aircraft, EffectorHealth, Engine, Initial};
use crate::error::NodeError;
use crate::gate::{CommandGate, Expect, Offer, RejectCounts};
use crate::pacing::{LatenessHistogram, Pacing, RealtimePacer, Tick};
use crate::summary::{StopReason, Summary};

/// Period of the TrimPoint re-announcement once a controller is connected, s.
pub const TRIM_ANNOUNCE_S: f64 = 1.0;

/// How long the node keeps its zenoh session open after its last message.
pub const ZENOH_LINGER: Duration = Duration::from_millis(750);

/// Longest single wait of the loop.
pub const MAX_WAIT: Duration = Duration::from_millis(20);

/// Converts the configured initial condition into the engine's.
pub fn initial_of(c: &NodeConfig) -> Initial {
    match &c.initial_state {
        Some(s) => {
            let d = s.euler_deg.map(f64::to_radians);
            Initial::State {
                rigid: RigidBody {
                    position_ned: s.position_ned_m.into(),
                    velocity_body: s.velocity_body_m_s.into(),
                    attitude: RigidBody::attitude_from_euler(d[0], d[1], d[2]),
                    rates_body: s.rates_body_rad_s.into(),
                },
                effectors: s.effectors_si.clone(),
            }
        }
        None if c.initial.on_ground => Initial::OnGround,
        None => {
            let i = &c.initial;
            let mut fc = FlightCondition::with_climb_rate(i.airspeed_m_s, i.climb_rate_m_s);
            fc.altitude_m = i.altitude_m;
            fc.turn_rate_rad_s = i.turn_rate_deg_s.to_radians();
            fc.sideslip_rad = i.sideslip_deg.to_radians();
            Initial::Trim(fc)
        }
    }
}

struct Ports {
    state: Publisher<AircraftState>,
    trim: Publisher<TrimPoint>,
    loads: Publisher<Loads>,
    health: Publisher<Health>,
    status: Publisher<EffectorStatus>,
    ack: Publisher<SimControl>,
    command: Subscriber<EffectorCommand>,
    control: Subscriber<SimControl>,
}

struct Stampers {
    state: Stamper,
    trim: Stamper,
    loads: Stamper,
    health: Stamper,
    status: Stamper,
    ack: Stamper,
}

/// Everything the loop owns.
struct Node {
    cfg: NodeConfig,
    engine: Engine,
    gate: CommandGate,
    control_gate: SequenceGate,
    control_rejected: RejectCounts,
    control_received: u64,
    control_accepted: u64,
    /// Failure requests left to the external actuators (not accepted, not refused).
    controls_for_actuators: u64,
    /// Law engagements left to the FCS bridge (not accepted, not refused).
    controls_for_fcs: u64,
    last_control_at: Option<Duration>,
    queue: ControlQueue,
    /// The SimControl messages of the queued requests (for their acknowledgement).
    pending_sources: Vec<SimControl>,
    run: RunState,
    ports: Ports,
    st: Stampers,
    session_id: u64,
    clock: Instant,
    pacer: RealtimePacer,
    hist: LatenessHistogram,
    /// Age of the held command at each step: how stale the loop's answer is (realtime
    /// over a slow or lossy link, docs/sessions.md "Across machines").
    command_age: LatenessHistogram,
    lateness_last: Duration,
    step_duration_max: Duration,
    next_health: Duration,
    next_announce: Duration,
    next_trim_announce: Duration,
    last_state: AircraftState,
    last_trim: TrimPoint,
    /// Lockstep: the step of the last accepted command that may drive a step.
    ready_step: Option<u64>,
    /// Failsafe mode while it applies in lockstep: the loop paces at realtime.
    failsafe_paced: bool,
    states_published: u64,
    /// Digest of every state published (not the re-announcements): what a recording of
    /// this run must hold (`Summary::state_digest`).
    state_digest: Digest,
    acks: u64,
    initial: Initial,
    receive_errors: u64,
    consecutive_errors: u64,
    /// State of the last Health published.
    last_health_state: Option<ProcessState>,
    /// Lockstep, until the first valid command: what the node waits for, said (Health
    /// `Waiting` and its standard error) instead of waiting silently.
    waiting: Option<vtol_bus::launcher::WaitingNote>,
}

impl Node {
    /// Messages published per topic (re-announcements excluded): the stamped count, except
    /// for states, which are stamped every step and published every `state_every`.
    fn published(&self) -> Vec<(String, u64)> {
        let p = &self.ports;
        let st = &self.st;
        [
            (p.state.topic(), self.states_published),
            (p.trim.topic(), st.trim.next_sequence()),
            (p.loads.topic(), st.loads.next_sequence()),
            (p.health.topic(), st.health.next_sequence()),
            (p.status.topic(), st.status.next_sequence()),
            (p.ack.topic(), st.ack.next_sequence()),
        ]
        .into_iter()
        .map(|(t, n)| (t.to_string(), n))
        .collect()
    }

    fn now(&self) -> Duration {
        self.clock.elapsed()
    }

    fn build(cfg: NodeConfig, bus: &Bus, session: &Session) -> Result<Node, NodeError> {
        let path = cfg.aircraft.display().to_string();
        let text = vtol_messages::files::read_text(&cfg.aircraft).map_err(|source| NodeError::Io { path: path.clone(), source })?;
        let mode = match cfg.actuators {
            Actuators::Internal => ActuatorMode::Internal,
            Actuators::External => ActuatorMode::External,
        };
        let (loaded, ac) = load_aircraft(&text, &path, &cfg.set, mode)?;
        crate::engine::check_capacity(&ac).map_err(|source| NodeError::Capacity { path: path.clone(), source })?;
        let hash = loaded.hash.short();
        let initial = initial_of(&cfg);
        let engine = Engine::with_plant(ac, cfg.environment.environment(), cfg.dt_s, &initial, &cfg.plant_options())?;
        if let Some(lin) = engine.linear_plant() {
            let s = lin.schedule();
            let grid: Vec<f64> = s.points.iter().map(|p| p.airspeed_m_s).collect();
            eprintln!(
                "{}: linear plant: {} trim points at {} m, airspeeds {grid:?} m/s, built in {:.3} s",
                cfg.name,
                grid.len(),
                s.altitude_m,
                s.build_s
            );
        }
        let min: Vec<f64> = engine.aircraft().effectors.iter().map(|e| e.min).collect();
        let max: Vec<f64> = engine.aircraft().effectors.iter().map(|e| e.max).collect();
        let gate = CommandGate::new(
            Expect { session_id: session.id(), aircraft_hash: hash },
            min,
            max,
            engine.trim_point().effectors.clone(),
            idle_values(engine.aircraft()),
            cfg.failsafe,
            period(cfg.command_timeout_s),
        );
        let port = |topic: &str| {
            let topic = topic.to_string();
            move |source| NodeError::Port { topic, source }
        };
        let (state, trim, loads) = (topics::aircraft_state(session), topics::trim_point(session), topics::loads(session));
        let (health, status, ack) = (topics::health(session), topics::effector_status(session), topics::sim_control_ack(session));
        let (command, control) = (topics::effector_command(session), topics::sim_control(session));
        let ports = Ports {
            state: bus.publisher(&state).map_err(port(state.name()))?,
            trim: bus.publisher(&trim).map_err(port(trim.name()))?,
            loads: bus.publisher(&loads).map_err(port(loads.name()))?,
            health: bus.publisher(&health).map_err(port(health.name()))?,
            status: bus.publisher(&status).map_err(port(status.name()))?,
            ack: bus.publisher(&ack).map_err(port(ack.name()))?,
            command: bus.subscriber(&command).map_err(port(command.name()))?,
            control: bus.subscriber(&control).map_err(port(control.name()))?,
        };
        let me = publisher_id(&cfg.name);
        let epoch = new_epoch();
        let stamper = |h| Stamper::new(session.id(), me, epoch, h);
        let st = Stampers {
            state: stamper(hash),
            trim: stamper(hash),
            loads: stamper(hash),
            health: stamper(0),
            status: stamper(hash),
            ack: stamper(0),
        };
        let pacing = cfg.pacing;
        let dt = pacer_period(cfg.dt_s, cfg.realtime_factor)?;
        let max_catch_up = cfg.max_catch_up;
        Ok(Node {
            engine,
            gate,
            control_gate: SequenceGate::new(),
            control_rejected: RejectCounts::default(),
            control_received: 0,
            control_accepted: 0,
            controls_for_actuators: 0,
            controls_for_fcs: 0,
            last_control_at: None,
            queue: ControlQueue::default(),
            pending_sources: Vec::new(),
            run: RunState::new(pacing),
            ports,
            st,
            session_id: session.id(),
            clock: Instant::now(),
            pacer: RealtimePacer::new(dt, Duration::ZERO, max_catch_up),
            hist: LatenessHistogram::default(),
            command_age: LatenessHistogram::default(),
            lateness_last: Duration::ZERO,
            step_duration_max: Duration::ZERO,
            next_health: Duration::ZERO,
            next_announce: Duration::ZERO,
            next_trim_announce: Duration::ZERO,
            last_state: AircraftState::default(),
            last_trim: TrimPoint::default(),
            ready_step: None,
            failsafe_paced: false,
            states_published: 0,
            state_digest: Digest::default(),
            acks: 0,
            initial,
            receive_errors: 0,
            consecutive_errors: 0,
            last_health_state: None,
            waiting: (pacing == Pacing::Lockstep).then(vtol_bus::launcher::WaitingNote::new),
            cfg,
        })
    }

    // ---- messages out -------------------------------------------------------------------

    fn fill_state(&mut self) {
        let mut m = state_message(&self.engine);
        self.st.state.stamp(&mut m, self.engine.steps_done(), self.engine.time_s());
        self.last_state = m;
    }

    fn publish_state(&mut self) -> Result<(), NodeError> {
        self.fill_state();
        self.last_state.fold_digest(&mut self.state_digest);
        self.states_published += 1;
        self.ports.state.publish(&self.last_state).map_err(publish("AircraftState"))
    }

    fn publish_loads(&mut self) -> Result<(), NodeError> {
        let e = &self.engine;
        let d = &e.outputs.diag;
        let mut m = Loads::default();
        m.element_count = d.elements.len() as u32;
        m.rotor_count = d.rotors.len() as u32;
        for (i, w) in d.elements.iter().enumerate() {
            m.element_force_x[i] = w.force.x;
            m.element_force_y[i] = w.force.y;
            m.element_force_z[i] = w.force.z;
            m.element_moment_x[i] = w.moment.x;
            m.element_moment_y[i] = w.moment.y;
            m.element_moment_z[i] = w.moment.z;
        }
        for (i, r) in d.rotors.iter().enumerate() {
            m.rotor_thrust[i] = r.thrust_n;
            m.rotor_torque[i] = r.torque_nm;
            m.rotor_power[i] = r.power_w;
            m.rotor_speed[i] = r.speed_rad_s;
            m.rotor_inflow[i] = r.induced_velocity_m_s;
        }
        m.total_force_body = d.total.force.to_array();
        m.total_moment_body = d.total.moment.to_array();
        m.total_power = d.total_power();
        self.st.loads.stamp(&mut m, e.steps_done(), e.time_s());
        self.ports.loads.publish(&m).map_err(publish("Loads"))
    }

    fn publish_trim(&mut self, reason: TrimReason, source: Option<&SimControl>, heading: f64) -> Result<(), NodeError> {
        let e = &self.engine;
        let tp = e.trim_point();
        let rb = RigidBody::read(&tp.state);
        let mut m = TrimPoint::default();
        m.reason = reason.code();
        m.converged = u32::from(tp.condition.is_some());
        if let Some(s) = source {
            m.source_publisher_id = s.header.publisher_id;
            m.source_sequence = s.header.sequence;
        }
        if let Some(fc) = &tp.condition {
            m.airspeed = fc.airspeed_m_s;
            m.flight_path_angle = fc.climb_angle_rad;
            m.altitude = fc.altitude_m;
        }
        m.heading = heading;
        m.position_ned = rb.position_ned.to_array();
        m.velocity_body = rb.velocity_body.to_array();
        let q = rb.attitude;
        m.quaternion = [q.w, q.x, q.y, q.z];
        m.body_rates = rb.rates_body.to_array();
        m.velocity_ned = rb.velocity_ned().to_array();
        m.euler = rb.euler();
        let va = e.outputs.diag.airspeed_body;
        let v = va.length();
        m.alpha = if v > 0.0 { va.z.atan2(va.x) } else { 0.0 };
        m.beta = if v > 0.0 { (va.y / v).clamp(-1.0, 1.0).asin() } else { 0.0 };
        m.residual = if tp.residual_norm.is_finite() { tp.residual_norm } else { 0.0 };
        m.power = e.outputs.diag.total_power();
        m.effector_count = tp.effectors.len() as u32;
        m.effector_value[..tp.effectors.len()].copy_from_slice(&tp.effectors);
        self.st.trim.stamp(&mut m, e.steps_done(), e.time_s());
        self.last_trim = m;
        self.ports.trim.publish(&m).map_err(publish("TrimPoint"))
    }

    fn publish_status(&mut self) -> Result<(), NodeError> {
        let e = &self.engine;
        let mut m = EffectorStatus::default();
        m.effector_count = e.health().len() as u32;
        for (i, h) in e.health().iter().enumerate() {
            let (code, v) = match h {
                EffectorHealth::Healthy => (vtol_messages::EffectorHealth::Healthy, 0.0),
                EffectorHealth::Failed => (vtol_messages::EffectorHealth::Failed, e.frozen_value(i)),
                EffectorHealth::Stuck => (vtol_messages::EffectorHealth::Stuck, e.frozen_value(i)),
            };
            m.health[i] = code.code();
            m.value[i] = v;
        }
        self.st.status.stamp(&mut m, e.steps_done(), e.time_s());
        self.ports.status.publish(&m).map_err(publish("EffectorStatus"))
    }

    fn health_message(&mut self, state: ProcessState) -> Health {
        let now = self.now();
        let mut m = Health::default();
        m.state = state.code();
        m.failsafe = if self.gate.in_failsafe() { self.cfg.failsafe.mode() } else { FailsafeMode::None }.code();
        m.pacing = self.run.pacing.code();
        m.input_count = 2;
        m.step = self.engine.steps_done();
        m.overruns = self.pacer.counters.overruns;
        m.skipped_steps = self.pacer.counters.skipped;
        m.received = self.gate.received + self.control_received;
        m.accepted = self.gate.accepted + self.control_accepted;
        m.dropped = self.ports.command.dropped() + self.ports.control.dropped();
        m.lateness_last = self.lateness_last.as_secs_f64();
        m.lateness_max = self.hist.max().as_secs_f64();
        m.step_duration_max = self.step_duration_max.as_secs_f64();
        m.input_kind[0] = MessageKind::EffectorCommand as u32;
        m.input_age[0] = self.gate.age(now).map_or(-1.0, |d| d.as_secs_f64());
        m.input_kind[1] = MessageKind::SimControl as u32;
        m.input_age[1] = self.last_control_at.map_or(-1.0, |t| now.saturating_sub(t).as_secs_f64());
        for r in RejectReason::ALL {
            m.rejected[r as usize] = self.gate.rejected.get(r) + self.control_rejected.get(r);
        }
        self.st.health.stamp(&mut m, self.engine.steps_done(), self.engine.time_s());
        m
    }

    fn process_state(&self) -> ProcessState {
        if self.gate.in_failsafe() {
            ProcessState::Failsafe
        } else if self.run.paused {
            ProcessState::Paused
        } else if self.waiting.as_ref().is_some_and(|w| w.is_waiting()) {
            ProcessState::Waiting
        } else {
            ProcessState::Running
        }
    }

    /// What a lockstep node without a command waits for, in words.
    fn waiting_line(&self) -> String {
        let refused = self.gate.received - self.gate.accepted;
        let mut line = format!(
            "waiting for {} of step {} (lockstep: each step waits for the command answering its state); {}",
            self.ports.command.topic(),
            self.engine.steps_done(),
            if self.gate.received == 0 { "no message on it yet".to_string() } else { format!("{refused} refused, see Health") }
        );
        match vtol_bus::launcher::waiting_for_outside(&self.cfg.outside) {
            Some(outside) => line.push_str(&format!("; the loop is {outside}")),
            None => line.push_str("; is a controller (fcs, allocation, actuators) running on this session?"),
        }
        line
    }

    fn publish_health(&mut self, state: ProcessState) -> Result<(), NodeError> {
        let m = self.health_message(state);
        self.ports.health.publish(&m).map_err(publish("Health"))
    }

    fn periodic(&mut self) -> Result<(), NodeError> {
        let now = self.now();
        if now >= self.next_trim_announce {
            // No history on the bus: late joiners need the TrimPoint (same bytes again).
            self.ports.trim.publish(&self.last_trim).map_err(publish("TrimPoint"))?;
            let period = if self.gate.accepted == 0 { self.cfg.announce_s } else { TRIM_ANNOUNCE_S };
            self.next_trim_announce = now + self::period(period);
        }
        if self.gate.accepted > 0 || self.run.pacing != Pacing::Lockstep {
            self.waiting = None;
        }
        let state = self.process_state();
        if state == ProcessState::Waiting {
            let line = self.waiting_line();
            if let Some(w) = self.waiting.as_mut() {
                w.say_if_due(&self.cfg.name, || line);
            }
        }
        // Health at its rate, and at once on a change of state (a failsafe shorter than
        // the Health period must still be seen).
        if now >= self.next_health || self.last_health_state != Some(state) {
            self.last_health_state = Some(state);
            self.publish_health(state)?;
            let period = self::period(1.0 / self.cfg.health_hz);
            self.next_health = (self.next_health + period).max(now);
        }
        Ok(())
    }

    /// Lockstep, waiting for a command: re-sends the current state (same bytes, same
    /// sequence number) for subscribers that joined late or lost it.
    fn announce(&mut self) -> Result<(), NodeError> {
        let now = self.now();
        if now >= self.next_announce {
            self.ports.state.publish(&self.last_state).map_err(publish("AircraftState"))?;
            self.next_announce = now + period(self.cfg.announce_s);
        }
        Ok(())
    }

    // ---- messages in --------------------------------------------------------------------

    fn expected_step(&self) -> Option<u64> {
        (self.run.pacing == Pacing::Lockstep).then_some(self.engine.steps_done())
    }

    fn offer_command(&mut self, r: Result<Option<EffectorCommand>, bus::ReceiveError>) -> Result<bool, NodeError> {
        match r {
            Ok(None) => {
                self.consecutive_errors = 0;
                Ok(false)
            }
            Ok(Some(c)) => {
                self.consecutive_errors = 0;
                let now = self.now();
                if let Offer::Accepted { step, late: false, .. } = self.gate.offer(&c, self.expected_step(), now) {
                    self.ready_step = Some(step);
                }
                Ok(true)
            }
            Err(e) => match e.reject_reason() {
                Some(reason) => {
                    self.gate.reject(reason);
                    Ok(true)
                }
                None => self.transient(e).map(|()| false),
            },
        }
    }

    /// A receive error that is not a bad message: a wait interrupted by a signal (iceoryx2
    /// reports EINTR as an error) or a transport hiccup. Tolerated, the loop then sees the
    /// stop flag; fatal only when it persists.
    fn transient(&mut self, e: bus::ReceiveError) -> Result<(), NodeError> {
        self.receive_errors += 1;
        self.consecutive_errors += 1;
        if self.consecutive_errors > 1000 {
            return Err(NodeError::Receive { message: "EffectorCommand or SimControl", count: self.consecutive_errors, source: e });
        }
        std::thread::sleep(Duration::from_micros(200));
        Ok(())
    }

    fn drain_commands(&mut self) -> Result<(), NodeError> {
        // Bounded: at most a queue's worth plus some per call.
        for _ in 0..1024 {
            let r = self.ports.command.try_next();
            if !self.offer_command(r)? {
                break;
            }
        }
        Ok(())
    }

    fn drain_controls(&mut self) -> Result<(), NodeError> {
        for _ in 0..1024 {
            match self.ports.control.try_next() {
                Ok(None) => break,
                Ok(Some(c)) => self.receive_control(c)?,
                Err(e) => match e.reject_reason() {
                    Some(reason) => {
                        self.control_received += 1;
                        self.control_rejected.add(reason);
                    }
                    None => {
                        self.transient(e)?;
                        break;
                    }
                },
            }
        }
        Ok(())
    }

    fn ack(&mut self, c: &SimControl, effective_step: u64, result: Result<(), RejectReason>) -> Result<(), NodeError> {
        let mut m = SimControl::default();
        m.command = SimCommand::Acknowledge.code();
        m.ack_publisher_id = c.header.publisher_id;
        m.ack_sequence = c.header.sequence;
        m.effective_step = effective_step;
        m.ack_result = match result {
            Ok(()) => 0,
            Err(r) => r as u32 + 1,
        };
        m.apply_at_step = effective_step;
        self.st.ack.stamp(&mut m, self.engine.steps_done(), self.engine.time_s());
        self.acks += 1;
        self.ports.ack.publish(&m).map_err(publish("SimControl acknowledgement"))
    }

    fn receive_control(&mut self, c: SimControl) -> Result<(), NodeError> {
        self.control_received += 1;
        let valid =
            c.validate().and_then(|()| c.header.check_origin(MessageKind::SimControl, self.session_id, self.gate.expect.aircraft_hash));
        let failure = matches!(c.command(), Some(SimCommand::InjectFailure | SimCommand::ClearFailure));
        if valid.is_ok() && failure && self.engine.aircraft().actuator_mode == ActuatorMode::External {
            // DESIGN.md: failures are applied (and acknowledged) by whoever runs the
            // actuators, here the actuators bridge: not this node's to accept or refuse.
            self.controls_for_actuators += 1;
            return Ok(());
        }
        if valid.is_ok() && c.command() == Some(SimCommand::EngageLaw) {
            // The FCS's: it engages the laws (and acknowledges), as it does the pilot's.
            self.controls_for_fcs += 1;
            return Ok(());
        }
        let verdict = valid
            .and_then(|()| match c.command() {
                Some(SimCommand::Acknowledge) | None => Err(RejectReason::InvalidCode),
                Some(_) => Ok(()),
            })
            .and_then(|()| self.control_action(&c))
            .and_then(|a| self.control_gate.accept(&c.header).map(|()| a));
        match verdict {
            Err(reason) => {
                self.control_rejected.add(reason);
                // Only a message from this session gets an answer.
                if c.header.session_id == self.session_id {
                    let step = self.engine.steps_done();
                    self.ack(&c, step, Err(reason))?;
                }
            }
            Ok(action) => {
                self.control_accepted += 1;
                self.last_control_at = Some(self.now());
                let at_step = if c.apply_at_step == vtol_messages::APPLY_NEXT_STEP { 0 } else { c.apply_at_step };
                let req = Request { id: c.header.sequence, publisher: c.header.publisher_id, at_step, action };
                if !self.queue.push(req) {
                    self.control_rejected.add(RejectReason::CountAboveCapacity);
                    let step = self.engine.steps_done();
                    self.ack(&c, step, Err(RejectReason::CountAboveCapacity))?;
                } else {
                    self.pending_sources.push(c);
                }
            }
        }
        Ok(())
    }

    fn control_action(&self, c: &SimControl) -> Result<Action, RejectReason> {
        action_of(c, &self.engine.aircraft().effectors)
    }

    /// Applies the requests due at the current step boundary.
    fn apply_due(&mut self) -> Result<(), NodeError> {
        let k = self.engine.steps_done();
        if self.queue.next_step().is_none_or(|s| s > k) {
            return Ok(());
        }
        for req in self.queue.due(k) {
            let src_index = self.pending_sources.iter().position(|s| s.header.publisher_id == req.publisher && s.header.sequence == req.id);
            let src = src_index.map(|i| self.pending_sources.swap_remove(i));
            let result = self.apply_action(&req.action, src.as_ref());
            if let Some(s) = src {
                self.ack(&s, k, result)?;
            }
        }
        Ok(())
    }

    fn apply_action(&mut self, a: &Action, src: Option<&SimControl>) -> Result<(), RejectReason> {
        let now = self.now();
        let was_paused = self.run.paused;
        let was_pacing = self.run.pacing;
        if self.run.apply(a) {
            if self.run.pacing != was_pacing || (was_paused && !self.run.paused) {
                self.pacer.restart(now);
                // Time stood still: so does the command age.
                if self.gate.armed() {
                    self.gate.touch(now);
                }
            }
            if let Action::SetPacing(_) = a {
                if let Some(s) = src {
                    if s.pacing == Pacing::Realtime as u32 {
                        let p = pacer_period(self.engine.dt(), s.realtime_factor).map_err(|_| RejectReason::OutOfLimits)?;
                        self.pacer.set_period(p, now);
                    }
                }
            }
            return Ok(());
        }
        match apply_to_engine(&mut self.engine, a)? {
            Applied::Failure => {
                if let (Some(_), Action::Failure(i, h, _)) = (self.engine.linear_plant(), a) {
                    let name = &self.engine.aircraft().effectors[*i].name;
                    eprintln!(
                        "{}: linear plant: effector `{name}` {h:?} at {} (SI): its deviation from trim acts through B, however large (a rotor at idle: the tangent's thrust loss, about twice the real one)",
                        self.cfg.name,
                        self.engine.frozen_value(*i)
                    );
                }
                self.publish_status().map_err(|_| RejectReason::InvalidValue)?
            }
            Applied::Reset { condition, heading_rad } => {
                self.gate.retrim(self.engine.trim_point().effectors.clone(), now);
                self.initial = Initial::Trim(condition);
                self.publish_trim(TrimReason::Reset, src, heading_rad).map_err(|_| RejectReason::InvalidValue)?;
                self.publish_state().map_err(|_| RejectReason::InvalidValue)?;
            }
            Applied::Wind | Applied::RunState => {}
        }
        Ok(())
    }

    // ---- stepping -----------------------------------------------------------------------

    fn do_step(&mut self, lateness: Duration) -> Result<(), NodeError> {
        let t0 = Instant::now();
        if let Some(age) = self.gate.age(self.now()) {
            self.command_age.record(age);
        }
        if self.cfg.physics {
            self.engine.step(self.gate.command())?;
        } else {
            self.engine.step_without_physics();
        }
        self.run.stepped();
        self.ready_step = None;
        let k = self.engine.steps_done();
        // The state last: in lockstep it wakes the pilot and the FCS, and on the loop's one
        // core whatever this process does after it waits for the rest of the ring's turn.
        if self.cfg.loads_every > 0 && k.is_multiple_of(self.cfg.loads_every) {
            self.publish_loads()?;
        }
        self.lateness_last = lateness;
        self.hist.record(lateness);
        if k.is_multiple_of(self.cfg.state_every) {
            self.publish_state()?;
        } else {
            self.fill_state();
        }
        self.step_duration_max = self.step_duration_max.max(t0.elapsed());
        Ok(())
    }

    fn done(&self, stop: &AtomicBool) -> Option<StopReason> {
        if stop.load(Ordering::Relaxed) {
            return Some(StopReason::Signal);
        }
        if self.cfg.steps > 0 && self.engine.steps_done() >= self.cfg.steps {
            return Some(StopReason::Steps);
        }
        if self.cfg.max_wall_s > 0.0 && self.now().as_secs_f64() >= self.cfg.max_wall_s {
            return Some(StopReason::WallTime);
        }
        None
    }

    /// Waits for a command (or anything else due) until `until`, at most [`MAX_WAIT`].
    fn wait_command(&mut self, until: Duration) -> Result<(), NodeError> {
        let now = self.now();
        let limit = until.min(self.next_health).min(now + MAX_WAIT).max(now);
        let deadline = self.clock + limit;
        let r = self.ports.command.wait_next_until(deadline);
        self.offer_command(r)?;
        Ok(())
    }

    /// Sleeps until `until` (at most [`MAX_WAIT`] and the next Health): realtime pacing
    /// sleeps like a bare loop, then drains its inputs at the step, so the deadline does not
    /// depend on the resolution of a transport's timed wait.
    fn sleep_until(&self, until: Duration) {
        let now = self.now();
        let limit = until.min(self.next_health).min(now + MAX_WAIT);
        if limit > now {
            std::thread::sleep(limit - now);
        }
    }

    fn run(&mut self, stop: &AtomicBool) -> Result<StopReason, NodeError> {
        let start = self.now();
        self.pacer.restart(start);
        if self.run.pacing != Pacing::Lockstep {
            self.gate.arm(start);
        }
        loop {
            if let Some(r) = self.done(stop) {
                return Ok(r);
            }
            self.drain_controls()?;
            self.apply_due()?;
            self.periodic()?;
            if !self.run.may_step() {
                let next = self.now() + MAX_WAIT;
                // Commands are still validated and held while paused.
                self.wait_command(next)?;
                continue;
            }
            match self.run.pacing {
                Pacing::Free => {
                    self.drain_commands()?;
                    let now = self.now();
                    self.gate.update(now);
                    self.do_step(Duration::ZERO)?;
                }
                Pacing::Realtime => {
                    let now = self.now();
                    match self.pacer.tick(now) {
                        Tick::WaitUntil(t) => self.sleep_until(t),
                        Tick::Step { lateness } => {
                            self.drain_commands()?;
                            self.gate.update(now);
                            self.do_step(lateness)?;
                        }
                    }
                }
                Pacing::Lockstep => self.lockstep_once()?,
            }
        }
    }

    fn lockstep_once(&mut self) -> Result<(), NodeError> {
        let k = self.engine.steps_done();
        // Take whatever is queued first (cheap), so a burst does not cost a wait each.
        self.drain_commands()?;
        let now = self.now();
        let failsafe = self.gate.update(now);
        if self.ready_step == Some(k) && !failsafe {
            self.failsafe_paced = false;
            return self.do_step(Duration::ZERO);
        }
        if failsafe {
            // No controller: keep simulated time running at realtime pace.
            if !self.failsafe_paced {
                self.failsafe_paced = true;
                self.pacer.restart(now);
            }
            match self.pacer.tick(now) {
                Tick::WaitUntil(t) => {
                    self.sleep_until(t);
                    Ok(())
                }
                Tick::Step { lateness } => self.do_step(lateness),
            }
        } else {
            self.failsafe_paced = false;
            self.announce()?;
            let until = match self.gate.age(now) {
                // Wake when the timeout would expire.
                Some(age) => now + self.gate.timeout.saturating_sub(age) + Duration::from_micros(100),
                None => now + MAX_WAIT,
            };
            self.wait_command(until.min(self.next_announce))
        }
    }
}

/// The `AircraftState` of the engine's current state, unstamped (header left default): what
/// the node publishes each step, and what `vtol resim` recomputes and compares.
pub fn state_message(e: &Engine) -> AircraftState {
    let o = &e.outputs;
    let mut m = AircraftState::default();
    m.position_ned = o.rigid.position_ned.to_array();
    m.velocity_ned = o.velocity_ned.to_array();
    m.velocity_body = o.rigid.velocity_body.to_array();
    let q = o.rigid.attitude;
    m.quaternion = [q.w, q.x, q.y, q.z];
    m.euler = o.euler;
    m.body_rates = o.rigid.rates_body.to_array();
    // d/dt (R v) = R (v̇ + ω × v).
    let a_ned = q * (o.accel_body + o.rigid.rates_body.cross(o.rigid.velocity_body));
    m.acceleration_ned = a_ned.to_array();
    m.angular_acceleration_body = o.angular_accel_body.to_array();
    m.specific_force_body = o.diag.specific_force.to_array();
    m.wind_ned = e.wind_ned().to_array();
    let va = o.diag.airspeed_body;
    let v = va.length();
    m.airspeed = v;
    m.alpha = if v > 0.0 { va.z.atan2(va.x) } else { 0.0 };
    m.beta = if v > 0.0 { (va.y / v).clamp(-1.0, 1.0).asin() } else { 0.0 };
    m.altitude = -o.rigid.position_ned.z;
    m
}

/// The pacer period for a step and a realtime speed factor, both range-checked first (their
/// ratio then lies within [1 ns, 100 s]).
/// The error of a failed publication of `message`.
fn publish(message: &'static str) -> impl Fn(bus::PublishError) -> NodeError {
    move |source| NodeError::Publish { message, source }
}

fn pacer_period(dt_s: f64, factor: f64) -> Result<Duration, OutOfRange> {
    let dt = limits::DT_S.check("dt_s", dt_s)?;
    let factor = limits::REALTIME_FACTOR.check("realtime_factor", factor)?;
    Ok(Duration::from_secs_f64(dt / factor).max(Duration::from_nanos(1)))
}

/// A period of the configuration, validated when it was read ([`NodeConfig::validate`]):
/// saturates at a day rather than panicking if a caller skipped the validation.
fn period(s: f64) -> Duration {
    limits::TIMEOUT_S.seconds("", s).unwrap_or(Duration::from_secs_f64(limits::DAY_S))
}

/// Runs a node until `stop` is set, its step or wall-time limit, or an error. For embedding
/// (tests, the in-process transport, the launcher); [`crate::run`] adds signal handling.
pub fn run_until(config: NodeConfig, stop: &AtomicBool) -> Result<Summary, NodeError> {
    config.validate()?;
    let session = Session::new(&config.session).map_err(|source| NodeError::Session { name: config.session.clone(), source })?;
    let transport = config.bus.transport_config();
    let bus = bus::connect(&transport, &session, &config.name)
        .map_err(|source| NodeError::Connect { process: config.name.clone(), source: Box::new(source) })?;
    let mut node = Node::build(config, &bus, &session)?;
    let reason = if node.engine.trim_point().condition.is_some() { TrimReason::Startup } else { TrimReason::GivenState };
    node.publish_trim(reason, None, 0.0)?;
    node.publish_state()?;
    if node.engine.aircraft().actuator_mode == ActuatorMode::Internal {
        node.publish_status()?;
    }
    node.next_announce = node.now() + period(node.cfg.announce_s);
    let result = node.run(stop);
    let final_health = node.health_message(match &result {
        Ok(_) => ProcessState::Stopping,
        Err(_) => ProcessState::Error,
    });
    // Best effort: the bus may be what failed.
    let _ = node.ports.health.publish(&final_health);
    if bus.transport() == vtol_bus::TransportKind::Zenoh {
        // zenoh drops what its transmission queue still holds when the session closes: a
        // subscriber that lags (on a loaded core) would lose the last states. Linger.
        std::thread::sleep(ZENOH_LINGER);
    }
    let reason = result?;
    Ok(Summary {
        transport: bus.transport().to_string(),
        stop: reason,
        steps: node.engine.steps_done(),
        sim_time_s: node.engine.time_s(),
        wall_s: node.now().as_secs_f64(),
        states_published: node.states_published,
        published: node.published(),
        state_digest: node.state_digest.value(),
        commands_received: node.gate.received,
        commands_accepted: node.gate.accepted,
        rejected: RejectReason::ALL
            .iter()
            .map(|&r| (r.name(), node.gate.rejected.get(r) + node.control_rejected.get(r)))
            .filter(|(_, n)| *n > 0)
            .collect(),
        failsafe_entries: node.gate.failsafe_entries,
        resyncs: node.gate.resyncs,
        controls_accepted: node.control_accepted,
        controls_for_actuators: node.controls_for_actuators,
        controls_for_fcs: node.controls_for_fcs,
        acks: node.acks,
        overruns: node.pacer.counters.overruns,
        skipped: node.pacer.counters.skipped,
        stalls: node.pacer.counters.stalls,
        lateness_p50_s: node.hist.quantile(0.5).as_secs_f64(),
        lateness_p99_s: node.hist.quantile(0.99).as_secs_f64(),
        lateness_max_s: node.hist.max().as_secs_f64(),
        step_duration_max_s: node.step_duration_max.as_secs_f64(),
        command_age_p50_s: node.command_age.quantile(0.5).as_secs_f64(),
        command_age_p99_s: node.command_age.quantile(0.99).as_secs_f64(),
        command_age_max_s: node.command_age.max().as_secs_f64(),
        final_position_ned: node.engine.outputs.rigid.position_ned.to_array(),
        peak_gear_load_n: node.engine.outputs.peak_gear_load_n,
    })
}
