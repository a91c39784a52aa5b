//! The open-loop history run of `Simulation` (what `vtol simulate` records): exactness of
//! RK4 on free fall, hover equilibrium, input profiles, the guards (actuator step limit,
//! divergence) and the effector-table parser.

mod common;

use common::{at_rest, quad_with, KT, MASS};
use vtol_dynamics::dynamics::Environment;
use vtol_dynamics::model::{ActuatorMode, Aircraft};
use vtol_dynamics::simulation::{parse_effector_table, InputProfile, InputSchedule, Sample, Simulation, SimulationError};

fn quad(mode: ActuatorMode, overrides: &[&str]) -> Aircraft {
    quad_with(mode, overrides)
}

fn env() -> Environment {
    Environment::default()
}

/// An open-loop run of `duration_s` (whole steps of `dt`) from the state `x0` with `base`
/// changed by `profiles`, recorded every `every` steps.
fn simulate(
    ac: &Aircraft,
    dt: f64,
    duration_s: f64,
    x0: &[f64],
    base: &[f64],
    profiles: &[InputProfile],
    every: usize,
) -> Result<Vec<Sample>, SimulationError> {
    let mut sim = Simulation::new(ac.clone(), dt)?;
    sim.set_state(x0, base)?;
    let schedule = InputSchedule { base_si: base.to_vec(), profiles: profiles.to_vec() };
    Ok(sim.run_history((duration_s / dt).round() as usize, &schedule, Some(every))?.samples)
}

