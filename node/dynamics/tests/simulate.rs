//! Open-loop simulation: exactness of RK4 on free fall, hover equilibrium, input profiles,
//! the guards (actuator step limit, divergence) and the effector-table parser.

use vtol_dynamics::description::{self, Override};
use vtol_dynamics::dynamics::Environment;
use vtol_dynamics::model::{ActuatorMode, Aircraft};
use vtol_dynamics::simulate::{parse_effector_table, simulate, InputProfile, SimulationError, SimulationSpec, Simulator};
use vtol_dynamics::state::{RigidBody, ACTUATORS};

/// A drag-free quadrotor with constant-coefficient rotors (T = k_T Ω²), X layout.
const QUAD: &str = r#"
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

const KT: f64 = 1.0e-5;
const MASS: f64 = 2.0;

fn quad(mode: ActuatorMode, overrides: &[&str]) -> Aircraft {
    let o: Vec<Override> = overrides.iter().map(|s| Override::parse(s).unwrap()).collect();
    let loaded = description::parse(QUAD, "quad.toml", &o).unwrap_or_else(|e| panic!("{e}"));
    Aircraft::build(&loaded, mode).unwrap()
}

/// State at rest, level, with the actuator states at `effectors`.
fn at_rest(ac: &Aircraft, effectors: &[f64]) -> Vec<f64> {
    let mut x = vec![0.0; ac.n_states()];
    RigidBody::at_rest().write(&mut x);
    if ac.actuator_mode == ActuatorMode::Internal {
        x[ACTUATORS..].copy_from_slice(effectors);
    }
    x
}

fn env() -> Environment {
    Environment::default()
}

#[test]
fn free_fall_is_exact() {
    for mode in [ActuatorMode::Internal, ActuatorMode::External] {
        let ac = quad(mode, &[]);
        let u = vec![0.0; 4];
        let dt = 0.01;
        let spec = SimulationSpec::for_duration(dt, 3.0, at_rest(&ac, &u), u);
        assert_eq!(spec.steps, 300);
        let samples = simulate(&ac, &env(), &spec, 10).unwrap();
        assert_eq!(samples.len(), 31);
        let g = env().gravity;
        for s in &samples[1..] {
            let rb = s.rigid_body();
            let expected = 0.5 * g * s.time_s * s.time_s;
            let rel = (rb.position_ned.z - expected).abs() / expected;
            assert!(rel < 1e-9, "t = {}: z = {}, ½gt² = {expected}, rel {rel:e}", s.time_s, rb.position_ned.z);
            assert!((rb.velocity_ned().z - g * s.time_s).abs() < 1e-9 * g * s.time_s);
            assert_eq!(rb.position_ned.x, 0.0);
            assert!(s.rotor_thrust_n.iter().all(|&t| t == 0.0));
        }
        assert!((samples.last().unwrap().time_s - 3.0).abs() < 1e-12);
    }
}

#[test]
fn hover_stays_put_and_a_rotor_step_pitches_and_climbs() {
    let ac = quad(ActuatorMode::Internal, &[]);
    let omega = (MASS * env().gravity / (4.0 * KT)).sqrt();
    let u = vec![omega; 4];
    let spec = SimulationSpec::for_duration(0.004, 5.0, at_rest(&ac, &u), u.clone());
    let samples = simulate(&ac, &env(), &spec, 250).unwrap();
    let end = samples.last().unwrap();
    let drift = end.rigid_body().position_ned.length();
    assert!(drift < 1e-9, "hover drift {drift} m over 5 s");
    let thrust: f64 = end.rotor_thrust_n.iter().sum();
    assert!((thrust - MASS * env().gravity).abs() < 1e-9);
    assert!(end.rotor_power_w.iter().all(|&p| p > 0.0));

    // Every rotor speeds up at t = 1 s: the aircraft climbs (−z) without turning.
    let mut spec = spec;
    spec.steps = 375; // 1.5 s
    spec.profiles = (0..4).map(|e| InputProfile::Step { effector: e, time_s: 1.0, delta_si: 20.0 }).collect();
    let samples = simulate(&ac, &env(), &spec, 25).unwrap();
    let before = samples.iter().find(|s| (s.time_s - 1.0).abs() < 1e-9).unwrap();
    assert!(before.rigid_body().position_ned.length() < 1e-9, "nothing happens before the step");
    assert_eq!(before.inputs[0], omega + 20.0, "the step is applied at its time");
    assert_eq!(before.effectors[0], omega, "the actuator lags the command");
    let end = samples.last().unwrap();
    let rb = end.rigid_body();
    assert!(rb.position_ned.z < -0.01 && rb.velocity_ned().z < 0.0, "climbs: down = {}", rb.position_ned.z);
    assert!(rb.rates_body.length() < 1e-9, "no rotation: {}", rb.rates_body);
    assert!((end.effectors[0] - (omega + 20.0)).abs() < 1e-2, "actuator converged: {}", end.effectors[0]);

    // The front rotors (1 and 3) speed up: nose up.
    spec.profiles = [0, 2].map(|e| InputProfile::Step { effector: e, time_s: 1.0, delta_si: 20.0 }).to_vec();
    let end = simulate(&ac, &env(), &spec, 25).unwrap().pop().unwrap();
    let rb = end.rigid_body();
    let [roll, pitch, _] = rb.euler();
    assert!(pitch > 0.01 && rb.rates_body.y > 0.0, "nose up: pitch {pitch}, q {}", rb.rates_body.y);
    assert!(roll.abs() < 1e-9, "no roll: {roll}");
}

