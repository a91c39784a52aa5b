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

/// Three lift rotors and the pusher, of both signs: the hover's effectors.
const HOVER_INPUTS: &[(&str, f64)] = &[("lift_1", 1.0), ("lift_2", 1.0), ("lift_7", -1.0), ("pusher", 1.0)];
/// The pusher and the surfaces: the wing-borne flight's (its lift rotors turn at 5 to 10 %
/// of their range there, where 1 % of range is a 10 to 20 % change of speed, not small).
const CRUISE_INPUTS: &[(&str, f64)] = &[("pusher", 1.0), ("elevator", 1.0), ("flap_left", -1.0), ("rudder", 1.0)];

fn engine(plant: Plant, fc: FlightCondition, grid: &[f64]) -> Engine {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../aircraft/lift_cruise.toml");
    let text = std::fs::read_to_string(path).unwrap();
    let ac = load_aircraft(&text, path, &[], ActuatorMode::External).unwrap().1;
    let options = PlantOptions { plant, airspeeds_m_s: grid.to_vec() };
    Engine::with_plant(ac, Environment::default(), DT, &Initial::Trim(fc), &options).unwrap()
}

fn cruise() -> FlightCondition {
    FlightCondition { altitude_m: 50.0, ..FlightCondition::level(45.0) }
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

/// Steps of `amplitude` × range on `inputs` (effector, sign), held 1 s on both plants from the same trim: the largest response of the
/// nonlinear plant (its distance from the unperturbed trim trajectory) and the largest
/// distance between the two trajectories.
fn response_and_error(fc: FlightCondition, grid: &[f64], inputs: &[(&str, f64)], amplitude: f64) -> (f64, f64) {
    let mut nl = engine(Plant::Nonlinear, fc, &[]);
    let mut lin = engine(Plant::Linear, fc, grid);
    let mut steady = engine(Plant::Nonlinear, fc, &[]);
    let ac = nl.aircraft().clone();
    let u0 = nl.trim_point().effectors.clone();
    let mut u = u0.clone();
    for &(name, sign) in inputs {
        let i = ac.effector_index(name).unwrap();
        let e = &ac.effectors[i];
        u[i] = (u[i] + sign * amplitude * (e.max - e.min)).clamp(e.min, e.max);
    }
    let q0 = nl.outputs.rigid.attitude;
    let (mut response, mut error) = (0.0f64, 0.0f64);
    for _ in 0..(1.0 / DT) as usize {
        nl.step(&u).unwrap();
        lin.step(&u).unwrap();
        steady.step(&u0).unwrap();
        let (a, b, c) = (rigid(&nl, q0), rigid(&lin, q0), rigid(&steady, q0));
        response = response.max(distance(&a, &c));
        error = error.max(distance(&a, &b));
    }
    (response, error)
}

/// Small inputs: the two plants agree to the second-order remainder of the linearization,
/// and that remainder grows with the square of the input.
#[test]
fn linear_plant_follows_the_nonlinear_one_to_second_order_on_small_inputs() {
    let (r1, e1) = response_and_error(hover(), &[0.0], HOVER_INPUTS, 0.01);
    let (r10, e10) = response_and_error(hover(), &[0.0], HOVER_INPUTS, 0.1);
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

/// Wing-borne flight at 45 m/s (the wing at 7° of incidence, clear of its 10.5° stall; at
/// 30 m/s the trim's wing is past it, a kink of the polar where the linear model is off at
/// first order, 11 % on these inputs), on a grid whose points bracket it: the error stays
/// second order in the model (1 % alone at 45 m/s on a one-point grid, 100x for 10x the
/// input) and the scheduling adds its own part, first order in the speed change with the
/// grid's secant slopes instead of the tangents (1.5 % and 72x on a 10 m/s grid).
#[test]
fn linear_plant_follows_the_nonlinear_one_in_forward_flight() {
    const GRID: &[f64] = &[35.0, 45.0, 55.0];
    let (r1, e1) = response_and_error(cruise(), GRID, CRUISE_INPUTS, 0.01);
    let (r10, e10) = response_and_error(cruise(), GRID, CRUISE_INPUTS, 0.1);
    eprintln!(
        "45 m/s: 1 %: response {r1:.4e}, error {e1:.4e} ({:.3} %); 10 %: response {r10:.4e}, error {e10:.4e}; ratio {:.1}",
        100.0 * e1 / r1,
        e10 / e1
    );
    assert!(e1 < 0.02 * r1, "1 % inputs: error {e1} against a response of {r1}");
    assert!((50.0..=160.0).contains(&(e10 / e1)), "10x the input: {}x the error", e10 / e1);
    let (_, e1) = response_and_error(cruise(), &[45.0], CRUISE_INPUTS, 0.01);
    let (_, e10) = response_and_error(cruise(), &[45.0], CRUISE_INPUTS, 0.1);
    assert!((60.0..=160.0).contains(&(e10 / e1)), "one grid point: 10x the input, {}x the error", e10 / e1);
}

/// A steady wind acts through the wind columns: 1 m/s from the side and 1 m/s head-on at
/// 45 m/s, against the same flight without wind (in a hover the wind's loads are second
/// order, drag ∝ V², and so is the nonlinear plant's response). On a one-point grid the
/// error is second order (1.8 %); on a grid the head wind moves the schedule off its point,
/// and the interpolated trims (not the aircraft's: the trim curve between grid points is
/// not a straight line) add a first-order part: 16 % with points 10 m/s apart, 7 % 5 m/s
/// apart (docs: read a linear plant between grid points with that in mind).
#[test]
fn wind_acts_on_the_linear_plant_as_on_the_nonlinear_one() {
    let grid = [45.0];
    let mut nl = engine(Plant::Nonlinear, cruise(), &[]);
    let mut lin = engine(Plant::Linear, cruise(), &grid);
    let mut steady = engine(Plant::Nonlinear, cruise(), &[]);
    let u = nl.trim_point().effectors.clone();
    let q0 = nl.outputs.rigid.attitude;
    for e in [&mut nl, &mut lin] {
        e.set_wind_ned([-1.0, 1.0, 0.0]).unwrap();
    }
    let (mut response, mut error) = (0.0f64, 0.0f64);
    for _ in 0..1000 {
        nl.step(&u).unwrap();
        lin.step(&u).unwrap();
        steady.step(&u).unwrap();
        let (a, b, c) = (rigid(&nl, q0), rigid(&lin, q0), rigid(&steady, q0));
        response = response.max(distance(&a, &c));
        error = error.max(distance(&a, &b));
    }
    eprintln!("wind at 45 m/s: response {response:.4e}, error {error:.4e} ({:.3} %)", 100.0 * error / response);
    assert!(response > 1e-2 && error < 0.03 * response, "response {response}, error {error}");
}

/// A reset at another altitude re-builds the grid there, and the plant starts at that trim
/// and stays; a stuck effector is held where the linear plant had it.
#[test]
fn reset_and_failures_on_the_linear_plant() {
    use vtol_node::control::{apply_to_engine, Action};
    use vtol_node::engine::EffectorHealth;
    let mut lin = engine(Plant::Linear, hover(), &[0.0, 10.0]);
    let condition = FlightCondition { altitude_m: 500.0, ..FlightCondition::level(0.0) };
    apply_to_engine(&mut lin, &Action::Reset { condition, heading_rad: 1.0 }).unwrap();
    assert_eq!(lin.linear_plant().unwrap().schedule().altitude_m, 500.0);
    assert!((lin.outputs.rigid.position_ned.z + 500.0).abs() < 1e-9);
    let u = lin.trim_point().effectors.clone();
    let q0 = lin.outputs.rigid.attitude;
    let start = rigid(&lin, q0);
    for _ in 0..500 {
        lin.step(&u).unwrap();
    }
    let drift = distance(&rigid(&lin, q0), &start);
    assert!(drift < 1e-12, "drift {drift} at the new trim, turned by 1 rad");
    let mut pushed = u.clone();
    pushed[0] += 20.0;
    lin.step(&pushed).unwrap();
    lin.set_health(0, EffectorHealth::Stuck, None).unwrap();
    assert_eq!(lin.frozen_value(0), pushed[0]);
    lin.step(&u).unwrap();
    assert_eq!(lin.achieved()[0], pushed[0], "stuck where it was");
}
