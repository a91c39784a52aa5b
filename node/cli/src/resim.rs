//! `vtol resim FILE`: re-simulates a recorded session and compares the recomputed
//! `AircraftState` stream with the recorded one (issue 6, "Replay").
//!
//! What it does, step by step, exactly as the node (`vtol_node::node`) does it:
//! - the aircraft: the text the recorder stored (metadata `session.aircraft_text`, the
//!   recorded `--set` overrides `session.aircraft_set`), or `--aircraft PATH` instead; `--set`
//!   adds overrides after the recorded ones (a deliberately perturbed aircraft);
//! - `Engine::new` with the session's `[initial]` trim condition (the `--airspeed`,
//!   `--climb-rate`, `--altitude` that `vtol run` gives the node) and `dt_s`, actuators
//!   external (a session runs them in the actuators bridge; `--actuators internal` for a
//!   node that ran them itself);
//! - for each step k: the recorded state k is compared; then the SimControl requests the
//!   node acknowledged as done with `effective_step = k` (its acks on `control/ack`, matched
//!   to the requests on `control/sim` by publisher id and sequence) are applied (reset with
//!   heading, wind, and failures with internal actuators); a reset re-publishes state k,
//!   which is compared too; then `engine.step(command)` with the recorded `EffectorCommand`
//!   of step k (the last one recorded before state k+1, checked like the node's gate does:
//!   a command the node would reject is not used). A step without any usable command was a
//!   failsafe step: the session's `[node] failsafe` value is used and the step is counted.
//! - Comparison: every `f64` of the state, bit for bit, and the absolute deviation per field.
//!
//! Verdict: a lockstep recording must reproduce bit for bit (same build, same platform:
//! DESIGN.md "Pacing"); with `--tolerance X` the largest absolute deviation of every field
//! must be at most X instead. A recording made under realtime or free pacing is only
//! reported (its commands met the state at wall-clock-dependent steps), unless `--tolerance`
//! is given. A failing verdict exits non-zero, naming the first diverging step and field.

use std::path::{Path, PathBuf};

use anyhow::{anyhow, bail, Context, Result};
use serde::Serialize;
use vtol_bridges::session::Session;
use vtol_dynamics::dynamics::Environment;
use vtol_dynamics::model::ActuatorMode;
use vtol_dynamics::state::RigidBody;
use vtol_dynamics::trim::FlightCondition;
use vtol_messages::{AircraftState, EffectorCommand, Message, MessageKind, SimCommand, SimControl, TrimPoint};
use vtol_node::engine::{idle_values, load_aircraft, EffectorHealth, Engine, Initial};
use vtol_node::gate::{check_command, Expect};
use vtol_node::node::{initial_of, state_message};
use vtol_node::NodeConfig;

use crate::recorded::Recording;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The MCAP recording (made by the recorder bridge of a session).
    pub file: PathBuf,
    /// Aircraft file instead of the one stored in the recording.
    #[arg(long)]
    pub aircraft: Option<PathBuf>,
    /// Parameter override of the aircraft, PATH=VALUE (repeatable; after the recorded ones).
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub set: Vec<String>,
    /// Pass when every field deviates by at most this (absolute, SI) instead of bit for bit;
    /// also gives a verdict for realtime/free recordings.
    #[arg(long)]
    pub tolerance: Option<f64>,
    /// Actuators of the recorded node: external (a session's node) or internal.
    #[arg(long, default_value = "external")]
    pub actuators: String,
    /// Print the report as JSON.
    #[arg(long)]
    pub json: bool,
}

/// Accessor of one field of the state: name and its values.
type FieldFn = fn(&AircraftState) -> &[f64];

