//! Re-simulation of a recorded session: the recorded effector commands and the SimControl
//! requests the node acknowledged are fed into the node's own engine, through the node's
//! own rules, and the recomputed `AircraftState` stream is compared with the recorded one
//! (DESIGN.md "What users do", 2; docs/recording.md).
//!
//! One implementation of the node's decisions: a request becomes an action through
//! [`crate::control::action_of`] and reaches the physics through
//! [`crate::control::apply_to_engine`]; a command is checked by
//! [`crate::gate::check_command`]; the failsafe command is [`crate::gate::Failsafe::values`];
//! the state message is [`crate::node::state_message`]. A change to any of them changes the
//! node and its re-simulation together.
//!
//! This crate does not read MCAP files (DESIGN.md's dependency rule: the recording reader
//! lives beside the recorder in `vtol-bridges`): the caller decodes the recorded messages
//! into [`RecordedMessage`]s and collects them into [`Streams`].
//!
//! Step by step, as the node does it: for each step k the recorded state k is compared; the
//! requests the node acknowledged as done with `effective_step = k` (its acks on
//! `control/ack`, matched to the requests on `control/sim` by publisher id and sequence) are
//! applied; a reset re-publishes state k, which is compared too; then the engine steps with
//! the first recorded command of step k that the node's gate accepts. A step without one was
//! a failsafe step: the session's failsafe command is used and the step is counted.

pub mod compare;
pub mod report;

use std::collections::BTreeMap;

use serde::Serialize;
use vtol_dynamics::dynamics::Environment;
use vtol_dynamics::model::ActuatorMode;
use vtol_dynamics::state::{RigidBody, RIGID_STATES};
use vtol_messages::{topics, AircraftState, EffectorCommand, Message, MessageKind, SimCommand, SimControl, TrimPoint};

use crate::config::InitialCondition;
use crate::config::NodeConfig;
use crate::control::{action_of, apply_to_engine, Action, Applied};
use crate::engine::{idle_values, load_aircraft, Engine, Initial};
use crate::error::NodeError;
use crate::gate::{check_command, Expect, Failsafe};
use crate::node::{initial_of, state_message};

pub use compare::{Comparison, Divergence, FieldDeviation, FIELDS};

/// Why a re-simulation could not run.
#[derive(Debug, thiserror::Error)]
pub enum ResimError {
    /// A recorded payload does not decode as its channel's type.
    #[error("recorded {topic} does not decode: {source}")]
    Decode {
        /// Topic suffix.
        topic: String,
        /// Why.
        source: vtol_messages::DecodeError,
    },
    /// The recording lacks an entry of the recorder's `session` metadata record.
    #[error("{file}: no `session` metadata entry `{key}` (not a recording of the recorder bridge?)")]
    Metadata {
        /// The recording.
        file: String,
        /// The missing entry.
        key: String,
    },
    /// The session file stored in the recording does not parse.
    #[error("{file}: the recorded session file")]
    Session {
        /// The recording.
        file: String,
        /// Why.
        #[source]
        source: Box<crate::session::SessionError>,
    },
    /// Nothing to compare.
    #[error("no AircraftState recorded")]
    NoStates,
    /// The recording starts late and the state vector cannot be rebuilt from a message.
    #[error(
        "the first recorded state is of step {0} and the aircraft has element states (dynamic inflow) that AircraftState does not carry: start the recorder before the node"
    )]
    LateStart(u64),
    /// The aircraft, the trim or the engine refused.
    #[error(transparent)]
    Node(#[from] NodeError),
}

/// One recorded message the re-simulation uses.
#[derive(Clone, Debug)]
pub enum RecordedMessage {
    /// `aircraft/state`.
    State(AircraftState),
    /// `effector/command`.
    Command(EffectorCommand),
    /// `control/sim`: a request.
    Request(SimControl),
    /// `control/ack`: an acknowledgement.
    Ack(SimControl),
    /// `aircraft/trim`.
    Trim(TrimPoint),
}

