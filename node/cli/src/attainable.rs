//! `vtol attainable`: accelerations reachable from every min/max combination of the lifting
//! rotors at a trim point, the linearised zonotope, its projection on two axes, and the
//! per-axis authority normalised by a baseline (paper section 8, Figures 21-23).

use std::path::PathBuf;

use anyhow::Result;
use serde_json::json;
use vtol_dynamics::analysis::attainable::{attainable, default_effectors, AttainableSet, AXES, AXIS_UNITS};
use vtol_dynamics::analysis::attainable_study::{parse_axes, Study};
use vtol_dynamics::dynamics::Environment;
use vtol_dynamics::model::ActuatorMode;

use crate::aircraft::{load, print_report, AircraftArgs};
use crate::condition::ConditionArgs;
use vtol_dynamics::text::headlines::attainable_headline;
use vtol_dynamics::text::reports::attainable_table;
use vtol_plot::Series;

#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub aircraft: AircraftArgs,
    /// Airspeed of the trim point, m/s.
    #[arg(long, value_name = "M_S", default_value_t = 0.0, value_parser = crate::condition::airspeed)]
    pub speed: f64,
    #[command(flatten)]
    pub condition: ConditionArgs,
    /// Two axes of the projection: du, dv, dw, dp, dq, dr (or lateral, vertical, roll, pitch, yaw).
    #[arg(long, value_name = "A,B", default_value = "roll,yaw")]
    pub axes: String,
    /// Baseline override(s) for the normalised authority, e.g. `lift_rotors.cant_deg=0`
    /// (applied after the `--set`s; repeatable). Without it, the file as given is the baseline.
    #[arg(long, value_name = "PATH=VALUE", allow_hyphen_values = true)]
    pub baseline: Vec<String>,
    /// Three axes of a 3-D set whose facets go into the JSON, e.g. `roll,pitch,yaw`.
    #[arg(long, value_name = "A,B,C")]
    pub axes3: Option<String>,
    /// Machine-readable output.
    #[arg(long)]
    pub json: bool,
    /// PNG of the nonlinear set's hull on the two axes with the projected vertices.
    #[arg(long, value_name = "PNG")]
    pub plot: Option<PathBuf>,
    /// Also draw the linearised zonogon (for comparison).
    #[arg(long)]
    pub linearised: bool,
    /// Overlay another configuration's nonlinear hull, e.g. `lift_rotors.cant_deg=-10`
    /// (applied after the `--set`s; repeatable: several cants on one plot).
    #[arg(long, value_name = "PATH=VALUE", allow_hyphen_values = true)]
    pub overlay: Vec<String>,
    /// PNG of the 3-D sets (the file's and each overlay's) on --axes3, default lateral,vertical,yaw.
    #[arg(long, value_name = "PNG")]
    pub plot3d: Option<PathBuf>,
    /// PNG of the authority per axis over the baseline's, for the file and each overlay
    /// (bars, the paper's Figure 23).
    #[arg(long, value_name = "PNG")]
    pub bars: Option<PathBuf>,
}

/// The attainable set of the aircraft with `extra` overrides after the `--set`s, at the trim.
fn compute(args: &Args, env: &Environment, extra: &[String]) -> Result<AttainableSet> {
    let set = args.aircraft.set.iter().chain(extra).cloned().collect();
    let ac = load(&AircraftArgs { aircraft: args.aircraft.aircraft.clone(), set }, ActuatorMode::External)?;
    let c = args.condition.condition(&ac, args.speed).map_err(|e| anyhow::anyhow!(e))?;
    let t = vtol_dynamics::trim::trim(&ac, &c, env, &args.condition.options())
        .map_err(|e| anyhow::anyhow!("cannot trim at {} m/s: {e}", args.speed))?;
    Ok(attainable(&ac, &t, env, &default_effectors(&ac))?)
}

pub fn run(args: &Args) -> Result<()> {
    let [i, j] = parse_axes::<2>(&args.axes)?;
    let env = args.condition.environment()?;
    let ac = load(&args.aircraft, ActuatorMode::External)?;
    let t0 = std::time::Instant::now();
    let study = Study::compute(&args.baseline, &args.overlay, |extra| compute(args, &env, extra))?;
    let (a, secs) = (&study.set, t0.elapsed().as_secs_f64());
    let axes_report = a.axes_report(&study.baseline);
    let (poly, hull) = (a.zonogon(i, j), a.hull(i, j));
    let facets = args.axes3.as_deref().map(|t| a.facets(parse_axes::<3>(t)?)).transpose()?;
    if args.json {
        print_report(
            &ac,
            &args.aircraft,
            json!({"airspeed_m_s": args.speed, "effectors": a.names,
            "vertex_count": a.vertices.len(), "time_s": secs, "axes": axes_report, "projection": {"x": AXES[i], "y": AXES[j], "hull": hull, "zonogon": poly},
            "generators": a.generators, "centre": a.centre, "vertices": a.vertices, "facets": facets}),
        )?;
    } else {
        println!("{}", attainable_headline(&ac, args.speed, a, secs));
        print!("{}", attainable_table(&axes_report));
        println!("on ({}, {}): nonlinear hull {} vertices, zonogon {}", AXES[i], AXES[j], hull.len(), poly.len());
    }
    crate::output::plot(&args.bars, |png| {
        let bars: Vec<_> = study.bars().into_iter().map(|(name, v)| vtol_plot::Bars { name, values: v.to_vec() }).collect();
        let title = format!("{}: authority over the baseline's at {} m/s", ac.name, args.speed);
        vtol_plot::bar_plot(png, &title, "normalised authority", &AXES.map(String::from), &bars)
    })?;
    let axes3 = parse_axes::<3>(args.axes3.as_deref().unwrap_or("lateral,vertical,yaw"))?;
    let solids = if args.plot3d.is_some() { study.solids(axes3)? } else { Vec::new() };
    crate::output::plot(&args.plot3d, |png| {
        let solids: Vec<_> = solids.into_iter().map(|(name, faces)| vtol_plot::Solid { name, faces }).collect();
        let (labels, title) =
            (axes3.map(|k| format!("{} ({})", AXES[k], AXIS_UNITS[k])), format!("{}: attainable set at {} m/s", ac.name, args.speed));
        vtol_plot::solid_plot(png, &title, labels.each_ref().map(String::as_str), &solids)
    })?;
    crate::output::plot(&args.plot, |png| {
        let series: Vec<Series> = study.projection(i, j, args.linearised).into_iter().map(Series::from).collect();
        let title = format!("{}: attainable ({}, {}) at {} m/s", ac.name, AXES[i], AXES[j], args.speed);
        let (x, y) = (format!("{} ({})", AXES[i], AXIS_UNITS[i]), format!("{} ({})", AXES[j], AXIS_UNITS[j]));
        vtol_plot::points_plot(png, &title, &x, &y, &series, series.len() - 1)
    })?;
    Ok(())
}
