//! `vtol failures`: every combination of N failed lifting rotors (paper sections 6 and 10,
//! Figure 16), worst first, with T_max/T₀, Q_max/Q₀, P_max/P₀ against all engines operative.

use anyhow::Result;
use serde_json::json;
use vtol_dynamics::analysis::failures::failures;
use vtol_dynamics::analysis::optimal_trim::OptimalTrimOptions;
use vtol_dynamics::dynamics::Environment;
use vtol_dynamics::model::ActuatorMode;
use vtol_dynamics::text::headlines::failures_headline;
use vtol_dynamics::text::reports::failures_table;

use crate::aircraft::{load, print_report, AircraftArgs};
use crate::condition::ConditionArgs;
use crate::trim::CriterionArg;

#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub aircraft: AircraftArgs,
    /// Number of failed rotors per case (1: OEI, 2: TEI).
    #[arg(long, value_name = "N")]
    pub engines_out: usize,
    /// Airspeed, m/s.
    #[arg(long, value_name = "M_S", default_value_t = 0.0, value_parser = crate::condition::airspeed)]
    pub speed: f64,
    #[command(flatten)]
    pub condition: ConditionArgs,
    /// What the redistribution minimises.
    #[arg(long, value_enum, default_value_t = CriterionArg::MaxThrust)]
    pub criterion: CriterionArg,
    /// Machine-readable output.
    #[arg(long)]
    pub json: bool,
    /// PNG of the ratios per trimmed case, worst first (the paper's Figure 16).
    #[arg(long, value_name = "FILE.png")]
    pub plot: Option<std::path::PathBuf>,
}

pub fn run(args: &Args) -> Result<()> {
    let ac = load(&args.aircraft, ActuatorMode::External)?;
    let env = Environment::default();
    let c = args.condition.condition(&ac, args.speed).map_err(|e| anyhow::anyhow!(e))?;
    let opts = OptimalTrimOptions {
        criterion: args.criterion.criterion(),
        strategy_starts: false,
        trim: args.condition.options(),
        ..Default::default()
    };
    let t0 = std::time::Instant::now();
    let a = failures(&ac, &c, &env, args.engines_out, &opts)?;
    let secs = t0.elapsed().as_secs_f64();
    crate::output::plot(&args.plot, |png| {
        let series: Vec<_> = a.ratio_curves().into_iter().map(|(name, points)| vtol_plot::Series { name: name.into(), points }).collect();
        let proven = a.cases.iter().filter(|k| k.proof().is_some()).count();
        let title = format!("{}: {} engine(s) out, {proven} case(s) proven untrimmable", ac.name, args.engines_out);
        vtol_plot::points_plot(png, &title, "case (worst first)", "ratio to all engines operative", &series, 0)
    })?;
    if args.json {
        print_report(
            &ac,
            &args.aircraft,
            json!({"airspeed_m_s": args.speed, "engines_out": args.engines_out,
            "nominal": a.nominal_report(), "cases": a.case_reports(&ac), "time_s": secs}),
        )?;
        return Ok(());
    }
    println!("{}", failures_headline(&ac, args.speed, args.engines_out, &a, secs));
    print!("{}", failures_table(&a));
    Ok(())
}