impl RecordedMessage {
    /// Decodes a recorded CDR payload of a channel (topic `suffix`, message `kind`);
    /// `Ok(None)` for a channel the re-simulation does not use.
    pub fn decode(suffix: &str, kind: MessageKind, cdr: &[u8]) -> Result<Option<Self>, ResimError> {
        fn de<M: Message>(suffix: &str, cdr: &[u8]) -> Result<M, ResimError> {
            M::decode_cdr(cdr).map_err(|source| ResimError::Decode { topic: suffix.to_string(), source })
        }
        Ok(Some(match kind {
            MessageKind::AircraftState => RecordedMessage::State(de(suffix, cdr)?),
            MessageKind::EffectorCommand => RecordedMessage::Command(de(suffix, cdr)?),
            MessageKind::TrimPoint => RecordedMessage::Trim(de(suffix, cdr)?),
            MessageKind::SimControl if suffix == topics::SIM_CONTROL_ACK => RecordedMessage::Ack(de(suffix, cdr)?),
            MessageKind::SimControl if suffix == topics::SIM_CONTROL => RecordedMessage::Request(de(suffix, cdr)?),
            _ => return Ok(None),
        }))
    }
}

/// The recorded streams, in recording (arrival) order within each.
#[derive(Clone, Debug, Default)]
pub struct Streams {
    /// States by step (a reset or a re-announcement gives a step several).
    pub states: BTreeMap<u64, Vec<AircraftState>>,
    /// Commands by the step they apply from. Log-time order is not enough: the recorder may
    /// drain state k+1 before the command of step k that caused it.
    pub commands: BTreeMap<u64, Vec<EffectorCommand>>,
    /// SimControl requests.
    pub requests: Vec<SimControl>,
    /// SimControl acknowledgements.
    pub acks: Vec<SimControl>,
    /// The first TrimPoint.
    pub trim: Option<TrimPoint>,
}

impl Streams {
    /// Adds one message.
    pub fn push(&mut self, m: RecordedMessage) {
        match m {
            RecordedMessage::State(s) => self.states.entry(s.header.step).or_default().push(s),
            RecordedMessage::Command(c) => self.commands.entry(c.header.step).or_default().push(c),
            RecordedMessage::Request(r) => self.requests.push(r),
            RecordedMessage::Ack(a) => self.acks.push(a),
            RecordedMessage::Trim(t) => {
                self.trim.get_or_insert(t);
            }
        }
    }
}

impl FromIterator<RecordedMessage> for Streams {
    fn from_iter<I: IntoIterator<Item = RecordedMessage>>(iter: I) -> Self {
        let mut s = Streams::default();
        iter.into_iter().for_each(|m| s.push(m));
        s
    }
}

/// What the node ran, as the session file gives it.
#[derive(Clone, Debug)]
pub struct Setup {
    /// Aircraft file text.
    pub aircraft_text: String,
    /// Its name in messages.
    pub aircraft_name: String,
    /// Parameter overrides `PATH=VALUE`, in order.
    pub overrides: Vec<String>,
    /// Who ran the actuators (a session: the actuators bridge, external).
    pub actuators: ActuatorMode,
    /// The trim condition the node started from.
    pub initial: InitialCondition,
    /// Step, s.
    pub dt_s: f64,
    /// The node's failsafe.
    pub failsafe: Failsafe,
    /// The model the node stepped, and the linear plant's grid.
    pub plant: crate::linear::PlantOptions,
}

impl Setup {
    /// The setup `vtol run` gave the node of a session of `file`: its initial condition,
    /// step and failsafe, with this aircraft.
    pub fn for_session(
        file: &crate::session::SessionFile,
        aircraft_text: String,
        aircraft_name: String,
        overrides: Vec<String>,
        actuators: ActuatorMode,
    ) -> Setup {
        let (initial, dt_s, failsafe) = (file.initial.condition(), file.dt_s, file.node.failsafe);
        let plant = crate::linear::PlantOptions { plant: file.node.plant, airspeeds_m_s: file.linear_airspeeds() };
        Setup { aircraft_text, aircraft_name, overrides, actuators, initial, dt_s, failsafe, plant }
    }
}

