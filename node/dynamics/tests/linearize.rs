//! Linearization and modes (paper section 7) against the analytic hover quadrotor.
//!
//! Tolerance 1e-6 relative on every analytic entry: the central differences use
//! h = 1e-6·max(1, |x|); for the coefficient rotor (T = k_T Ω|Ω|, exactly quadratic) and the
//! gravity terms (sin/cos, third derivative O(1)) the truncation error is ~h² ≈ 1e-12
//! relative and the round-off ~ε·|f|/h ≈ 1e-9 relative, so 1e-6 leaves three orders of
//! margin. Entries that should vanish are tested against 1e-6 of the column's scale.

#![allow(clippy::needless_range_loop)]

use nalgebra::DMatrix;
use vtol_dynamics::description;
use vtol_dynamics::dynamics::Environment;
use vtol_dynamics::linearize::{linearize, LinearModel};
use vtol_dynamics::model::{ActuatorMode, Aircraft};
use vtol_dynamics::modes::modes;
use vtol_dynamics::trim::{trim, FlightCondition, TrimOptions};

const KT: f64 = 1.2451e-5;
const KQ: f64 = 1.9266e-7;

fn quadrotor(mode: ActuatorMode) -> Aircraft {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../aircraft/quadrotor.toml");
    let text = std::fs::read_to_string(&path).expect("aircraft/quadrotor.toml");
    let loaded = description::parse(&text, "quadrotor.toml", &[]).unwrap_or_else(|e| panic!("{e}"));
    Aircraft::build(&loaded, mode).unwrap()
}

fn idx(lin: &LinearModel, name: &str) -> usize {
    lin.state_names.iter().position(|n| n == name).unwrap_or_else(|| panic!("no state {name}"))
}

fn close(got: f64, want: f64, what: &str) {
    let tol = 1e-6 * want.abs().max(1e-12);
    assert!((got - want).abs() <= tol, "{what}: {got} vs analytic {want}");
}

fn hover(mode: ActuatorMode) -> (Aircraft, Environment, LinearModel, Vec<f64>) {
    let ac = quadrotor(mode);
    let env = Environment::default();
    let r = trim(&ac, &FlightCondition::level(0.0), &env, &TrimOptions::default()).unwrap();
    let lin = linearize(&ac, &r.state, &r.effectors, &env);
    (ac, env, lin, r.effectors)
}

/// Element positions relative to the CG, from the model.
fn rotor_geometry(ac: &Aircraft) -> Vec<(glam::DVec3, f64)> {
    ac.rotors
        .iter()
        .map(|&e| {
            let pose = ac.pose(e, &vec![0.0; ac.n_effectors()]);
            let spin = match &ac.elements[e].model {
                vtol_dynamics::model::ElementModel::Rotor(b) => b.rotor.spin_sign(),
                _ => unreachable!(),
            };
            (pose.position, spin)
        })
        .collect()
}

#[test]
fn hover_a_and_b_match_analytic_entries() {
    for mode in [ActuatorMode::External, ActuatorMode::Internal] {
        let (ac, env, lin, omega) = hover(mode);
        let g = env.gravity;
        let m = ac.mass_kg;
        let rho = env.atmosphere.at(0.0).density / 1.225;
        let (ixx, iyy, izz) = (ac.inertia.x_axis.x, ac.inertia.y_axis.y, ac.inertia.z_axis.z);
        let a = &lin.a;
        let (u, v, w) = (idx(&lin, "u"), idx(&lin, "v"), idx(&lin, "w"));
        let (ex, ey, ez) = (idx(&lin, "e_x"), idx(&lin, "e_y"), idx(&lin, "e_z"));
        let (p, q, r) = (idx(&lin, "p"), idx(&lin, "q"), idx(&lin, "r"));
        // Gravity coupling and kinematics.
        close(a[(u, ey)], -g, "du/dtheta");
        close(a[(v, ex)], g, "dv/dphi");
        close(a[(idx(&lin, "x_N"), u)], 1.0, "dxN/du");
        close(a[(idx(&lin, "y_E"), v)], 1.0, "dyE/dv");
        close(a[(idx(&lin, "z_D"), w)], 1.0, "dzD/dw");
        for (i, j) in [(ex, p), (ey, q), (ez, r)] {
            close(a[(i, j)], 1.0, "de/domega");
        }
        for (i, j) in [(ex, q), (ex, r), (ey, p), (ey, r), (ez, p), (ez, q)] {
            assert!(a[(i, j)].abs() < 1e-9, "de/domega off-diagonal {}", a[(i, j)]);
        }
        // Rotor derivatives: B (external: achieved speeds) or the actuator columns of A.
        let geometry = rotor_geometry(&ac);
        for (k, (pos, spin)) in geometry.iter().enumerate() {
            let dt = 2.0 * KT * rho * omega[k];
            let dq = 2.0 * KQ * rho * omega[k];
            let (col, mat): (usize, &DMatrix<f64>) = match mode {
                ActuatorMode::External => (k, &lin.b),
                ActuatorMode::Internal => (12 + k, &lin.a),
            };
            close(mat[(w, col)], -dt / m, "dw/dOmega");
            // Thrust −T ẑ at r: moment r × F = (−y·T, x·T, 0).
            close(mat[(p, col)], -pos.y * dt / ixx, "dp/dOmega");
            close(mat[(q, col)], pos.x * dt / iyy, "dq/dOmega");
            // Reaction torque +s·Q ẑ; internal actuators add the spin-up reaction
            // +s·J·Ω̇ (the motor's reaction to spinning the rotor up, h = −s·J·Ω·ẑ) with
            // ∂Ω̇/∂Ω = −1/τ, and +1/τ on the command (in B).
            let tau = ac.effectors[k].actuator.time_constant_s;
            let j = 9.0e-5;
            let want_r = match mode {
                ActuatorMode::External => spin * dq / izz,
                ActuatorMode::Internal => (spin * dq - spin * j / tau) / izz,
            };
            close(mat[(r, col)], want_r, "dr/dOmega");
            if mode == ActuatorMode::Internal {
                close(lin.a[(12 + k, 12 + k)], -1.0 / tau, "motor pole");
                close(lin.b[(12 + k, k)], 1.0 / tau, "B actuator");
                close(lin.b[(r, k)], spin * j / tau / izz, "dr/dcommand (spin-up reaction)");
                for kk in 0..4 {
                    if kk != k {
                        assert!(lin.a[(12 + k, 12 + kk)].abs() < 1e-9);
                        assert!(lin.b[(12 + k, kk)].abs() < 1e-9);
                    }
                }
            }
        }
        assert_eq!(lin.a.nrows(), 12 + ac.n_actuator_states());
        assert_eq!(lin.b.ncols(), 4);
    }
}

