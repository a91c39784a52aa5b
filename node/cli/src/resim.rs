//! `vtol resim FILE`: re-simulates a recorded session with the node's own engine and rules
//! (`vtol_node::resim`) and compares.
//!
//! - **Verification** (no `--set`): the recomputed `AircraftState` stream against the
//!   recorded one. A lockstep recording must reproduce bit for bit (same build, same
//!   platform: DESIGN.md "Pacing"); with `--tolerance X` every field's largest absolute
//!   deviation must be at most X instead. A realtime or free recording is only reported
//!   (its commands met the state at wall-clock-dependent steps), unless `--tolerance` is
//!   given. A failing verdict exits non-zero, naming the first diverging step and field.
//! - **What-if** (`--set PATH=VALUE ...`): the recorded commands flown by the perturbed
//!   aircraft against the baseline re-simulation (the recorded aircraft, or `--aircraft`):
//!   the first step where they differ, the largest deviation per state group and the
//!   difference of the final state. It exits 0: a difference is the answer, not a failure.
//!
//! The aircraft is the text the recorder stored (metadata `session.aircraft_text`, the
//! recorded overrides `session.aircraft_set`), or `--aircraft PATH`; the trim condition and
//! dt are the recorded session file's, as `vtol run` hands them to the node.

use std::path::{Path, PathBuf};

use anyhow::{anyhow, bail, Context, Result};
use serde::Serialize;
use vtol_bridges::recorder::reader::Recording;
use vtol_dynamics::model::ActuatorMode;
use vtol_node::config::InitialCondition;
use vtol_node::gate::Failsafe;
use vtol_node::resim::{resimulate, Comparison, RecordedMessage, Run, Setup, Streams};
use vtol_node::session::Session;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The MCAP recording (made by the recorder bridge of a session).
    pub file: PathBuf,
    /// Aircraft file instead of the one stored in the recording.
    #[arg(long)]
    pub aircraft: Option<PathBuf>,
    /// What-if: parameter override of the aircraft, PATH=VALUE (repeatable; after the
    /// recorded ones); compared with the baseline re-simulation, exit 0.
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub set: Vec<String>,
    /// Verification: pass when every field deviates by at most this (absolute, SI) instead
    /// of bit for bit, also for realtime/free recordings. What-if: report the first step
    /// beyond it.
    #[arg(long)]
    pub tolerance: Option<f64>,
    /// Actuators of the recorded node: external (a session's node) or internal.
    #[arg(long, default_value = "external")]
    pub actuators: String,
    /// Print the report as JSON.
    #[arg(long)]
    pub json: bool,
}

/// What `vtol resim` found.
#[derive(Serialize)]
struct Report<'a> {
    file: String,
    /// `verification` or `what-if`.
    mode: &'static str,
    aircraft: String,
    overrides: Vec<String>,
    set: &'a [String],
    pacing: String,
    recorded_version: String,
    dt_s: f64,
    #[serde(flatten)]
    run: &'a Run,
    states_compared: u64,
    bit_identical: bool,
    #[serde(flatten)]
    comparison: &'a Comparison,
    /// What-if: whether the baseline re-simulation reproduces the recording bit for bit.
    baseline_reproduces: Option<bool>,
    /// Verification: whether the verdict applies (lockstep, or a tolerance given).
    checked: bool,
    pass: bool,
}

impl std::fmt::Display for Report<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let r = self.run;
        writeln!(f, "{}: {} pacing, dt {} s, recorded by version {}", self.file, self.pacing, self.dt_s, self.recorded_version)?;
        let set = |v: &[String]| if v.is_empty() { String::new() } else { format!(" --set {}", v.join(" --set ")) };
        writeln!(
            f,
            "aircraft: {}{} (hash {}, recorded {})",
            self.aircraft,
            set(&self.overrides),
            r.aircraft_hash_resim,
            r.aircraft_hash_recorded
        )?;
        writeln!(
            f,
            "steps: {} re-simulated, {} states compared, {} commands applied ({} rejected as the node would), {} failsafe steps",
            r.steps, self.states_compared, r.commands_applied, r.commands_rejected, r.failsafe_steps
        )?;
        for c in &r.controls_applied {
            writeln!(f, "control: {c}")?;
        }
        for n in r.notes.iter().chain(&r.diverged) {
            writeln!(f, "note: {n}")?;
        }
        let c = self.comparison;
        let what_if = self.baseline_reproduces.is_some();
        if let Some(b) = self.baseline_reproduces {
            let base = if b { "reproduces the recording bit for bit" } else { "does not reproduce the recording bit for bit" };
            writeln!(f, "what-if:{} against the baseline re-simulation, which {base}", set(self.set))?;
        }
        let fin = c.final_step.map_or(String::new(), |s| format!("final |dev| (step {s})"));
        writeln!(f, "{:<28} {:>14} {:>30} {:>8} {:>10} {:>22}", "field", "max |dev|", "worst at", "step", "steps !=", fin)?;
        for d in &c.fields {
            writeln!(
                f,
                "{:<28} {:>14.6e} {:>30} {:>8} {:>10} {:>22.6e}",
                d.field, d.max_abs, d.worst_component, d.worst_step, d.steps_differing, d.final_abs
            )?;
        }
        let (a, b) = if what_if { ("baseline", "what-if") } else { ("recorded", "recomputed") };
        match (&c.first_difference, what_if) {
            (None, false) => writeln!(f, "bit-identical: yes ({} states)", c.compared)?,
            (None, true) => writeln!(f, "first divergence: none, the runs are bit-identical ({} states)", c.compared)?,
            (Some(d), false) => writeln!(
                f,
                "bit-identical: no, first difference at step {} in {} ({a} {:e}, {b} {:e})",
                d.step, d.field, d.recorded, d.recomputed
            )?,
            (Some(d), true) => {
                writeln!(f, "first divergence: step {} in {} ({a} {:e}, {b} {:e})", d.step, d.field, d.recorded, d.recomputed)?
            }
        }
        if let Some(t) = c.tolerance {
            match &c.first_exceeding {
                None => writeln!(f, "within tolerance {t:e}: yes")?,
                Some(d) => writeln!(
                    f,
                    "within tolerance {t:e}: no, first exceeded at step {} in {} ({a} {:e}, {b} {:e})",
                    d.step, d.field, d.recorded, d.recomputed
                )?,
            }
        }
        let verdict = match (what_if, self.checked, self.pass) {
            (true, _, _) => "what-if reported (no verdict)",
            (false, false, _) => "not checked (not a lockstep recording and no --tolerance)",
            (false, true, true) => "reproduces",
            (false, true, false) => "DOES NOT REPRODUCE",
        };
        write!(f, "verdict: {verdict}")
    }
}

