//! Runs N RK4 steps of the Lift+Cruise with its rotors on BEMT (the rotor bench's
//! configurations, `benches/support/lift_cruise_bemt.rs`), for instruction counts that do
//! not depend on machine noise:
//! `valgrind --tool=callgrind target/release/examples/bemt_steps 100 [all|lift|file] [EXTRA]`,
//! EXTRA being inserted into the BEMT model tables (e.g. `" inflow_passes = 3,"`); N = 0
//! measures the set-up and trim, to subtract.

use vtol_dynamics::description::parse;
use vtol_dynamics::dynamics::Environment;
use vtol_dynamics::integrate::Rk4;
use vtol_dynamics::model::{ActuatorMode, Aircraft};
use vtol_dynamics::trim::{trim, FlightCondition, TrimOptions};

include!("../benches/support/lift_cruise_bemt.rs");

fn main() {
    let mut args = std::env::args().skip(1);
    let steps: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(100);
    let which = args.next().unwrap_or_else(|| "all".into());
    let extra: &'static str = args.next().unwrap_or_default().leak();
    let rotors = match which.as_str() {
        "lift" => Rotors::LiftBemt(extra),
        "file" => Rotors::File,
        _ => Rotors::AllBemt(extra),
    };
    let (text, path) = lift_cruise_text(rotors);
    let loaded = parse(&text, &path, &[]).expect("valid aircraft");
    let ac = Aircraft::build(&loaded, ActuatorMode::Internal).expect("builds");
    let env = Environment::default();
    let t = trim(&ac, &FlightCondition::level(20.0), &env, &TrimOptions::default()).expect("trims");
    let mut rk4 = Rk4::for_aircraft(&ac);
    let mut x = t.state.clone();
    let start = std::time::Instant::now();
    for _ in 0..steps {
        rk4.step(&ac, &mut x, std::hint::black_box(&t.effectors), &env, std::hint::black_box(0.004));
        x.copy_from_slice(&t.state);
    }
    let per_step = start.elapsed().as_secs_f64() / steps.max(1) as f64;
    rk4.step(&ac, &mut x, &t.effectors, &env, 0.004);
    let hash = x
        .iter()
        .flat_map(|v| v.to_bits().to_le_bytes())
        .fold(0xcbf2_9ce4_8422_2325_u64, |h, b| (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3));
    println!("{steps} steps, {:.1} us per step, one-step state hash {hash:016x}", per_step * 1e6);
}
