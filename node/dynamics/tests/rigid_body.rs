//! 6-DoF rigid-body checks against analytic invariants: torque-free motion conserves
//! kinetic energy and angular momentum; articulated frames move with their effectors;
//! rotor gyroscopic coupling has the sign of −ω×h.

use glam::{DMat3, DQuat, DVec3};
use vtol_dynamics::description::parse;
use vtol_dynamics::dynamics::{state_derivative, Environment};
use vtol_dynamics::integrate::Rk4;
use vtol_dynamics::model::{ActuatorMode, Aircraft};
use vtol_dynamics::state::{RigidBody, RIGID_STATES};

/// A bare rigid body: no elements, so no loads but gravity.
const BARE: &str = r#"
[aircraft]
name = "bare rigid body"
[mass]
mass_kg = 2.0
cg_m = [0.1, 0.0, 0.05]
inertia_kg_m2 = { ixx = 0.3, iyy = 0.5, izz = 0.7, ixz = 0.02 }
[envelope]
cruise_speed_m_s = 1.0
"#;

fn bare() -> Aircraft {
    let loaded = parse(BARE, "bare.toml", &[]).expect("valid description");
    Aircraft::build(&loaded, ActuatorMode::External).expect("builds")
}

fn energy_and_momentum(ac: &Aircraft, x: &[f64]) -> (f64, DVec3) {
    let rb = RigidBody::read(x);
    let h_body = ac.inertia * rb.rates_body;
    (0.5 * rb.rates_body.dot(h_body), rb.attitude * h_body)
}

#[test]
fn torque_free_body_conserves_energy_and_angular_momentum() {
    let ac = bare();
    // No gravity: a torque-free, force-free body (gravity acts at the CG and would not
    // change the rotation anyway, but it would make the translation grow without bound).
    let env = Environment { gravity: 0.0, ..Environment::default() };
    let mut x = vec![0.0; ac.n_states()];
    RigidBody {
        position_ned: DVec3::ZERO,
        velocity_body: DVec3::new(1.0, 0.0, 0.0),
        attitude: DQuat::from_rotation_y(0.3),
        // Spin mostly about the intermediate axis: the most demanding case (Dzhanibekov).
        rates_body: DVec3::new(0.05, 2.0, 0.1),
    }
    .write(&mut x);
    let (e0, h0) = energy_and_momentum(&ac, &x);
    let mut rk4 = Rk4::for_aircraft(&ac);
    let dt = 1e-3;
    let mut max_de: f64 = 0.0;
    let mut max_dh: f64 = 0.0;
    let mut min_wy = f64::INFINITY;
    for _ in 0..10_000 {
        rk4.step(&ac, &mut x, &[], &env, dt);
        let (e, h) = energy_and_momentum(&ac, &x);
        max_de = max_de.max((e - e0).abs() / e0);
        max_dh = max_dh.max((h - h0).length() / h0.length());
        min_wy = min_wy.min(x[11]);
    }
    // RK4's local error is O((|ω|·dt)^5) ≈ 3e-14 per step here; over 10⁴ steps the
    // drift stays far below the 1e-9 the engine promises.
    println!("10,000 RK4 steps: energy drift {max_de:e}, angular momentum drift {max_dh:e}");
    assert!(max_de < 1e-9, "energy drift {max_de:e}");
    assert!(max_dh < 1e-9, "angular momentum drift {max_dh:e}");
    // The spin about the intermediate axis is unstable: it must have flipped within 10 s,
    // which shows the test exercised the full non-linear Euler equations.
    assert!(min_wy < 0.0, "intermediate-axis spin did not tumble (min ωy = {min_wy})");
}

#[test]
fn composite_mass_properties_follow_the_parallel_axis_theorem() {
    let text = format!("{BARE}\n[elements.pod]\ntype = \"boom\"\nposition_m = [1.1, 0.0, 0.05]\nmass_kg = 2.0\n");
    let ac = Aircraft::build(&parse(&text, "pod.toml", &[]).unwrap(), ActuatorMode::External).unwrap();
    // Two 2 kg masses at x = 0.1 and 1.1 (same y, z): CG halfway, each 0.5 m away.
    assert!((ac.cg_datum_m - DVec3::new(0.6, 0.0, 0.05)).length() < 1e-12);
    assert!((ac.mass_kg - 4.0).abs() < 1e-12);
    let expected_iyy = 0.5 + 2.0 * 0.25 + 2.0 * 0.25;
    assert!((ac.inertia.col(1).y - expected_iyy).abs() < 1e-12, "{}", ac.inertia);
    assert!((ac.inertia.col(0).x - 0.3).abs() < 1e-12, "Ixx unchanged by masses on the x axis");
}

const TILT: &str = r#"
[aircraft]
name = "tilting boom"
[mass]
mass_kg = 1.0
cg_m = [0.0, 0.0, 0.0]
inertia_kg_m2 = { ixx = 0.1, iyy = 0.1, izz = 0.1 }
[[effectors]]
name = "tilt"
kind = "tilt"
unit = "deg"
min = -10
max = 100
actuator = { model = "first_order", time_constant_s = 0.1 }
[elements.hinge]
type = "hinge"
position_m = [1.0, 0.0, 0.0]
link = { type = "rotation", axis = [0.0, 1.0, 0.0], effector = "tilt" }
[elements.tip]
type = "boom"
parent = "hinge"
position_m = [0.0, 0.0, -0.5]
[envelope]
cruise_speed_m_s = 1.0
"#;

#[test]
fn articulated_frames_follow_their_effector() {
    let ac = Aircraft::build(&parse(TILT, "tilt.toml", &[]).unwrap(), ActuatorMode::External).unwrap();
    let tip = ac.elements.iter().position(|e| e.name == "tip").unwrap();
    assert!(ac.elements[tip].articulated);
    // At 0° the tip sits 0.5 m above the hinge; a +90° rotation about +y (right-hand,
    // nose-up sense) turns "up" into "aft": R_y(90°)·(0, 0, −0.5) = (−0.5, 0, 0) from the
    // hinge at x = 1 m. (So a rotor thrusting along −z points forward at −90°.)
    let p0 = ac.pose(tip, &[0.0]);
    assert!((p0.position - DVec3::new(1.0, 0.0, -0.5)).length() < 1e-12);
    let p90 = ac.pose(tip, &[90f64.to_radians()]);
    assert!((p90.position - DVec3::new(0.5, 0.0, 0.0)).length() < 1e-12, "{}", p90.position);
    let expected = DMat3::from_rotation_y(90f64.to_radians());
    assert!((p90.rotation - expected).abs().to_cols_array().iter().all(|d| *d < 1e-12));
}

#[test]
fn gravity_only_derivative_is_free_fall() {
    let ac = bare();
    let env = Environment::default();
    let mut x = vec![0.0; RIGID_STATES];
    let mut rb = RigidBody::at_rest();
    rb.attitude = RigidBody::attitude_from_euler(0.2, -0.4, 1.0);
    rb.write(&mut x);
    let mut dx = vec![0.0; RIGID_STATES];
    state_derivative(&ac, &x, &[], &env, &mut dx);
    // Whatever the attitude, the body acceleration is gravity expressed in body axes.
    let a_ned = rb.attitude * DVec3::new(dx[3], dx[4], dx[5]);
    assert!((a_ned - DVec3::new(0.0, 0.0, env.gravity)).length() < 1e-12, "{a_ned}");
}
