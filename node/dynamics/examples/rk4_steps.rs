//! Runs N RK4 steps of one example aircraft at its benchmark trim point, for instruction
//! counts that do not depend on machine noise:
//! `valgrind --tool=callgrind target/release/examples/rk4_steps quadrotor 1000`
//! (the trim itself is measured once with N = 0 and subtracted).

use vtol_dynamics::description::parse;
use vtol_dynamics::dynamics::Environment;
use vtol_dynamics::integrate::Rk4;
use vtol_dynamics::model::{ActuatorMode, Aircraft};
use vtol_dynamics::trim::{trim, FlightCondition, TrimOptions};

fn main() {
    let mut args = std::env::args().skip(1);
    let name = args.next().unwrap_or_else(|| "quadrotor".into());
    let steps: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(1000);
    let path = format!("{}/../../aircraft/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).expect("aircraft file");
    let loaded = parse(&text, &path, &[]).expect("valid aircraft");
    let ac = Aircraft::build(&loaded, ActuatorMode::Internal).expect("builds");
    let env = Environment::default();
    // The same trim point as benches/engine.rs.
    let speed = if ac.description.envelope.min_speed_m_s > 0.0 {
        ac.description.envelope.cruise_speed_m_s
    } else {
        0.5 * ac.description.envelope.cruise_speed_m_s
    };
    let t = trim(&ac, &FlightCondition::level(speed), &env, &TrimOptions::default()).expect("trims");
    let mut rk4 = Rk4::for_aircraft(&ac);
    let mut x = t.state.clone();
    let mut check = 0.0;
    for _ in 0..steps {
        rk4.step(&ac, &mut x, std::hint::black_box(&t.effectors), &env, std::hint::black_box(0.004));
        check += x.iter().enumerate().map(|(i, v)| (i as f64 + 1.0) * (v - t.state[i])).sum::<f64>();
        x.copy_from_slice(&t.state);
    }
    // Bits of the state after one step (FNV-1a over every f64): equal hashes = identical
    // results, for comparing builds.
    rk4.step(&ac, &mut x, &t.effectors, &env, 0.004);
    let hash = x
        .iter()
        .flat_map(|v| v.to_bits().to_le_bytes())
        .fold(0xcbf2_9ce4_8422_2325_u64, |h, b| (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3));
    println!("{name}: {steps} steps, checksum {check:.17e}, one-step state hash {hash:016x}");
}
