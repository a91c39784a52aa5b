//! The MPC's two QP solvers agree: the condensed QP on the warm-started dual active-set
//! method (the default) and clarabel's interior-point method on the sparse QP (the
//! reference) give the same first move, on the 17-effector Lift+Cruise and the helicopter
//! in hover, from states near the reference (no constraint active) to far off it (ranges
//! and rate limits active over the horizon), over sequences of steps so that the previous
//! command (the rate constraints' bound) and the warm start change as in flight.
//!
//! Tolerance: 1e-3 of each effector's half range (up to 4e-4 seen). Clarabel stops at its
//! default tolerances (gap and residuals 1e-8), while the active-set solution is the exact
//! optimum on its working set (it equals the discrete LQR to 1e-15 when nothing is active,
//! where clarabel's is 3e-4 off); run to 1e-12, clarabel closes on it to 3e-6 (unit tests
//! of `controllers::mpc`). The first move of this ill-conditioned QP (Hessian condition
//! number about 1e7) inherits clarabel's residuals amplified.

use vtol_control::controllers::mpc::{Mpc, MpcOptions, QpSolver, WarmStart};
use vtol_control::controllers::{Controller, Plant, Reference};
use vtol_dynamics::dynamics::Environment;
use vtol_dynamics::model::ActuatorMode;
use vtol_dynamics::trim::FlightCondition;

const TOLERANCE: f64 = 1e-3;

fn hover(file: &str) -> Plant {
    let path = format!("{}/../../aircraft/{file}", env!("CARGO_MANIFEST_DIR"));
    let ac = vtol_control::parse_aircraft(&std::fs::read_to_string(&path).unwrap(), &path, &[], ActuatorMode::External).unwrap().aircraft;
    let fc = FlightCondition { altitude_m: 50.0, ..FlightCondition::level(0.0) };
    Plant::trimmed(&ac, &fc, &Environment::default()).unwrap()
}

/// The state `offset` (position, m, and body velocity, m/s) from the trim.
fn state(plant: &Plant, offset: [f64; 6]) -> Vec<f64> {
    let mut x = plant.trim.state.clone();
    for (xi, d) in x.iter_mut().zip(offset) {
        *xi += d;
    }
    x
}

fn mpc(plant: &Plant, solver: QpSolver, warm_start: WarmStart) -> Mpc {
    Mpc::new(plant, &Default::default(), &MpcOptions { solver, warm_start, ..Default::default() }).unwrap()
}

/// `steps` steps of the four MPCs (active set from each start, clarabel) from the same
/// states; the largest difference of the first moves from clarabel's (fraction of the half
/// range) and the most constraints active at once.
fn compare(plant: &Plant, offset: [f64; 6], steps: usize) -> (f64, usize) {
    let mut warm = mpc(plant, QpSolver::DualActiveSet, WarmStart::Previous);
    let mut shifted = mpc(plant, QpSolver::DualActiveSet, WarmStart::Shifted);
    let mut cold = mpc(plant, QpSolver::DualActiveSet, WarmStart::None);
    let mut reference = mpc(plant, QpSolver::Clarabel, WarmStart::None);
    let r = Reference { position_ned: [0.0, 0.0, -50.0], ..Default::default() };
    let half = plant.limits.half_range();
    let m = plant.m();
    let (mut uw, mut us, mut uc, mut ur) = (vec![0.0; m], vec![0.0; m], vec![0.0; m], vec![0.0; m]);
    let (mut worst, mut most_active) = (0.0f64, 0);
    for k in 0..steps {
        // The state drifts back toward the reference, as it would in flight.
        let fade = 1.0 - k as f64 / steps as f64;
        let x = state(plant, offset.map(|d| d * fade));
        warm.step(&x, &r, 0.02, &mut uw).unwrap();
        shifted.step(&x, &r, 0.02, &mut us).unwrap();
        cold.step(&x, &r, 0.02, &mut uc).unwrap();
        reference.step(&x, &r, 0.02, &mut ur).unwrap();
        for j in 0..m {
            assert!((uw[j] - uc[j]).abs() <= 1e-9 * half[j], "warm and cold starts differ at step {k}, effector {j}");
            assert!((us[j] - uc[j]).abs() <= 1e-9 * half[j], "shifted and cold starts differ at step {k}, effector {j}");
            worst = worst.max((uw[j] - ur[j]).abs() / half[j]);
        }
        assert!(plant.limits.contains(&uw, 0.0));
        most_active = most_active.max(warm.active_constraints().unwrap());
    }
    (worst, most_active)
}

#[test]
fn the_active_set_first_move_equals_clarabels() {
    let cases = [
        ("lift_cruise.toml", [1.5, 0.0, 0.0, 0.0, 0.5, 0.0], "1.5 m off, drifting"),
        ("lift_cruise.toml", [30.0, -20.0, 10.0, 0.0, 0.0, 0.0], "36 m off: bounds active"),
        ("lift_cruise.toml", [0.0, 0.0, -15.0, 8.0, -6.0, 4.0], "15 m high, 11 m/s off: bounds active"),
        ("helicopter.toml", [2.0, 1.0, 0.0, 0.0, 0.0, 0.0], "2.2 m off"),
        ("helicopter.toml", [40.0, 0.0, 20.0, 0.0, 5.0, 0.0], "45 m off: bounds active"),
    ];
    let mut any_active = false;
    for (file, offset, what) in cases {
        let plant = hover(file);
        let (worst, active) = compare(&plant, offset, 25);
        println!("{file}, {what}: largest first-move difference {worst:.2e} of the half range, up to {active} constraints active");
        assert!(worst <= TOLERANCE, "{file}, {what}: the first moves differ by {worst:.2e} of the half range");
        any_active |= active > 0;
    }
    assert!(any_active, "no case had an active constraint");
}
