//! `vtol trim --optimal CRITERION`: the paper's Figure 15 (section 6): one curve per fixed
//! trim strategy (where it trims) and the optimal trim over all effectors with free pitch.

use anyhow::{bail, Result};
use serde_json::{json, Value};
use vtol_dynamics::analysis::optimal_trim::{fixed_strategies, optimal_trim, strategy_trims, Method, OptimalTrimOptions};
use vtol_dynamics::dynamics::Environment;
use vtol_dynamics::model::ActuatorMode;
use vtol_dynamics::trim::parse_speeds;

use crate::aircraft::{json_report, load, short_hash};
use crate::format::{fixed, speed, Table};
use crate::trim::{CriterionArg, MethodArg};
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
    let mut header = vec!["airspeed_m_s".to_string()];
    header.extend(strats.iter().map(|s| format!("{}_kw", s.name)));
    header.extend(["optimal_kw".into(), "optimal_pitch_deg".into(), "criterion".into(), "ms".into()]);
    let mut table = Table::new(header);
    let mut curves: Vec<plot::Series> = strats.iter().map(|s| plot::Series { name: s.name.clone(), points: Vec::new() }).collect();
    curves.push(plot::Series { name: format!("{} optimal", criterion.criterion().name()), points: Vec::new() });
    let mut points = Vec::new();
    let mut failed = Vec::new();
    for &s in &speeds {
        let c = args.condition.condition(&ac, s).map_err(|e| anyhow::anyhow!(e))?;
        let mut row = vec![speed(s)];
        let strategy_trims = strategy_trims(&ac, &c, &env, &strats);
        for (k, t) in strategy_trims.iter().enumerate() {
            row.push(t.total_power_w.map_or("-".into(), |p| fixed(p / 1e3, 3)));
            if let Some(p) = t.total_power_w {
                curves[k].points.push((s, p / 1e3));
            }
        }
        let t0 = std::time::Instant::now();
        let o = optimal_trim(&ac, &c, &env, &opts);
        let ms = t0.elapsed().as_secs_f64() * 1e3;
        match &o {
            Ok(o) => {
                row.extend([
                    fixed(o.trim.total_power_w / 1e3, 3),
                    fixed(o.trim.pitch_rad.to_degrees(), 2),
                    format!("{:.6e}", o.value),
                    format!("{ms:.0}"),
                ]);
                curves.last_mut().expect("optimal curve").points.push((s, o.trim.total_power_w / 1e3));
            }
            Err(e) => {
                row.push(format!("optimal: {e}"));
                failed.push(s);
            }
        }
        table.row(row);
        let mut p = json!({"airspeed_m_s": s, "strategies": strategy_trims, "time_ms": ms});
        p["optimal"] = match &o {
            Ok(o) => json!(o.report(&ac)),
            Err(e) => json!({"trimmed": false, "error": e.to_string()}),
        };
        points.push(p);
    }
    let plot_path = if !args.wants_plot(speeds.len()) {
        None
    } else {
        let path = args.plot_path("optimal_power.png")?;
        let title = format!("{}: power vs speed by trim strategy", ac.name);
        match plot::line_plot(&path, &title, "airspeed (m/s)", "power (kW)", &curves) {
            Ok(()) => Some(path),
            Err(e) => {
                eprintln!("warning: the plot was not written: {:#}", anyhow::Error::from(e));
                None
            }
        }
    };
    if args.json {
        let out: Value = json_report(
            &ac,
            &args.aircraft,
            json!({"criterion": criterion.criterion().name(),
            "method": format!("{method:?}").to_lowercase(), "points": points, "plot": plot_path.as_ref().map(|p| p.display().to_string())}),
        );
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        println!(
            "{} (hash {}), optimal trim minimising {} ({:?} method); strategy columns: total power of each fixed strategy's trim",
            ac.name,
            short_hash(&ac),
            criterion.criterion().name(),
            method
        );
        print!("{}", table.render());
    }
    if let Some(p) = &plot_path {
        eprintln!("wrote the power-versus-speed plot to {}", p.display());
    }
    if !failed.is_empty() {
        bail!("no optimal trim at {} of {} speed(s): {:?} m/s", failed.len(), speeds.len(), failed);
    }
    Ok(())
}
