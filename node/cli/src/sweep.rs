//! `vtol sweep`: eigenmodes and hover power over a design parameter (paper section 7,
//! Figures 17-18): table of modes per value, root-locus PNG, power-versus-parameter PNG.

use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use serde_json::json;
use vtol_dynamics::analysis::sweep::{parse_range, power_change_curve, reference_power, reference_value, root_locus, sweep};
use vtol_dynamics::model::ActuatorMode;

use crate::aircraft::{load, overrides, print_report, AircraftArgs};
use crate::condition::ConditionArgs;
use vtol_dynamics::text::reports::sweep_table;
use vtol_plot::{self as plot, Series};

#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub aircraft: AircraftArgs,
    /// Airspeed of the trim point, m/s.
    #[arg(long, value_name = "M_S", default_value_t = 0.0, value_parser = crate::condition::airspeed)]
    pub speed: f64,
    #[command(flatten)]
    pub condition: ConditionArgs,
    /// Machine-readable output.
    #[arg(long)]
    pub json: bool,
    /// Root-locus PNG (real vs imaginary part, one series per value).
    #[arg(long, value_name = "PNG")]
    pub plot: Option<PathBuf>,
    /// Relative power change ΔP/P0 (%) versus the parameter, PNG (P0 at 0, else the first value).
    #[arg(long, value_name = "PNG")]
    pub power_plot: Option<PathBuf>,
}

pub fn run(args: &Args) -> Result<()> {
    // The one `--set PATH=FROM:TO:STEP` is the swept parameter; the other `--set`s are fixed.
    let (ranges, fixed): (Vec<String>, Vec<String>) = args.aircraft.set.iter().cloned().partition(|s| s.contains(':'));
    let [spec] = ranges.as_slice() else {
        bail!("give exactly one --set PATH=FROM:TO:STEP to sweep (got {})", ranges.len());
    };
    let (param, values) = parse_range(spec)?;
    let base = overrides(&fixed)?;
    let path = &args.aircraft.aircraft;
    let text = vtol_messages::files::read_text(path).with_context(|| format!("cannot read {}", path.display()))?;
    let mut first = fixed.clone();
    first.push(format!("{param}={}", values[0]));
    let ac = load(&AircraftArgs { aircraft: path.clone(), set: first }, ActuatorMode::External)?;
    let env = args.condition.environment()?;
    let c = args.condition.condition(&ac, args.speed).map_err(|e| anyhow::anyhow!(e))?;
    let points = sweep(&text, &path.display().to_string(), &base, &param, &values, &c, &env, &args.condition.options())?;
    let p0 = reference_power(&points);
    if args.json {
        let out: Vec<_> = points.iter().map(|p| p.report(p0)).collect();
        print_report(&ac, &args.aircraft, json!({"parameter": param, "airspeed_m_s": args.speed, "points": out}))?;
    } else {
        println!("{} swept over {param} at {} m/s ({} values)", ac.name, args.speed, values.len());
        print!("{}", sweep_table(&points, p0));
    }
    crate::output::plot(&args.plot, |png| {
        let series: Vec<Series> = root_locus(&points, &param).into_iter().map(Series::from).collect();
        vtol_plot::locus_plot(png, &format!("{}: eigenvalues over {param}", ac.name), "Re λ (1/s)", "Im λ (rad/s)", &series)
    })?;
    crate::output::plot(&args.power_plot, |png| {
        let title = format!("{}: power change at {} m/s, P0 at {param} = {}", ac.name, args.speed, reference_value(&points).unwrap_or(0.0));
        let series = [Series { name: "total rotor power".into(), points: power_change_curve(&points) }];
        plot::line_plot(png, &title, &param, "ΔP/P0 (%)", &series)
    })?;
    Ok(())
}