/// Every `f64` field of `AircraftState`, in declaration order.
const FIELDS: [(&str, FieldFn); 14] = [
    ("position_ned", |s| &s.position_ned),
    ("velocity_ned", |s| &s.velocity_ned),
    ("velocity_body", |s| &s.velocity_body),
    ("quaternion", |s| &s.quaternion),
    ("euler", |s| &s.euler),
    ("body_rates", |s| &s.body_rates),
    ("acceleration_ned", |s| &s.acceleration_ned),
    ("angular_acceleration_body", |s| &s.angular_acceleration_body),
    ("specific_force_body", |s| &s.specific_force_body),
    ("wind_ned", |s| &s.wind_ned),
    ("airspeed", |s| std::slice::from_ref(&s.airspeed)),
    ("alpha", |s| std::slice::from_ref(&s.alpha)),
    ("beta", |s| std::slice::from_ref(&s.beta)),
    ("altitude", |s| std::slice::from_ref(&s.altitude)),
];

fn component(field: &str, n: usize, i: usize) -> String {
    if n == 1 {
        field.to_string()
    } else {
        format!("{field}[{i}]")
    }
}

/// Largest deviation of one field over the run.
#[derive(Clone, Debug, Serialize)]
pub struct FieldDeviation {
    /// Field name (`position_ned`).
    pub field: String,
    /// Largest absolute deviation over its components and the steps, SI.
    pub max_abs: f64,
    /// Component and step where it occurred.
    pub worst_component: String,
    /// Step of it.
    pub worst_step: u64,
    /// Steps where some component differs in its bits.
    pub steps_differing: u64,
}

/// A point of divergence.
#[derive(Clone, Debug, Serialize)]
pub struct Divergence {
    /// Step.
    pub step: u64,
    /// Field component (`position_ned[2]`).
    pub field: String,
    /// Recorded value.
    pub recorded: f64,
    /// Recomputed value.
    pub recomputed: f64,
}

/// What `vtol resim` found.
#[derive(Clone, Debug, Serialize)]
pub struct ResimReport {
    pub file: String,
    pub aircraft: String,
    pub overrides: Vec<String>,
    pub pacing: String,
    pub recorded_version: String,
    pub dt_s: f64,
    pub steps: u64,
    pub states_compared: u64,
    pub commands_applied: u64,
    pub commands_rejected: u64,
    pub failsafe_steps: u64,
    pub controls_applied: Vec<String>,
    pub aircraft_hash_recorded: String,
    pub aircraft_hash_resim: String,
    pub bit_identical: bool,
    pub first_difference: Option<Divergence>,
    pub tolerance: Option<f64>,
    pub first_exceeding: Option<Divergence>,
    pub fields: Vec<FieldDeviation>,
    /// Whether the verdict applies (lockstep, or a tolerance given).
    pub checked: bool,
    pub pass: bool,
    pub notes: Vec<String>,
}

impl std::fmt::Display for ResimReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(f, "{}: {} pacing, dt {} s, recorded by version {}", self.file, self.pacing, self.dt_s, self.recorded_version)?;
        let set = if self.overrides.is_empty() { String::new() } else { format!(" --set {}", self.overrides.join(" --set ")) };
        writeln!(f, "aircraft: {}{set} (hash {}, recorded {})", self.aircraft, self.aircraft_hash_resim, self.aircraft_hash_recorded)?;
        writeln!(
            f,
            "steps: {} re-simulated, {} states compared, {} commands applied ({} rejected as the node would), {} failsafe steps",
            self.steps, self.states_compared, self.commands_applied, self.commands_rejected, self.failsafe_steps
        )?;
        for c in &self.controls_applied {
            writeln!(f, "control: {c}")?;
        }
        for n in &self.notes {
            writeln!(f, "note: {n}")?;
        }
        writeln!(f, "{:<28} {:>14} {:>30} {:>8} {:>10}", "field", "max |dev|", "worst at", "step", "steps !=")?;
        for d in &self.fields {
            writeln!(f, "{:<28} {:>14.6e} {:>30} {:>8} {:>10}", d.field, d.max_abs, d.worst_component, d.worst_step, d.steps_differing)?;
        }
        match &self.first_difference {
            None => writeln!(f, "bit-identical: yes ({} states)", self.states_compared)?,
            Some(d) => writeln!(
                f,
                "bit-identical: no, first difference at step {} in {} (recorded {:e}, recomputed {:e})",
                d.step, d.field, d.recorded, d.recomputed
            )?,
        }
        if let Some(t) = self.tolerance {
            match &self.first_exceeding {
                None => writeln!(f, "within tolerance {t:e}: yes")?,
                Some(d) => writeln!(
                    f,
                    "within tolerance {t:e}: no, first exceeded at step {} in {} (recorded {:e}, recomputed {:e})",
                    d.step, d.field, d.recorded, d.recomputed
                )?,
            }
        }
        let verdict = match (self.checked, self.pass) {
            (false, _) => "not checked (not a lockstep recording and no --tolerance)",
            (true, true) => "reproduces",
            (true, false) => "DOES NOT REPRODUCE",
        };
        write!(f, "verdict: {verdict}")
    }
}