/// One state compared: the recorded one (`None` where it cannot match, the first state of a
/// late start without its command) and the recomputed one.
#[derive(Clone, Debug)]
pub struct Point {
    /// Step.
    pub step: u64,
    /// Recorded.
    pub recorded: Option<AircraftState>,
    /// Recomputed.
    pub recomputed: AircraftState,
}

/// What a re-simulation did.
#[derive(Clone, Debug, Serialize)]
pub struct Run {
    /// The states, in the node's publication order.
    #[serde(skip)]
    pub points: Vec<Point>,
    /// First step re-simulated (the recording's first state).
    pub first_step: u64,
    /// Steps integrated.
    pub steps: u64,
    /// Recorded commands applied.
    pub commands_applied: u64,
    /// Recorded commands the node's gate rejects.
    pub commands_rejected: u64,
    /// Steps without a usable command: the failsafe's command was used.
    pub failsafe_steps: u64,
    /// Acknowledged requests applied, `step k: what`.
    pub controls_applied: Vec<String>,
    /// Aircraft hash of the recorded state headers, hex.
    pub aircraft_hash_recorded: String,
    /// Aircraft hash of the aircraft re-simulated, hex.
    pub aircraft_hash_resim: String,
    /// What the reader should know.
    pub notes: Vec<String>,
    /// The engine diverged (the step and why).
    pub diverged: Option<String>,
}

impl Run {
    /// The recorded stream against this run.
    pub fn verify(&self, tolerance: Option<f64>) -> Comparison {
        let mut c = Comparison::new(tolerance);
        for p in &self.points {
            if let Some(r) = &p.recorded {
                c.add(p.step, r, &p.recomputed);
            }
        }
        c
    }

    /// This run (the baseline) against `other` (a what-if run of the same recording), state
    /// by state as far as both went.
    pub fn against(&self, other: &Run, tolerance: Option<f64>) -> Comparison {
        let mut c = Comparison::new(tolerance);
        for (a, b) in self.points.iter().zip(&other.points).take_while(|(a, b)| a.step == b.step) {
            c.add(a.step, &a.recomputed, &b.recomputed);
        }
        c
    }
}

/// What an applied action was, for the report.
fn describe(a: &Action) -> Option<String> {
    match a {
        Action::Reset { condition: c, heading_rad } => {
            Some(format!("reset to {} m/s at {} m, heading {heading_rad} rad", c.airspeed_m_s, c.altitude_m))
        }
        Action::Wind(w) => Some(format!("wind {w:?} m/s")),
        Action::Failure(i, h, _) => Some(format!("effector {i} {h:?}")),
        _ => None,
    }
}