#[test]
fn free_fall_is_exact() {
    for mode in [ActuatorMode::Internal, ActuatorMode::External] {
        let ac = quad(mode, &[]);
        let u = vec![0.0; 4];
        let dt = 0.01;
        let samples = simulate(&ac, dt, 3.0, &at_rest(&ac, &u), &u, &[], 10).unwrap();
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
    let x0 = at_rest(&ac, &u);
    let samples = simulate(&ac, 0.004, 5.0, &x0, &u, &[], 250).unwrap();
    let end = samples.last().unwrap();
    let drift = end.rigid_body().position_ned.length();
    assert!(drift < 1e-9, "hover drift {drift} m over 5 s");
    let thrust: f64 = end.rotor_thrust_n.iter().sum();
    assert!((thrust - MASS * env().gravity).abs() < 1e-9);
    assert!(end.rotor_power_w.iter().all(|&p| p > 0.0));

    // Every rotor speeds up at t = 1 s: the aircraft climbs (−z) without turning.
    let profiles: Vec<InputProfile> = (0..4).map(|e| InputProfile::Step { effector: e, time_s: 1.0, delta_si: 20.0 }).collect();
    let samples = simulate(&ac, 0.004, 1.5, &x0, &u, &profiles, 25).unwrap();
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
    let profiles = [0, 2].map(|e| InputProfile::Step { effector: e, time_s: 1.0, delta_si: 20.0 });
    let end = simulate(&ac, 0.004, 1.5, &x0, &u, &profiles, 25).unwrap().pop().unwrap();
    let rb = end.rigid_body();
    let [roll, pitch, _] = rb.euler();
    assert!(pitch > 0.01 && rb.rates_body.y > 0.0, "nose up: pitch {pitch}, q {}", rb.rates_body.y);
    assert!(roll.abs() < 1e-9, "no roll: {roll}");
}

#[test]
fn profiles_combine() {
    let base = vec![100.0, 200.0, 300.0, 400.0];
    let mut spec = InputSchedule::hold(base);
    spec.profiles = vec![
        InputProfile::Hold,
        InputProfile::Ramp { effector: 1, start_s: 1.0, end_s: 2.0, delta_si: 10.0 },
        InputProfile::Step { effector: 1, time_s: 1.5, delta_si: 1.0 },
        InputProfile::Table { times_s: vec![0.0, 1.0], values_si: vec![vec![0.0, 200.0, 300.0, 400.0], vec![50.0, 200.0, 300.0, 400.0]] },
    ];
    let mut u = vec![0.0; 4];
    let mut at = |t: f64| {
        spec.at(t, 0.01, &mut u);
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
    let x0 = at_rest(&ac, &u);
    assert!(simulate(&ac, 0.05, 0.1, &x0, &u, &[], 1).is_ok());
    let err = simulate(&ac, 0.051, 0.1, &x0, &u, &[], 1).unwrap_err();
    assert!(matches!(&err, SimulationError::StepTooLarge { effector, .. } if effector == "rotor_4"), "{err}");
    assert!(err.to_string().contains("rotor_4"), "{err}");
    // External actuators: the engine integrates no actuator, any dt goes.
    let ext = quad(ActuatorMode::External, &[]);
    assert!(simulate(&ext, 0.1, 0.2, &at_rest(&ext, &u), &u, &[], 1).is_ok());
}

#[test]
fn bad_specs_are_refused() {
    let ac = quad(ActuatorMode::Internal, &[]);
    let u = vec![0.0; 4];
    let x = at_rest(&ac, &u);
    let run = |dt: f64, x: &[f64], profiles: &[InputProfile]| simulate(&ac, dt, 1.0, x, &u, profiles, 1).unwrap_err().to_string();
    assert!(run(0.0, &x, &[]).contains("time step"));
    let r = run(0.01, &x[..16], &[]);
    assert!(r.contains("state has 16 entries, the aircraft needs 17"), "{r}");
    let mut bad = x.clone();
    bad[4] = f64::NAN;
    let r = run(0.01, &bad, &[]);
    assert!(r.contains("v_m_s"), "{r}");
    assert!(run(0.01, &x, &[InputProfile::Step { effector: 9, time_s: 0.0, delta_si: 1.0 }]).contains("out of range"));
    assert!(run(0.01, &x, &[InputProfile::Ramp { effector: 0, start_s: 2.0, end_s: 1.0, delta_si: 1.0 }]).contains("before it starts"));
    let table = InputProfile::Table { times_s: vec![0.0, 0.0], values_si: vec![u.clone(), u.clone()] };
    assert!(run(0.01, &x, &[table]).contains("increase"));
    let mut sim = Simulation::new(ac.clone(), 0.01).unwrap();
    assert!(matches!(sim.run_history(10, &InputSchedule::hold(u.clone()), Some(0)), Err(SimulationError::RecordEvery)));
    let r = sim.run_history(10, &InputSchedule::hold(vec![0.0; 3]), None).unwrap_err().to_string();
    assert!(r.contains("base inputs has 3 entries"), "{r}");
    // The `--step` and `--ramp` forms.
    assert_eq!(
        InputProfile::parse_step(&ac, "rotor_2=60@0.5").unwrap(),
        InputProfile::Step { effector: 1, time_s: 0.5, delta_si: ac.effectors[1].to_si(60.0) }
    );
    assert!(InputProfile::parse_step(&ac, "rotor_9=1@1").unwrap_err().to_string().contains("rotor_1, rotor_2"));
    assert!(InputProfile::parse_step(&ac, "rotor_1=1").unwrap_err().to_string().contains("EFFECTOR=DELTA@TIME"));
    assert!(InputProfile::parse_ramp(&ac, "rotor_1=1@2..1").unwrap_err().to_string().contains("before it starts"));
    assert!(InputProfile::parse_ramp(&ac, "rotor_1=x@1..2").unwrap_err().to_string().contains("delta (rpm) `x`"));
}

#[test]
fn divergence_stops_with_the_step_and_state() {
    let ac = quad(ActuatorMode::External, &[]);
    let u = vec![0.0; 4];
    let mut x = at_rest(&ac, &u);
    x[3] = 2.5e307; // north grows by 2.5e307 m a step and overflows on step 8
    let err = simulate(&ac, 1.0, 10.0, &x, &u, &[], 1).unwrap_err();
    match &err {
        SimulationError::Diverged { step, index, name, .. } => {
            assert_eq!((*step, *index, name.as_str()), (8, 0, "north_m"), "{err}");
        }
        other => panic!("{other}"),
    }
    // The simulation keeps the last finite state.
    let mut sim = Simulation::new(ac, 1.0).unwrap();
    sim.set_state(&x, &u).unwrap();
    assert!(sim.run_history(10, &InputSchedule::hold(u), None).is_err());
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
