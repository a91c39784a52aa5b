//! `vtol trim`: trim over speeds; table, JSON, and the power-versus-speed plot.

use std::path::PathBuf;

use anyhow::{bail, Result};
use serde_json::json;
use vtol_dynamics::analysis::optimal_trim::Criterion;
use vtol_dynamics::model::ActuatorMode;
use vtol_dynamics::text::reports::trim_table;
use vtol_dynamics::trim::{parse_speeds, TrimPointReport};

use crate::aircraft::{load, print_report, AircraftArgs};
use crate::condition::ConditionArgs;
use crate::output::OutputDir;
use vtol_dynamics::text::headlines::{aircraft_tag, trim_condition};
use vtol_plot as plot;

#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub aircraft: AircraftArgs,
    /// Airspeeds, m/s: START:END:STEP (inclusive), one value, or a comma list.
    #[arg(long, value_name = "SPEEDS")]
    pub speed: String,
    #[command(flatten)]
    pub condition: ConditionArgs,
    /// Where to write the PNG of power versus speed (default `power.png` in the output
    /// directory when more than one speed is trimmed; a single speed is plotted only here).
    #[arg(long, value_name = "FILE.png")]
    pub plot: Option<PathBuf>,
    /// Do not write the plot.
    #[arg(long, conflicts_with = "plot")]
    pub no_plot: bool,
    #[command(flatten)]
    pub output: OutputDir,
    /// Machine-readable output.
    #[arg(long)]
    pub json: bool,
    /// Optimal trim (paper section 6, Figure 15): every fixed strategy's power and the
    /// optimum of this criterion over all effectors with free pitch.
    #[arg(long, value_enum, value_name = "CRITERION")]
    pub optimal: Option<CriterionArg>,
    /// Optimiser for --optimal: the paper's kernel search or the reference SQP.
    #[arg(long, value_enum, default_value_t = MethodArg::Kernel)]
    pub method: MethodArg,
}

impl Args {
    /// A plot of power against speed needs more than one speed, unless the user asks for it.
    pub fn wants_plot(&self, speeds: usize) -> bool {
        !self.no_plot && (self.plot.is_some() || speeds > 1)
    }

    /// `--plot`, or `name` in the output directory (`runs/trim/<aircraft>` by default).
    pub fn plot_path(&self, name: &str) -> Result<PathBuf> {
        self.output.file(self.plot.as_deref(), "trim", &self.aircraft.aircraft, name)
    }
}

/// The optimal trim's criterion (`--optimal`).
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum CriterionArg {
    Power,
    MaxThrust,
    MaxTorque,
}

impl CriterionArg {
    pub fn criterion(self) -> Criterion {
        match self {
            CriterionArg::Power => Criterion::Power,
            CriterionArg::MaxThrust => Criterion::MaxThrust,
            CriterionArg::MaxTorque => Criterion::MaxTorque,
        }
    }
}

/// The optimiser of `--optimal`.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum MethodArg {
    Kernel,
    Sqp,
}

/// Writes a plot of power against airspeed; one that cannot be written is a warning, not a
/// failure (the numbers are the result).
pub fn power_plot(path: PathBuf, title: &str, series: &[plot::Series]) -> Option<PathBuf> {
    match plot::line_plot(&path, title, "airspeed (m/s)", "power (kW)", series) {
        Ok(()) => Some(path),
        Err(e) => {
            eprintln!("warning: the plot was not written: {:#}", anyhow::Error::from(e));
            None
        }
    }
}

/// `vtol trim` without `--optimal` (main.rs sends that to `optimal::run`).
pub fn run(args: &Args) -> Result<()> {
    let ac = load(&args.aircraft, ActuatorMode::External)?;
    let speeds = parse_speeds(&args.speed)?;
    let env = args.condition.environment()?;
    let results = args.condition.sweep(&ac, &speeds, &env);

    let plot_path = if !args.wants_plot(speeds.len()) {
        None
    } else {
        let path = args.plot_path("power.png")?;
        let points: Vec<(f64, f64)> =
            speeds.iter().zip(&results).filter_map(|(s, r)| r.as_ref().ok().map(|r| (*s, r.total_power_w / 1000.0))).collect();
        if points.is_empty() {
            eprintln!("warning: no speed trimmed, no plot written");
            None
        } else {
            let title = format!("{}: trimmed power", ac.name);
            let series = [plot::Series { name: "total rotor power".into(), points }];
            power_plot(path, &title, &series)
        }
    };

    if args.json {
        let points: Vec<_> = speeds.iter().zip(&results).map(|(s, r)| TrimPointReport::new(&ac, *s, r)).collect();
        print_report(
            &ac,
            &args.aircraft,
            json!({
                "controls": format!("{:?}", args.condition.controls).to_lowercase(),
                "points": points,
                "plot": plot_path.as_ref().map(|p| p.display().to_string()),
            }),
        )?;
    } else {
        let c = &args.condition;
        let altitude = c.altitude.unwrap_or(ac.description.envelope.altitude_m);
        let controls = format!("{:?}", c.controls).to_lowercase();
        let condition = trim_condition(altitude, c.climb_rate, c.climb_angle_deg, c.sideslip_deg, c.turn_rate_deg_s, &controls);
        println!("{}, {condition}", aircraft_tag(&ac));
        print!("{}", trim_table(&ac, &speeds, &results));
        if results.iter().any(|r| matches!(r, Ok(t) if !t.at_limits.is_empty())) {
            println!("* at a limit");
        }
    }
    if let Some(p) = &plot_path {
        eprintln!("wrote the power-versus-speed plot to {}", p.display());
    }
    let failed: Vec<String> = speeds.iter().zip(&results).filter(|(_, r)| r.is_err()).map(|(s, _)| format!("{s}")).collect();
    if !failed.is_empty() {
        bail!("{} of {} speed(s) did not trim: {} m/s", failed.len(), speeds.len(), failed.join(", "));
    }
    Ok(())
}
