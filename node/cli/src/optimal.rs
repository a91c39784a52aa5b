//! `vtol trim --optimal CRITERION`: the paper's Figure 15 (section 6): one curve per fixed
//! trim strategy (where it trims) and the optimal trim over all effectors with free pitch.

use anyhow::{bail, Result};
use serde_json::json;
use vtol_dynamics::analysis::optimal_trim::{compare_strategies, fixed_strategies, power_curves, Method, OptimalTrimOptions};
use vtol_dynamics::dynamics::Environment;
use vtol_dynamics::model::ActuatorMode;
use vtol_dynamics::trim::parse_speeds;

use crate::aircraft::{load, print_report};
use crate::trim::{power_plot, CriterionArg, MethodArg};
use vtol_dynamics::text::headlines::aircraft_tag;
use vtol_dynamics::text::reports::strategies_table;
use vtol_plot as plot;

pub fn run(args: &crate::trim::Args, criterion: CriterionArg) -> Result<()> {
    let ac = load(&args.aircraft, ActuatorMode::External)?;
    let speeds = parse_speeds(&args.speed)?;
    let env = Environment::default();
    let strats = fixed_strategies(&ac);
    let method = match args.method {
        MethodArg::Kernel => Method::Kernel,
        MethodArg::Sqp => Method::Sqp,
    };
    let opts = OptimalTrimOptions { criterion: criterion.criterion(), method, ..Default::default() };
    let mut points = Vec::new();
    for &s in &speeds {
        let c = args.condition.condition(&ac, s).map_err(|e| anyhow::anyhow!(e))?;
        points.push(compare_strategies(&ac, &c, &env, &strats, &opts));
    }
    let curves: Vec<plot::Series> = power_curves(&strats, &points, criterion.criterion()).into_iter().map(plot::Series::from).collect();
    let failed: Vec<f64> = points.iter().filter(|p| p.optimum.is_err()).map(|p| p.airspeed_m_s).collect();
    let title = format!("{}: power vs speed by trim strategy", ac.name);
    let plot_path = if args.wants_plot(speeds.len()) { power_plot(args.plot_path("optimal_power.png")?, &title, &curves) } else { None };
    if args.json {
        print_report(
            &ac,
            &args.aircraft,
            json!({"criterion": criterion.criterion().name(),
            "method": format!("{method:?}").to_lowercase(), "points": points.iter().map(|p| p.report(&ac)).collect::<Vec<_>>(), "plot": plot_path.as_ref().map(|p| p.display().to_string())}),
        )?;
    } else {
        let name = criterion.criterion().name();
        println!(
            "{}, optimal trim minimising {name} ({method:?} method); strategy columns: total power of each fixed strategy's trim",
            aircraft_tag(&ac)
        );
        print!("{}", strategies_table(&strats, &points));
    }
    if let Some(p) = &plot_path {
        eprintln!("wrote the power-versus-speed plot to {}", p.display());
    }
    if !failed.is_empty() {
        bail!("no optimal trim at {} of {} speed(s): {:?} m/s", failed.len(), speeds.len(), failed);
    }
    Ok(())
}