/// Accumulates the comparison.
struct Compare {
    tolerance: Option<f64>,
    fields: Vec<FieldDeviation>,
    first_difference: Option<Divergence>,
    first_exceeding: Option<Divergence>,
    compared: u64,
}

impl Compare {
    fn new(tolerance: Option<f64>) -> Self {
        let fields = FIELDS
            .iter()
            .map(|(name, _)| FieldDeviation {
                field: name.to_string(),
                max_abs: 0.0,
                worst_component: String::new(),
                worst_step: 0,
                steps_differing: 0,
            })
            .collect();
        Compare { tolerance, fields, first_difference: None, first_exceeding: None, compared: 0 }
    }

    fn compare(&mut self, step: u64, recorded: &AircraftState, recomputed: &AircraftState) {
        self.compared += 1;
        for ((name, get), dev) in FIELDS.iter().zip(self.fields.iter_mut()) {
            let (a, b) = (get(recorded), get(recomputed));
            let mut differs = false;
            for (i, (&r, &c)) in a.iter().zip(b).enumerate() {
                if r.to_bits() == c.to_bits() {
                    continue;
                }
                differs = true;
                let d = (r - c).abs();
                // NaN on one side only is an infinite deviation.
                let d = if d.is_nan() { f64::INFINITY } else { d };
                let at = || Divergence { step, field: component(name, a.len(), i), recorded: r, recomputed: c };
                if self.first_difference.is_none() {
                    self.first_difference = Some(at());
                }
                if d > dev.max_abs {
                    dev.max_abs = d;
                    dev.worst_component = component(name, a.len(), i);
                    dev.worst_step = step;
                }
                if let Some(t) = self.tolerance {
                    if d > t && self.first_exceeding.is_none() {
                        self.first_exceeding = Some(at());
                    }
                }
            }
            if differs {
                dev.steps_differing += 1;
            }
        }
    }
}

fn decode<M: Message>(data: &[u8], what: &str) -> Result<M> {
    M::decode_cdr(data).map_err(|e| anyhow!("recorded {what} does not decode: {e}"))
}

/// A request the node acknowledged as done, and the step it took effect.
struct Applied {
    step: u64,
    request: SimControl,
}

