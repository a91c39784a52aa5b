//! The `Simulation` front door: analytic checks (free fall, trimmed hover), bit-for-bit
//! equality of its open-loop history run with RK4 written out, and with the node's step (failures applied, then
//! one RK4 step), failures and reset, the views, and every refused input.

mod common;

use common::{aircraft_path, example, quad, KT, MASS, QUAD};
use vtol_dynamics::description;
use vtol_dynamics::integrate::Rk4;
use vtol_dynamics::prelude::*;

/// Every rotor failed (off) while commanded to hover, no aerodynamics: the aircraft falls
/// freely. RK4 integrates z = g t²/2 exactly (a quadratic) up to round-off; 1e-9 relative
/// is a bound on 300 steps of round-off, far below any modelling error.
#[test]
fn free_fall_with_every_rotor_off_is_half_g_t_squared() {
    for mode in [ActuatorMode::Internal, ActuatorMode::External] {
        let mut sim = Simulation::new(quad(mode), 0.01).unwrap();
        let hover = (MASS * sim.environment().gravity / (4.0 * KT)).sqrt();
        sim.set_rigid_state(&RigidBody::at_rest(), &[0.0; 4]).unwrap();
        sim.set_commands(&[hover; 4]).unwrap();
        for i in 0..4 {
            sim.fail_effector(i, EffectorHealth::Failed, None).unwrap();
        }
        let g = sim.environment().gravity;
        for k in 1..=300u64 {
            sim.step().unwrap();
            let t = sim.time_s();
            assert_eq!(t, k as f64 * 0.01);
            let z = sim.position_ned()[2];
            let expected = 0.5 * g * t * t;
            assert!((z - expected).abs() <= 1e-9 * expected, "{mode:?} t = {t}: z = {z}, ½gt² = {expected}");
            assert!((sim.velocity_ned()[2] - g * t).abs() <= 1e-9 * g * t);
            assert_eq!(sim.position_ned()[0], 0.0);
        }
        assert!(sim.rotor_loads().iter().all(|r| r.thrust_n == 0.0));
        assert_eq!(sim.effector_states(), &[0.0; 4]);
        let a = sim.accelerations();
        assert!((a.linear_ned[2] - g).abs() < 1e-12 && a.specific_force_body == [0.0; 3], "{a:?}");
    }
}

/// A trimmed hover of the example quadrotor stays put (drift under a millimetre in 10 s),
/// in both actuator modes, and its rotors carry the weight.
#[test]
fn trimmed_hover_stays_put() {
    for mode in [ActuatorMode::Internal, ActuatorMode::External] {
        let mut sim = Simulation::new(example("quadrotor.toml", mode), 0.004).unwrap();
        let residual = sim.trim(&FlightCondition::level(0.0)).unwrap().residual_norm;
        assert!(residual < 1e-8);
        let p0 = sim.position_ned();
        sim.step_n(2500).unwrap();
        assert_eq!(sim.steps_done(), 2500);
        let drift = (0..3).map(|i| (sim.position_ned()[i] - p0[i]).powi(2)).sum::<f64>().sqrt();
        assert!(drift < 1e-3, "{mode:?}: drift {drift} m");
        let weight = sim.aircraft().mass_kg * sim.environment().gravity;
        let thrust: f64 = sim.rotor_loads().iter().map(|r| r.thrust_n).sum();
        assert!((thrust - weight).abs() < 1e-3 * weight, "{mode:?}: thrust {thrust} N, weight {weight} N");
        assert!(sim.total_power_w() > 0.0);
        let air = sim.air_data();
        assert!(air.airspeed_m_s < 1e-3);
        // The round-off airspeed of a hover has no direction: no -90° angle of attack.
        assert_eq!((air.alpha_rad, air.beta_rad), (0.0, 0.0), "{mode:?}: {air:?}");
    }
}

