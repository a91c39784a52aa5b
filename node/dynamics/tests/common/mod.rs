//! Set-up shared by the stepper tests (`simulation.rs`, `simulate.rs`): a drag-free test
//! quadrotor, the example aircraft, and a state at rest.

#![allow(dead_code)]

use vtol_dynamics::prelude::*;
use vtol_dynamics::state::ACTUATORS;

/// A drag-free quadrotor with constant-coefficient rotors (T = k_T Ω²), X layout: no
/// aerodynamics but the rotors'.
pub const QUAD: &str = r#"
[aircraft]
name = "test quad"

[mass]
mass_kg = 2.0
cg_m = [0.0, 0.0, 0.0]
inertia_kg_m2 = { ixx = 0.02, iyy = 0.02, izz = 0.035 }

[[effectors]]
name = "rotor_1"
kind = "rotor_speed"
unit = "rpm"
min = 0.0
max = 12000.0
actuator = { model = "first_order", time_constant_s = 0.05 }

[[effectors]]
name = "rotor_2"
kind = "rotor_speed"
unit = "rpm"
min = 0.0
max = 12000.0
actuator = { model = "first_order", time_constant_s = 0.05 }

[[effectors]]
name = "rotor_3"
kind = "rotor_speed"
unit = "rpm"
min = 0.0
max = 12000.0
actuator = { model = "first_order", time_constant_s = 0.05 }

[[effectors]]
name = "rotor_4"
kind = "rotor_speed"
unit = "rpm"
min = 0.0
max = 12000.0
actuator = { model = "first_order", time_constant_s = 0.05 }

[elements.rotor_1]
type = "rotor"
position_m = [0.2, 0.2, 0.0]
speed_effector = "rotor_1"
rotor = { radius_m = 0.12, blades = 2, spin = "ccw", model = { type = "coefficients", kt_n_s2_per_rad2 = 1.0e-5, kq_n_m_s2_per_rad2 = 1.0e-7 } }

[elements.rotor_2]
type = "rotor"
position_m = [-0.2, -0.2, 0.0]
speed_effector = "rotor_2"
rotor = { radius_m = 0.12, blades = 2, spin = "ccw", model = { type = "coefficients", kt_n_s2_per_rad2 = 1.0e-5, kq_n_m_s2_per_rad2 = 1.0e-7 } }

[elements.rotor_3]
type = "rotor"
position_m = [0.2, -0.2, 0.0]
speed_effector = "rotor_3"
rotor = { radius_m = 0.12, blades = 2, spin = "cw", model = { type = "coefficients", kt_n_s2_per_rad2 = 1.0e-5, kq_n_m_s2_per_rad2 = 1.0e-7 } }

[elements.rotor_4]
type = "rotor"
position_m = [-0.2, 0.2, 0.0]
speed_effector = "rotor_4"
rotor = { radius_m = 0.12, blades = 2, spin = "cw", model = { type = "coefficients", kt_n_s2_per_rad2 = 1.0e-5, kq_n_m_s2_per_rad2 = 1.0e-7 } }

[envelope]
cruise_speed_m_s = 10.0
"#;

/// Thrust coefficient of the test quadrotor's rotors, N s²/rad².
pub const KT: f64 = 1.0e-5;
/// Mass of the test quadrotor, kg.
pub const MASS: f64 = 2.0;

/// Path of an example aircraft file.
pub fn aircraft_path(name: &str) -> String {
    format!("{}/../../aircraft/{name}", env!("CARGO_MANIFEST_DIR"))
}

/// The test quadrotor with `--set`-style `overrides`.
pub fn quad_with(mode: ActuatorMode, overrides: &[&str]) -> Aircraft {
    load_aircraft(QUAD, "quad.toml", &parse_overrides(overrides).unwrap(), mode).unwrap_or_else(|e| panic!("{e}")).1
}

/// The test quadrotor.
pub fn quad(mode: ActuatorMode) -> Aircraft {
    quad_with(mode, &[])
}

/// An example aircraft of `aircraft/`.
pub fn example(name: &str, mode: ActuatorMode) -> Aircraft {
    let text = std::fs::read_to_string(aircraft_path(name)).unwrap();
    load_aircraft(&text, name, &[], mode).unwrap().1
}

/// State at rest, level, with the actuator states at `effectors`.
pub fn at_rest(ac: &Aircraft, effectors: &[f64]) -> Vec<f64> {
    let mut x = vec![0.0; ac.n_states()];
    RigidBody::at_rest().write(&mut x);
    if ac.actuator_mode == ActuatorMode::Internal {
        x[ACTUATORS..ACTUATORS + effectors.len()].copy_from_slice(effectors);
    }
    x
}
