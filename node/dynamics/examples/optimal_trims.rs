//! One optimal trim (power, kernel method, default options) of the 17-effector Lift+Cruise
//! per speed given, for instruction counts that do not depend on machine noise:
//! `valgrind --tool=callgrind target/release/examples/optimal_trims 20`
//! (speed 'none' measures the parsing and building alone, to subtract). `sqp`: the reference
//! optimiser instead; `sweep`: the Figure 15 speeds 0..70 by 2 m/s; `tei`: the 66
//! two-engines-out cases in hover (max-thrust criterion, as benches/analysis.rs), printed.

use vtol_dynamics::analysis::failures::failures;
use vtol_dynamics::analysis::optimal_trim::{optimal_trim, Criterion, Method, OptimalTrimOptions};
use vtol_dynamics::description::parse;
use vtol_dynamics::dynamics::Environment;
use vtol_dynamics::model::{ActuatorMode, Aircraft};
use vtol_dynamics::trim::FlightCondition;

fn main() {
    let path = format!("{}/../../aircraft/lift_cruise.toml", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).expect("aircraft file");
    let loaded = parse(&text, &path, &[]).expect("valid aircraft");
    let ac = Aircraft::build(&loaded, ActuatorMode::External).expect("builds");
    let env = Environment::default();
    let mut opts = OptimalTrimOptions::default();
    let mut speeds: Vec<f64> = Vec::new();
    for arg in std::env::args().skip(1) {
        match arg.as_str() {
            "sqp" => opts.method = Method::Sqp,
            "sweep" => speeds.extend((0..=35).map(|k| 2.0 * k as f64)),
            "tei" => {
                let o = OptimalTrimOptions { criterion: Criterion::MaxThrust, strategy_starts: false, ..Default::default() };
                let a = failures(&ac, &FlightCondition::level(0.0), &env, 2, &o).expect("failure analysis");
                for c in &a.cases {
                    match &c.outcome {
                        Ok(r) => {
                            println!("TEI {:?}: T {:.9} Q {:.9} P {:.9}", c.failed_names, r.thrust_ratio, r.torque_ratio, r.power_ratio)
                        }
                        Err(e) => println!("TEI {:?}: {e}", c.failed_names),
                    }
                }
            }
            _ => speeds.extend(arg.parse::<f64>().ok()),
        }
    }
    for speed in speeds {
        let o = optimal_trim(&ac, &FlightCondition::level(speed), &env, &opts).expect("optimal trim");
        println!(
            "{speed} m/s: {:.6} W, residual {:.1e}, {} starts, {} iterations, {} evaluations, {} partial",
            o.value, o.residual_norm, o.starts, o.iterations, o.evaluations, o.partial_evaluations
        );
    }
}