/// Re-simulates the recorded `streams` with `setup`.
pub fn resimulate(setup: &Setup, streams: &Streams) -> Result<Run, ResimError> {
    let (loaded, ac) = load_aircraft(&setup.aircraft_text, &setup.aircraft_name, &setup.overrides, setup.actuators)?;
    let mut cfg = NodeConfig::default();
    cfg.initial = setup.initial;
    let mut engine = Engine::with_plant(ac, Environment::default(), setup.dt_s, &initial_of(&cfg), &setup.plant)?;

    let Some((&first_step, first)) = streams.states.iter().next() else {
        return Err(ResimError::NoStates);
    };
    let mut notes = Vec::new();
    // The failsafe's trim is the node's current trim point (the initial one, then a reset's).
    let mut trim = engine.trim_point().effectors.clone();
    let idle = idle_values(engine.aircraft());
    let mut skip_first = false;
    if first_step != 0 {
        // The recorder joined late: start from the first recorded state, whose rigid-body
        // values are the node's state vector bit for bit (nothing else is in it when the
        // aircraft has no element states), with the command of the step before it applied.
        if engine.aircraft().n_states() != engine.aircraft().n_actuator_states() + RIGID_STATES {
            return Err(ResimError::LateStart(first_step));
        }
        let s = &first[0];
        let q = s.quaternion;
        let rigid = RigidBody {
            position_ned: s.position_ned.into(),
            velocity_body: s.velocity_body.into(),
            attitude: glam::DQuat::from_xyzw(q[1], q[2], q[3], q[0]),
            rates_body: s.body_rates.into(),
        };
        let n = engine.aircraft().n_effectors();
        let before = streams.commands.get(&(first_step - 1)).and_then(|v| v.first()).map(|c| c.value[..n].to_vec());
        notes.push(format!(
            "the recording starts at step {first_step} (the recorder joined late): started from that recorded state{}",
            if before.is_some() { "" } else { " with the trim effectors (no command of the step before)" }
        ));
        // Without it, the derived fields of that first state (accelerations) cannot match.
        skip_first = before.is_none();
        let effectors = before.unwrap_or_else(|| trim.clone());
        engine.reset(&Initial::State { rigid, effectors })?;
        engine.set_wind_ned(s.wind_ned)?;
        engine.set_steps_done(first_step);
    }
    let node_id = first[0].header.publisher_id;
    let expect = Expect { session_id: first[0].header.session_id, aircraft_hash: first[0].header.aircraft_hash };
    let last_step = *streams.states.keys().next_back().unwrap_or(&first_step);

    // The node's acknowledged (done) requests, by effective step.
    let mut due: Vec<(u64, &SimControl)> = streams
        .acks
        .iter()
        .filter(|a| a.header.publisher_id == node_id && a.command() == Some(SimCommand::Acknowledge) && a.ack_result == 0)
        .filter_map(|a| {
            let r = streams.requests.iter().find(|r| r.header.publisher_id == a.ack_publisher_id && r.header.sequence == a.ack_sequence);
            r.map(|r| (a.effective_step, r))
        })
        .collect();
    due.sort_by_key(|d| d.0);

    let hash_resim = format!("{:016x}", loaded.hash.short());
    let hash_recorded = format!("{:016x}", expect.aircraft_hash);
    if hash_resim != hash_recorded {
        notes.push("the aircraft differs from the recorded one (hash)".into());
    }
    if let Some(t) = &streams.trim {
        let n = trim.len().min(t.effector_value.len());
        if trim[..n].iter().zip(&t.effector_value[..n]).any(|(a, b)| a.to_bits() != b.to_bits()) {
            notes.push("the recomputed trim effectors differ from the recorded TrimPoint".into());
        }
    }

    let min: Vec<f64> = engine.aircraft().effectors.iter().map(|e| e.min).collect();
    let max: Vec<f64> = engine.aircraft().effectors.iter().map(|e| e.max).collect();
    let n_eff = engine.aircraft().n_effectors();
    let mut points = Vec::with_capacity(streams.states.len() + 1);
    let mut controls_applied = Vec::new();
    let mut held: Vec<f64> = engine.achieved().to_vec();
    let (mut applied_n, mut rejected_n, mut failsafe_n) = (0u64, 0u64, 0u64);
    let mut next = 0;
    let mut diverged = None;
    for k in first_step..=last_step {
        let recorded = streams.states.get(&k);
        let first_recorded = recorded.and_then(|v| v.first()).filter(|_| !(skip_first && k == first_step));
        if recorded.is_some() {
            points.push(Point { step: k, recorded: first_recorded.copied(), recomputed: state_message(&engine) });
        }
        let mut reset = false;
        while next < due.len() && due[next].0 <= k {
            let request = due[next].1;
            next += 1;
            let applied = action_of(request, &engine.aircraft().effectors).and_then(|a| apply_to_engine(&mut engine, &a).map(|d| (a, d)));
            match applied {
                Ok((a, what)) => {
                    if let Applied::Reset { .. } = what {
                        reset = true;
                        // The gate's retrim: the held command and the failsafe's trim.
                        trim.clone_from(&engine.trim_point().effectors);
                        held.clone_from(&trim);
                    }
                    if let Some(d) = describe(&a) {
                        controls_applied.push(format!("step {k}: {d}"));
                    }
                }
                Err(r) => notes.push(format!("step {k}: a request the node acknowledged is refused here ({})", r.name())),
            }
        }
        // A reset re-publishes state k.
        if let (true, Some(v)) = (reset, recorded) {
            if v.len() > 1 {
                points.push(Point { step: k, recorded: v.last().copied(), recomputed: state_message(&engine) });
            }
        }
        if k == last_step {
            break;
        }
        let commands = streams.commands.get(&k).map(Vec::as_slice).unwrap_or_default();
        let mut command = None;
        for c in commands {
            if check_command(&expect, c, &min, &max).is_ok() {
                command = Some(c);
                break;
            }
            rejected_n += 1;
        }
        match command {
            Some(c) => {
                held.copy_from_slice(&c.value[..n_eff]);
                applied_n += 1;
            }
            None => {
                failsafe_n += 1;
                held = setup.failsafe.values(&held, &idle, &trim).to_vec();
            }
        }
        if let Err(e) = engine.step(&held) {
            diverged = Some(format!("the re-simulation diverged at step {}: {e}", k + 1));
            break;
        }
    }
    if failsafe_n > 0 {
        notes.push(format!(
            "{failsafe_n} steps had no usable recorded command: failsafe `{}` applied",
            format!("{:?}", setup.failsafe).to_lowercase()
        ));
    }
    Ok(Run {
        points,
        first_step,
        steps: engine.steps_done() - first_step,
        commands_applied: applied_n,
        commands_rejected: rejected_n,
        failsafe_steps: failsafe_n,
        controls_applied,
        aircraft_hash_recorded: hash_recorded,
        aircraft_hash_resim: hash_resim,
        notes,
        diverged,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use vtol_messages::{new_epoch, topics::publisher_id, Session, Stamper};

    const STEPS: u64 = 60;
    const WIND_STEP: u64 = 15;
    const KICK_STEP: u64 = 10;
    /// No command recorded for this step: a failsafe step.
    const LOST_STEP: u64 = 30;

    fn setup() -> Setup {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../aircraft/quadrotor.toml");
        Setup {
            aircraft_text: std::fs::read_to_string(path).unwrap(),
            aircraft_name: path.into(),
            overrides: Vec::new(),
            actuators: ActuatorMode::External,
            initial: InitialCondition { altitude_m: 50.0, ..Default::default() },
            dt_s: 1e-3,
            failsafe: Failsafe::Trim,
            plant: Default::default(),
        }
    }

    /// The streams a node leaves when it runs `setup` as the node loop does: state k, the
    /// requests due at k, the command of step k (or the failsafe's), the step.
    fn recorded(s: &Setup) -> Streams {
        let (loaded, ac) = load_aircraft(&s.aircraft_text, &s.aircraft_name, &s.overrides, s.actuators).unwrap();
        let mut cfg = NodeConfig::default();
        cfg.initial = s.initial;
        let mut engine = Engine::new(ac, Environment::default(), s.dt_s, &initial_of(&cfg)).unwrap();
        let session = Session::new("rs-resim-unit").unwrap();
        let hash = loaded.hash.short();
        let epoch = new_epoch();
        let mut node = Stamper::new(session.id(), publisher_id("node"), epoch, hash);
        let mut ack_stamper = Stamper::new(session.id(), publisher_id("node"), epoch, 0);
        let mut actuators = Stamper::new(session.id(), publisher_id("actuators"), epoch, hash);
        let mut pilot = Stamper::new(session.id(), publisher_id("pilot"), epoch, 0);
        let trim = engine.trim_point().effectors.clone();
        let mut out = Streams::default();
        let mut wind = SimControl::default();
        wind.command = SimCommand::SetWind.code();
        wind.apply_at_step = WIND_STEP;
        wind.wind_ned = [2.0, -1.0, 0.0];
        pilot.stamp(&mut wind, 0, 0.0);
        out.push(RecordedMessage::Request(wind));
        for k in 0..=STEPS {
            let mut m = state_message(&engine);
            node.stamp(&mut m, k, engine.time_s());
            out.push(RecordedMessage::State(m));
            if k == STEPS {
                break;
            }
            if k == WIND_STEP {
                let action = action_of(&wind, &engine.aircraft().effectors).unwrap();
                apply_to_engine(&mut engine, &action).unwrap();
                let mut a = SimControl::default();
                a.command = SimCommand::Acknowledge.code();
                a.ack_publisher_id = wind.header.publisher_id;
                a.ack_sequence = wind.header.sequence;
                a.effective_step = k;
                ack_stamper.stamp(&mut a, k, engine.time_s());
                out.push(RecordedMessage::Ack(a));
            }
            let mut values = trim.clone();
            if k >= KICK_STEP {
                values[0] *= 1.02;
            }
            if k == LOST_STEP {
                values.clone_from(&trim); // the failsafe's trim
            } else {
                let mut c = EffectorCommand::default();
                c.effector_count = values.len() as u32;
                c.value[..values.len()].copy_from_slice(&values);
                actuators.stamp(&mut c, k, engine.time_s());
                // A command the gate rejects (out of limits) comes first: it is not used.
                if k == KICK_STEP {
                    let mut bad = c;
                    bad.value[0] = f64::MAX;
                    out.push(RecordedMessage::Command(bad));
                }
                out.push(RecordedMessage::Command(c));
            }
            engine.step(&values).unwrap();
        }
        out
    }

    #[test]
    fn a_run_of_the_node_rules_reproduces_bit_for_bit_and_a_what_if_diverges() {
        let s = setup();
        let streams = recorded(&s);
        let run = resimulate(&s, &streams).unwrap();
        let v = run.verify(None);
        assert!(v.identical(), "{:?}", v.first_difference);
        assert_eq!(v.compared, STEPS + 1);
        assert_eq!((run.steps, run.commands_applied, run.commands_rejected, run.failsafe_steps), (STEPS, STEPS - 1, 1, 1));
        assert_eq!(run.controls_applied, vec![format!("step {WIND_STEP}: wind [2.0, -1.0, 0.0] m/s")]);
        assert!(run.notes.iter().any(|n| n.contains("failsafe `trim`")), "{:?}", run.notes);

        // Another failsafe is another command at the lost step: it diverges from there.
        let hold = Setup { failsafe: Failsafe::Hold, ..setup() };
        let d = resimulate(&hold, &streams).unwrap().verify(None);
        assert_eq!(d.first_difference.map(|d| d.step), Some(LOST_STEP + 1));

        // What-if: a heavier aircraft, against the baseline run.
        let mut heavy = setup();
        heavy.overrides.push("mass.mass_kg=1.2".into());
        let w = resimulate(&heavy, &streams).unwrap();
        assert!(w.notes.iter().any(|n| n.contains("differs from the recorded one")));
        let c = run.against(&w, None);
        assert_eq!(c.compared, STEPS + 1);
        assert!(!c.identical());
        assert!(c.fields[0].final_abs > 0.0, "the heavier aircraft ends elsewhere");
        assert!(run.against(&run, None).identical());
    }

    #[test]
    fn no_states_is_an_error() {
        assert!(matches!(resimulate(&setup(), &Streams::default()), Err(ResimError::NoStates)));
    }
}
