//! Rotor-fidelity benchmarks (paper section 5): the cost of one blade-element evaluation (target
//! ≤ 20 ns), one RK4 step of the 17-effector Lift+Cruise with every rotor (12 lift rotors
//! and the pusher) on BEMT at 8 radial × 12 azimuthal elements (target ≤ 200 µs; with the
//! uniform momentum inflow and with Pitt–Peters inflow states), and the ratio BEMT /
//! performance model (per rotor and per aircraft step).
//! Run: `cargo bench -p vtol-dynamics --bench rotor`; results in BENCHMARKS.md
//! ("Rotor fidelity").

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use glam::DVec3;
use vtol_dynamics::atmosphere::AirState;
use vtol_dynamics::description::parse;
use vtol_dynamics::dynamics::Environment;
use vtol_dynamics::integrate::Rk4;
use vtol_dynamics::loads::ElementFlow;
use vtol_dynamics::model::{ActuatorMode, Aircraft};
use vtol_dynamics::rotor::{Rotor, RotorOperating};
use vtol_dynamics::trim::{trim, FlightCondition, TrimOptions};

include!("support/lift_cruise_bemt.rs");

fn lift_cruise(rotors: Rotors) -> Aircraft {
    let (text, path) = lift_cruise_text(rotors);
    let loaded = parse(&text, &path, &[]).expect("valid aircraft");
    Aircraft::build(&loaded, ActuatorMode::Internal).expect("builds")
}

fn rotor(model: &str, radial: usize, azimuthal: usize) -> Rotor {
    let model = model
        .trim()
        .replace("radial_elements = 8, azimuthal_elements = 12", &format!("radial_elements = {radial}, azimuthal_elements = {azimuthal}"));
    let t: toml::Table = toml::from_str(&format!("r = {{ radius_m = 1.244, blades = 3, spin = \"ccw\", {model} }}")).expect("rotor");
    t["r"].clone().try_into().expect("rotor")
}

/// One pass over 32 × 32 = 1024 elements at a given inflow (Pitt–Peters states given: the
/// loads and the state rates with no inflow iteration), edgewise flow μ = 0.2: the cost per
/// element includes the per-pass overhead spread over 1024 elements.
fn blade_element(c: &mut Criterion) {
    let bemt = BEMT_MODEL.replace("type = \"bemt\",", "type = \"bemt\", inflow = \"pitt_peters\",");
    let r = rotor(&bemt, 32, 32).prepare();
    let omega = 132.5;
    let flow =
        ElementFlow { velocity: DVec3::new(0.2 * omega * 1.244, 0.0, -1.0), angular_velocity: DVec3::ZERO, air: AirState::sea_level() };
    let op = RotorOperating::at_speed(omega);
    let states = [8.0, 0.2, 1.0];
    let mut d = [0.0; 3];
    let mut group = c.benchmark_group("bemt");
    group.throughput(Throughput::Elements(1024));
    group.bench_function("one_pass_1024_elements", |b| {
        b.iter(|| r.evaluate_with_states(black_box(&flow), black_box(&op), Some(black_box(&states)), Some(&mut d)))
    });
    group.finish();

    // One rotor evaluation, as f(x, u) calls it: BEMT 8 × 12 with uniform momentum inflow
    // (2 passes) against the performance model.
    let bemt = rotor(BEMT_MODEL, 8, 12).prepare();
    let perf = rotor(PERFORMANCE_MODEL, 8, 12).prepare();
    let mut group = c.benchmark_group("rotor_evaluate");
    group.bench_function("bemt_8x12_uniform", |b| b.iter(|| bemt.evaluate(black_box(&flow), black_box(&op))));
    group.bench_function("performance", |b| b.iter(|| perf.evaluate(black_box(&flow), black_box(&op))));
    group.finish();
}

fn rk4_lift_cruise(c: &mut Criterion) {
    let env = Environment::default();
    let mut group = c.benchmark_group("rk4_step_lift_cruise");
    // Uniform momentum inflow: 2 passes over the elements per evaluation; Pitt–Peters: the
    // inflow is 3 states per rotor in x, one pass per evaluation. The 12-lift-rotor rows are
    // kept for comparison with earlier runs.
    let variants = [
        ("performance_lift_rotors", Rotors::File),
        ("bemt_8x12_lift_rotors", Rotors::LiftBemt("")),
        ("bemt_8x12_lift_rotors_pitt_peters", Rotors::LiftBemt(" inflow = \"pitt_peters\",")),
        ("bemt_8x12_every_rotor", Rotors::AllBemt("")),
        ("bemt_8x12_every_rotor_pitt_peters", Rotors::AllBemt(" inflow = \"pitt_peters\",")),
    ];
    for (name, bemt) in variants {
        let ac = lift_cruise(bemt);
        // Transition speed: lift rotors, pusher and wing all loaded.
        let t = trim(&ac, &FlightCondition::level(20.0), &env, &TrimOptions::default()).expect("trims");
        let (x0, u) = (t.state, t.effectors);
        let mut rk4 = Rk4::for_aircraft(&ac);
        let mut x = x0.clone();
        group.bench_function(name, |b| {
            b.iter(|| {
                rk4.step(&ac, &mut x, black_box(&u), &env, black_box(0.004));
                x.copy_from_slice(&x0);
            })
        });
    }
    group.finish();
}

criterion_group!(benches, blade_element, rk4_lift_cruise);
criterion_main!(benches);
