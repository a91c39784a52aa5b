//! What scheduling the FCS and the allocation on airspeed costs (docs/sessions.md,
//! "Scheduled designs"), on the 17-effector Lift+Cruise with the cruise session's grid
//! (0, 10, 20, 30, 40 m/s): the designs made at start, and one step of each bridge's core
//! against the same core designed once at one trim (the session without `[schedule]`).
//! A scheduled step at a new airspeed re-interpolates every scheduled quantity first; at
//! the airspeed of the last step it does not. `cargo bench --workspace --locked --bench
//! schedule_step`. Results in BENCHMARKS.md.

use criterion::{criterion_group, criterion_main, Criterion};
use vtol_control::allocation::{AllocationOptions, Allocator, EffectorState};
use vtol_control::fcs::{Fcs, FcsOptions};
use vtol_control::laws::Law;
use vtol_control::schedule::{Interpolation, ScheduleOptions, ScheduledAllocator, ScheduledFcs, TrimGrid};
use vtol_control::{MeasuredState, PilotValues};
use vtol_dynamics::model::ActuatorMode;

const GRID: [f64; 5] = [0.0, 10.0, 20.0, 30.0, 40.0];
/// The bridges' period in the sessions, s.
const DT: f64 = 0.001;

fn bench(c: &mut Criterion) {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../aircraft/lift_cruise.toml");
    let text = std::fs::read_to_string(path).expect("the Lift+Cruise example");
    let ac = vtol_control::parse_aircraft(&text, path, &[], ActuatorMode::External).expect("parses").aircraft;
    let schedule = ScheduleOptions {
        airspeeds_m_s: GRID.to_vec(),
        interpolation: Interpolation::Linear,
        effector_weights: Default::default(),
        tilt_deg: Default::default(),
        speed_force_share: Vec::new(),
    };
    let mut fcs_options = FcsOptions::default();
    // The cruise session's laws (sessions/cruise.toml).
    fcs_options.laws.pitch = Law::Sas;

    let mut g = c.benchmark_group("schedule_design_lift_cruise");
    g.sample_size(10);
    g.bench_function("trim_grid_5_points", |b| b.iter(|| TrimGrid::new(&ac, &schedule, 50.0).expect("grid trims")));
    let grid = TrimGrid::new(&ac, &schedule, 50.0).expect("grid trims");
    g.bench_function("fcs_designs_5_points", |b| b.iter(|| ScheduledFcs::new(&ac, &grid, &fcs_options, DT).expect("designs")));
    g.bench_function("allocators_5_points", |b| {
        b.iter(|| ScheduledAllocator::new(&ac, &grid, &AllocationOptions::default()).expect("allocators"))
    });
    g.finish();

    // The measured state: the 20 m/s trim (between grid points when scheduled), sticks centred.
    let mid = &grid.points[2];
    let state = MeasuredState::from_state(&mid.state);
    let pilot = PilotValues { throttle: 0.5, ..Default::default() };
    let healthy = vec![EffectorState::HEALTHY; ac.n_effectors()];
    let demand = {
        let mut f = Fcs::new(&ac, &mid.state, &mid.effectors, &fcs_options, DT).expect("design");
        f.step(&state, &pilot, DT)
    };
    // Airspeeds of successive steps: a transition accelerating at 2 m/s² (2 mm/s a step).
    let ramp = |k: &mut u64| {
        *k += 1;
        15.0 + (*k % 5000) as f64 * 2.0 * DT
    };

    let mut g = c.benchmark_group("schedule_step_lift_cruise");
    let mut fixed = Fcs::new(&ac, &mid.state, &mid.effectors, &fcs_options, DT).expect("design");
    g.bench_function("fcs_designed_once", |b| b.iter(|| fixed.step(std::hint::black_box(&state), &pilot, DT)));
    let mut scheduled = ScheduledFcs::new(&ac, &grid, &fcs_options, DT).expect("designs");
    g.bench_function("fcs_scheduled_same_airspeed", |b| b.iter(|| scheduled.step(std::hint::black_box(25.0), &state, &pilot, DT)));
    let mut k = 0;
    g.bench_function("fcs_scheduled_new_airspeed", |b| b.iter(|| scheduled.step(ramp(&mut k), &state, &pilot, DT)));

    let mut once = Allocator::new(&ac, &mid.state, &mid.effectors, &AllocationOptions::default()).expect("allocator");
    g.bench_function("allocation_designed_once", |b| {
        b.iter(|| once.allocate(std::hint::black_box(demand.force_body), demand.moment_body, &healthy)[0])
    });
    let mut alloc = ScheduledAllocator::new(&ac, &grid, &AllocationOptions::default()).expect("allocators");
    g.bench_function("allocation_scheduled_same_airspeed", |b| {
        b.iter(|| alloc.allocate(std::hint::black_box(25.0), demand.force_body, demand.moment_body, &healthy)[0])
    });
    let mut k = 0;
    g.bench_function("allocation_scheduled_new_airspeed", |b| {
        b.iter(|| alloc.allocate(ramp(&mut k), demand.force_body, demand.moment_body, &healthy)[0])
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
