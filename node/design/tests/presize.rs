//! The presizing loop: the fixed point from three starting masses, the growth factor
//! against converged designs, the aircraft at the converged mass, and the refusals.

use std::path::Path;

use vtol_design::presize::{growth_factor, minimise, presize, presize_from, sweep, Design, PresizeError, ScalingPlan, Variable};
use vtol_dynamics::model::ActuatorMode;
use vtol_dynamics::simulation::load_aircraft;

const QUAD: &str = "../../designs/quadrotor_delivery.toml";
const LIFT_CRUISE: &str = "../../designs/lift_cruise_urban.toml";

fn design(path: &str, sets: &[(&str, f64)]) -> Design {
    let sets: Vec<(String, f64)> = sets.iter().map(|(p, v)| (p.to_string(), *v)).collect();
    Design::load(Path::new(path), &sets).unwrap()
}

/// The quadrotor's trims are unique, so f(m) is smooth to round-off and the secant
/// iteration reaches the design's tolerance of 1e-9: from 0.5, 1.5 and 6 kg (a third, the
/// file's and four times the converged mass) the gross masses agree within 1e-6 relative.
#[test]
fn the_fixed_point_is_the_same_from_three_starting_masses() {
    let d = design(QUAD, &[]);
    let masses: Vec<f64> = [0.5, 1.5, 6.0].iter().map(|&m0| presize_from(&d, m0).unwrap().gross_mass_kg).collect();
    for m in &masses {
        assert!((m - masses[1]).abs() < 1e-6 * masses[1], "{masses:?}");
    }
    let p = presize(&d).unwrap();
    assert!(p.last().residual.abs() < 1e-9);
    assert!(p.iterations.len() <= 10, "{} evaluations", p.iterations.len());
}

/// The Lift+Cruise's trims are not unique (17 effectors): the loop continues every
/// mission's trims from the trims at the design's starting mass (`presize/solve.rs`), which
/// makes f(m) one smooth function of m, so that its fixed point is reached to the design's
/// tolerance (a residual of 1e-7, the gross mass within 3e-7) and from 1,500, 2,700 and
/// 5,000 kg the gross masses agree within 1e-6 relative (measured: within 7e-8, 4 to 5
/// evaluations each).
#[test]
fn the_lift_cruise_converges_from_three_starting_masses() {
    let d = design(LIFT_CRUISE, &[]);
    let runs: Vec<_> = [1500.0, 2700.0, 5000.0].iter().map(|&m0| presize_from(&d, m0).unwrap()).collect();
    let masses: Vec<f64> = runs.iter().map(|p| p.gross_mass_kg).collect();
    for (p, m) in runs.iter().zip(&masses) {
        assert!((m - masses[1]).abs() < 1e-6 * masses[1], "{masses:?}");
        assert!(p.last().residual.abs() < d.file.convergence.relative_tolerance, "{}", p.last().residual);
    }
    eprintln!("lift+cruise: {masses:?}, evaluations {:?}", runs.iter().map(|p| p.iterations.len()).collect::<Vec<_>>());
}

/// d(gross)/d(payload) of the implicit function theorem, 1/(1 − ∂f/∂m), against the central
/// difference of two converged designs at payload ± 10 %: the two agree to 1e-3 relative
/// (the finite differences' truncation, f being close to linear in m).
#[test]
fn the_growth_factor_matches_a_finite_difference_of_converged_designs() {
    let d = design(QUAD, &[]);
    let p = presize(&d).unwrap();
    let g = growth_factor(&d, &p).unwrap();
    let payload = d.file.design.payload_kg;
    let dp = 0.1 * payload;
    let at = |pl: f64| presize(&design(QUAD, &[("design.payload_kg", pl)])).unwrap().gross_mass_kg;
    let fd = (at(payload + dp) - at(payload - dp)) / (2.0 * dp);
    assert!(g > 1.0, "every kg of payload carries more than a kg: {g}");
    assert!((g - fd).abs() < 1e-3 * fd, "growth factor {g}, finite difference of converged designs {fd}");
}

