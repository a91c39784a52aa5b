//! Pitt–Peters dynamic inflow (Pitt & Peters 1981; Peters & HaQuang 1988): in hover the steady state is momentum
//! theory, and the thrust-forced inflow response has the time constant M₁₁/(4·λ₀·Ω)
//! within 2 %; the inflow states live in the simulation state vector (trim fills them with
//! their steady values, linearization includes them).
//!
//! The aircraft is `aircraft/helicopter.toml` with its main rotor switched to
//! `inflow = "pitt_peters"` (M₁₁ = 8/(3π), see `rotor::dynamic_inflow`).

use std::f64::consts::PI;

use glam::DVec3;
use vtol_dynamics::atmosphere::AirState;
use vtol_dynamics::description;
use vtol_dynamics::dynamics::{rigid_derivative, state_derivative, Environment};
use vtol_dynamics::linearize::linearize;
use vtol_dynamics::loads::ElementFlow;
use vtol_dynamics::model::{ActuatorMode, Aircraft, ElementModel, RotorBinding};
use vtol_dynamics::rotor::dynamic_inflow::M_UNIFORM;
use vtol_dynamics::rotor::RotorOperating;
use vtol_dynamics::state::RIGID_STATES;
use vtol_dynamics::trim::{trim, FlightCondition, TrimControls, TrimOptions};

fn helicopter_pp(mode: ActuatorMode) -> Aircraft {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../aircraft/helicopter.toml");
    let text = std::fs::read_to_string(path).expect("aircraft/helicopter.toml");
    assert!(text.contains("inflow = \"johnson_vrs\""));
    let text = text.replace("inflow = \"johnson_vrs\"", "inflow = \"pitt_peters\"");
    let loaded = description::parse(&text, path, &[]).unwrap_or_else(|e| panic!("{e}"));
    Aircraft::build(&loaded, mode).unwrap_or_else(|e| panic!("{e}"))
}

fn main_rotor(ac: &Aircraft) -> &RotorBinding {
    match &ac.elements[ac.rotors[0]].model {
        ElementModel::Rotor(b) => b,
        _ => unreachable!(),
    }
}

fn hover_flow() -> ElementFlow {
    ElementFlow { velocity: DVec3::ZERO, angular_velocity: DVec3::ZERO, air: AirState::sea_level() }
}

const OMEGA: f64 = 424.0 * 2.0 * PI / 60.0;

/// Hover, classical control at 8° collective: the steady Pitt–Peters inflow is the
/// momentum-theory v = √(T/(2ρA)) of the blade thrust at that inflow. Tolerance 2e-5: the
/// only difference is the 0.05 m/s flow floor of V_T (relative (0.05/10.6)²/2 ≈ 1e-5); the
/// harmonics vanish by symmetry (1e-9 m/s), and the state rates at the steady state are
/// those of a 1e-12 Newton residual.
#[test]
fn pitt_peters_hover_steady_state_is_momentum_theory() {
    let ac = helicopter_pp(ActuatorMode::External);
    let rotor = &main_rotor(&ac).rotor;
    assert_eq!(rotor.n_states(), 3);
    let flow = hover_flow();
    let op = RotorOperating { collective_rad: 8f64.to_radians(), ..RotorOperating::at_speed(OMEGA) };
    let mut v = [0.0; 3];
    rotor.steady_states(&flow, &op, &mut v);
    let mut dv = [1.0; 3];
    let out = rotor.evaluate_with_states(&flow, &op, Some(&v), Some(&mut dv));
    let rho = flow.air.density;
    let v_mt = (out.thrust_n / (2.0 * rho * rotor.disc_area_m2())).sqrt();
    println!(
        "hover: T {:.1} N, Pitt–Peters v0 {:.6} m/s, momentum {:.6} m/s, v1s {:.2e}, v1c {:.2e}, rates {dv:?}",
        out.thrust_n, v[0], v_mt, v[1], v[2]
    );
    assert!(((v[0] - v_mt) / v_mt).abs() < 2e-5, "{} vs {v_mt}", v[0]);
    assert!(v[1].abs() < 1e-9 && v[2].abs() < 1e-9, "{v:?}");
    assert!(dv.iter().all(|d| d.abs() < 1e-8), "{dv:?}");
    // The quasi-static evaluation (no states) gives the same loads.
    let qs = rotor.evaluate(&flow, &op);
    assert!((qs.thrust_n - out.thrust_n).abs() < 1e-9 * out.thrust_n);
}

