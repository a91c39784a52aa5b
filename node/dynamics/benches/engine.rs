//! Engine benchmarks: one RK4 step of each example aircraft, one trim, one linearization.
//! Run: `cargo bench -p vtol-dynamics --bench engine`; results in BENCHMARKS.md.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use vtol_dynamics::description::parse;
use vtol_dynamics::dynamics::Environment;
use vtol_dynamics::integrate::Rk4;
use vtol_dynamics::linearize::linearize;
use vtol_dynamics::model::{ActuatorMode, Aircraft};
use vtol_dynamics::trim::{trim, FlightCondition, TrimOptions};

const AIRCRAFT: [&str; 5] = ["quadrotor", "quad_lift_cruise", "lift_cruise", "tandem_tilt", "fixed_wing"];

fn load(name: &str) -> Aircraft {
    let path = format!("{}/../../aircraft/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).expect("aircraft file");
    let loaded = parse(&text, &path, &[]).expect("valid aircraft");
    Aircraft::build(&loaded, ActuatorMode::Internal).expect("builds")
}

/// A trimmed state at the aircraft's cruise speed (hover for the multirotor), so the step
/// exercises the models where they are used.
fn trimmed(ac: &Aircraft) -> (Vec<f64>, Vec<f64>) {
    let env = Environment::default();
    let speed = if ac.description.envelope.min_speed_m_s > 0.0 {
        ac.description.envelope.cruise_speed_m_s
    } else {
        0.5 * ac.description.envelope.cruise_speed_m_s
    };
    let t = trim(ac, &FlightCondition::level(speed), &env, &TrimOptions::default()).expect("trims");
    (t.state, t.effectors)
}

fn rk4_step(c: &mut Criterion) {
    let env = Environment::default();
    let mut group = c.benchmark_group("rk4_step");
    for name in AIRCRAFT {
        let ac = load(name);
        let (x0, u) = trimmed(&ac);
        let mut rk4 = Rk4::for_aircraft(&ac);
        let mut x = x0.clone();
        group.bench_function(name, |b| {
            b.iter(|| {
                rk4.step(&ac, &mut x, black_box(&u), &env, black_box(0.004));
                // Stay near the trim point: restart from it every step.
                x.copy_from_slice(&x0);
            })
        });
    }
    group.finish();
}

fn trim_and_linearize(c: &mut Criterion) {
    let env = Environment::default();
    let ac = load("lift_cruise");
    let condition = FlightCondition::level(30.0);
    c.bench_function("trim/lift_cruise_30_m_s", |b| {
        b.iter(|| trim(&ac, black_box(&condition), &env, &TrimOptions::default()).expect("trims"))
    });
    let t = trim(&ac, &condition, &env, &TrimOptions::default()).expect("trims");
    c.bench_function("linearize/lift_cruise_30_m_s", |b| b.iter(|| linearize(&ac, black_box(&t.state), black_box(&t.effectors), &env)));
}

criterion_group!(benches, rk4_step, trim_and_linearize);
criterion_main!(benches);
