//! `vtol sweep`: eigenmodes and hover power over a design parameter (paper section 7,
//! Figures 17-18): table of modes per value, root-locus PNG, power-versus-parameter PNG.

use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use serde_json::json;
use vtol_dynamics::analysis::sweep::{parse_range, reference_power, sweep};
use vtol_dynamics::model::ActuatorMode;

use crate::aircraft::{json_report, load, overrides, AircraftArgs};
use crate::condition::ConditionArgs;
use crate::format::{num, Table};
use vtol_plot::{self as plot, Series};

#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub aircraft: AircraftArgs,
    /// Airspeed of the trim point, m/s.
    #[arg(long, value_name = "M_S", default_value_t = 0.0)]
    pub speed: f64,
    #[command(flatten)]
    pub condition: ConditionArgs,
    /// Machine-readable output.
    #[arg(long)]
    pub json: bool,
    /// Root-locus PNG (real vs imaginary part, one series per value).
    #[arg(long, value_name = "PNG")]
    pub plot: Option<PathBuf>,
    /// Total power versus the parameter, PNG.
    #[arg(long, value_name = "PNG")]
    pub power_plot: Option<PathBuf>,
}

pub fn run(args: &Args) -> Result<()> {
    if !(args.speed.is_finite() && args.speed >= 0.0) {
        bail!("--speed {}: must be a finite speed ≥ 0", args.speed);
    }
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
        println!(
            "{}",
            serde_json::to_string_pretty(&json_report(
                &ac,
                &args.aircraft,
                json!({"parameter": param, "airspeed_m_s": args.speed, "points": out})
            ))?
        );
    } else {
        println!("{} swept over {param} at {} m/s ({} values)", ac.name, args.speed, values.len());
        let mut t =
            Table::new(["value", "power_kw", "P/P_ref", "pitch_deg", "eigenvalue", "label"].map(String::from).to_vec()).left_align(&[5]);
        for p in &points {
            match &p.outcome {
                Ok(s) => {
                    for (k, m) in s.modes.iter().enumerate() {
                        let ev = if m.eigenvalue_im == 0.0 {
                            num(m.eigenvalue_re, 4)
                        } else {
                            format!("{} ± {}i", num(m.eigenvalue_re, 4), num(m.eigenvalue_im, 4))
                        };
                        let head = if k == 0 {
                            vec![
                                num(p.value, 4),
                                num(s.total_power_w / 1e3, 5),
                                p0.map_or("-".into(), |p0| num(s.total_power_w / p0, 6)),
                                num(s.trim.pitch_rad.to_degrees(), 4),
                            ]
                        } else {
                            vec![String::new(); 4]
                        };
                        let mut row = head;
                        row.extend([ev, m.label.clone()]);
                        t.row(row);
                    }
                }
                Err(e) => t.row(vec![num(p.value, 4), format!("untrimmable: {e}")]),
            }
        }
        print!("{}", t.render());
    }
    if let Some(png) = &args.plot {
        let series: Vec<Series> = points
            .iter()
            .filter_map(|p| {
                p.outcome.as_ref().ok().map(|s| Series {
                    name: format!("{param} = {}", num(p.value, 4)),
                    points: s
                        .modes
                        .iter()
                        .flat_map(|m| {
                            let v = vec![(m.eigenvalue_re, m.eigenvalue_im)];
                            if m.eigenvalue_im > 0.0 {
                                [v, vec![(m.eigenvalue_re, -m.eigenvalue_im)]].concat()
                            } else {
                                v
                            }
                        })
                        .collect(),
                })
            })
            .collect();
        vtol_plot::points_plot(png, &format!("{}: eigenvalues over {param}", ac.name), "Re λ (1/s)", "Im λ (rad/s)", &series, 0)?;
        eprintln!("wrote {}", png.display());
    }
    if let Some(png) = &args.power_plot {
        let pts: Vec<(f64, f64)> =
            points.iter().filter_map(|p| p.outcome.as_ref().ok().map(|s| (p.value, s.total_power_w / 1e3))).collect();
        plot::line_plot(
            png,
            &format!("{}: total power at {} m/s", ac.name, args.speed),
            &param,
            "power (kW)",
            &[Series { name: "total rotor power".into(), points: pts }],
        )?;
        eprintln!("wrote {}", png.display());
    }
    Ok(())
}