/// The same for the Lift+Cruise, whose f(m) is smooth by the continuation of its trims:
/// the growth factor of the implicit function theorem against the central difference of
/// converged designs at payload ± 10 %, within 1e-3 (measured: 2.9748 and 2.9754).
#[test]
fn the_lift_cruise_growth_factor_matches_a_finite_difference_of_converged_designs() {
    let d = design(LIFT_CRUISE, &[]);
    let p = presize(&d).unwrap();
    let g = growth_factor(&d, &p).unwrap();
    let payload = d.file.design.payload_kg;
    let dp = 0.1 * payload;
    let at = |pl: f64| presize(&design(LIFT_CRUISE, &[("design.payload_kg", pl)])).unwrap().gross_mass_kg;
    let fd = (at(payload + dp) - at(payload - dp)) / (2.0 * dp);
    eprintln!("lift+cruise growth factor {g}, finite difference {fd}, gross {}", p.gross_mass_kg);
    assert!(g > 1.0, "{g}");
    assert!((g - fd).abs() < 1e-3 * fd, "growth factor {g}, finite difference of converged designs {fd}");
}

/// The aircraft built at the converged mass weighs the gross mass, with the file's mass
/// distribution (its CG) kept.
#[test]
fn the_scaled_aircraft_weighs_the_gross_mass() {
    let d = design(LIFT_CRUISE, &[]);
    let plan = ScalingPlan::new(&d.aircraft_text, &d.file.scaling).unwrap();
    let base = load_aircraft(&d.aircraft_text, "lift_cruise.toml", &[], ActuatorMode::External).unwrap().1;
    assert!((plan.file_mass_kg - base.mass_kg).abs() < 1e-9 * base.mass_kg, "{} against {}", plan.file_mass_kg, base.mass_kg);
    for m in [1800.0, 3300.0] {
        let ac = load_aircraft(&d.aircraft_text, "lift_cruise.toml", &plan.overrides(m, 1.3), ActuatorMode::External).unwrap().1;
        assert!((ac.mass_kg - m).abs() < 1e-9 * m, "{} kg built for {m}", ac.mass_kg);
        assert!((ac.cg_datum_m - base.cg_datum_m).length() < 1e-9);
    }
}

/// The airframe follows the square-cube law: drag areas and control-surface areas ∝ m^(2/3),
/// wing spans and chords ∝ m^(1/3), the body's and the elements' own inertias ∝ m^(5/3).
#[test]
fn the_airframe_follows_the_square_cube_law() {
    let d = design(LIFT_CRUISE, &[]);
    let plan = ScalingPlan::new(&d.aircraft_text, &d.file.scaling).unwrap();
    let m = 1800.0;
    let k = m / plan.file_mass_kg;
    let overrides = plan.overrides(m, plan.file_radius_m);
    let value = |path: &str| overrides.iter().find(|o| o.path == path).unwrap_or_else(|| panic!("no override of {path}")).value;
    for (path, file, exponent) in [
        ("elements.fuselage.drag.cds_m2", 0.45, 2.0 / 3.0),
        ("elements.boom_inner_left.drag.cds_m2", 0.05, 2.0 / 3.0),
        ("elements.flap_left.surface.reference_area_m2", 9.779, 2.0 / 3.0),
        ("elements.wing_left.span_m", 7.7, 1.0 / 3.0),
        ("elements.horizontal_tail.chord_m", 0.9, 1.0 / 3.0),
        ("elements.wing_left.inertia_kg_m2.ixx", 741.0, 5.0 / 3.0),
        ("mass.inertia_kg_m2.iyy", 5000.0, 5.0 / 3.0),
        ("mass.mass_kg", 1600.0, 1.0),
    ] {
        let expected = file * k.powf(exponent);
        assert!((value(path) - expected).abs() < 1e-12 * expected, "{path}: {} against {expected}", value(path));
    }
}

