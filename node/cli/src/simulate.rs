//! `vtol simulate`: open-loop response from a trim point (or rest), as a CSV history, or a
//! timed run of N steps.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{bail, Context, Result};
use serde_json::json;
use vtol_dynamics::dynamics::Environment;
use vtol_dynamics::model::{ActuatorMode, Aircraft};
use vtol_dynamics::simulate::{parse_effector_table, InputProfile, Sample, SimulationSpec};
use vtol_dynamics::simulation::Simulation;
use vtol_dynamics::state::{RigidBody, ACTUATORS};

use crate::aircraft::{json_report, load, short_hash, AircraftArgs};
use crate::condition::ConditionArgs;
use crate::output::OutputDir;

#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub aircraft: AircraftArgs,
    /// Trim at this airspeed (m/s) first and start from the trim point; without it the
    /// aircraft starts at rest, level, with every effector at its trim reference.
    #[arg(long, value_name = "M_S")]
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
    /// Machine-readable summary.
    #[arg(long)]
    pub json: bool,
}

/// `N,E,D` → wind vector (m/s).
fn parse_wind(spec: &str) -> Result<glam::DVec3> {
    let parts: Vec<&str> = spec.split(',').map(str::trim).collect();
    let [n, e, d] = parts.as_slice() else { bail!("--wind-ned {spec}: expected three numbers N,E,D in m/s") };
    let mut v = [0.0; 3];
    for (slot, (text, name)) in v.iter_mut().zip([(n, "north"), (e, "east"), (d, "down")]) {
        *slot = text
            .parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .ok_or_else(|| anyhow::anyhow!("--wind-ned {spec}: the {name} component `{text}` is not a finite number"))?;
    }
    Ok(glam::DVec3::from_array(v))
}

/// `EFFECTOR=DELTA@TIME` → (index, SI delta, time).
fn parse_step(ac: &Aircraft, spec: &str) -> Result<InputProfile> {
    let (effector, delta, at) = split_change(ac, spec, "EFFECTOR=DELTA@TIME")?;
    let time_s = number(at, spec, "time")?;
    Ok(InputProfile::Step { effector, time_s, delta_si: delta })
}

/// `EFFECTOR=DELTA@T0..T1` → ramp.
fn parse_ramp(ac: &Aircraft, spec: &str) -> Result<InputProfile> {
    let (effector, delta, at) = split_change(ac, spec, "EFFECTOR=DELTA@T0..T1")?;
    let Some((t0, t1)) = at.split_once("..") else {
        bail!("--ramp {spec}: expected EFFECTOR=DELTA@T0..T1 (e.g. motor_1=200@1..3)");
    };
    let (start_s, end_s) = (number(t0, spec, "start time")?, number(t1, spec, "end time")?);
    if end_s < start_s {
        bail!("--ramp {spec}: the ramp ends ({end_s} s) before it starts ({start_s} s)");
    }
    Ok(InputProfile::Ramp { effector, start_s, end_s, delta_si: delta })
}

fn number(s: &str, spec: &str, what: &str) -> Result<f64> {
    let v: f64 = s.trim().parse().map_err(|_| anyhow::anyhow!("{spec}: the {what} `{}` is not a number", s.trim()))?;
    if !v.is_finite() {
        bail!("{spec}: the {what} must be finite");
    }
    Ok(v)
}

fn split_change<'a>(ac: &Aircraft, spec: &'a str, form: &str) -> Result<(usize, f64, &'a str)> {
    let (name, rest) = spec.split_once('=').with_context(|| format!("`{spec}`: expected {form}"))?;
    let (delta, at) = rest.split_once('@').with_context(|| format!("`{spec}`: expected {form}"))?;
    let name = name.trim();
    let Some(i) = ac.effector_index(name) else {
        let names: Vec<&str> = ac.effectors.iter().map(|e| e.name.as_str()).collect();
        bail!("`{spec}`: no effector `{name}` (the aircraft has: {})", names.join(", "));
    };
    let e = &ac.effectors[i];
    Ok((i, e.to_si(number(delta, spec, &format!("delta ({})", e.unit))?), at))
}

