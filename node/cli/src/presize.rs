//! `vtol presize`: the mass-and-performance loop of the paper's Figure 19 to its fixed
//! point, a sweep of one design variable, or the minimisation of gross mass.

use std::path::PathBuf;

use anyhow::Result;
use vtol_design::presize::{growth_factor, minimise, presize, sweep, sweep_table, Design, Variable};
use vtol_dynamics::analysis::sweep::parse_range;
use vtol_dynamics::description::Override;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Design file (`designs/*.toml`).
    #[arg(value_name = "DESIGN")]
    pub design: PathBuf,
    /// Set a numeric field of the design, e.g. `--set battery.specific_energy_wh_kg=300`.
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub set: Vec<String>,
    /// Presize at each value of a design variable, `PATH=FROM:TO:STEP`.
    #[arg(long, value_name = "PATH=FROM:TO:STEP")]
    pub sweep: Option<String>,
    /// Minimise the gross mass over a design variable within bounds (repeatable).
    #[arg(long, value_name = "PATH=LOWER:UPPER", conflicts_with = "sweep")]
    pub minimise: Vec<String>,
    /// Machine-readable output.
    #[arg(long)]
    pub json: bool,
    /// PNG: the mass breakdown per iteration, or the masses against the swept variable.
    #[arg(long, value_name = "PNG")]
    pub plot: Option<PathBuf>,
}

pub fn run(args: &Args) -> Result<()> {
    let sets = args.set.iter().map(|s| Override::parse(s).map(|o| (o.path, o.value))).collect::<Result<Vec<_>, _>>()?;
    if let Some(spec) = &args.sweep {
        let (param, values) = parse_range(spec)?;
        let points = sweep(&args.design, &sets, &param, &values)?;
        match args.json {
            true => println!("{}", serde_json::to_string_pretty(&serde_json::json!({ "parameter": param, "points": points }))?),
            false => print!("{}", sweep_table(&param, &points)),
        }
        return crate::output::plot(&args.plot, |png| vtol_design::plot::sweep(png, &param, &points));
    }
    let (p, extra) = if args.minimise.is_empty() {
        let p = presize(&Design::load(&args.design, &sets)?)?;
        let g = growth_factor(&Design::load(&args.design, &sets)?, &p)?;
        (p, serde_json::json!({ "growth_factor": g }))
    } else {
        let vars = args.minimise.iter().map(|s| Variable::parse(s)).collect::<Result<Vec<_>, _>>()?;
        let o = minimise(&args.design, &sets, &vars, 1e-6, 100)?;
        let extra = serde_json::json!({ "optimum": o.values, "simplex_iterations": o.iterations, "history": o.history });
        (o.presizing, extra)
    };
    if args.json {
        println!("{}", serde_json::to_string_pretty(&serde_json::json!({ "presizing": p, "result": extra }))?);
    } else {
        println!("{}: converged to {:.3} kg in {} evaluations; {extra}", p.design, p.gross_mass_kg, p.iterations.len());
        print!("{}\n{}", p.table(), p.mission.table());
    }
    crate::output::plot(&args.plot, |png| vtol_design::plot::mass_breakdown(png, &p))
}
