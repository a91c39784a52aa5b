//! `vtol linearize`: trim at one speed, linearize, list the eigenmodes.

use anyhow::{bail, Result};
use serde_json::json;
use vtol_dynamics::linearize::linearize;
use vtol_dynamics::model::ActuatorMode;
use vtol_dynamics::modes::modes;

use crate::aircraft::{json_report, load, short_hash, AircraftArgs};
use crate::condition::ConditionArgs;
use crate::format::{num, Table};

#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub aircraft: AircraftArgs,
    /// Airspeed of the trim point, m/s.
    #[arg(long, value_name = "M_S")]
    pub speed: f64,
    #[command(flatten)]
    pub condition: ConditionArgs,
    /// Where actuator dynamics run: `external` linearizes the airframe with the achieved
    /// effector values as inputs; `internal` adds one actuator state per effector (motor
    /// and servo lags) and takes effector commands as inputs.
    #[arg(long, value_enum, default_value_t = Actuators::External)]
    pub actuators: Actuators,
    /// Machine-readable output.
    #[arg(long)]
    pub json: bool,
}

#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Actuators {
    Internal,
    External,
}

pub fn run(args: &Args) -> Result<()> {
    if !(args.speed.is_finite() && args.speed >= 0.0) {
        bail!("--speed {}: must be a finite speed ≥ 0", args.speed);
    }
    let mode = match args.actuators {
        Actuators::Internal => ActuatorMode::Internal,
        Actuators::External => ActuatorMode::External,
    };
    let ac = load(&args.aircraft, mode)?;
    let env = args.condition.environment()?;
    let t = args.condition.trim_at(&ac, args.speed, &env)?;
    let lm = linearize(&ac, &t.state, &t.effectors, &env);
    let ms = modes(&lm);

    if args.json {
        let out = json_report(
            &ac,
            &args.aircraft,
            json!({
                "airspeed_m_s": args.speed,
                "trim": t.report(&ac),
                "state_names": lm.state_names, "input_names": lm.input_names,
                "a": rows(lm.a.nrows(), lm.a.ncols(), |i, j| lm.a[(i, j)]), "b": rows(lm.b.nrows(), lm.b.ncols(), |i, j| lm.b[(i, j)]), "modes": ms,
            }),
        );
        println!("{}", serde_json::to_string_pretty(&out)?);
        return Ok(());
    }
    println!(
        "{} (hash {}), trimmed at {} m/s: pitch {:.3} deg, roll {:.3} deg, alpha {:.3} deg, power {:.4} kW, residual {:.1e}",
        ac.name,
        short_hash(&ac),
        args.speed,
        t.pitch_rad.to_degrees(),
        t.roll_rad.to_degrees(),
        t.alpha_rad.to_degrees(),
        t.total_power_w / 1000.0,
        t.residual_norm
    );
    println!("\nA (d state/dt per state, SI):");
    print!("{}", matrix(|i, j| lm.a[(i, j)], &lm.state_names, &lm.state_names));
    println!("\nB (d state/dt per input, SI: rad/s, rad, N, m):");
    print!("{}", matrix(|i, j| lm.b[(i, j)], &lm.state_names, &lm.input_names));
    println!("\nModes:");
    let mut table = Table::new(
        ["eigenvalue", "freq_rad_s", "damping", "period_s", "t_half_double_s", "label", "dominant_states"].map(String::from).to_vec(),
    )
    .left_align(&[5, 6]);
    for m in &ms {
        let ev = if m.eigenvalue_im == 0.0 {
            num(m.eigenvalue_re, 4)
        } else {
            format!("{} {} {}i", num(m.eigenvalue_re, 4), if m.eigenvalue_im < 0.0 { "-" } else { "+" }, num(m.eigenvalue_im.abs(), 4))
        };
        let opt = |v: Option<f64>| v.map_or("-".to_string(), |x| num(x, 4));
        let dominant: Vec<String> = m.dominant_states.iter().map(|(n, w)| format!("{n} {w:.2}")).collect();
        table.row(vec![
            ev,
            num(m.natural_frequency_rad_s, 4),
            num(m.damping_ratio, 3),
            opt(m.period_s),
            opt(m.time_to_half_or_double_s),
            m.label.clone(),
            dominant.join(", "),
        ]);
    }
    print!("{}", table.render());
    Ok(())
}

fn rows(n: usize, m: usize, at: impl Fn(usize, usize) -> f64) -> Vec<Vec<f64>> {
    (0..n).map(|i| (0..m).map(|j| at(i, j)).collect()).collect()
}

/// A matrix as a table, rows and columns named (sizes from the names).
fn matrix(at: impl Fn(usize, usize) -> f64, row_names: &[String], col_names: &[String]) -> String {
    let mut header = vec![String::new()];
    header.extend(col_names.iter().cloned());
    let mut t = Table::new(header);
    for (i, name) in row_names.iter().enumerate() {
        let mut r = vec![name.clone()];
        r.extend((0..col_names.len()).map(|j| at(i, j)).map(|v| if v.abs() < 1e-12 { "0".to_string() } else { num(v, 4) }));
        t.row(r);
    }
    t.render()
}