/// The history run from a trim with a step of one effector (an [`InputSchedule`]), and the
/// same commands given one step at a time, equal RK4 written out (the commands of each
/// step held over it) bit for bit at every step; the recorded loads of the last instant
/// (the CSV's rotor thrust and power) are those of the front door's views.
fn equals_rk4_written_out(file: &str, condition: FlightCondition, effector: &str, delta: f64, steps: usize) {
    let ac = example(file, ActuatorMode::Internal);
    let dt = 0.004;
    let mut sim = Simulation::new(ac.clone(), dt).unwrap();
    sim.trim(&condition).unwrap_or_else(|e| panic!("{file}: {e}: {:?}", std::error::Error::source(&e)));
    let e = sim.effector_index(effector).unwrap();
    let at_step = steps / 4;
    let (x0, trim) = (sim.state().to_vec(), sim.commands().to_vec());
    let mut schedule = InputSchedule::hold(trim.clone());
    schedule.profiles.push(InputProfile::Step { effector: e, time_s: at_step as f64 * dt, delta_si: delta });
    let mut by_history = sim.clone();
    let history = by_history.run_history(steps, &schedule, Some(1)).unwrap();
    assert_eq!(history.samples.len(), steps + 1);
    let (mut x, mut rk4, env) = (x0, Rk4::for_aircraft(&ac), *sim.environment());
    let mut u = trim.clone();
    for k in 0..steps {
        if k == at_step {
            sim.set_command(effector, trim[e] + delta).unwrap();
            u[e] = trim[e] + delta;
        }
        assert!(history.samples[k].inputs == u, "{file}: step {}: the commands differ", k + 1);
        sim.step().unwrap();
        rk4.step(&ac, &mut x, &u, &env, dt);
        assert!(sim.state() == &x[..], "{file}: step {}: the states differ", k + 1);
        let sample = &history.samples[k + 1];
        assert!(sample.state == x, "{file}: step {}: the history differs", k + 1);
        assert_eq!(sim.time_s(), sample.time_s);
    }
    let thrust: Vec<f64> = sim.rotor_loads().iter().map(|r| r.thrust_n).collect();
    let power: Vec<f64> = sim.rotor_loads().iter().map(|r| r.power_w).collect();
    assert_eq!((&thrust, &power), (&history.last.rotor_thrust_n, &history.last.rotor_power_w), "{file}");
    assert_eq!(sim.effector_states(), &history.last.effectors[..], "{file}");
    assert_eq!(&history.last, history.samples.last().unwrap());
}

#[test]
fn quadrotor_history_equals_rk4_bit_for_bit() {
    equals_rk4_written_out("quadrotor.toml", FlightCondition::level(0.0), "motor_1", 40.0, 1000);
    equals_rk4_written_out("quadrotor.toml", FlightCondition::level(5.0), "motor_3", -30.0, 500);
}

#[test]
fn lift_cruise_history_equals_rk4_bit_for_bit() {
    equals_rk4_written_out("lift_cruise.toml", FlightCondition::level(0.0), "lift_1", 20.0, 500);
    equals_rk4_written_out("lift_cruise.toml", FlightCondition::level(30.0), "pusher", 30.0, 500);
}