/// A new lifting-rotor radius R rescales the rotor from the file's R₀ at constant CT, CP and
/// solidity: kt ∝ R⁴, kq ∝ R⁵, and the spin inertia ∝ R⁵ (blade mass ∝ R³ times R²); the
/// speed limit keeps the thrust margin, Ω_max ∝ √k/(R/R₀)².
#[test]
fn the_lifting_rotors_follow_their_radius() {
    let d = design(QUAD, &[]);
    let plan = ScalingPlan::new(&d.aircraft_text, &d.file.scaling).unwrap();
    let m = 1.3 * plan.file_mass_kg;
    let r = 1.2;
    let overrides = plan.overrides(m, r * plan.file_radius_m);
    let value = |path: &str| overrides.iter().find(|o| o.path == path).unwrap_or_else(|| panic!("no override of {path}")).value;
    for (path, file, factor) in [
        ("elements.rotors.rotor.radius_m", 0.127, r),
        ("elements.rotors.rotor.model.kt_n_s2_per_rad2", 1.2451e-5, r.powi(4)),
        ("elements.rotors.rotor.model.kq_n_m_s2_per_rad2", 1.9266e-7, r.powi(5)),
        ("elements.rotors.rotor.spin_inertia_kg_m2", 9.0e-5, r.powi(5)),
    ] {
        let expected = file * factor;
        assert!((value(path) - expected).abs() < 1e-12 * expected, "{path}: {} against {expected}", value(path));
    }
    // The scaled file builds: every override names a field of the file.
    let ac = load_aircraft(&d.aircraft_text, "quadrotor.toml", &overrides, ActuatorMode::External).unwrap().1;
    assert!((ac.mass_kg - m).abs() < 1e-9 * m);
}

#[test]
fn infeasible_and_divergent_designs_are_refused() {
    // A pack sized for energy that cannot deliver the peak power.
    let d = design(QUAD, &[("battery.specific_power_w_kg", 500.0)]);
    let mut f = d.clone();
    f.file.battery.size_for_power = false;
    match presize(&f) {
        Err(e @ PresizeError::BatteryPower { .. }) => assert!(e.to_string().contains("below the peak"), "{e}"),
        other => panic!("expected a refusal for battery power, got {other:?}"),
    }
    // Sized for power instead, the same pack converges (heavier).
    assert!(presize(&d).unwrap().last().battery.driver == "power");
    // Structure at 75 % of gross: each kg needs more than a kg, no fixed point.
    let e = presize(&design(QUAD, &[("structure.fraction", 0.75)])).unwrap_err();
    assert!(matches!(e, PresizeError::Diverged { .. }), "{e}");
    // A quadrotor cannot lose a rotor.
    let e = presize(&design(QUAD, &[("failure.engines_out", 1.0)])).unwrap_err();
    assert!(matches!(e, PresizeError::NoFailureTolerance { .. }), "{e}");
}

/// Larger rotors hover on less power: along the sweep the battery shrinks; the minimisation
/// over the rotor radius ends inside its bounds at a gross mass no larger than any swept one.
#[test]
fn sweep_and_minimisation_over_the_rotor_radius() {
    let values = [0.10, 0.127, 0.16];
    let points = sweep(Path::new(QUAD), &[], "rotor_radius_m", &values).unwrap();
    let battery: Vec<f64> = points.iter().map(|p| p.battery_kg.unwrap()).collect();
    assert!(battery[0] > battery[1] && battery[1] > battery[2], "{battery:?}");
    let v = Variable::parse("scaling.rotor_radius_m=0.08:0.2").unwrap();
    let o = minimise(Path::new(QUAD), &[], &[v], 1e-7, 60).unwrap();
    let r = o.values[0].1;
    assert!((0.08..=0.2).contains(&r), "{r}");
    let best_swept = points.iter().map(|p| p.gross_mass_kg.unwrap()).fold(f64::INFINITY, f64::min);
    assert!(o.gross_mass_kg <= best_swept * (1.0 + 1e-9), "{} kg at R = {r} against {best_swept}", o.gross_mass_kg);
}