#[test]
fn profiles_combine() {
    let ac = quad(ActuatorMode::External, &[]);
    let base = vec![100.0, 200.0, 300.0, 400.0];
    let mut spec = SimulationSpec::for_duration(0.01, 1.0, at_rest(&ac, &base), base.clone());
    spec.profiles = vec![
        InputProfile::Hold,
        InputProfile::Ramp { effector: 1, start_s: 1.0, end_s: 2.0, delta_si: 10.0 },
        InputProfile::Step { effector: 1, time_s: 1.5, delta_si: 1.0 },
        InputProfile::Table { times_s: vec![0.0, 1.0], values_si: vec![vec![0.0, 200.0, 300.0, 400.0], vec![50.0, 200.0, 300.0, 400.0]] },
    ];
    let mut u = vec![0.0; 4];
    let mut at = |t: f64| {
        spec.inputs_at(t, &mut u);
        u.clone()
    };
    assert_eq!(at(0.5), vec![25.0, 200.0, 300.0, 400.0]);
    assert_eq!(at(1.25), vec![50.0, 202.5, 300.0, 400.0]);
    assert_eq!(at(1.5), vec![50.0, 206.0, 300.0, 400.0]);
    assert_eq!(at(3.0), vec![50.0, 211.0, 300.0, 400.0]);
}

#[test]
fn step_too_large_for_an_actuator_names_it() {
    let ac = quad(ActuatorMode::Internal, &["effectors[3].actuator.time_constant_s=0.02"]);
    let u = vec![0.0; 4];
    // rotor_4 now has τ = 0.02 s: the limit is 0.05 s.
    let ok = SimulationSpec::for_duration(0.05, 0.1, at_rest(&ac, &u), u.clone());
    assert!(simulate(&ac, &env(), &ok, 1).is_ok());
    let spec = SimulationSpec::for_duration(0.051, 0.1, at_rest(&ac, &u), u.clone());
    let err = simulate(&ac, &env(), &spec, 1).unwrap_err();
    assert!(matches!(&err, SimulationError::StepTooLarge { effector, .. } if effector == "rotor_4"), "{err}");
    assert!(err.to_string().contains("rotor_4"), "{err}");
    // External actuators: the engine integrates no actuator, any dt goes.
    let ext = quad(ActuatorMode::External, &[]);
    let spec = SimulationSpec::for_duration(0.1, 0.2, at_rest(&ext, &u), u.clone());
    assert!(simulate(&ext, &env(), &spec, 1).is_ok());
}

#[test]
fn bad_specs_are_refused() {
    let ac = quad(ActuatorMode::Internal, &[]);
    let u = vec![0.0; 4];
    let x = at_rest(&ac, &u);
    let run = |spec: &SimulationSpec| simulate(&ac, &env(), spec, 1).unwrap_err().to_string();
    let mut spec = SimulationSpec::for_duration(0.0, 1.0, x.clone(), u.clone());
    assert!(run(&spec).contains("time step"));
    spec.dt_s = 0.01;
    spec.initial_state.pop();
    assert!(run(&spec).contains("initial state has 16 entries, the aircraft needs 17"), "{}", run(&spec));
    spec.initial_state = x.clone();
    spec.initial_state[4] = f64::NAN;
    assert!(run(&spec).contains("v_m_s"), "{}", run(&spec));
    spec.initial_state = x.clone();
    spec.profiles = vec![InputProfile::Step { effector: 9, time_s: 0.0, delta_si: 1.0 }];
    assert!(run(&spec).contains("out of range"));
    spec.profiles = vec![InputProfile::Ramp { effector: 0, start_s: 2.0, end_s: 1.0, delta_si: 1.0 }];
    assert!(run(&spec).contains("before it starts"));
    spec.profiles = vec![InputProfile::Table { times_s: vec![0.0, 0.0], values_si: vec![u.clone(), u.clone()] }];
    assert!(run(&spec).contains("increase"));
    spec.profiles.clear();
    assert!(matches!(simulate(&ac, &env(), &spec, 0), Err(SimulationError::RecordEvery)));
}

