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

use anyhow::{bail, Context, Result};
use vtol_bridges::recorder::reader::Recording;
use vtol_bridges::recorder::SESSION_METADATA;
use vtol_node::resim::{RecordedMessage, Streams};
use vtol_node::resim_recording::{OtherAircraft, RecordedSession, Resimulation};

use crate::aircraft::Actuators;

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
    #[arg(long, value_enum, default_value_t = Actuators::External)]
    pub actuators: Actuators,
    /// Print the report as JSON.
    #[arg(long)]
    pub json: bool,
}

/// The recording as the re-simulation reads it: its session metadata and decoded messages.
fn recorded_session(path: &Path) -> Result<RecordedSession> {
    let (rec, file) = (Recording::load(path)?, path.display().to_string());
    let decoded = rec.messages.iter().filter_map(|m| {
        let c = rec.channel(m);
        RecordedMessage::decode(&c.suffix, c.kind, &m.data).transpose()
    });
    let streams = decoded.collect::<Result<Streams, _>>().with_context(|| file.clone())?;
    let meta = rec.metadata.get(SESSION_METADATA).cloned().unwrap_or_default();
    Ok(RecordedSession { notes: rec.resim_notes(env!("CARGO_PKG_VERSION")), file, meta, streams })
}

pub fn run(args: &Args) -> Result<()> {
    let rec = recorded_session(&args.file)?;
    let read = |p: &PathBuf| std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()));
    let other = args.aircraft.as_ref().map(|p| Ok::<_, anyhow::Error>(OtherAircraft { name: p.display().to_string(), text: read(p)? }));
    let runs = Resimulation::run(&rec, other.transpose()?, &args.set, args.actuators.mode())?;
    let report = runs.report(args.tolerance);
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
