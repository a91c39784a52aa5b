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
use vtol_bridges::recorder::reader::Recording;
use vtol_dynamics::model::ActuatorMode;
use vtol_node::resim::report::{Recorded, Report};
use vtol_node::resim::{resimulate, RecordedMessage, Setup, Streams};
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
    let setup = Setup::for_session(sf, aircraft_text, aircraft_name.clone(), overrides, actuators);
    let streams = streams(&rec).with_context(|| file.clone())?;
    let mut baseline = resimulate(&setup, &streams).with_context(|| format!("{file}: re-simulation"))?;

    let mut what_if = if args.set.is_empty() {
        None
    } else {
        let mut s = setup.clone();
        s.overrides.extend(args.set.iter().cloned());
        Some(resimulate(&s, &streams).with_context(|| format!("{file}: what-if re-simulation"))?)
    };
    let file_notes = rec.resim_notes(env!("CARGO_PKG_VERSION"));
    for r in std::iter::once(&mut baseline).chain(what_if.as_mut()) {
        r.notes.extend(file_notes.iter().cloned());
    }
    let recorded = Recorded {
        file: file.clone(),
        aircraft: aircraft_name,
        pacing,
        recorded_version: rec.session_meta("version").unwrap_or("?").to_string(),
        dt_s: sf.dt_s,
    };
    let report = Report::new(&recorded, &setup.overrides, &args.set, &baseline, what_if.as_ref(), args.tolerance);
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        println!("{report}");
    }
    if let Some(why) = report.failure() {
        bail!(why);
    }
    Ok(())
}
