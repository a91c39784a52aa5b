//! Analysis benchmarks (paper sections 6 and 7): one optimal trim of the 17-effector Lift+Cruise (power,
//! kernel method) in hover, transition and cruise; the Figure 15 speed sweep 0..70 m/s by
//! 2 m/s; all 66 two-engines-out cases of the 12-rotor aircraft; the 4096-vertex attainable set.
//! Run: `cargo bench -p vtol-dynamics --bench analysis`; results in BENCHMARKS.md.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use vtol_dynamics::analysis::attainable::{attainable, default_effectors};
use vtol_dynamics::analysis::failures::failures;
use vtol_dynamics::analysis::optimal_trim::{optimal_trim, Criterion as Crit, OptimalTrimOptions};
use vtol_dynamics::description::parse;
use vtol_dynamics::dynamics::Environment;
use vtol_dynamics::model::{ActuatorMode, Aircraft};
use vtol_dynamics::trim::{trim, FlightCondition, TrimOptions};

fn load(name: &str) -> Aircraft {
    let path = format!("{}/../../aircraft/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).expect("aircraft file");
    let loaded = parse(&text, &path, &[]).expect("valid aircraft");
    Aircraft::build(&loaded, ActuatorMode::External).expect("builds")
}

fn optimal(c: &mut Criterion) {
    let env = Environment::default();
    let ac = load("lift_cruise");
    let opts = OptimalTrimOptions::default();
    let mut group = c.benchmark_group("optimal_trim");
    group.sample_size(10);
    for speed in [0.0, 20.0, 30.0, 60.0] {
        let condition = FlightCondition::level(speed);
        group.bench_function(format!("lift_cruise_power_{speed}_m_s"), |b| {
            b.iter(|| optimal_trim(&ac, black_box(&condition), &env, &opts).expect("optimal trim"))
        });
    }
    group.bench_function("lift_cruise_power_sweep_0_70_2", |b| {
        b.iter(|| {
            for k in 0..=35 {
                let condition = FlightCondition::level(2.0 * k as f64);
                black_box(optimal_trim(&ac, &condition, &env, &opts).ok());
            }
        })
    });
    group.finish();
}

fn failures_and_attainable(c: &mut Criterion) {
    let env = Environment::default();
    let ac = load("lift_cruise");
    let mut group = c.benchmark_group("analysis");
    group.sample_size(10);
    let opts = OptimalTrimOptions { criterion: Crit::MaxThrust, strategy_starts: false, ..Default::default() };
    let hover = FlightCondition::level(0.0);
    group.bench_function("failures_lift_cruise_tei_66", |b| b.iter(|| failures(&ac, black_box(&hover), &env, 2, &opts).expect("runs")));
    let t = trim(&ac, &hover, &env, &TrimOptions::default()).expect("trims");
    let eff = default_effectors(&ac);
    group.bench_function("attainable_lift_cruise_4096", |b| b.iter(|| attainable(&ac, black_box(&t), &env, &eff).expect("set")));
    group.finish();
}

criterion_group!(benches, optimal, failures_and_attainable);
criterion_main!(benches);
