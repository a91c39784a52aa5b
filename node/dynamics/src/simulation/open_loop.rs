//! The open-loop response of `vtol simulate` (paper section 8, "OLR"): from a trim point
//! (carried by the wind) or from rest, the commands of an [`InputSchedule`] held over each
//! step, timed, with the report the command prints. Pure: the caller reads the effector
//! table and writes the CSV.

use std::time::Instant;

use serde::Serialize;

use super::error::SimulationError;
use super::history::{BodySummary, History};
use super::inputs::{InputProfile, InputSchedule, ProfileSpecError};
use super::stepper::Simulation;
use super::table::{parse_effector_table, TableError};
use crate::dynamics::Environment;
use crate::model::Aircraft;
use crate::trim::TrimResult;

/// Why the inputs of an open-loop run were refused.
#[derive(Debug, thiserror::Error)]
pub enum OpenLoopInputError {
    /// The effector table (named by its source) is not valid.
    #[error("{source_name}: {source}")]
    Table {
        /// The file the table came from.
        source_name: String,
        /// What is wrong, with its line and column.
        #[source]
        source: TableError,
    },
    /// A step or ramp specification is not valid.
    #[error(transparent)]
    Profile(#[from] ProfileSpecError),
}

/// Where an open-loop run starts.
#[derive(Clone, Copy, Debug)]
pub enum OpenLoopStart<'a> {
    /// A trim point computed in still air (at this airspeed, m/s), carried by the wind.
    Trimmed(&'a TrimResult, f64),
    /// At rest, level, at this altitude (m), every effector at its trim reference.
    AtRest(f64),
    /// At rest on the gear on the environment's ground plane
    /// ([`Simulation::rest_on_ground`]), every effector at its trim reference.
    OnGround,
}

impl OpenLoopStart<'_> {
    /// The effector values the schedule starts from (SI).
    pub fn base(&self, ac: &Aircraft) -> Vec<f64> {
        match self {
            OpenLoopStart::Trimmed(t, _) => t.effectors.clone(),
            OpenLoopStart::AtRest(_) | OpenLoopStart::OnGround => ac.effectors.iter().map(|e| e.reference).collect(),
        }
    }

    /// How reports name the start.
    pub fn describe(&self) -> String {
        match self {
            OpenLoopStart::Trimmed(t, speed) => format!(
                "trimmed at {speed} m/s (pitch {:.3} deg, roll {:.3} deg, residual {:.1e})",
                t.pitch_rad.to_degrees(),
                t.roll_rad.to_degrees(),
                t.residual_norm
            ),
            OpenLoopStart::AtRest(_) => "at rest, effectors at their trim references (not trimmed)".to_string(),
            OpenLoopStart::OnGround => "at rest on the ground, effectors at their trim references (not trimmed)".to_string(),
        }
    }
}

/// The schedule of an open-loop run: `base` held, changed by an effector table (CSV text and
/// the name of its source), then by steps (`EFFECTOR=DELTA@TIME`) and ramps
/// (`EFFECTOR=DELTA@T0..T1`), in that order.
pub fn open_loop_schedule(
    ac: &Aircraft,
    base: Vec<f64>,
    table: Option<(&str, &str)>,
    steps: &[String],
    ramps: &[String],
) -> Result<InputSchedule, OpenLoopInputError> {
    let mut schedule = InputSchedule::hold(base);
    if let Some((text, source_name)) = table {
        let table = parse_effector_table(text, &ac.effectors)
            .map_err(|source| OpenLoopInputError::Table { source_name: source_name.to_string(), source })?;
        schedule.profiles.push(table.to_profile(&schedule.base_si));
    }
    for s in steps {
        schedule.profiles.push(InputProfile::parse_step(ac, s)?);
    }
    for s in ramps {
        schedule.profiles.push(InputProfile::parse_ramp(ac, s)?);
    }
    Ok(schedule)
}

/// What an open-loop run did (the JSON of `vtol simulate`; its text is [`OpenLoopReport::text`]).
#[derive(Clone, Debug, Serialize)]
pub struct OpenLoopReport {
    /// How it started ([`OpenLoopStart::describe`]).
    pub start: String,
    /// Step, s.
    pub dt_s: f64,
    /// Steps run.
    pub steps: usize,
    /// Simulated time at the end, s.
    pub end_time_s: f64,
    /// Instants recorded.
    pub rows: usize,
    /// Wall-clock time of the run (recording included), s.
    pub wall_time_s: f64,
    /// Mean wall-clock time per step, µs.
    pub time_per_step_us: f64,
    /// The rigid body at the end.
    #[serde(rename = "final")]
    pub end: BodySummary,
}

impl OpenLoopReport {
    /// The lines `vtol simulate` prints: the end state, and with `timed` the time per step.
    pub fn text(&self, timed: bool, recording: bool) -> String {
        let mut s = format!("t = {:.3} s: {}\n", self.end_time_s, self.end);
        if timed {
            let with = if recording { ", including the CSV recording" } else { "" };
            let (n, us) = (self.steps, self.time_per_step_us);
            s += &format!("{n} steps of {} s in {:.6} s: {us:.3} µs per step (mean over {n} steps{with})\n", self.dt_s, self.wall_time_s);
        }
        s
    }
}

/// Runs `steps` steps of `dt_s` of `ac` in `env` from `start` under `schedule`, recording every
/// `record_every`-th step when given; returns the simulation (its aircraft names the CSV
/// columns), the history and the report.
pub fn run_open_loop(
    ac: Aircraft,
    env: Environment,
    start: OpenLoopStart<'_>,
    schedule: &InputSchedule,
    dt_s: f64,
    steps: usize,
    record_every: Option<usize>,
) -> Result<(Simulation, History, OpenLoopReport), SimulationError> {
    let mut sim = Simulation::new(ac, dt_s)?;
    sim.set_environment(env)?;
    match start {
        OpenLoopStart::Trimmed(t, _) => sim.start_from_still_air_trim(t)?,
        OpenLoopStart::AtRest(altitude_m) => sim.start_at_rest(altitude_m)?,
        OpenLoopStart::OnGround => {
            let base = start.base(sim.aircraft());
            sim.rest_on_ground(&base)?
        }
    }
    let t0 = Instant::now();
    let history = sim.run_history(steps, schedule, record_every)?;
    let wall_time_s = t0.elapsed().as_secs_f64();
    let report = OpenLoopReport {
        start: start.describe(),
        dt_s,
        steps,
        end_time_s: history.last.time_s,
        rows: history.samples.len(),
        wall_time_s,
        time_per_step_us: if steps > 0 { wall_time_s / steps as f64 * 1e6 } else { 0.0 },
        end: history.last.body_summary(),
    };
    Ok((sim, history, report))
}
