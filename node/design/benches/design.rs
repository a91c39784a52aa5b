//! Design benchmarks (paper section 10): one mission evaluation (every phase trimmed and
//! integrated) of the quadrotor and of the 17-effector Lift+Cruise, standard and optimal
//! power trims, with and without the per-phase failure analysis; one evaluation of the
//! presizing loop at a gross mass (the mission continued from the loop's trims, the failure
//! case alongside); one converged presizing run (the loop of Figure 19 to its fixed point)
//! of each example design.
//! Run: `cargo bench -p vtol-design --bench design`; results in BENCHMARKS.md.

use std::hint::black_box;
use std::path::Path;

use criterion::{criterion_group, criterion_main, Criterion};
use vtol_design::mission::{evaluate, evaluate_continued, Mission, MissionOptions, TrimChoice};
use vtol_design::presize::{evaluate_at, presize, Continuation, Design, ScalingPlan};
use vtol_dynamics::model::{ActuatorMode, Aircraft};
use vtol_dynamics::simulation::load_aircraft;

fn root(rel: &str) -> String {
    format!("{}/../../{rel}", env!("CARGO_MANIFEST_DIR"))
}

fn aircraft(name: &str) -> Aircraft {
    let path = root(&format!("aircraft/{name}.toml"));
    load_aircraft(&std::fs::read_to_string(&path).expect("aircraft"), &path, &[], ActuatorMode::External).expect("builds").1
}

fn mission(name: &str) -> Mission {
    let path = root(&format!("missions/{name}.toml"));
    Mission::parse(&std::fs::read_to_string(&path).expect("mission"), &path).expect("valid mission")
}

fn missions(c: &mut Criterion) {
    let mut group = c.benchmark_group("mission");
    group.sample_size(10);
    let cases = [
        ("quadrotor_standard", "quadrotor", "urban_quadrotor", TrimChoice::Standard, 0),
        ("lift_cruise_standard", "lift_cruise", "urban_lift_cruise", TrimChoice::Standard, 0),
        ("lift_cruise_standard_oei", "lift_cruise", "urban_lift_cruise", TrimChoice::Standard, 1),
        ("lift_cruise_optimal_power", "lift_cruise", "urban_lift_cruise", TrimChoice::OptimalPower, 0),
    ];
    for (name, ac, m, trim, engines_out) in cases {
        let (ac, m) = (aircraft(ac), mission(m));
        let options = MissionOptions { trim, engines_out, ..Default::default() };
        group.bench_function(name, |b| b.iter(|| evaluate(&ac, black_box(&m), &options).expect("mission")));
    }
    group.finish();
}

fn presizing(c: &mut Criterion) {
    let mut group = c.benchmark_group("presize");
    group.sample_size(10);
    for name in ["quadrotor_delivery", "lift_cruise_urban"] {
        let design = Design::load(Path::new(&root(&format!("designs/{name}.toml"))), &[]).expect("design");
        // One evaluation at the converged mass, the continuation's nodes up to it computed
        // beforehand (as after the loop's first steps).
        let plan = ScalingPlan::new(&design.aircraft_text, &design.file.scaling).expect("plan");
        let m = presize(&design).expect("converges").gross_mass_kg;
        let mut continuation = Continuation::new(&design, &plan).expect("continuation");
        evaluate_at(&design, &plan, continuation.as_mut(), m).expect("evaluation");
        group.bench_function(format!("{name}_evaluation"), |b| {
            b.iter(|| evaluate_at(&design, &plan, continuation.as_mut(), black_box(m)).expect("evaluation"))
        });
        // The mission alone, continued from the last node's trims (what the loop flies).
        if let Some(c) = continuation.as_mut() {
            let start = c.start_for(&design, &plan, m).expect("node").to_vec();
            let overrides = plan.overrides(m, plan.radius_m(&design.file.scaling, m));
            let ac = load_aircraft(&design.aircraft_text, "aircraft", &overrides, ActuatorMode::External).expect("builds").1;
            let options = MissionOptions { engines_out: 0, ..Default::default() };
            group.bench_function(format!("{name}_mission_continued"), |b| {
                b.iter(|| evaluate_continued(&ac, black_box(&design.mission), &options, Some(&start)).expect("mission"))
            });
        }
        group.bench_function(name, |b| b.iter(|| presize(black_box(&design)).expect("converges")));
    }
    group.finish();
}

criterion_group!(benches, missions, presizing);
criterion_main!(benches);
