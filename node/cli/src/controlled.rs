//! `vtol simulate --controller C --waypoints FILE`: a waypoint flight with one of the paper's
//! controllers (section 8, Figure 20); the flight itself is `vtol_control::controllers`.

use anyhow::{Context, Result};
use vtol_control::controllers::flight::{fly, FailureEvent, FlightOptions};
use vtol_control::controllers::waypoints::WaypointPlan;
use vtol_control::controllers::{ControllerKind, Limits};
use vtol_dynamics::model::ActuatorMode;
use vtol_plot::{panel_plot, Panel, Series};

use crate::aircraft::{load, print_report};
use crate::simulate::Args;

pub fn run(args: &Args, kind: ControllerKind, waypoints: &std::path::Path) -> Result<()> {
    let ac = load(&args.aircraft, ActuatorMode::External)?;
    let text = vtol_messages::files::read_text(waypoints).with_context(|| format!("cannot read {}", waypoints.display()))?;
    let plan = WaypointPlan::parse(&text, &waypoints.display().to_string())?;
    let failure = args.fail.as_deref().map(FailureEvent::parse).transpose().map_err(|e| anyhow::anyhow!("--fail {e}"))?;
    let options = FlightOptions { dt_s: args.dt, failure, ..FlightOptions::new(kind).scheduled(!args.no_schedule) };
    let report = fly(&ac, &args.condition.environment()?, &plan, &options)?;
    let csv = args.output_dir.file(args.output.as_deref(), "simulate", &args.aircraft.aircraft, "flight.csv")?;
    std::fs::write(&csv, report.to_csv()).with_context(|| format!("cannot write {}", csv.display()))?;
    let png = args.output_dir.file(args.plot.as_deref(), "simulate", &args.aircraft.aircraft, "flight.png")?;
    let track = png.with_file_name("track.png");
    let title = format!("{} {} on {}", ac.name, report.controller, report.trajectory);
    let track_series: Vec<Series> = report.track().into_iter().map(Series::from).collect();
    vtol_plot::line_plot(&track, &title, "east (m)", "north (m)", &track_series)?;
    let panels = report.panels(&Limits::of(&ac)).into_iter();
    let panels: Vec<Panel> = panels.map(|p| Panel::of(p.title, p.y_label, p.curves.into_iter().map(Series::from).collect())).collect();
    panel_plot(&png, &title, "time (s)", &panels)?;
    let files =
        serde_json::json!({"csv": csv.display().to_string(), "plot": png.display().to_string(), "track": track.display().to_string()});
    if args.json {
        return print_report(&ac, &args.aircraft, serde_json::json!({"flight": report, "files": files}));
    }
    print!("{}", report.summary());
    println!("wrote {}, {} and {}", csv.display(), png.display(), track.display());
    Ok(())
}