/// Re-simulates `rec`; `file` names it in the report.
pub fn resimulate(rec: &Recording, file: &str, args: &Args) -> Result<ResimReport> {
    let meta = |k: &str| rec.session_meta(k).ok_or_else(|| anyhow!("{file}: no `session` metadata entry `{k}` (not a recording of the recorder bridge?)"));
    let session_text = meta("session_text")?;
    let session_file = meta("session_file")?;
    let session = Session::parse(session_text, Path::new(session_file)).with_context(|| format!("{file}: the recorded session file"))?;
    let f = &session.file;
    let pacing = rec.session_meta("pacing").unwrap_or(f.pacing.name()).to_string();

    // The aircraft: recorded text and overrides, or the given file; then --set.
    let (aircraft_name, aircraft_text, mut overrides) = match &args.aircraft {
        Some(p) => {
            let t = std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()))?;
            (p.display().to_string(), t, Vec::new())
        }
        None => {
            let name = format!("{} (stored in the recording)", meta("aircraft_file")?);
            let set: Vec<String> = meta("aircraft_set")?.split_whitespace().map(String::from).collect();
            (name, meta("aircraft_text")?.to_string(), set)
        }
    };
    overrides.extend(args.set.iter().cloned());
    let mode = match args.actuators.as_str() {
        "external" => ActuatorMode::External,
        "internal" => ActuatorMode::Internal,
        other => bail!("--actuators: unknown `{other}` (external or internal)"),
    };
    let (loaded, ac) = load_aircraft(&aircraft_text, &aircraft_name, &overrides, mode)?;

    // The trim condition exactly as `vtol run` hands it to the node.
    let mut cfg = NodeConfig::default();
    cfg.initial.airspeed_m_s = f.initial.airspeed_m_s;
    cfg.initial.climb_rate_m_s = f.initial.climb_rate_m_s;
    cfg.initial.altitude_m = f.initial.altitude_m;
    let initial = initial_of(&cfg);
    let mut engine = Engine::new(ac, Environment::default(), f.dt_s, &initial)?;

    // The recorded streams.
    let mut states: std::collections::BTreeMap<u64, Vec<AircraftState>> = Default::default();
    let mut commands: std::collections::BTreeMap<u64, Vec<EffectorCommand>> = Default::default();
    let mut requests: Vec<SimControl> = Vec::new();
    let mut acks: Vec<SimControl> = Vec::new();
    let mut trim: Option<TrimPoint> = None;
    for m in &rec.messages {
        let ch = rec.channel(m);
        match ch.kind {
            MessageKind::AircraftState => {
                let s: AircraftState = decode(&m.data, &ch.topic)?;
                states.entry(s.header.step).or_default().push(s);
            }
            MessageKind::EffectorCommand => {
                let c: EffectorCommand = decode(&m.data, &ch.topic)?;
                // The node steps from k with the first valid command of step k it gets (a
                // later one is late). Log-time order is not enough: the recorder may drain
                // state k+1 before the command of step k that caused it.
                commands.entry(c.header.step).or_default().push(c);
            }
            MessageKind::SimControl => {
                let c: SimControl = decode(&m.data, &ch.topic)?;
                if ch.suffix == vtol_messages::topics::SIM_CONTROL_ACK {
                    acks.push(c);
                } else if ch.suffix == vtol_messages::topics::SIM_CONTROL {
                    requests.push(c);
                }
            }
            MessageKind::TrimPoint if trim.is_none() => trim = Some(decode(&m.data, &ch.topic)?),
            _ => {}
        }
    }
    let Some((&first_step, first)) = states.iter().next() else {
        bail!("{file}: no AircraftState recorded");
    };
    let mut notes = Vec::new();
    // Failsafe `trim` uses the trim of the session's initial condition, wherever we start.
    let trim_effectors = engine.trim_point.effectors.clone();
    let mut skip_first = false;
    if first_step != 0 {
        // The recorder joined late: start from the first recorded state, whose rigid-body
        // values are the node's state vector bit for bit (nothing else is in it when the
        // aircraft has no element states), with the command of the step before it applied.
        if engine.ac.n_states() != engine.ac.n_actuator_states() + vtol_dynamics::state::RIGID_STATES {
            bail!(
                "{file}: the first recorded state is of step {first_step} and the aircraft has element states (dynamic inflow) that AircraftState does not carry: start the recorder before the node"
            );
        }
        let s = &first[0];
        let q = s.quaternion;
        let rigid = RigidBody {
            position_ned: s.position_ned.into(),
            velocity_body: s.velocity_body.into(),
            attitude: glam::DQuat::from_xyzw(q[1], q[2], q[3], q[0]),
            rates_body: s.body_rates.into(),
        };
        let n = engine.ac.n_effectors();
        let before = commands.get(&(first_step - 1)).and_then(|v| v.first()).map(|c| c.value[..n].to_vec());
        notes.push(format!(
            "the recording starts at step {first_step} (the recorder joined late): started from that recorded state{}",
            if before.is_some() { "" } else { " with the trim effectors (no command of the step before)" }
        ));
        // Without it, the derived fields of that first state (accelerations) cannot match.
        skip_first = before.is_none();
        let effectors = before.unwrap_or_else(|| trim_effectors.clone());
        engine.reset(&Initial::State { rigid, effectors })?;
        engine.env.wind_ned = s.wind_ned.into();
        engine.refresh();
        engine.step = first_step;
    }
    let node_id = first[0].header.publisher_id;
    let expect = Expect { session_id: first[0].header.session_id, aircraft_hash: first[0].header.aircraft_hash };
    let last_step = *states.keys().next_back().unwrap_or(&0);

    // The node's acknowledged (done) requests, by effective step.
    let mut applied: Vec<Applied> = acks
        .iter()
        .filter(|a| a.header.publisher_id == node_id && a.command() == Some(SimCommand::Acknowledge) && a.ack_result == 0)
        .filter_map(|a| {
            requests
                .iter()
                .find(|r| r.header.publisher_id == a.ack_publisher_id && r.header.sequence == a.ack_sequence)
                .map(|r| Applied { step: a.effective_step, request: *r })
        })
        .collect();
    applied.sort_by_key(|a| a.step);

    if let Some(v) = rec.session_meta("version") {
        if v != env!("CARGO_PKG_VERSION") {
            notes.push(format!("recorded by version {v}, re-simulated by {}", env!("CARGO_PKG_VERSION")));
        }
    }
    if let Some(why) = &rec.truncated {
        notes.push(format!("the file is truncated ({why}): compared up to its last complete chunk"));
    }
    let hash_resim = format!("{:016x}", loaded.hash.short());
    let hash_recorded = format!("{:016x}", expect.aircraft_hash);
    if hash_resim != hash_recorded {
        notes.push("the aircraft differs from the recorded one (hash)".into());
    }
    if let Some(t) = &trim {
        let n = trim_effectors.len().min(t.effector_value.len());
        if trim_effectors[..n].iter().zip(&t.effector_value[..n]).any(|(a, b)| a.to_bits() != b.to_bits()) {
            notes.push("the recomputed trim effectors differ from the recorded TrimPoint".into());
        }
    }

    let min: Vec<f64> = engine.ac.effectors.iter().map(|e| e.min).collect();
    let max: Vec<f64> = engine.ac.effectors.iter().map(|e| e.max).collect();
    let n_eff = engine.ac.n_effectors();
    let mut cmp = Compare::new(args.tolerance);
    let mut controls_applied = Vec::new();
    let mut held: Vec<f64> = engine.achieved().to_vec();
    let (mut applied_n, mut rejected_n, mut failsafe_n) = (0u64, 0u64, 0u64);
    let mut next_control = 0;
    let mut diverged = None;
    for k in first_step..=last_step {
        let recorded = states.get(&k);
        if let Some(s) = recorded.and_then(|v| v.first()).filter(|_| !(skip_first && k == first_step)) {
            cmp.compare(k, s, &state_message(&engine));
        }
        let mut reset = false;
        while next_control < applied.len() && applied[next_control].step <= k {
            let a = &applied[next_control];
            next_control += 1;
            if let Some(what) = apply_control(&mut engine, &a.request, mode)? {
                if a.request.command() == Some(SimCommand::Reset) {
                    reset = true;
                    held.copy_from_slice(&engine.trim_point.effectors);
                }
                controls_applied.push(format!("step {k}: {what}"));
            }
        }
        // A reset re-publishes state k.
        if let (true, Some(v)) = (reset, recorded) {
            if v.len() > 1 {
                cmp.compare(k, &v[v.len() - 1], &state_message(&engine));
            }
        }
        if k == last_step {
            break;
        }
        let mut command = None;
        for c in commands.get(&k).map(Vec::as_slice).unwrap_or_default() {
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
                match f.node.failsafe.as_str() {
                    "hold" => {}
                    "idle" => held = idle_values(&engine.ac),
                    _ => held.copy_from_slice(&trim_effectors),
                }
            }
        }
        if let Err(e) = engine.step(&held) {
            diverged = Some(format!("the re-simulation diverged at step {}: {e}", k + 1));
            break;
        }
    }
    if failsafe_n > 0 {
        notes.push(format!("{failsafe_n} steps had no usable recorded command: failsafe `{}` applied", f.node.failsafe));
    }
    if let Some(d) = diverged {
        notes.push(d);
    }
    let lockstep = pacing == "lockstep";
    let checked = lockstep || args.tolerance.is_some();
    let pass = match args.tolerance {
        Some(_) => cmp.first_exceeding.is_none(),
        None => cmp.first_difference.is_none(),
    } && notes.iter().all(|n| !n.starts_with("the re-simulation diverged"));
    Ok(ResimReport {
        file: file.to_string(),
        aircraft: aircraft_name,
        overrides,
        pacing,
        recorded_version: rec.session_meta("version").unwrap_or("?").to_string(),
        dt_s: f.dt_s,
        steps: engine.step - first_step,
        states_compared: cmp.compared,
        commands_applied: applied_n,
        commands_rejected: rejected_n,
        failsafe_steps: failsafe_n,
        controls_applied,
        aircraft_hash_recorded: hash_recorded,
        aircraft_hash_resim: hash_resim,
        bit_identical: cmp.first_difference.is_none(),
        first_difference: cmp.first_difference,
        tolerance: args.tolerance,
        first_exceeding: cmp.first_exceeding,
        fields: cmp.fields,
        checked,
        pass,
        notes,
    })
}