#[test]
fn hover_modes_include_motor_poles_and_zero_position_modes() {
    let (ac, _env, lin, _) = hover(ActuatorMode::Internal);
    let ms = modes(&lin);
    let n_eig: usize = ms.iter().map(|m| if m.eigenvalue_im > 0.0 { 2 } else { 1 }).sum();
    assert_eq!(n_eig, lin.a.nrows(), "one mode per real eigenvalue or complex pair");
    for m in &ms {
        println!(
            "{:>10.5} {:+10.5}i  wn {:8.4} zeta {:+.3}  {:18} {:?}",
            m.eigenvalue_re,
            m.eigenvalue_im,
            m.natural_frequency_rad_s,
            m.damping_ratio,
            m.label,
            m.dominant_states.iter().map(|(n, s)| format!("{n} {s:.2}")).collect::<Vec<_>>()
        );
    }
    let tau = ac.effectors[0].actuator.time_constant_s;
    let motors: Vec<_> = ms.iter().filter(|m| m.label == "motor/actuator").collect();
    assert_eq!(motors.len(), 4);
    for m in &motors {
        close(m.eigenvalue_re, -1.0 / tau, "motor eigenvalue");
        assert_eq!(m.eigenvalue_im, 0.0);
        close(m.time_to_half_or_double_s.unwrap(), std::f64::consts::LN_2 * tau, "motor time to half");
    }
    // Each motor mode is dominated by its own motor (aligned basis of the repeated pole).
    let mut names: Vec<&str> = motors.iter().map(|m| m.dominant_states[0].0.as_str()).collect();
    names.sort();
    assert_eq!(names, ["motor_1", "motor_2", "motor_3", "motor_4"]);
    // N and E do not enter f: two zero eigenvalues labelled position; heading likewise.
    let positions: Vec<_> = ms.iter().filter(|m| m.label == "position").collect();
    assert!(positions.len() >= 2, "{positions:?}");
    assert!(ms.iter().any(|m| m.label == "heading"));
}

/// In a steady turn, ė = J_r⁻¹(e)·ω gives ∂ė/∂e = −½[ω]× at e = 0: check the attitude block.
#[test]
fn turn_attitude_kinematics_block() {
    let ac = quadrotor(ActuatorMode::Internal);
    let env = Environment::default();
    let cond = FlightCondition { turn_rate_rad_s: 0.4, ..FlightCondition::level(6.0) };
    let r = trim(&ac, &cond, &env, &TrimOptions::default()).unwrap();
    let lin = linearize(&ac, &r.state, &r.effectors, &env);
    let w = glam::DVec3::new(r.state[10], r.state[11], r.state[12]);
    let skew = [[0.0, -w.z, w.y], [w.z, 0.0, -w.x], [-w.y, w.x, 0.0]];
    for i in 0..3 {
        for j in 0..3 {
            let want = -0.5 * skew[i][j];
            assert!((lin.a[(6 + i, 6 + j)] - want).abs() < 1e-8, "de/de[{i}][{j}] {} vs {want}", lin.a[(6 + i, 6 + j)]);
        }
    }
    let ms = modes(&lin);
    assert!(!ms.is_empty());
}
