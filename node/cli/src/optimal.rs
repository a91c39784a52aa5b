//! `vtol trim --optimal CRITERION`: the paper's Figure 15 (section 6): one curve per fixed
//! trim strategy (where it trims) and the optimal trim over all effectors with free pitch.

use anyhow::{bail, Result};
use serde_json::{json, Value};
use vtol_dynamics::analysis::optimal_trim::{optimal_trim, Method, OptimalTrimOptions};
use vtol_dynamics::dynamics::Environment;
use vtol_dynamics::model::ActuatorMode;
use vtol_dynamics::trim::{parse_speeds, trim, TrimControls, TrimOptions};

use crate::aircraft::{json_report, load, short_hash};
use crate::format::{fixed, speed, Table};
use crate::trim::{CriterionArg, MethodArg};
use vtol_plot as plot;

/// The fixed strategies of Figure 15 that the file's mixers allow.
fn strategies(modes: &[String]) -> Vec<(String, TrimOptions)> {
    let m = |v: &[&String]| TrimControls::Mixers(v.iter().map(|s| s.to_string()).collect());
    let mut out = Vec::new();
    for mode in modes {
        out.push((format!("{mode} mixers"), TrimOptions { controls: m(&[mode]), ..TrimOptions::default() }));
    }
    if modes.len() > 1 {
        let all: Vec<&String> = modes.iter().collect();
        out.push((format!("{} mixers", modes.join("+")), TrimOptions { controls: m(&all), ..TrimOptions::default() }));
        out.push((
            format!("{} mixers, pitch level", modes.join("+")),
            TrimOptions { controls: m(&all), free_pitch: false, ..TrimOptions::default() },
        ));
    }
    out.push(("all effectors (min-norm)".into(), TrimOptions::default()));
    out
}

pub fn run(args: &crate::trim::Args, criterion: CriterionArg) -> Result<()> {
    let ac = load(&args.aircraft, ActuatorMode::External)?;
    let speeds = parse_speeds(&args.speed)?;
    let env = Environment::default();
    let modes: Vec<String> = ac.description.mixers.keys().cloned().collect();
    let strats = strategies(&modes);
    let method = match args.method {
        MethodArg::Kernel => Method::Kernel,
        MethodArg::Sqp => Method::Sqp,
    };
    let opts = OptimalTrimOptions { criterion: criterion.criterion(), method, ..Default::default() };
    let mut header = vec!["airspeed_m_s".to_string()];
    header.extend(strats.iter().map(|(n, _)| format!("{n}_kw")));
    header.extend(["optimal_kw".into(), "optimal_pitch_deg".into(), "criterion".into(), "ms".into()]);
    let mut table = Table::new(header);
    let mut curves: Vec<plot::Series> = strats.iter().map(|(n, _)| plot::Series { name: n.clone(), points: Vec::new() }).collect();
    curves.push(plot::Series { name: format!("{} optimal", criterion.criterion().name()), points: Vec::new() });
    let mut points = Vec::new();
    let mut failed = Vec::new();
    for &s in &speeds {
        let c = args.condition.condition(&ac, s).map_err(|e| anyhow::anyhow!(e))?;
        let mut row = vec![speed(s)];
        let mut strategy_json = Vec::new();
        for (k, (name, o)) in strats.iter().enumerate() {
            match trim(&ac, &c, &env, o) {
                Ok(t) => {
                    row.push(fixed(t.total_power_w / 1e3, 3));
                    curves[k].points.push((s, t.total_power_w / 1e3));
                    strategy_json.push(
                        json!({"strategy": name, "trimmed": true, "total_power_w": t.total_power_w, "pitch_deg": t.pitch_rad.to_degrees()}),
                    );
                }
                Err(e) => {
                    row.push("-".into());
                    strategy_json.push(json!({"strategy": name, "trimmed": false, "error": e.to_string()}));
                }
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
        let mut p = json!({"airspeed_m_s": s, "strategies": strategy_json, "time_ms": ms});
        p["optimal"] = match &o {
            Ok(o) => {
                let mut v = json!(o.trim.report(&ac));
                v["criterion_value"] = json!(o.value);
                v["minimum_norm_value"] = json!(o.minimum_norm_value);
                v["starts"] = json!(o.starts);
                v["evaluations"] = json!(o.evaluations);
                v
            }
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