pub fn run(args: &Args) -> Result<()> {
    let ac = load(&args.aircraft, ActuatorMode::Internal)?;
    let still_air = args.condition.environment()?;
    let wind = args.wind_ned.as_deref().map(parse_wind).transpose()?.unwrap_or_default();
    let env = Environment { wind_ned: wind, ..still_air };
    if args.every == 0 {
        bail!("--every must be at least 1");
    }

    // Initial state and inputs: the trim point, or rest at the references.
    let (mut x0, u0, start) = match args.speed {
        Some(speed) => {
            let external = ac.with_actuator_mode(ActuatorMode::External);
            let Some(r) = args.condition.sweep(&external, &[speed], &still_air).pop() else { bail!("no trim") };
            let t = r.map_err(|e| anyhow::anyhow!("cannot trim at {speed} m/s: {e}"))?;
            let start = format!(
                "trimmed at {speed} m/s (pitch {:.3} deg, roll {:.3} deg, residual {:.1e})",
                t.pitch_rad.to_degrees(),
                t.roll_rad.to_degrees(),
                t.residual_norm
            );
            // Carried by the wind: ground velocity = air-relative velocity + wind.
            let mut x = t.state[..ACTUATORS].to_vec();
            let mut rb = RigidBody::read(&x);
            rb.velocity_body += rb.attitude.inverse() * wind;
            rb.write(&mut x);
            (x, t.effectors, start)
        }
        None => {
            let mut x = vec![0.0; ACTUATORS];
            let mut rb = RigidBody::at_rest();
            rb.position_ned.z = -args.condition.altitude.unwrap_or(ac.description.envelope.altitude_m);
            rb.write(&mut x);
            let u: Vec<f64> = ac.effectors.iter().map(|e| e.reference).collect();
            (x, u, "at rest, effectors at their trim references (not trimmed)".to_string())
        }
    };
    x0.extend_from_slice(&u0);

    let duration = match args.n_steps {
        Some(n) => n as f64 * args.dt,
        None => args.duration,
    };
    if !(duration.is_finite() && duration >= 0.0) {
        bail!("--duration {duration}: must be a finite time ≥ 0");
    }
    let mut spec = SimulationSpec::for_duration(args.dt, duration, x0, u0.clone());
    if let Some(n) = args.n_steps {
        spec.steps = n;
    }
    if let Some(path) = &args.table {
        let text = vtol_messages::files::read_text(path).with_context(|| format!("cannot read {}", path.display()))?;
        let table = parse_effector_table(&text, &ac.effectors).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
        spec.profiles.push(table.to_profile(&u0));
    }
    for s in &args.steps_in {
        spec.profiles.push(parse_step(&ac, s).with_context(|| "--step")?);
    }
    for s in &args.ramps {
        spec.profiles.push(parse_ramp(&ac, s).with_context(|| "--ramp")?);
    }

    let output = match (&args.output, args.n_steps) {
        (None, Some(_)) => None,
        (explicit, _) => Some(args.output_dir.file(explicit.as_deref(), "simulate", &args.aircraft.aircraft, "history.csv")?),
    };

    // The engine's front door steps it; the profiles give the command of each step.
    let mut sim = Simulation::new(ac, args.dt)?;
    sim.set_environment(env)?;
    sim.set_state(&spec.initial_state, &spec.trim_inputs)?;
    let mut u = vec![0.0; spec.trim_inputs.len()];
    let mut samples = Vec::new();
    let record = output.is_some();
    if record {
        samples.push(sample(&mut sim, &spec, &mut u));
    }
    let t0 = Instant::now();
    for k in 1..=spec.steps {
        spec.inputs_at(sim.time_s(), &mut u);
        sim.set_commands(&u)?;
        sim.step()?;
        if record && (k % args.every == 0 || k == spec.steps) {
            samples.push(sample(&mut sim, &spec, &mut u));
        }
    }
    let wall = t0.elapsed().as_secs_f64();
    let last = sample(&mut sim, &spec, &mut u);
    let ac = sim.aircraft();

    if let Some(path) = &output {
        write_csv(path, ac, &samples)?;
    }
    let per_step_us = if spec.steps > 0 { wall / spec.steps as f64 * 1e6 } else { 0.0 };
    let rb = last.rigid_body();
    let [roll, pitch, yaw] = rb.euler();
    if args.json {
        let out = json_report(
            ac,
            &args.aircraft,
            json!({
                "start": start,
                "dt_s": args.dt, "steps": spec.steps, "end_time_s": last.time_s,
                "output": output.as_ref().map(|p| p.display().to_string()), "rows": samples.len(),
                "wall_time_s": wall, "time_per_step_us": per_step_us, "recording": record,
                "final": {
                    "position_ned_m": rb.position_ned.to_array(), "velocity_ned_m_s": rb.velocity_ned().to_array(),
                    "roll_deg": roll.to_degrees(), "pitch_deg": pitch.to_degrees(), "yaw_deg": yaw.to_degrees(),
                    "rates_rad_s": rb.rates_body.to_array(),
                },
            }),
        );
        println!("{}", serde_json::to_string_pretty(&out)?);
        return Ok(());
    }
    println!("{} (hash {}), {start}", ac.name, short_hash(ac));
    let p = rb.position_ned;
    let v = rb.velocity_ned();
    println!(
        "t = {:.3} s: position N {:.3} E {:.3} D {:.3} m, velocity N {:.3} E {:.3} D {:.3} m/s, roll {:.2} pitch {:.2} yaw {:.2} deg",
        last.time_s,
        p.x,
        p.y,
        p.z,
        v.x,
        v.y,
        v.z,
        roll.to_degrees(),
        pitch.to_degrees(),
        yaw.to_degrees()
    );
    if args.n_steps.is_some() {
        println!(
            "{} steps of {} s in {:.6} s: {:.3} µs per step (mean over {} steps{})",
            spec.steps,
            args.dt,
            wall,
            per_step_us,
            spec.steps,
            if record { ", including the CSV recording" } else { "" }
        );
    }
    if let Some(path) = &output {
        println!("wrote {} rows to {}", samples.len(), path.display());
    }
    Ok(())
}