#[test]
fn divergence_stops_with_the_step_and_state() {
    let ac = quad(ActuatorMode::External, &[]);
    let u = vec![0.0; 4];
    let mut x = at_rest(&ac, &u);
    x[3] = 2.5e307; // north grows by 2.5e307 m a step and overflows on step 8
    let spec = SimulationSpec::for_duration(1.0, 10.0, x, u);
    let err = simulate(&ac, &env(), &spec, 1).unwrap_err();
    match &err {
        SimulationError::NonFinite { step, index, name, .. } => {
            assert_eq!((*step, *index, name.as_str()), (8, 0, "north_m"), "{err}");
        }
        other => panic!("{other}"),
    }
    // The simulator keeps the last finite state.
    let mut sim = Simulator::new(&ac, &env(), &spec).unwrap();
    for _ in 0..7 {
        sim.step().unwrap();
    }
    assert!(sim.step().is_err());
    assert_eq!(sim.steps_done(), 7);
    assert!(sim.state().iter().all(|v| v.is_finite()));
}

#[test]
fn effector_tables_parse_with_units_and_locate_errors() {
    let ac = quad(ActuatorMode::Internal, &[]);
    let rpm = std::f64::consts::PI / 30.0;
    let t = parse_effector_table(
        "# a comment\ntime_s, rotor_3_rpm ,rotor_1,rotor_2_rad_per_s\n0,1000,2000,10\n\n0.5,1100,2100,20\n",
        &ac.effectors,
    )
    .unwrap();
    assert_eq!(t.times_s, vec![0.0, 0.5]);
    assert_eq!(t.columns, vec![2, 0, 1]);
    assert!((t.values_si[1][0] - 1100.0 * rpm).abs() < 1e-12);
    assert!((t.values_si[0][1] - 2000.0 * rpm).abs() < 1e-12);
    assert_eq!(t.values_si[1][2], 20.0);
    let InputProfile::Table { values_si, .. } = t.to_profile(&[1.0, 2.0, 3.0, 4.0]) else { panic!() };
    assert_eq!(values_si[0][3], 4.0, "columns not given keep the base value");
    assert_eq!(values_si[0][2], 1000.0 * rpm);

    let err = |text: &str| parse_effector_table(text, &ac.effectors).unwrap_err();
    let e = err("t,rotor_1\n0,1\n");
    assert_eq!((e.line, e.column), (1, 1), "{e}");
    let e = err("time_s,rotor_1,rotor_9_rpm\n0,1,2\n");
    assert_eq!((e.line, e.column), (1, 3), "{e}");
    assert!(e.to_string().contains("rotor_9_rpm") && e.to_string().contains("rotor_1_rpm"), "{e}");
    let e = err("time_s,rotor_1_deg\n0,1\n");
    assert_eq!((e.line, e.column), (1, 2), "a unit the kind does not allow: {e}");
    let e = err("time_s,rotor_1,rotor_1_rpm\n0,1,2\n");
    assert!(e.to_string().contains("twice"), "{e}");
    let e = err("time_s,rotor_1\n0,1\n1,abc\n");
    assert_eq!((e.line, e.column), (3, 2), "{e}");
    let e = err("time_s,rotor_1\n0,1\n1,2,3\n");
    assert_eq!(e.line, 3, "{e}");
    let e = err("time_s,rotor_1\n0,1\n0,2\n");
    assert_eq!((e.line, e.column), (3, 1), "{e}");
    let e = err("time_s,rotor_1\n0,nan\n");
    assert_eq!((e.line, e.column), (2, 2), "{e}");
    let e = err("time_s,rotor_1\n");
    assert!(e.to_string().contains("no rows"), "{e}");
    assert!(err("").to_string().contains("empty"));
}