/// Applies an acknowledged request as the node's `apply_action` does; returns what it did
/// (`None`: nothing that changes the physics, e.g. pause or pacing).
fn apply_control(engine: &mut Engine, c: &SimControl, mode: ActuatorMode) -> Result<Option<String>> {
    Ok(match c.command() {
        Some(SimCommand::Reset) => {
            let mut fc = FlightCondition::level(c.airspeed);
            fc.climb_angle_rad = c.flight_path_angle;
            fc.altitude_m = c.altitude;
            engine.reset(&Initial::Trim(fc))?;
            if c.heading != 0.0 {
                engine.rotate_heading(c.heading);
            }
            Some(format!("reset to {} m/s at {} m, heading {} rad", c.airspeed, c.altitude, c.heading))
        }
        Some(SimCommand::SetWind) => {
            engine.env.wind_ned = c.wind_ned.into();
            engine.refresh();
            Some(format!("wind {:?} m/s", c.wind_ned))
        }
        Some(cmd @ (SimCommand::InjectFailure | SimCommand::ClearFailure)) if mode == ActuatorMode::Internal => {
            let i = c.effector_index as usize;
            let (h, v) = if cmd == SimCommand::ClearFailure {
                (EffectorHealth::Healthy, None)
            } else if c.failure == vtol_messages::EffectorHealth::Stuck.code() as u32 {
                (EffectorHealth::Stuck, Some(c.failure_value))
            } else {
                (EffectorHealth::Failed, Some(c.failure_value))
            };
            engine.set_health(i, h, v)?;
            Some(format!("effector {i} {h:?}"))
        }
        _ => None,
    })
}

pub fn run(args: &Args) -> Result<()> {
    let rec = Recording::load(&args.file)?;
    let report = resimulate(&rec, &args.file.display().to_string(), args)?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        println!("{report}");
    }
    if report.checked && !report.pass {
        let d = report.first_exceeding.as_ref().filter(|_| report.tolerance.is_some()).or(report.first_difference.as_ref());
        match d {
            Some(d) => bail!(
                "{} does not reproduce: first divergence at step {} in {} (recorded {:e}, recomputed {:e})",
                report.file,
                d.step,
                d.field,
                d.recorded,
                d.recomputed
            ),
            None => bail!("{} does not reproduce: {}", report.file, report.notes.join("; ")),
        }
    }
    Ok(())
}