/// The instant `sim` is at, with the commanded inputs of its time (`u` is scratch); the
/// rotor loads are evaluated with the commands that led to it (with the engine running the
/// actuators they depend on the actuator states only).
fn sample(sim: &mut Simulation, spec: &SimulationSpec, u: &mut [f64]) -> Sample {
    let time_s = sim.time_s();
    spec.inputs_at(time_s, u);
    let (rotor_thrust_n, rotor_power_w) = sim.rotor_loads().iter().map(|r| (r.thrust_n, r.power_w)).unzip();
    Sample {
        time_s,
        state: sim.state().to_vec(),
        inputs: u.to_vec(),
        effectors: sim.effector_states().to_vec(),
        rotor_thrust_n,
        rotor_power_w,
    }
}

/// The CSV header: rigid body, achieved effectors in their file units, rotor thrust and power.
pub fn csv_header(ac: &Aircraft) -> Vec<String> {
    let mut h: Vec<String> = [
        "time_s",
        "north_m",
        "east_m",
        "down_m",
        "vn_m_s",
        "ve_m_s",
        "vd_m_s",
        "qw",
        "qx",
        "qy",
        "qz",
        "roll_deg",
        "pitch_deg",
        "yaw_deg",
        "p_rad_s",
        "q_rad_s",
        "r_rad_s",
    ]
    .map(String::from)
    .to_vec();
    h.extend(ac.effectors.iter().map(|e| format!("{}_{}", e.name, e.unit)));
    for r in ac.rotor_names() {
        h.push(format!("{r}_thrust_n"));
        h.push(format!("{r}_power_w"));
    }
    h
}

fn write_csv(path: &Path, ac: &Aircraft, samples: &[Sample]) -> Result<()> {
    let mut out = csv_header(ac).join(",");
    out.push('\n');
    for s in samples {
        let rb = s.rigid_body();
        let v = rb.velocity_ned();
        let [roll, pitch, yaw] = rb.euler();
        let q = &s.state[6..10];
        let mut fields: Vec<f64> = vec![s.time_s];
        fields.extend(rb.position_ned.to_array());
        fields.extend(v.to_array());
        fields.extend_from_slice(q);
        fields.extend([roll.to_degrees(), pitch.to_degrees(), yaw.to_degrees()]);
        fields.extend(rb.rates_body.to_array());
        fields.extend(ac.effectors.iter().zip(&s.effectors).map(|(e, v)| e.from_si(*v)));
        for (t, p) in s.rotor_thrust_n.iter().zip(&s.rotor_power_w) {
            fields.extend([*t, *p]);
        }
        for (i, f) in fields.iter().enumerate() {
            if i > 0 {
                out.push(',');
            }
            let _ = write!(out, "{}", crate::format::exact(*f));
        }
        out.push('\n');
    }
    std::fs::write(path, out).with_context(|| format!("cannot write {}", path.display()))
}
