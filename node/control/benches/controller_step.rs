//! One controller step (state and reference in, effector commands out) of each of the
//! paper's controllers (section 8) for the 17-effector Lift+Cruise in hover:
//! `cargo bench --workspace --locked --bench controller_step`. Results in BENCHMARKS.md.

use criterion::{criterion_group, criterion_main, Criterion};
use vtol_control::controllers::{mpc, Controller, ControllerKind, Plant, Reference};
use vtol_dynamics::dynamics::Environment;
use vtol_dynamics::model::ActuatorMode;
use vtol_dynamics::trim::FlightCondition;

fn bench(c: &mut Criterion) {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../aircraft/lift_cruise.toml");
    let text = std::fs::read_to_string(path).expect("the Lift+Cruise example");
    let ac = vtol_control::parse_aircraft(&text, path, &[], ActuatorMode::External).expect("parses").aircraft;
    let fc = FlightCondition { altitude_m: 50.0, ..FlightCondition::level(0.0) };
    let plant = Plant::trimmed(&ac, &fc, &Environment::default()).expect("hover trim");
    assert_eq!(plant.m(), 17, "the 17-effector Lift+Cruise");
    let mut x = plant.trim.state.clone();
    x[0] += 1.5; // 1.5 m north of the reference, 0.5 m/s sideways
    x[4] += 0.5;
    let r = Reference { position_ned: [0.0, 0.0, -50.0], ..Default::default() };
    let weights = Default::default();
    let mut u = vec![0.0; plant.m()];
    let mut g = c.benchmark_group("controller_step_lift_cruise");
    for kind in ControllerKind::ALL {
        let mut ctl = kind.build(&plant, &weights, mpc::MpcOptions::default().period_s).expect("builds");
        g.bench_function(kind.name(), |b| b.iter(|| ctl.step(std::hint::black_box(&x), &r, 0.02, &mut u).expect("steps")));
    }
    // The MPC's QP on its other settings (the active-set solver without its warm start, and
    // clarabel, the reference: the same QP, see `mpc`'s module doc), and from a state 36 m
    // off the reference, where about 150 range and rate constraints are active over the
    // horizon.
    let mut far = plant.trim.state.clone();
    far[0] += 30.0;
    far[1] -= 20.0;
    far[2] += 10.0;
    let variants = [
        ("mpc_cold_start", &x, mpc::MpcOptions { warm_start: mpc::WarmStart::None, ..Default::default() }),
        ("mpc_clarabel", &x, mpc::MpcOptions { solver: mpc::QpSolver::Clarabel, ..Default::default() }),
        ("mpc_far", &far, mpc::MpcOptions::default()),
        ("mpc_far_shifted_start", &far, mpc::MpcOptions { warm_start: mpc::WarmStart::Shifted, ..Default::default() }),
        ("mpc_far_cold_start", &far, mpc::MpcOptions { warm_start: mpc::WarmStart::None, ..Default::default() }),
        ("mpc_far_clarabel", &far, mpc::MpcOptions { solver: mpc::QpSolver::Clarabel, ..Default::default() }),
    ];
    for (name, state, options) in variants {
        let mut ctl = mpc::Mpc::new(&plant, &weights, &options).expect("builds");
        g.bench_function(name, |b| b.iter(|| ctl.step(std::hint::black_box(state), &r, 0.02, &mut u).expect("steps")));
    }
    // A transient: 50 states from 36 m off back to the reference, one per step, cycled, so
    // that the working set changes from step to step as the constraints release.
    let transient: Vec<Vec<f64>> = (0..50)
        .map(|k| {
            let fade = 1.0 - k as f64 / 50.0;
            let mut s = plant.trim.state.clone();
            for (i, d) in [(0, 30.0), (1, -20.0), (2, 10.0)] {
                s[i] += d * fade;
            }
            s
        })
        .collect();
    let transient_variants = [
        ("mpc_transient", mpc::MpcOptions::default()),
        ("mpc_transient_cold_start", mpc::MpcOptions { warm_start: mpc::WarmStart::None, ..Default::default() }),
        ("mpc_transient_clarabel", mpc::MpcOptions { solver: mpc::QpSolver::Clarabel, ..Default::default() }),
    ];
    for (name, options) in transient_variants {
        let mut ctl = mpc::Mpc::new(&plant, &weights, &options).expect("builds");
        let mut k = 0;
        g.bench_function(name, |b| {
            b.iter(|| {
                k = (k + 1) % transient.len();
                ctl.step(std::hint::black_box(&transient[k]), &r, 0.02, &mut u).expect("steps")
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
