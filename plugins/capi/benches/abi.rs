//! The cost of the C boundary per step: one step of the trimmed quadrotor with its commands
//! set and its rigid-body state read, through the exported functions (pointer and length
//! checks, `catch_unwind`, the last-error slot) against the same calls on the Rust front door.
//! Run: `cargo bench --workspace --bench abi`; results in BENCHMARKS.md.
#![allow(missing_docs)] // criterion_group! generates an undocumented function

use std::hint::black_box;
use std::ptr;

use criterion::{criterion_group, criterion_main, Criterion};
use vtol_capi::*;
use vtol_dynamics::simulation::Simulation;
use vtol_dynamics::trim::FlightCondition;

const QUADROTOR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../aircraft/quadrotor.toml\0");

fn step(c: &mut Criterion) {
    let mut group = c.benchmark_group("step_with_commands_and_state/quadrotor");
    let mut rust = Simulation::from_file(QUADROTOR.trim_end_matches('\0'), &[], 0.004).unwrap();
    rust.trim(&FlightCondition::level(0.0)).unwrap();
    let u = rust.commands().to_vec();
    group.bench_function("rust_front_door", |b| {
        b.iter(|| {
            rust.set_commands(black_box(&u)).unwrap();
            rust.step().unwrap();
            black_box((rust.position_ned(), rust.velocity_ned(), rust.quaternion(), rust.euler(), rust.rates_body()));
            rust.reset();
        })
    });

    let (mut ac, mut sim) = (ptr::null_mut(), ptr::null_mut());
    let hover = vtol_flight_condition_level(0.0);
    // SAFETY: a NUL-terminated path and valid out-pointers; the handles live to the end.
    unsafe {
        assert_eq!(vtol_aircraft_load_file(QUADROTOR.as_ptr().cast(), ptr::null(), 0, &mut ac), VtolStatus::Ok);
        assert_eq!(vtol_simulation_new(ac, 0.004, &mut sim), VtolStatus::Ok);
        assert_eq!(vtol_simulation_trim(sim, &hover), VtolStatus::Ok);
    }
    let mut rb = VtolRigidBody::default();
    group.bench_function("c_abi", |b| {
        b.iter(|| {
            // SAFETY: live handle, `u` has the effector count of entries, `rb` is writable.
            unsafe {
                vtol_simulation_set_commands(sim, black_box(u.as_ptr()), u.len());
                vtol_simulation_step(sim, 1);
                vtol_simulation_rigid_body(sim, &mut rb);
                vtol_simulation_reset(sim);
            }
            black_box(&rb);
        })
    });
    group.finish();
    // SAFETY: handles made above, freed once.
    unsafe {
        vtol_simulation_free(sim);
        vtol_aircraft_free(ac);
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().warm_up_time(std::time::Duration::from_secs(1)).measurement_time(std::time::Duration::from_secs(4));
    targets = step
}
criterion_main!(benches);
