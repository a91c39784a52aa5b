//! The session's PNG, beside its summary: commands against responses, one panel per axis (the paper's
//! Figure 25), titled by the quantity the axis's law commands, in its unit (under TRC the
//! pitch and roll panels are ground speeds in m/s); then the allocation's effector demands
//! as fractions of their ranges with the saturated stretches shaded (rotor speeds among them);
//! with a speed axis or flight-envelope bands, the airspeed against its command and the
//! altitude against the start's before them; a marker at each effector failure and at each
//! law engaged in flight on every panel.

use std::path::Path;

use vtol_control::laws::{Axis, CommandScaling, Law};
use vtol_plot::{panel_plot, Marker, Panel, PlotError, Series};

use super::monitor::{self, Monitor};
use super::summary::PlotOutline;

/// The panels of a session's plot (what [`write()`] draws).
pub fn panels(mon: &Monitor) -> Vec<Panel> {
    let laws = mon.laws();
    let mut markers: Vec<Marker> =
        mon.failure_times().into_iter().map(|(t, name)| Marker { x: t, label: format!("{name} failed at {t:.2} s") }).collect();
    // Laws engaged in flight: a marker each; an axis's panel keeps its session law's
    // quantity and shows the command only while that law flies.
    markers.extend(mon.law_switch_times().iter().map(|(t, what)| Marker { x: *t, label: format!("{what} engaged at {t:.2} s") }));
    let mut panels = Vec::new();
    for (ai, axis) in Axis::ALL.iter().enumerate() {
        let law = laws.of(*axis);
        let edge = |v: f64| CommandScaling::si_to_edge(law, v);
        let pts = |g: &dyn Fn(&monitor::Sample) -> f64| -> Vec<(f64, f64)> {
            mon.samples.plot_samples().iter().map(|s| (s.t, edge(g(s)))).filter(|p| p.1.is_finite()).collect()
        };
        let unit = CommandScaling::edge_unit(law);
        panels.push(Panel {
            title: format!("{}: {} ({}), {unit}", axis.name(), monitor::quantity(*axis, law), law.name().to_uppercase()),
            y_label: unit.into(),
            series: {
                // The command while the panel's law flies: one series per stretch (a line
                // across a stretch under another law would draw a command nobody gave).
                let mut runs = command_runs(mon.samples.plot_samples(), *axis, law, ai, &edge).into_iter();
                let mut series = vec![Series { name: "command".into(), points: runs.next().unwrap_or_default() }];
                series.push(Series { name: "response".into(), points: pts(&|s| monitor::response(s, *axis, law)) });
                series.extend(runs.map(|points| Series { name: "command (again)".into(), points }));
                series
            },
            markers: markers.clone(),
            ..Panel::default()
        });
    }
    // The flight envelope of a session with a speed axis or bands: airspeed against its
    // command, altitude against the start's.
    if laws.speed.is_some() || !mon.bands.bands().is_empty() {
        let samples = mon.samples.plot_samples();
        let h0 = samples.first().map_or(0.0, |s| -s.position_ned[2]);
        let mut speed = vec![Series { name: "airspeed".into(), points: samples.iter().map(|s| (s.t, s.airspeed)).collect() }];
        if laws.speed.is_some() {
            speed.insert(0, Series { name: "command".into(), points: mon.bands.speed_commands().to_vec() });
        }
        panels.push(Panel {
            title: "airspeed, m/s".into(),
            y_label: "m/s".into(),
            series: speed,
            markers: markers.clone(),
            ..Panel::default()
        });
        panels.push(Panel {
            title: "altitude, m".into(),
            y_label: "m".into(),
            series: vec![
                Series { name: "start".into(), points: samples.iter().map(|s| (s.t, h0)).collect() },
                Series { name: "altitude".into(), points: samples.iter().map(|s| (s.t, -s.position_ned[2])).collect() },
            ],
            markers: markers.clone(),
            ..Panel::default()
        });
    }
    let demands = mon.effectors.plot_samples();
    let count = demands.first().map_or(0, |d| d.fraction.len());
    panels.push(Panel {
        title: format!("effector demands, fraction of range: {} saturated steps (shaded)", mon.effectors.saturated_steps()),
        y_label: "fraction of range".into(),
        series: (0..count)
            .map(|i| Series { name: mon.effector_name(i), points: demands.iter().map(|d| (d.t, d.fraction[i])).collect() })
            .collect(),
        spans: mon.effectors.saturated_intervals(),
        markers,
    });
    panels
}

/// The (t, command) points of `axis` in edge units while `law` flies it, one list per
/// stretch between laws engaged in flight.
fn command_runs(samples: &[monitor::Sample], axis: Axis, law: Law, ai: usize, edge: &dyn Fn(f64) -> f64) -> Vec<Vec<(f64, f64)>> {
    let mut runs: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
    for s in samples {
        if s.laws.is_none_or(|l| l.of(axis) == law) {
            let v = edge(s.command[ai]);
            if let (true, Some(r)) = (v.is_finite(), runs.last_mut()) {
                r.push((s.t, v));
            }
        } else if runs.last().is_some_and(|r| !r.is_empty()) {
            runs.push(Vec::new());
        }
    }
    runs.retain(|r| !r.is_empty());
    runs
}

/// Draws the plot of the session `name` seen by `mon` into `path`; returns what it shows.
pub fn write(path: &Path, name: &str, mon: &Monitor) -> Result<PlotOutline, PlotError> {
    let panels = panels(mon);
    panel_plot(path, &format!("{name}: commands and responses, effector demands"), "time, s", &panels)?;
    Ok(PlotOutline {
        panels: panels.iter().map(|p| p.title.clone()).collect(),
        markers: panels.first().map(|p| p.markers.iter().map(|m| m.label.clone()).collect()).unwrap_or_default(),
    })
}