/// The node's step, written out: failures replace the command by the held value, then one
/// RK4 step with that command, the state checked for divergence. (vtol-dynamics cannot
/// depend on vtol-node, so the Engine itself is compared where it is built on this type.)
#[test]
fn equals_the_node_step_with_failures_bit_for_bit() {
    for mode in [ActuatorMode::Internal, ActuatorMode::External] {
        let ac = example("lift_cruise.toml", mode);
        let dt = 0.004;
        let mut sim = Simulation::new(ac.clone(), dt).unwrap();
        sim.trim(&FlightCondition::level(0.0)).unwrap();
        sim.set_wind_ned([1.0, -2.0, 0.5]).unwrap();
        let mut x = sim.state().to_vec();
        let trim = sim.commands().to_vec();
        let env = *sim.environment();
        let mut rk4 = Rk4::for_aircraft(&ac);
        let mut applied = trim.clone();
        // Rotor 3 fails (held at idle), rotor 5 sticks where it is, at step 100.
        let achieved = |x: &[f64], applied: &[f64], i: usize| if mode == ActuatorMode::Internal { x[13 + i] } else { applied[i] };
        let (mut failed, mut stuck) = (None, None);
        for k in 0..400 {
            let mut u = trim.clone();
            u[0] += 30.0 * (k as f64 * 0.01).sin();
            u[4] += 10.0;
            if k == 100 {
                sim.fail_effector("lift_3", EffectorHealth::Failed, None).unwrap();
                sim.fail_effector(4, EffectorHealth::Stuck, None).unwrap();
                failed = Some(ac.effectors[2].clamp(0.0));
                stuck = Some(achieved(&x, &applied, 4));
            }
            sim.set_commands(&u).unwrap();
            sim.step().unwrap();
            applied.copy_from_slice(&u);
            if let (Some(f), Some(s)) = (failed, stuck) {
                applied[2] = f;
                applied[4] = s;
            }
            rk4.step(&ac, &mut x, &applied, &env, dt);
            assert!(sim.state() == &x[..], "{mode:?} step {}", k + 1);
        }
        assert_eq!(sim.applied_commands(), &applied[..]);
        assert_eq!(sim.effector_health()[2], EffectorHealth::Failed);
        assert_eq!(sim.held_values()[4], stuck.unwrap());
    }
}

#[test]
fn stuck_and_failed_effectors_then_reset() {
    let mut sim = Simulation::new(example("quadrotor.toml", ActuatorMode::External), 1e-3).unwrap();
    sim.trim(&FlightCondition::level(0.0)).unwrap();
    let trim = sim.commands().to_vec();
    let start = sim.state().to_vec();
    sim.fail_effector("motor_1", EffectorHealth::Failed, None).unwrap();
    sim.fail_effector(1, EffectorHealth::Stuck, None).unwrap();
    sim.set_command(1, trim[1] + 50.0).unwrap();
    sim.step().unwrap();
    assert_eq!(sim.effector_states()[0], 0.0);
    assert_eq!(sim.effector_states()[1], trim[1]);
    assert_eq!(sim.commands()[1], trim[1] + 50.0, "the command is kept, the failure overrides it");
    sim.clear_failure(1).unwrap();
    sim.step().unwrap();
    assert_eq!(sim.effector_states()[1], trim[1] + 50.0);
    // A held value within the limits.
    let max = sim.aircraft().effectors[2].max;
    sim.fail_effector(2, EffectorHealth::Stuck, Some(max)).unwrap();
    sim.step().unwrap();
    assert_eq!(sim.effector_states()[2], max);
    sim.reset();
    assert_eq!((sim.steps_done(), sim.time_s()), (0, 0.0));
    assert_eq!(sim.state(), &start[..]);
    assert_eq!(sim.commands(), &trim[..]);
    assert!(sim.effector_health().iter().all(|h| *h == EffectorHealth::Healthy));
    assert_eq!(sim.start_point().condition, Some(FlightCondition::level(0.0)));
}

