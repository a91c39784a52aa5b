//! `vtol simulate`: open-loop response from a trim point (or rest), as a CSV history, or a
//! timed run of N steps; with `--controller`, main.rs runs the waypoint flight (`controlled.rs`).

use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use serde_json::json;
use vtol_dynamics::dynamics::Environment;
use vtol_dynamics::ground::GroundPlane;
use vtol_dynamics::model::ActuatorMode;
use vtol_dynamics::simulation::{open_loop_schedule, parse_wind_ned, run_open_loop, OpenLoopStart, Simulation};

use crate::aircraft::{load, print_report, AircraftArgs};
use crate::condition::ConditionArgs;
use crate::output::OutputDir;
use vtol_dynamics::text::headlines::aircraft_tag;

#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub aircraft: AircraftArgs,
    /// Trim at this airspeed (m/s) first and start from the trim point; without it the
    /// aircraft starts at rest, level, with every effector at its trim reference.
    #[arg(long, value_name = "M_S", value_parser = crate::condition::airspeed)]
    pub speed: Option<f64>,
    #[command(flatten)]
    pub condition: ConditionArgs,
    /// Simulated time, s.
    #[arg(long, value_name = "S", default_value_t = 10.0)]
    pub duration: f64,
    /// Fixed step, s (RK4; at most 2.5 × the fastest actuator time constant).
    #[arg(long, value_name = "S", default_value_t = 0.004)]
    pub dt: f64,
    /// Step of an effector: EFFECTOR=DELTA@TIME, DELTA in the effector's file unit (repeatable).
    #[arg(long = "step", value_name = "EFFECTOR=DELTA@TIME", allow_hyphen_values = true)]
    pub steps_in: Vec<String>,
    /// Ramp of an effector: EFFECTOR=DELTA@T0..T1, DELTA in the file unit (repeatable).
    #[arg(long = "ramp", value_name = "EFFECTOR=DELTA@T0..T1", allow_hyphen_values = true)]
    pub ramps: Vec<String>,
    /// Effector time table (CSV: time_s,<effector or effector_unit>,...); absolute values,
    /// interpolated linearly; effectors not in it keep their trim value.
    #[arg(long, value_name = "FILE.csv")]
    pub table: Option<PathBuf>,
    /// CSV history to write (default `history.csv` in the output directory; with --steps,
    /// none unless given).
    #[arg(long, short, value_name = "FILE.csv")]
    pub output: Option<PathBuf>,
    #[command(flatten)]
    pub output_dir: OutputDir,
    /// Record every K-th step in the CSV (the last step is always recorded).
    #[arg(long, value_name = "K", default_value_t = 1)]
    pub every: usize,
    /// Run exactly N steps and report the mean wall time per step.
    #[arg(long = "steps", value_name = "N")]
    pub n_steps: Option<usize>,
    /// Steady wind, NED components of the air-mass velocity, m/s: `N,E,D` (e.g. `0,5,0`
    /// blows toward the east). A trimmed start is trimmed relative to the air mass and
    /// carried by it, so it stays steady in the wind.
    #[arg(long, value_name = "N,E,D", allow_hyphen_values = true)]
    pub wind_ned: Option<String>,
    /// Fly --waypoints with this controller of the paper's section 8 (jpi, djpi, lqr, mpc,
    /// lmi) instead of an open-loop response; files `flight.csv`, `flight.png`, `track.png`.
    #[arg(long, value_name = "NAME", requires = "waypoints")]
    pub controller: Option<vtol_control::controllers::ControllerKind>,
    /// Waypoint file (TOML, see `waypoints/`) for --controller.
    #[arg(long, value_name = "FILE.toml", requires = "controller")]
    pub waypoints: Option<PathBuf>,
    /// With --controller: an effector fails during the flight (a rotor stops), or sticks.
    #[arg(long, value_name = "EFFECTOR@TIME[:stuck]", requires = "controller")]
    pub fail: Option<String>,
    /// With --controller: one design about the starting hover, never re-designed along the trajectory.
    #[arg(long, requires = "controller")]
    pub no_schedule: bool,
    /// With --controller: the time-history PNG (default `flight.png` in the output directory).
    #[arg(long, value_name = "FILE.png", requires = "controller")]
    pub plot: Option<PathBuf>,
    /// A ground plane at this altitude, m: the gear rests on it, the rotors feel its effect.
    #[arg(long, value_name = "M", allow_hyphen_values = true)]
    pub ground_height: Option<f64>,
    /// Start at rest on the gear, on the --ground-height plane.
    #[arg(long, requires = "ground_height", conflicts_with = "speed")]
    pub on_ground: bool,
    /// Machine-readable summary.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: &Args) -> Result<()> {
    let ac = load(&args.aircraft, ActuatorMode::Internal)?;
    let still_air = args.condition.environment()?;
    let wind = args.wind_ned.as_deref().map(parse_wind_ned).transpose().context("--wind-ned")?.unwrap_or_default();
    if args.every == 0 {
        bail!("--every must be at least 1");
    }
    // The start: the trim point (in still air, then carried by the wind), or rest.
    let external = ac.with_actuator_mode(ActuatorMode::External);
    let trimmed = args.speed.map(|speed| args.condition.trim_at(&external, speed, &still_air)).transpose()?;
    let start = match (&trimmed, args.speed) {
        (Some(t), Some(speed)) => OpenLoopStart::Trimmed(t, speed),
        _ if args.on_ground => OpenLoopStart::OnGround,
        _ => OpenLoopStart::AtRest(args.condition.altitude.unwrap_or(ac.description.envelope.altitude_m)),
    };
    let duration = args.n_steps.map_or(args.duration, |n| n as f64 * args.dt);
    if !(duration.is_finite() && duration >= 0.0) {
        bail!("--duration {duration}: must be a finite time ≥ 0");
    }
    let steps = args.n_steps.unwrap_or_else(|| Simulation::steps_in(duration, args.dt));
    let read = |p: &PathBuf| {
        vtol_messages::files::read_text(p).with_context(|| format!("cannot read {}", p.display())).map(|t| (t, p.display().to_string()))
    };
    let table = args.table.as_ref().map(read).transpose()?;
    let table = table.as_ref().map(|(text, name)| (text.as_str(), name.as_str()));
    let schedule = open_loop_schedule(&ac, start.base(&ac), table, &args.steps_in, &args.ramps)?;
    let output = match (&args.output, args.n_steps) {
        (None, Some(_)) => None,
        (explicit, _) => Some(args.output_dir.file(explicit.as_deref(), "simulate", &args.aircraft.aircraft, "history.csv")?),
    };
    let env = Environment { wind_ned: wind, ground: args.ground_height.map(GroundPlane::at), ..still_air };
    let (sim, history, report) = run_open_loop(ac, env, start, &schedule, args.dt, steps, output.is_some().then_some(args.every))?;
    let ac = sim.aircraft();
    if let Some(path) = &output {
        std::fs::write(path, history.to_csv(ac)).with_context(|| format!("cannot write {}", path.display()))?;
    }
    if args.json {
        let mut body = json!(report);
        (body["output"], body["recording"]) = (json!(output.as_ref().map(|p| p.display().to_string())), json!(output.is_some()));
        return print_report(ac, &args.aircraft, body);
    }
    println!("{}, {}", aircraft_tag(ac), report.start);
    print!("{}", report.text(args.n_steps.is_some(), output.is_some()));
    if let Some(path) = &output {
        println!("wrote {} rows to {}", report.rows, path.display());
    }
    Ok(())
}