/// The recorded messages the re-simulation uses, decoded.
fn streams(rec: &Recording) -> Result<Streams> {
    let decoded = rec.messages.iter().filter_map(|m| {
        let c = rec.channel(m);
        RecordedMessage::decode(&c.suffix, c.kind, &m.data).transpose()
    });
    Ok(decoded.collect::<Result<Streams, _>>()?)
}

pub fn run(args: &Args) -> Result<()> {
    let rec = Recording::load(&args.file)?;
    let file = args.file.display().to_string();
    let meta = |k: &str| {
        rec.session_meta(k).ok_or_else(|| anyhow!("{file}: no `session` metadata entry `{k}` (not a recording of the recorder bridge?)"))
    };
    let session = Session::parse(meta("session_text")?, Path::new(meta("session_file")?))
        .with_context(|| format!("{file}: the recorded session file"))?;
    let sf = &session.file;
    let pacing = rec.session_meta("pacing").unwrap_or(sf.pacing.name()).to_string();

    let (aircraft_name, aircraft_text, overrides) = match &args.aircraft {
        Some(p) => (p.display().to_string(), std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()))?, Vec::new()),
        None => {
            let set = meta("aircraft_set")?.split_whitespace().map(String::from).collect();
            (format!("{} (stored in the recording)", meta("aircraft_file")?), meta("aircraft_text")?.to_string(), set)
        }
    };
    let actuators = match args.actuators.as_str() {
        "external" => ActuatorMode::External,
        "internal" => ActuatorMode::Internal,
        other => bail!("--actuators: unknown `{other}` (external or internal)"),
    };
    let initial = InitialCondition {
        airspeed_m_s: sf.initial.airspeed_m_s,
        climb_rate_m_s: sf.initial.climb_rate_m_s,
        altitude_m: sf.initial.altitude_m,
        ..Default::default()
    };
    let failsafe: Failsafe = sf.node.failsafe;
    let setup = Setup { aircraft_text, aircraft_name: aircraft_name.clone(), overrides, actuators, initial, dt_s: sf.dt_s, failsafe };
    let streams = streams(&rec).with_context(|| file.clone())?;
    let mut baseline = resimulate(&setup, &streams).with_context(|| format!("{file}: re-simulation"))?;

    let mut what_if = if args.set.is_empty() {
        None
    } else {
        let mut s = setup.clone();
        s.overrides.extend(args.set.iter().cloned());
        Some(resimulate(&s, &streams).with_context(|| format!("{file}: what-if re-simulation"))?)
    };
    let mut file_notes = Vec::new();
    if let Some(v) = rec.session_meta("version").filter(|v| *v != env!("CARGO_PKG_VERSION")) {
        file_notes.push(format!("recorded by version {v}, re-simulated by {}", env!("CARGO_PKG_VERSION")));
    }
    if let Some(why) = &rec.truncated {
        file_notes.push(format!("the file is truncated ({why}): compared up to its last complete chunk"));
    }
    for r in std::iter::once(&mut baseline).chain(what_if.as_mut()) {
        r.notes.extend(file_notes.iter().cloned());
    }
    let verification = baseline.verify(if what_if.is_some() { None } else { args.tolerance });
    let comparison = match &what_if {
        Some(w) => baseline.against(w, args.tolerance),
        None => verification.clone(),
    };
    let checked = pacing == "lockstep" || args.tolerance.is_some();
    let report = Report {
        file: file.clone(),
        mode: if what_if.is_some() { "what-if" } else { "verification" },
        aircraft: aircraft_name,
        overrides: setup.overrides.iter().chain(&args.set).cloned().collect(),
        set: &args.set,
        pacing,
        recorded_version: rec.session_meta("version").unwrap_or("?").to_string(),
        dt_s: sf.dt_s,
        run: what_if.as_ref().unwrap_or(&baseline),
        states_compared: comparison.compared,
        bit_identical: comparison.identical(),
        comparison: &comparison,
        baseline_reproduces: what_if.as_ref().map(|_| verification.identical() && baseline.diverged.is_none()),
        checked: what_if.is_none() && checked,
        pass: comparison.within() && baseline.diverged.is_none(),
    };
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        println!("{report}");
    }
    if report.checked && !report.pass {
        match comparison.deciding() {
            Some(d) => bail!(
                "{file} does not reproduce: first divergence at step {} in {} (recorded {:e}, recomputed {:e})",
                d.step,
                d.field,
                d.recorded,
                d.recomputed
            ),
            None => bail!("{file} does not reproduce: {}", baseline.diverged.as_deref().unwrap_or("the re-simulation stopped")),
        }
    }
    Ok(())
}