#[test]
fn views_in_forward_flight_and_wind() {
    let mut sim = Simulation::new(example("lift_cruise.toml", ActuatorMode::Internal), 0.004).unwrap();
    let wind = [0.0, 5.0, 0.0];
    sim.set_wind_ned(wind).unwrap();
    let r = sim.trim(&FlightCondition::level(30.0)).unwrap().clone();
    let air = sim.air_data();
    assert!((air.airspeed_m_s - 30.0).abs() < 1e-6, "{air:?}");
    assert!((air.alpha_rad - r.alpha_rad).abs() < 1e-6, "{air:?} vs α {}", r.alpha_rad);
    assert!(air.beta_rad.abs() < 1e-6);
    assert!((air.dynamic_pressure_pa - 0.5 * air.density_kg_m3 * 900.0).abs() < 1e-3);
    // The ground velocity is the air-relative one (30 m/s, level) carried by the wind.
    let v = sim.velocity_ned();
    let air_ned: Vec<f64> = v.iter().zip(wind).map(|(v, w)| v - w).collect();
    let speed = air_ned.iter().map(|c| c * c).sum::<f64>().sqrt();
    assert!((speed - 30.0).abs() < 1e-6 && air_ned[2].abs() < 1e-9 && air_ned[0] > 29.9, "{v:?}");
    let a = sim.accelerations();
    assert!(a.linear_body.iter().chain(&a.angular_body).all(|x| x.abs() < 1e-6), "trimmed: {a:?}");
    let [roll, pitch, _] = sim.euler();
    assert!((roll - r.roll_rad).abs() < 1e-12 && (pitch - r.pitch_rad).abs() < 1e-12);
    let q = sim.quaternion();
    assert!((q.iter().map(|c| c * c).sum::<f64>() - 1.0).abs() < 1e-12);
    // Loads: per element and total, per rotor.
    let n_el = sim.element_names().len();
    assert_eq!(sim.element_loads().len(), n_el);
    let total = sim.total_load();
    let weight = sim.aircraft().mass_kg * sim.environment().gravity;
    assert!((total.force.length() - weight).abs() < 1e-6 * weight, "lift + thrust balance weight");
    assert_eq!(sim.rotor_names().len(), sim.rotor_loads().len());
    assert_eq!(sim.rotor_load(12).unwrap().thrust_n, r.rotors[12].thrust_n);
    assert!(sim.rotor_load(12).unwrap().thrust_n > 0.0, "the pusher pushes");
    assert_eq!(sim.state_names().len(), sim.state().len());
    assert_eq!(sim.state_names()[0], "north_m");
    assert_eq!(sim.state_derivative().len(), sim.state().len());
    assert_eq!(sim.effector_names()[12], "pusher");
    assert!(sim.element_states().is_empty());
    assert_eq!(sim.rates_body(), [0.0; 3]);
    assert_eq!(sim.velocity_body(), sim.rigid_body().velocity_body.to_array());
}

