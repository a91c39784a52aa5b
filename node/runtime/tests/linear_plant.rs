//! The linear-model plant against the nonlinear one (the module doc of `vtol_node::linear`):
//! the Lift+Cruise of the default session, actuators external as in a session, trimmed in
//! hover at 50 m, both plants stepped by the node's engine at its step.

use glam::DQuat;
use vtol_dynamics::dynamics::Environment;
use vtol_dynamics::model::ActuatorMode;
use vtol_dynamics::trim::FlightCondition;
use vtol_node::engine::{load_aircraft, Engine, Initial};
use vtol_node::linear::{Plant, PlantOptions};

const DT: f64 = 1e-3;

fn engine(plant: Plant, fc: FlightCondition, grid: &[f64]) -> Engine {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../aircraft/lift_cruise.toml");
    let text = std::fs::read_to_string(path).unwrap();
    let ac = load_aircraft(&text, path, &[], ActuatorMode::External).unwrap().1;
    let options = PlantOptions { plant, airspeeds_m_s: grid.to_vec() };
    Engine::with_plant(ac, Environment::default(), DT, &Initial::Trim(fc), &options).unwrap()
}

fn hover() -> FlightCondition {
    FlightCondition { altitude_m: 50.0, ..FlightCondition::level(0.0) }
}

/// Position (m), body velocity (m/s), attitude (rotation vector from `q_ref`, rad), rates
/// (rad/s): every scale of order one, as the linearization's own state scales are.
fn rigid(e: &Engine, q_ref: DQuat) -> [f64; 12] {
    let r = &e.outputs.rigid;
    let mut s = [0.0; 12];
    s[0..3].copy_from_slice(&r.position_ned.to_array());
    s[3..6].copy_from_slice(&r.velocity_body.to_array());
    s[6..9].copy_from_slice(&(q_ref.conjugate() * r.attitude).to_scaled_axis().to_array());
    s[9..12].copy_from_slice(&r.rates_body.to_array());
    s
}

fn distance(a: &[f64; 12], b: &[f64; 12]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<f64>().sqrt()
}

/// Steps of `amplitude` × range on four effectors (three lift rotors and the pusher, of
/// both signs), held 1 s on both plants from the same trim: the largest response of the
/// nonlinear plant and the largest distance between the two trajectories.
fn response_and_error(amplitude: f64) -> (f64, f64) {
    let mut nl = engine(Plant::Nonlinear, hover(), &[]);
    let mut lin = engine(Plant::Linear, hover(), &[0.0]);
    let ac = nl.aircraft().clone();
    let mut u = nl.trim_point().effectors.clone();
    for (name, sign) in [("lift_1", 1.0), ("lift_2", 1.0), ("lift_7", -1.0), ("pusher", 1.0)] {
        let i = ac.effector_index(name).unwrap();
        let e = &ac.effectors[i];
        u[i] = (u[i] + sign * amplitude * (e.max - e.min)).clamp(e.min, e.max);
    }
    let q0 = nl.outputs.rigid.attitude;
    let trim = rigid(&nl, q0);
    let (mut response, mut error) = (0.0f64, 0.0f64);
    for _ in 0..(1.0 / DT) as usize {
        nl.step(&u).unwrap();
        lin.step(&u).unwrap();
        let (a, b) = (rigid(&nl, q0), rigid(&lin, q0));
        response = response.max(distance(&a, &trim));
        error = error.max(distance(&a, &b));
    }
    (response, error)
}

/// Small inputs: the two plants agree to the second-order remainder of the linearization,
/// and that remainder grows with the square of the input.
#[test]
fn linear_plant_follows_the_nonlinear_one_to_second_order_on_small_inputs() {
    let (r1, e1) = response_and_error(0.01);
    let (r10, e10) = response_and_error(0.1);
    eprintln!(
        "1 %: response {r1:.4e}, error {e1:.4e} ({:.3} %); 10 %: response {r10:.4e}, error {e10:.4e}; ratio {:.1}",
        100.0 * e1 / r1,
        e10 / e1
    );
    assert!(r1 > 1e-3, "the inputs move the aircraft: {r1}");
    assert!(e1 < 0.02 * r1, "1 % inputs: error {e1} against a response of {r1}");
    let ratio = e10 / e1;
    assert!((60.0..=160.0).contains(&ratio), "10x the input: {ratio}x the error (quadratic: 100x)");
}

/// At the trim point, with the trim inputs, the linear plant stays at the trim: its δx is
/// zero and its derivative the trim residual alone.
#[test]
fn linear_plant_stays_at_its_trim_point() {
    let mut lin = engine(Plant::Linear, hover(), &[0.0, 10.0, 20.0]);
    let u = lin.trim_point().effectors.clone();
    let q0 = lin.outputs.rigid.attitude;
    let trim = rigid(&lin, q0);
    let residual = lin.trim_point().residual_norm;
    let mut worst = 0.0f64;
    for _ in 0..1000 {
        lin.step(&u).unwrap();
        worst = worst.max(distance(&rigid(&lin, q0), &trim));
    }
    eprintln!("trim residual {residual:.3e}, largest distance from the trim in 1 s {worst:.3e}");
    assert!(worst <= 1e-12, "drift {worst} from the trim (residual {residual})");
}
