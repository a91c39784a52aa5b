//! The paper's Rotor Performance Model fitted to BEMT (paper section 5), to the project's thresholds: hover power
//! within 3 % and forward-flight power within 10 % over μ ≤ 0.3.
//!
//! The rotor: the Lift+Cruise lift rotor (`aircraft/lift_cruise.toml`: R = 1.244 m, 3
//! blades, chord 0.156 m, fixed pitch, performance model C_zm 0.75, C_xp 0.012, κ 1.15)
//! given a BEMT blade (`tests/data/lift_rotor_bemt_model.txt`: linear twist 22° → 10°, the
//! NACA 0012 fit of `aircraft/helicopter.toml`, 8 × 12 elements, uniform momentum inflow).
//! Reference points from the BEMT at sea level: hover at 80-115 % of the 1265 rpm hover
//! speed, and edgewise flight (level disc) at μ = 0.05…0.30 at 1265 rpm. The performance
//! model is compared at the BEMT's thrust (thrust control), see `rotor::performance_fit`.

use glam::DVec3;
use vtol_dynamics::rotor::performance_fit::{fit_performance, reference_points};
use vtol_dynamics::rotor::{Rotor, RotorModel};

const LIFT_ROTOR_PERFORMANCE: &str = r#"{ radius_m = 1.244, blades = 3, spin = "ccw", model = { type = "performance", chord_m = 0.156, czm = 0.75, czm_max = 1.2, cxp = 0.012, kappa = 1.15, tip_loss = 0.97, pitch = "fixed" } }"#;

fn rotor(text: &str) -> Rotor {
    let t: toml::Table = toml::from_str(&format!("r = {text}")).unwrap();
    t["r"].clone().try_into().unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn performance_model_fitted_to_bemt() {
    let bemt_model = include_str!("data/lift_rotor_bemt_model.txt").trim();
    let perf = rotor(LIFT_ROTOR_PERFORMANCE);
    let bemt = rotor(&format!(r#"{{ radius_m = 1.244, blades = 3, spin = "ccw", {bemt_model} }}"#));
    assert!(matches!(bemt.model, RotorModel::Bemt(_)));
    let omega = 1265.0 * std::f64::consts::PI / 30.0;
    let tip = omega * 1.244;
    let mut conditions: Vec<(DVec3, f64)> = [0.8, 0.9, 1.0, 1.05, 1.15].iter().map(|k| (DVec3::ZERO, k * omega)).collect();
    let mus = [0.05, 0.1, 0.15, 0.2, 0.25, 0.3];
    conditions.extend(mus.iter().map(|mu| (DVec3::new(mu * tip, 0.0, 0.0), omega)));
    let points = reference_points(&bemt, &conditions, 1.225).unwrap();
    let before: Vec<f64> = points
        .iter()
        .map(|p| {
            let (_, pw) = vtol_dynamics::rotor::performance_fit::predict(&perf, p);
            (pw - p.power_w) / p.power_w
        })
        .collect();
    let fit = fit_performance(&perf, &points).unwrap();
    let RotorModel::Performance(m) = &fit.rotor.model else { unreachable!() };
    println!("fitted C_zm {:.4}, C_xp {:.5}, κ {:.4} ({} iterations); file: 0.75, 0.012, 1.15", m.czm, m.cxp, m.kappa, fit.iterations);
    println!("| point | μ | BEMT T (N) | BEMT P (kW) | power error, file values | power error, fitted | speed error, fitted |");
    for (i, p) in points.iter().enumerate() {
        println!(
            "| {i} | {:.2} | {:.0} | {:.1} | {:+.1} % | {:+.2} % | {:+.2} % |",
            p.advance_ratio(1.244),
            p.thrust_n,
            p.power_w / 1e3,
            100.0 * before[i],
            100.0 * fit.power_errors[i],
            100.0 * fit.speed_errors[i]
        );
    }
    let n_hover = 5;
    let hover_max = fit.power_errors[..n_hover].iter().fold(0.0f64, |a, e| a.max(e.abs()));
    let forward_max = fit.power_errors[n_hover..].iter().fold(0.0f64, |a, e| a.max(e.abs()));
    println!("max |power error|: hover {:.2} %, forward flight (μ ≤ 0.3) {:.2} %", 100.0 * hover_max, 100.0 * forward_max);
    // The issue's thresholds, on every point.
    assert!(hover_max <= 0.03, "hover power error {hover_max}");
    assert!(forward_max <= 0.10, "forward-flight power error {forward_max}");
    // A physical fit: κ ≥ 1 (induced losses beyond ideal), C_zm within the blade's range.
    assert!(m.kappa >= 1.0 && (0.2..1.2).contains(&m.czm), "{m:?}");
}
