//! The plots of docs/validation.md, "Rotor fidelity", drawn as the paper's Figure 2: BEMT
//! from the UIUC geometry with one airfoil fitted on the APC 10x7 sweeps (as
//! `vtol-dynamics/tests/bemt_uiuc.rs`) and the Rotor Performance model (momentum theory and
//! power balance, its C_zm, C_xp and κ fitted to that BEMT over the sweep's J at the middle
//! rpm, as the paper validated one model against the other), CT and CP versus J against the
//! measured sweeps of each propeller (markers, no line: the points of several rpm scatter),
//! one PNG per propeller.
//!
//! Written to a scratch folder (checked: four PNG files); with `VTOL_WRITE_DOCS=1` into
//! `docs/validation/` (the committed plots were made so:
//! `VTOL_WRITE_DOCS=1 cargo test --workspace --release --test rotor_validation_plots`).

use std::path::PathBuf;

use glam::DVec3;
use vtol_plot::{chart_plot, Chart, Series, Style};
#[path = "../../dynamics/tests/uiuc/mod.rs"]
mod uiuc;

use uiuc::{rotor, start_airfoil, sweeps, PROPS};
use vtol_dynamics::rotor::bemt_fit::{coefficients, fit_propeller_airfoil, mean_relative_errors, PROPELLER_PARAMS};
use vtol_dynamics::rotor::performance_fit::{fit_performance, reference_points};
use vtol_dynamics::rotor::{PerformanceModel, Pitch, Rotor, RotorModel};

/// The Rotor Performance model of `bemt` (same radius and blades, its mean chord), fitted to
/// the BEMT's thrust and power at `rpm` over axial advance ratios 0 to `jmax` (positive
/// thrust only).
fn performance_model(bemt: &Rotor, rpm: f64, jmax: f64) -> Rotor {
    let RotorModel::Bemt(b) = &bemt.model else { unreachable!() };
    let chord = bemt.radius_m * b.sections.iter().map(|s| s.chord_over_radius).sum::<f64>() / b.sections.len() as f64;
    let start = Rotor {
        model: RotorModel::Performance(PerformanceModel {
            chord_m: chord,
            czm: 0.5,
            czm_max: 1.5,
            cxp: 0.015,
            kappa: 1.15,
            tip_loss: 0.97,
            pitch: Pitch::Fixed,
            tip_speed_m_s: None,
            czm_per_collective_rad: 0.0,
        }),
        ..bemt.clone()
    };
    let n = rpm / 60.0;
    let omega = std::f64::consts::TAU * n;
    let conditions: Vec<(DVec3, f64)> = (0..=8)
        .map(|k| jmax * k as f64 / 8.0)
        .filter(|&j| coefficients(bemt, rpm, j).0 > 0.01)
        .map(|j| (DVec3::new(0.0, 0.0, -j * n * 2.0 * bemt.radius_m), omega))
        .collect();
    let points = reference_points(bemt, &conditions, 1.225).unwrap();
    fit_performance(&start, &points).unwrap().rotor
}

#[test]
fn uiuc_ct_cp_plots() {
    let start = start_airfoil();
    let fitted = fit_propeller_airfoil(&rotor("10x7", 10.0, start, 0.0), &sweeps("10x7", &PROPS[2].3), &PROPELLER_PARAMS, 0.02).unwrap();
    let RotorModel::Bemt(m) = &fitted.model else { unreachable!() };
    let airfoil = m.airfoil.clone();
    let out = if std::env::var_os("VTOL_WRITE_DOCS").is_some() {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../docs/validation")
    } else {
        std::env::temp_dir().join(format!("vtol-rotor-plots-{}", std::process::id()))
    };
    std::fs::create_dir_all(&out).unwrap();
    for (name, d, _, files) in PROPS {
        let r = rotor(name, d, airfoil.clone(), m.reynolds_lift_exponent);
        let mut pts = sweeps(name, &files);
        pts.sort_by(|a, b| a.j.total_cmp(&b.j));
        let (et, ep, n) = mean_relative_errors(&r, &pts, 0.02);
        // Model curves at the lowest and highest sweep rpm (the Reynolds scaling of lift
        // makes the coefficients depend on rpm at a fixed J).
        let jmax = pts.iter().map(|p| p.j).fold(0.0, f64::max);
        let curve = |rpm: f64| -> Vec<(f64, (f64, f64))> {
            (0..=40).map(|k| jmax * k as f64 / 40.0).map(|j| (j, coefficients(&r, rpm, j))).collect()
        };
        let (lo, hi) = (pts.iter().map(|p| p.rpm).fold(f64::INFINITY, f64::min), pts.iter().map(|p| p.rpm).fold(0.0, f64::max));
        let (c_lo, c_hi) = (curve(lo), curve(hi));
        let model =
            |c: &[(f64, (f64, f64))], ct: bool| -> Vec<(f64, f64)> { c.iter().map(|(j, v)| (*j, if ct { v.0 } else { v.1 })).collect() };
        let mid = 0.5 * (lo + hi);
        let perf = performance_model(&r, mid, jmax);
        let c_perf: Vec<(f64, (f64, f64))> = (0..=40).map(|k| jmax * k as f64 / 40.0).map(|j| (j, coefficients(&perf, mid, j))).collect();
        let series = [
            Series { name: "CT measured".into(), points: pts.iter().map(|p| (p.j, p.ct)).collect() },
            Series { name: format!("CT BEMT ({lo:.0} rpm)"), points: model(&c_lo, true) },
            Series { name: format!("CT BEMT ({hi:.0} rpm)"), points: model(&c_hi, true) },
            Series { name: format!("CT performance ({mid:.0} rpm)"), points: model(&c_perf, true) },
            Series { name: "CP measured".into(), points: pts.iter().map(|p| (p.j, p.cp)).collect() },
            Series { name: format!("CP BEMT ({lo:.0} rpm)"), points: model(&c_lo, false) },
            Series { name: format!("CP BEMT ({hi:.0} rpm)"), points: model(&c_hi, false) },
            Series { name: format!("CP performance ({mid:.0} rpm)"), points: model(&c_perf, false) },
        ];
        // As the paper's Figure 2: measured points as markers (grey CT, brown CP), BEMT in blue (light
        // at the higher rpm), the performance model in red.
        let styles = [Style::Markers, Style::Line, Style::Line, Style::Line];
        let colors = [7, 0, 9, 1];
        let cp_colors = [5, 0, 9, 1];
        let png = out.join(format!("uiuc_apc_{}_ct_cp.png", name));
        let title = format!("APC {name}E: mean |error| CT {:.1} %, CP {:.1} % ({n} points, CT > 0.02)", 100.0 * et, 100.0 * ep);
        let chart = Chart {
            title: &title,
            x_label: "advance ratio J",
            y_label: "CT, CP",
            series: &series,
            styles: &[styles, styles].concat(),
            colors: &[colors, cp_colors].concat(),
            y_from_zero: true,
        };
        chart_plot(&png, &chart).unwrap();
        let bytes = std::fs::read(&png).unwrap();
        assert!(bytes.starts_with(&[0x89, b'P', b'N', b'G']), "{}", png.display());
        println!("{}: {title}", png.display());
    }
}