/// Thrust-forced response in hover: with a demanded thrust (thrust control, the collective
/// follows so that the blade thrust is the demand) a 0.1 % step of thrust moves v₀ as a first
/// order lag of time constant τ = M₁₁R/(4v₀) = M₁₁/(4λ₀Ω). Measured: the time to 1 − e⁻¹ of
/// the step (RK4, dt = τ/400: integration error ≪ 1e-4). Issue tolerance 2 %; the
/// nonlinearity of a 0.1 % step shifts τ by ~0.05 %.
#[test]
fn pitt_peters_hover_time_constant() {
    let ac = helicopter_pp(ActuatorMode::External);
    let rotor = &main_rotor(&ac).rotor;
    let flow = hover_flow();
    let t0 = 21_000.0;
    let op0 = RotorOperating { speed_rad_s: OMEGA, ..RotorOperating::at_thrust(t0) };
    let op1 = RotorOperating { speed_rad_s: OMEGA, ..RotorOperating::at_thrust(1.001 * t0) };
    let mut v = [0.0; 3];
    rotor.steady_states(&flow, &op0, &mut v);
    let mut v_end = [0.0; 3];
    rotor.steady_states(&flow, &op1, &mut v_end);
    let lambda0 = v[0] / (OMEGA * rotor.radius_m());
    let tau = M_UNIFORM / (4.0 * lambda0 * OMEGA);
    let target = v[0] + (1.0 - (-1.0f64).exp()) * (v_end[0] - v[0]);
    let dt = tau / 400.0;
    let f = |x: &[f64; 3]| {
        let mut d = [0.0; 3];
        rotor.evaluate_with_states(&flow, &op1, Some(x), Some(&mut d));
        d
    };
    let mut t = 0.0;
    let mut crossed = None;
    for _ in 0..2000 {
        let k1 = f(&v);
        let add = |a: &[f64; 3], k: &[f64; 3], h: f64| [a[0] + h * k[0], a[1] + h * k[1], a[2] + h * k[2]];
        let k2 = f(&add(&v, &k1, 0.5 * dt));
        let k3 = f(&add(&v, &k2, 0.5 * dt));
        let k4 = f(&add(&v, &k3, dt));
        let prev = v[0];
        for i in 0..3 {
            v[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        t += dt;
        if prev < target && v[0] >= target {
            // Linear interpolation within the step.
            crossed = Some(t - dt + dt * (target - prev) / (v[0] - prev));
            break;
        }
    }
    let measured = crossed.expect("the inflow reaches 63 % of its step");
    println!(
        "hover v0 {:.4} m/s, λ0 {lambda0:.5}: τ = M11/(4λ0Ω) = {tau:.5} s, measured {measured:.5} s ({:+.3} %)",
        v[0],
        100.0 * (measured / tau - 1.0)
    );
    assert!((measured / tau - 1.0).abs() < 0.02, "measured {measured} s vs {tau} s");
}

/// The inflow states in the state vector: n_states counts them, they are named
/// `main_rotor.v0/v1s/v1c`, trim (hover and 30 m/s) returns them at their steady values
/// with a residual < 1e-8 and rates < 1e-6 m/s², and the linearization has them as states.
#[test]
fn pitt_peters_states_in_the_state_vector() {
    let ac = helicopter_pp(ActuatorMode::Internal);
    let n_eff = ac.n_effectors();
    assert_eq!(ac.n_element_states, 3);
    assert_eq!(ac.n_states(), RIGID_STATES + n_eff + 3);
    assert_eq!(ac.element_state_start(), RIGID_STATES + n_eff);
    assert_eq!(ac.element_state_names(), ["main_rotor.v0", "main_rotor.v1s", "main_rotor.v1c"]);
    let env = Environment::default();
    let opts = TrimOptions { controls: TrimControls::Mixers(vec!["hover".into()]), ..Default::default() };
    let s = ac.element_state_start();
    for speed in [0.0, 30.0] {
        let r = trim(&ac, &FlightCondition::level(speed), &env, &opts).unwrap_or_else(|e| panic!("{speed} m/s: {e}"));
        assert_eq!(r.state.len(), ac.n_states());
        let mut dx = vec![0.0; ac.n_states()];
        state_derivative(&ac, &r.state, &r.effectors, &env, &mut dx);
        let acc = [dx[3], dx[4], dx[5], dx[10], dx[11], dx[12]];
        let acc_norm = acc.iter().map(|a| a * a).sum::<f64>().sqrt();
        println!(
            "{speed} m/s: residual {:.2e}, full-state accelerations {acc_norm:.2e}, inflow {:?}, rates {:?}",
            r.residual_norm,
            &r.state[s..],
            &dx[s..]
        );
        assert!(r.residual_norm < 1e-8, "{speed}: {}", r.residual_norm);
        assert!(acc_norm < 1e-8, "{speed}: {acc_norm}");
        assert!(dx[s..].iter().all(|d| d.abs() < 1e-6), "{:?}", &dx[s..]);
        assert!(r.state[s] > 1.0, "an induced velocity, m/s");
        if speed > 0.0 {
            // Forward flight: the longitudinal gradient (more inflow at the rear, v1c > 0).
            assert!(r.state[s + 2] > 0.0, "{:?}", &r.state[s..]);
        }
        // rigid_derivative on the full state uses the states; on 13 states the steady ones.
        let mut d13 = vec![0.0; RIGID_STATES];
        rigid_derivative(&ac, &r.state[..RIGID_STATES], &r.state[RIGID_STATES..RIGID_STATES + n_eff], None, &env, &mut d13, None);
        assert!((d13[5] - dx[5]).abs() < 1e-8);
    }
    let r = trim(&ac, &FlightCondition::level(0.0), &env, &opts).unwrap();
    let lin = linearize(&ac, &r.state, &r.effectors, &env);
    assert_eq!(lin.a.nrows(), 12 + n_eff + 3);
    assert_eq!(&lin.state_names[12 + n_eff..], ["main_rotor.v0", "main_rotor.v1s", "main_rotor.v1c"]);
    // ∂v̇₀/∂v₀ < 0: the inflow settles; faster than the thrust-forced 1/τ because the blade
    // thrust drops as the inflow grows.
    let k = 12 + n_eff;
    let v0 = r.state[s];
    let tau = M_UNIFORM * main_rotor(&ac).rotor.radius_m() / (4.0 * v0);
    println!("∂v̇0/∂v0 = {:.3} 1/s, thrust-forced −1/τ = {:.3} 1/s", lin.a[(k, k)], -1.0 / tau);
    assert!(lin.a[(k, k)] < -1.0 / tau);
}

/// The inflow states' own modes are labelled `inflow`, not `motor/actuator` (they are not
/// actuators), and with external actuators no mode is an actuator's.
#[test]
fn inflow_modes_are_labelled_inflow() {
    use vtol_dynamics::modes::modes;
    let ac = helicopter_pp(ActuatorMode::External);
    let env = Environment::default();
    let t = trim(&ac, &FlightCondition::level(0.0), &env, &TrimOptions::default()).expect("hover trim");
    let lin = linearize(&ac, &t.state, &t.effectors, &env);
    let ms = modes(&lin);
    let labels: Vec<&str> = ms.iter().map(|m| m.label.as_str()).collect();
    assert!(!labels.contains(&"motor/actuator"), "{labels:?}");
    // Three inflow states (v0, v1s, v1c): their modes are fast and stable.
    let inflow: Vec<_> = ms.iter().filter(|m| m.label == "inflow").collect();
    assert!(!inflow.is_empty(), "{labels:?}");
    assert!(inflow.iter().all(|m| m.eigenvalue_re < 0.0), "{inflow:?}");
}