#[test]
fn heading_turns_the_state_and_the_start() {
    let mut sim = Simulation::new(example("quadrotor.toml", ActuatorMode::Internal), 0.004).unwrap();
    sim.trim(&FlightCondition::level(5.0)).unwrap();
    sim.rotate_heading(std::f64::consts::FRAC_PI_2).unwrap();
    let v = sim.velocity_ned();
    assert!((v[1] - 5.0).abs() < 1e-9 && v[0].abs() < 1e-9, "flies east: {v:?}");
    assert!((sim.euler()[2] - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    sim.step_n(10).unwrap();
    sim.reset();
    assert!((sim.velocity_ned()[1] - 5.0).abs() < 1e-9, "the start point turned too");
}

#[test]
fn loads_from_a_file_and_a_string_with_overrides() {
    let path = aircraft_path("quadrotor.toml");
    let a = Simulation::from_file(&path, &[], 0.004).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    let b = Simulation::from_toml(&text, "quadrotor.toml", &[], 0.004).unwrap();
    assert_eq!(a.aircraft().hash, b.aircraft().hash);
    let o = parse_overrides(&["envelope.cruise_speed_m_s=9"]).unwrap();
    let c = Simulation::from_toml(&text, "quadrotor.toml", &o, 0.004).unwrap();
    assert_ne!(c.aircraft().hash, b.aircraft().hash);
    assert_eq!(c.aircraft().description.envelope.cruise_speed_m_s, 9.0);
    let altitude = c.aircraft().description.envelope.altitude_m;
    assert_eq!(c.position_ned()[2], -altitude, "starts at the envelope altitude");
    assert_eq!(c.commands(), &c.aircraft().effectors.iter().map(|e| e.reference).collect::<Vec<_>>()[..]);
    assert_eq!(idle_values(c.aircraft()), vec![0.0; 4]);
}

#[test]
fn bad_inputs_are_refused_with_what_and_where() {
    use SimulationError as E;
    let path = aircraft_path("quadrotor.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let ac = example("quadrotor.toml", ActuatorMode::Internal);

    // Loading.
    let err = Simulation::from_file("/nonexistent/quad.toml", &[], 0.004).unwrap_err();
    assert!(matches!(&err, E::Read { path, .. } if path.ends_with("quad.toml")), "{err}");
    let err = Simulation::from_toml("[aircraft\n", "broken.toml", &[], 0.004).unwrap_err();
    assert!(matches!(&err, E::Description(d) if d.to_string().contains("broken.toml:1")), "{err:?}");
    let err = parse_overrides(&["no_equals_sign"]).unwrap_err();
    assert!(matches!(err, E::Description(_)), "{err}");
    let o = vec![Override { path: "no_such_field".into(), value: 1.0 }];
    assert!(matches!(Simulation::from_toml(&text, "q.toml", &o, 0.004), Err(E::Description(_))));

    // The time step.
    for dt in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let err = Simulation::new(ac.clone(), dt).unwrap_err();
        assert!(matches!(err, E::BadStep { .. }), "{dt}: {err}");
    }
    let tau = ac.effectors.iter().map(|e| e.actuator.time_constant_s).fold(f64::INFINITY, f64::min);
    let err = Simulation::new(ac.clone(), 2.6 * tau).unwrap_err();
    assert!(matches!(&err, E::StepTooLarge { effector, .. } if effector.starts_with("motor_")), "{err}");
    assert!(Simulation::new(ac.with_actuator_mode(ActuatorMode::External), 2.6 * tau).is_ok(), "no actuator to resolve");

    let mut sim = Simulation::new(ac.clone(), 0.004).unwrap();
    sim.trim(&FlightCondition::level(0.0)).unwrap();
    let before = (sim.state().to_vec(), sim.commands().to_vec());

    // Commands.
    let err = sim.set_commands(&[1.0; 3]).unwrap_err();
    assert!(err.to_string().contains("the commands has 3 entries, the aircraft needs 4"), "{err}");
    let err = sim.set_commands(&[1.0, f64::NAN, 1.0, 1.0]).unwrap_err();
    assert!(matches!(&err, E::NonFiniteCommand { effector, index: 1, .. } if effector == "motor_2"), "{err}");
    assert!(matches!(sim.set_commands(&[1.0, 1.0, 1.0, f64::INFINITY]), Err(E::NonFiniteCommand { index: 3, .. })));
    let err = sim.set_command("motor_9", 1.0).unwrap_err();
    assert!(matches!(&err, E::UnknownEffector { name, known } if name == "motor_9" && known.contains("motor_4")), "{err}");
    assert!(matches!(sim.set_command(4, 1.0), Err(E::EffectorIndex { index: 4, count: 4 })));
    assert!(matches!(sim.set_command(String::from("motor_1"), f64::NAN), Err(E::NonFiniteCommand { index: 0, .. })));

    // States.
    let n = sim.state().len();
    let err = sim.set_state(&vec![0.0; n - 1], &before.1).unwrap_err();
    assert!(matches!(err, E::Length { what: "the state", .. }), "{err}");
    let mut x = before.0.clone();
    x[4] = f64::NAN;
    let err = sim.set_state(&x, &before.1).unwrap_err();
    assert!(matches!(&err, E::NonFiniteState { index: 4, name, .. } if name == "v_m_s"), "{err}");
    let mut x = before.0.clone();
    x[6] = 2.0;
    assert!(matches!(sim.set_state(&x, &before.1), Err(E::Quaternion { .. })));
    assert!(matches!(sim.set_state(&before.0, &[0.0; 2]), Err(E::Length { what: "the commands", .. })));
    assert!(matches!(sim.set_rigid_state(&RigidBody::at_rest(), &[0.0; 5]), Err(E::Length { .. })));
    let mut rb = RigidBody::at_rest();
    rb.position_ned.x = f64::INFINITY;
    assert!(matches!(sim.set_rigid_state(&rb, &before.1), Err(E::NonFiniteState { index: 0, .. })));

    // Environment, failures, heading, indices.
    assert!(matches!(sim.set_wind_ned([0.0, f64::NAN, 0.0]), Err(E::NonFiniteEnvironment { what: "the wind", .. })));
    let env = Environment { gravity: f64::NAN, ..Environment::default() };
    assert!(matches!(sim.set_environment(env), Err(E::NonFiniteEnvironment { .. })));
    let max = sim.aircraft().effectors[0].max;
    let err = sim.fail_effector(0, EffectorHealth::Stuck, Some(2.0 * max)).unwrap_err();
    assert!(matches!(&err, E::OutOfLimits { effector, .. } if effector == "motor_1"), "{err}");
    assert!(matches!(sim.fail_effector(0, EffectorHealth::Stuck, Some(f64::NAN)), Err(E::NonFiniteCommand { what: "the held value", .. })));
    assert!(matches!(sim.fail_effector("rotor_x", EffectorHealth::Failed, None), Err(E::UnknownEffector { .. })));
    assert!(matches!(sim.clear_failure(7), Err(E::EffectorIndex { .. })));
    assert!(matches!(sim.rotate_heading(f64::NAN), Err(E::NonFiniteEnvironment { .. })));
    assert!(matches!(sim.rotor_load(4), Err(E::Index { what: "rotor", index: 4, count: 4 })));
    let n_el = sim.element_names().len();
    assert!(matches!(sim.element_load(n_el), Err(E::Index { what: "element", .. })));

    // Trim.
    let err = sim.trim(&FlightCondition::level(f64::NAN)).unwrap_err();
    assert!(matches!(err, E::Trim(_)), "{err}");

    // Nothing refused changed anything.
    assert_eq!((sim.state().to_vec(), sim.commands().to_vec()), before);
    assert!(sim.effector_health().iter().all(|h| *h == EffectorHealth::Healthy));
    assert_eq!(sim.environment(), &Environment::default());
}

/// A state that overflows: the step is refused with its number and the state entry, the
/// last finite state is kept and the clock stays.
#[test]
fn divergence_is_an_error_and_keeps_the_last_finite_state() {
    let mut sim = Simulation::new(quad(ActuatorMode::External), 1.0).unwrap();
    let mut x = sim.state().to_vec();
    x[3] = 2.5e307; // north grows by 2.5e307 m a step and overflows on step 8
    sim.set_state(&x, &[0.0; 4]).unwrap();
    sim.step_n(7).unwrap();
    let last = sim.state().to_vec();
    let err = sim.step_n(5).unwrap_err();
    match &err {
        SimulationError::Diverged { step, index, name, time_s, .. } => {
            assert_eq!((*step, *index, name.as_str(), *time_s), (8, 0, "north_m", 8.0), "{err}");
        }
        other => panic!("{other}"),
    }
    assert_eq!(sim.steps_done(), 7);
    assert_eq!(sim.state(), &last[..]);
    assert!(sim.state().iter().all(|v| v.is_finite()));
    let _ = sim.accelerations();
}

/// The test aircraft's file parses (guards the constant above against schema drift).
#[test]
fn the_test_quad_is_valid() {
    description::parse(QUAD, "quad.toml", &[]).unwrap();
}

/// A simulation owns everything it steps: it moves to another thread and many can be
/// stepped side by side (a batch of instances with the interpreter's lock released).
#[test]
fn a_simulation_is_send_and_sync_and_clones_independently() {
    fn owned<T: Send + Sync + Clone + 'static>() {}
    owned::<Simulation>();
    let mut a = Simulation::new(example("quadrotor.toml", ActuatorMode::Internal), 0.004).unwrap();
    a.trim(&FlightCondition::level(0.0)).unwrap();
    let mut b = a.clone();
    b.set_command("motor_2", b.commands()[1] + 10.0).unwrap();
    let handle = std::thread::spawn(move || {
        b.step_n(100).unwrap();
        b
    });
    a.step_n(100).unwrap();
    let b = handle.join().unwrap();
    assert_ne!(a.state(), b.state());
    assert_eq!(a.steps_done(), b.steps_done());
}
