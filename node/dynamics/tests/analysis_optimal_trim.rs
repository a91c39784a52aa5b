//! Optimal trim (paper section 6): the optimum is a trim, is no worse than any fixed
//! strategy or the reference optimiser, beats every fixed strategy in the transition, and
//! equals the unique trim of a square configuration.

use std::time::Instant;

use vtol_dynamics::analysis::optimal_trim::{optimal_trim, Criterion, Method, OptimalTrimOptions};
use vtol_dynamics::description;
use vtol_dynamics::dynamics::Environment;
use vtol_dynamics::model::{ActuatorMode, Aircraft};
use vtol_dynamics::trim::{trim, FlightCondition, TrimControls, TrimOptions};

fn load(file: &str) -> Aircraft {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../aircraft").join(file);
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let loaded = description::parse(&text, &path.display().to_string(), &[]).unwrap_or_else(|e| panic!("{e}"));
    Aircraft::build(&loaded, ActuatorMode::External).unwrap()
}

fn strategies() -> Vec<(&'static str, TrimOptions)> {
    let m = |modes: &[&str]| TrimControls::Mixers(modes.iter().map(|s| s.to_string()).collect());
    vec![
        ("hover", TrimOptions { controls: m(&["hover"]), ..TrimOptions::default() }),
        ("airplane", TrimOptions { controls: m(&["airplane"]), ..TrimOptions::default() }),
        ("hover+airplane", TrimOptions { controls: m(&["hover", "airplane"]), ..TrimOptions::default() }),
        ("all", TrimOptions::default()),
        ("hover+airplane, pitch level", TrimOptions { controls: m(&["hover", "airplane"]), free_pitch: false, ..TrimOptions::default() }),
    ]
}

/// Optimum vs every fixed strategy and the reference SQP over the Figure 15 speeds.
/// Tolerances: p = 1e-6 m/s² on the residual (the options' default); "no worse" allows
/// 1e-9 relative (the criterion's round-off near the optimum); the SQP agreement is
/// checked as kernel ≤ SQP·(1 + 1e-6) (both are local methods from the same starts; the
/// kernel search must be no worse than the reference).
#[test]
fn lift_cruise_power_optimum_beats_every_strategy() {
    let ac = load("lift_cruise.toml");
    let env = Environment::default();
    let mut best_gain = 0.0f64;
    for speed in [0.0, 10.0, 20.0, 30.0, 40.0, 50.0, 60.0] {
        let c = FlightCondition::level(speed);
        let t0 = Instant::now();
        let k = optimal_trim(&ac, &c, &env, &OptimalTrimOptions::default()).unwrap();
        let tk = t0.elapsed();
        let t0 = Instant::now();
        let s = optimal_trim(&ac, &c, &env, &OptimalTrimOptions { method: Method::Sqp, ..Default::default() }).unwrap();
        let ts = t0.elapsed();
        assert!(k.residual_norm <= 1e-6, "{speed} m/s: residual {}", k.residual_norm);
        let mut min_fixed = f64::INFINITY;
        let mut line = format!(
            "{speed:4} m/s: kernel {:.3} kW ({:.1} ms, {} evals), sqp {:.3} kW ({:.1} ms, {} evals)",
            k.value / 1e3,
            tk.as_secs_f64() * 1e3,
            k.evaluations,
            s.value / 1e3,
            ts.as_secs_f64() * 1e3,
            s.evaluations
        );
        for (name, o) in strategies() {
            if let Ok(t) = trim(&ac, &c, &env, &o) {
                line += &format!(", {name} {:.3}", t.total_power_w / 1e3);
                assert!(k.value <= t.total_power_w * (1.0 + 1e-9), "{speed} m/s: optimum {} W > {name} {} W", k.value, t.total_power_w);
                min_fixed = min_fixed.min(t.total_power_w);
            }
        }
        println!("{line}");
        assert!(k.value <= s.value * (1.0 + 1e-6), "{speed} m/s: kernel {} W vs SQP {} W", k.value, s.value);
        best_gain = best_gain.max(1.0 - k.value / min_fixed);
    }
    assert!(best_gain >= 0.05, "best gain over every fixed strategy only {:.2} %", 100.0 * best_gain);
}

/// Square configuration: the quadrotor in hover has 4 rotors + roll + pitch for 6
/// equations; the trim is unique and the optimum must be it (power to 1e-9 relative,
/// effectors to 1e-6 of their range: the trim's own convergence).
#[test]
fn square_configuration_optimum_is_the_unique_trim() {
    let ac = load("quadrotor.toml");
    let env = Environment::default();
    let c = FlightCondition::level(0.0);
    let t = trim(&ac, &c, &env, &TrimOptions::default()).unwrap();
    for method in [Method::Kernel, Method::Sqp] {
        for criterion in [Criterion::Power, Criterion::MaxThrust] {
            let o = optimal_trim(&ac, &c, &env, &OptimalTrimOptions { method, criterion, random_starts: 2, ..Default::default() }).unwrap();
            assert!(
                (o.trim.total_power_w - t.total_power_w).abs() <= 1e-9 * t.total_power_w,
                "{method:?} {criterion:?}: {} vs {}",
                o.trim.total_power_w,
                t.total_power_w
            );
            for (i, e) in ac.effectors.iter().enumerate() {
                assert!((o.trim.effectors[i] - t.effectors[i]).abs() <= 1e-6 * (e.max - e.min), "{method:?}: {}", e.name);
            }
        }
    }
}

/// Steep climbs: the optimal trim's climb-angle equation has a simple root on every
/// non-vertical path (as the standard trim's), so the Lift+Cruise trims optimally at 30°, 60°,
/// 80°, 89° and 89.9° of climb at 15 m/s. Checked: the residual within the options' 1e-6, the
/// trimmed air-relative path angle equal to the condition's within 1e-6 rad (the residual's
/// tolerance over g), and the optimum's power no worse than the standard trim's (1e-9
/// relative, round-off at the optimum).
#[test]
fn lift_cruise_trims_optimally_on_steep_climbs() {
    let ac = load("lift_cruise.toml");
    let env = Environment::default();
    for deg in [30.0f64, 60.0, 80.0, 89.0, 89.9] {
        let c = FlightCondition { climb_angle_rad: deg.to_radians(), ..FlightCondition::level(15.0) };
        let o = optimal_trim(&ac, &c, &env, &OptimalTrimOptions::default()).unwrap_or_else(|e| panic!("{deg}°: {e}"));
        assert!(o.residual_norm <= 1e-6, "{deg}°: residual {}", o.residual_norm);
        let rb = vtol_dynamics::state::RigidBody::read(&o.trim.state);
        let v = rb.velocity_ned();
        let gamma = (-v.z).atan2(v.x.hypot(v.y));
        assert!((gamma - c.climb_angle_rad).abs() < 1e-6, "{deg}°: path angle {} deg", gamma.to_degrees());
        let standard = trim(&ac, &c, &env, &TrimOptions::default()).unwrap_or_else(|e| panic!("{deg}°, standard: {e}"));
        assert!(
            o.trim.total_power_w <= standard.total_power_w * (1.0 + 1e-9),
            "{deg}°: {} W against {}",
            o.trim.total_power_w,
            standard.total_power_w
        );
    }
}
