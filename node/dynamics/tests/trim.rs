//! Trim (paper section 6): analytic hover, climb, coordinated turn, the over-actuated
//! minimum-norm solution against a closed form, limits, and every example aircraft across
//! its envelope.
//!
//! Tolerances. The trim converges the acceleration residual to 1e-10 m/s² (default). A
//! rotor speed error δΩ changes the thrust acceleration by 2·δΩ/Ω·g, so the speeds are
//! right to ~1e-10/(2g) ≈ 5e-12 relative; we test 1e-9 relative (two orders of margin for
//! the central-difference Jacobian's effect on the last Newton step, which does not matter
//! at convergence). Angles follow from accelerations divided by g: 1e-11 rad, tested 1e-9.

#![allow(clippy::needless_range_loop)]

use glam::{DMat3, DVec3};
use vtol_dynamics::description;
use vtol_dynamics::dynamics::{rigid_derivative, Environment};
use vtol_dynamics::model::{ActuatorMode, Aircraft};
use vtol_dynamics::state::{RigidBody, RIGID_STATES};
use vtol_dynamics::trim::{trim, trim_from, trim_sweep, trim_sweep_by, FlightCondition, TrimControls, TrimError, TrimOptions};

fn aircraft_dir() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../aircraft")
}

fn build(text: &str, name: &str) -> Aircraft {
    let loaded = description::parse(text, name, &[]).unwrap_or_else(|e| panic!("{e}"));
    Aircraft::build(&loaded, ActuatorMode::Internal).unwrap()
}

/// An example aircraft; a missing file fails the test (the examples are part of the repo).
fn load(file: &str) -> Option<Aircraft> {
    let path = aircraft_dir().join(file);
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    Some(build(&text, &path.display().to_string()))
}

const KT: f64 = 1.2451e-5;
const KQ: f64 = 1.9266e-7;
const RPM: f64 = std::f64::consts::PI / 30.0;

fn quadrotor() -> Aircraft {
    load("quadrotor.toml").expect("aircraft/quadrotor.toml")
}

fn density_ratio(env: &Environment) -> f64 {
    env.atmosphere.at(0.0).density / 1.225
}

/// Independent check of a trim: f(x, u) at the returned state has zero accelerations.
fn check_state(ac: &Aircraft, r: &vtol_dynamics::trim::TrimResult, env: &Environment, tol: f64) {
    let mut dx = vec![0.0; RIGID_STATES];
    rigid_derivative(ac, &r.state, &r.effectors, None, env, &mut dx, None);
    let acc = [dx[3], dx[4], dx[5], dx[10], dx[11], dx[12]];
    let n = acc.iter().map(|v| v * v).sum::<f64>().sqrt();
    assert!(n < tol, "re-evaluated residual {n:e} ({acc:?})");
    // And through the full f(x, u) with internal actuators: actuators at rest.
    let mut full = vec![0.0; ac.n_states()];
    vtol_dynamics::dynamics::state_derivative(ac, &r.state, &r.effectors, env, &mut full);
    assert!(full[RIGID_STATES..].iter().all(|v| v.abs() < 1e-12));
}

#[test]
fn quadrotor_hover_matches_momentum_free_analytic_speed() {
    let ac = quadrotor();
    let env = Environment::default();
    let r = trim(&ac, &FlightCondition::level(0.0), &env, &TrimOptions::default()).unwrap();
    assert!(r.residual_norm < 1e-8, "residual {:e}", r.residual_norm);
    // T = kT·Ω²·ρ/ρ_ref per rotor, 4T = m g.
    let omega = (ac.mass_kg * env.gravity / (4.0 * KT * density_ratio(&env))).sqrt();
    for (i, u) in r.effectors.iter().enumerate() {
        assert!((u / omega - 1.0).abs() < 1e-9, "rotor {i}: {u} vs {omega} rad/s");
    }
    println!("hover {:.3} rpm (analytic {:.3}), {} iterations", r.effectors[0] / RPM, omega / RPM, r.iterations);
    assert!(r.roll_rad.abs() < 1e-9 && r.pitch_rad.abs() < 1e-9);
    // Power = Σ kQ Ω³ ρ/ρref.
    let p = 4.0 * KQ * density_ratio(&env) * omega.powi(3);
    assert!((r.total_power_w / p - 1.0).abs() < 1e-9, "power {} vs {p}", r.total_power_w);
    assert_eq!(r.rotors.len(), 4);
    assert!(r.at_limits.is_empty());
    check_state(&ac, &r, &env, 1e-8);
}

#[test]
fn quadrotor_hover_by_hover_mixer() {
    let ac = quadrotor();
    let env = Environment::default();
    let opts = TrimOptions { controls: TrimControls::Mixers(vec!["hover".into()]), ..Default::default() };
    let r = trim(&ac, &FlightCondition::level(0.0), &env, &opts).unwrap();
    let omega = (ac.mass_kg * env.gravity / (4.0 * KT * density_ratio(&env))).sqrt();
    assert!(r.residual_norm < 1e-8);
    for u in &r.effectors {
        assert!((u / omega - 1.0).abs() < 1e-9);
    }
    let bad = TrimOptions { controls: TrimControls::Mixers(vec!["nope".into()]), ..Default::default() };
    assert!(matches!(trim(&ac, &FlightCondition::level(0.0), &env, &bad), Err(TrimError::UnknownMixer { .. })));
}

#[test]
fn quadrotor_steady_climb_and_descent() {
    let ac = quadrotor();
    let env = Environment::default();
    for (speed, rate) in [(6.0, 2.0), (8.0, -1.5), (3.0, 3.0)] {
        let cond = FlightCondition::with_climb_rate(speed, rate);
        let r = trim(&ac, &cond, &env, &TrimOptions::default()).unwrap_or_else(|e| panic!("V={speed} climb {rate}: {e}"));
        assert!(r.residual_norm < 1e-8, "residual {:e}", r.residual_norm);
        let rb = RigidBody::read(&r.state);
        let v = rb.velocity_ned();
        // Climb rate and airspeed as asked (no wind): 1e-9 m/s.
        assert!((-v.z - rate).abs() < 1e-9, "climb rate {} vs {rate}", -v.z);
        assert!((v.length() - speed).abs() < 1e-9);
        check_state(&ac, &r, &env, 1e-8);
        println!(
            "V={speed} climb {rate}: pitch {:.3} deg alpha {:.3} deg power {:.1} W ({} it)",
            r.pitch_rad.to_degrees(),
            r.alpha_rad.to_degrees(),
            r.total_power_w,
            r.iterations
        );
    }
}

/// Steady level turn with zero sideslip: the non-gravitational force lies in the body's
/// plane of symmetry, so its bank about the velocity vector μ obeys tan μ = Vψ̇/g exactly
/// (the accelerations are zeroed to 1e-10 m/s², i.e. μ to ~1e-11 rad; tested 1e-9). The
/// Euler roll φ equals μ only at zero pitch and angle of attack; here (flat-plate drag, a
/// few degrees of nose-down pitch) they differ by the product of the small angles, and we
/// test |φ − μ| ≤ |θ|·|α| + |θ|²·|φ| + 1e-9, a bound of the second-order terms. Both also
/// allow for the measured side force f_y/g (drag acting off the CG, see below).
#[test]
fn quadrotor_coordinated_turn_bank_angle() {
    let ac = quadrotor();
    let env = Environment::default();
    for (speed, rate) in [(8.0, 0.3), (5.0, -0.5), (0.0, 0.5)] {
        let cond = FlightCondition { turn_rate_rad_s: rate, ..FlightCondition::level(speed) };
        let r = trim(&ac, &cond, &env, &TrimOptions::default()).unwrap_or_else(|e| panic!("{e}"));
        assert!(r.residual_norm < 1e-8, "residual {:e}", r.residual_norm);
        check_state(&ac, &r, &env, 1e-8);
        let rb = RigidBody::read(&r.state);
        // Heading rate: the body rates are Rᵀ(0, 0, ψ̇).
        let w_ned = rb.attitude * rb.rates_body;
        assert!((w_ned - DVec3::new(0.0, 0.0, rate)).length() < 1e-12);
        if speed == 0.0 {
            assert!(r.roll_rad.abs() < 1e-9, "pirouette roll {}", r.roll_rad);
            continue;
        }
        let r_nb = DMat3::from_quat(rb.attitude);
        let x_w = (r_nb * rb.velocity_body).normalize();
        assert!(x_w.z.abs() < 1e-9, "level path {}", x_w.z);
        let (sa, ca) = r.alpha_rad.sin_cos();
        let z_w = r_nb * DVec3::new(-sa, 0.0, ca);
        let y_perp = DVec3::Z.cross(x_w);
        let mu = (-z_w.dot(y_perp)).atan2(z_w.dot(DVec3::Z));
        let expected = (speed * rate / env.gravity).atan();
        // The frame's drag acts 6 mm above the CG, where the turn rate adds ω×r to the flow:
        // a side force f_y that tilts the force out of the symmetry plane by ~f_y/g.
        let mut diag = vtol_dynamics::dynamics::Diagnostics::new(&ac);
        let mut dx = vec![0.0; ac.n_states()];
        vtol_dynamics::dynamics::evaluate(&ac, &r.state, &r.effectors, &env, &mut dx, &mut diag);
        let side = diag.specific_force.y.abs() / env.gravity;
        assert!((mu - expected).abs() < 1e-9 + 1.01 * side, "wind-axis bank {mu} vs {expected} (side force/g {side:e})");
        let bound = r.pitch_rad.abs() * r.alpha_rad.abs() + r.pitch_rad.powi(2) * r.roll_rad.abs() + 1e-9 + 1.01 * side;
        println!(
            "V={speed} psi_dot={rate}: mu {:.6} deg, roll {:.6} deg (atan(V psi_dot/g) = {:.6} deg), pitch {:.3} alpha {:.3} deg",
            mu.to_degrees(),
            r.roll_rad.to_degrees(),
            expected.to_degrees(),
            r.pitch_rad.to_degrees(),
            r.alpha_rad.to_degrees()
        );
        assert!((r.roll_rad - expected).abs() <= bound, "roll {} vs {expected} (bound {bound})", r.roll_rad);
    }
}

/// Four rotors at the CG (no moment arms), two of each spin, attitude held level: the trim
/// equations are k_T·ΣΩ² = m g and Ω₁² + Ω₂² = Ω₃² + Ω₄² (yaw), so each spin pair lies on a
/// circle of radius √(mg/2k_T). With equal ranges the weighted norm is Euclidean and the
/// solution nearest to references (r₁, r₂) is the radial projection √(mg/2k_T)·r/|r|; when
/// that exceeds a limit, the nearest feasible point is the limit and the other speed from the
/// circle. Converged to 1e-10 m/s² and ~1e-9 in the KKT step: tested 1e-7 relative.
fn point_quad(refs_rpm: [f64; 4], max_rpm: [f64; 4]) -> String {
    let mut s = String::from(
        "[aircraft]\nname = \"point_quad\"\n[mass]\nmass_kg = 2.0\ncg_m = [0.0, 0.0, 0.0]\n\
         inertia_kg_m2 = { ixx = 0.02, iyy = 0.02, izz = 0.04 }\n[envelope]\ncruise_speed_m_s = 1.0\n",
    );
    let spins = ["ccw", "ccw", "cw", "cw"];
    for i in 0..4 {
        s += &format!(
            "[[effectors]]\nname = \"m{i}\"\nkind = \"rotor_speed\"\nunit = \"rpm\"\nmin = 0.0\nmax = {}\n\
             trim_reference = {}\nactuator = {{ model = \"first_order\", time_constant_s = 0.05 }}\n",
            max_rpm[i], refs_rpm[i]
        );
    }
    for i in 0..4 {
        s += &format!(
            "[elements.r{i}]\ntype = \"rotor\"\nposition_m = [0.0, 0.0, 0.0]\nspeed_effector = \"m{i}\"\n\
             rotor = {{ radius_m = 0.12, blades = 2, spin = \"{}\", model = {{ type = \"coefficients\", \
             kt_n_s2_per_rad2 = 1.0e-5, kq_n_m_s2_per_rad2 = 2.0e-7 }} }}\n",
            spins[i]
        );
    }
    s
}

#[test]
fn over_actuated_min_norm_matches_closed_form() {
    let env = Environment::default();
    let level = TrimOptions { free_pitch: false, free_roll: false, ..Default::default() };
    let kt = 1.0e-5;
    let refs = [3000.0, 5000.0, 4000.0, 6000.0];
    let ac = build(&point_quad(refs, [10000.0; 4]), "point_quad");
    let radius = (ac.mass_kg * env.gravity / (2.0 * kt)).sqrt(); // rad/s
    let r = trim(&ac, &FlightCondition::level(0.0), &env, &level).unwrap();
    assert!(r.residual_norm < 1e-8);
    for pair in [[0, 1], [2, 3]] {
        let rr = (refs[pair[0]].powi(2) + refs[pair[1]].powi(2)).sqrt();
        for &i in &pair {
            let expected = radius * refs[i] / rr;
            assert!((r.effectors[i] / expected - 1.0).abs() < 1e-7, "rotor {i}: {} vs {expected}", r.effectors[i]);
        }
    }
    println!("min-norm: {:?} rpm in {} iterations", r.effectors.iter().map(|v| v / RPM).collect::<Vec<_>>(), r.iterations);

    // Rotor 1 limited below its unconstrained value (≈ 7810 rpm): it sits at the limit,
    // rotor 0 takes the rest of the circle.
    let max1 = 4500.0;
    let refs = [3000.0, 4400.0, 4000.0, 6000.0];
    let ac = build(&point_quad(refs, [10000.0, max1, 10000.0, 10000.0]), "point_quad");
    let r = trim(&ac, &FlightCondition::level(0.0), &env, &level).unwrap();
    assert!(r.residual_norm < 1e-8);
    let m1 = max1 * RPM;
    assert!((r.effectors[1] - m1).abs() <= 1e-9 * m1, "limit respected: {} vs {m1}", r.effectors[1]);
    let expected0 = (radius * radius - m1 * m1).sqrt();
    assert!((r.effectors[0] / expected0 - 1.0).abs() < 1e-7, "{} vs {expected0}", r.effectors[0]);
    assert_eq!(r.at_limits, vec![1]);
    for i in 0..4 {
        let e = &ac.effectors[i];
        assert!(r.effectors[i] >= e.min && r.effectors[i] <= e.max);
    }

    // Impossible: every rotor limited below what the weight needs.
    let ac = build(&point_quad([2000.0; 4], [3000.0; 4]), "point_quad");
    match trim(&ac, &FlightCondition::level(0.0), &env, &level) {
        Err(TrimError::NotConverged { at_limits, residual_norm, .. }) => {
            assert_eq!(at_limits.len(), 4);
            assert!(residual_norm > 1.0);
        }
        other => panic!("expected NotConverged, got {other:?}"),
    }
}

#[test]
fn fixed_effectors_and_reference_are_honoured() {
    let env = Environment::default();
    let level = TrimOptions { free_pitch: false, free_roll: false, ..Default::default() };
    let refs = [3000.0, 5000.0, 4000.0, 6000.0];
    let ac = build(&point_quad(refs, [10000.0; 4]), "point_quad");
    let fixed = 4000.0 * RPM;
    let opts = TrimOptions { fixed_effectors: vec![(0, fixed)], ..level.clone() };
    let r = trim(&ac, &FlightCondition::level(0.0), &env, &opts).unwrap();
    assert_eq!(r.effectors[0], fixed);
    let radius2 = ac.mass_kg * env.gravity / (2.0 * 1.0e-5);
    assert!((r.effectors[1] / (radius2 - fixed * fixed).sqrt() - 1.0).abs() < 1e-7);
    // A given reference replaces the file's: equal references give equal speeds.
    let opts = TrimOptions { reference: Some(vec![500.0; 4]), ..level };
    let r = trim(&ac, &FlightCondition::level(0.0), &env, &opts).unwrap();
    let omega = (radius2 / 2.0).sqrt();
    assert!(r.effectors.iter().all(|u| (u / omega - 1.0).abs() < 1e-7), "{:?}", r.effectors);
    let bad = TrimOptions { reference: Some(vec![1.0; 3]), ..Default::default() };
    assert!(matches!(trim(&ac, &FlightCondition::level(0.0), &env, &bad), Err(TrimError::Invalid { .. })));
    let none = TrimOptions { fixed_effectors: (0..4).map(|i| (i, 400.0)).collect(), ..Default::default() };
    assert!(matches!(trim(&ac, &FlightCondition::level(0.0), &env, &none), Err(TrimError::NoControls)));
}

#[test]
fn non_finite_condition_is_an_error() {
    let ac = quadrotor();
    let env = Environment::default();
    let r = trim(&ac, &FlightCondition::level(f64::NAN), &env, &TrimOptions::default());
    assert!(matches!(r, Err(TrimError::NonFinite { .. })), "{r:?}");
}

/// Every example aircraft trims at every speed from its minimum (0 for VTOL) to cruise,
/// in 1 m/s steps (fixed-wing from its minimum speed), residual < 1e-8.
#[test]
fn example_aircraft_trim_across_envelope() {
    let env = Environment::default();
    let mut files: Vec<_> = std::fs::read_dir(aircraft_dir())
        .map(|d| d.filter_map(|e| e.ok()).map(|e| e.path()).filter(|p| p.extension().is_some_and(|x| x == "toml")).collect())
        .unwrap_or_default();
    files.sort();
    let mut failures = Vec::new();
    for path in &files {
        let text = std::fs::read_to_string(path).unwrap();
        let ac = build(&text, &path.display().to_string());
        let env_ = &ac.description.envelope;
        let (lo, hi) = (env_.min_speed_m_s, env_.cruise_speed_m_s);
        let n = ((hi - lo) / 1.0).ceil() as usize;
        let speeds: Vec<f64> = (0..=n).map(|k| (lo + k as f64).min(hi)).collect();
        let base = FlightCondition { altitude_m: env_.altitude_m, ..FlightCondition::level(0.0) };
        let t0 = std::time::Instant::now();
        let results = trim_sweep(&ac, &speeds, &base, &env, &TrimOptions::default());
        let dt = t0.elapsed();
        for (v, r) in speeds.iter().zip(&results) {
            match r {
                Ok(r) if r.residual_norm < 1e-8 => println!(
                    "{} V={v:5.1}: pitch {:7.3} deg alpha {:7.3} deg power {:9.1} W, {} it, at limits {:?}",
                    ac.name,
                    r.pitch_rad.to_degrees(),
                    r.alpha_rad.to_degrees(),
                    r.total_power_w,
                    r.iterations,
                    r.at_limits.iter().map(|&i| ac.effectors[i].name.as_str()).collect::<Vec<_>>()
                ),
                Ok(r) => failures.push(format!("{} V={v}: residual {:e}", ac.name, r.residual_norm)),
                Err(e) => failures.push(format!("{} V={v}: {e}", ac.name)),
            }
        }
        println!("{}: {} speeds in {:?}", ac.name, speeds.len(), dt);
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Power versus speed of the quad lift+cruise has a bucket: lower at some intermediate
/// speed than in hover and at the top of the speed range (its `max_speed_m_s`, where the
/// pusher is close to its rpm limit).
#[test]
fn quad_lift_cruise_power_bucket() {
    let Some(ac) = load("quad_lift_cruise.toml") else { return };
    let env = Environment::default();
    let vtop = ac.description.envelope.max_speed();
    let mut speeds: Vec<f64> = (0..=(vtop as usize)).map(|v| v as f64).collect();
    // The top speed once (30 m/s is on the 1 m/s grid: a second trim there, continued from
    // the first, differs from it by round-off and made the monotonicity check flaky).
    if speeds.last() != Some(&vtop) {
        speeds.push(vtop);
    }
    let results = trim_sweep(&ac, &speeds, &FlightCondition::level(0.0), &env, &TrimOptions::default());
    let power: Vec<(f64, f64)> = speeds
        .iter()
        .zip(&results)
        .filter_map(|(v, r)| r.as_ref().ok().filter(|r| r.residual_norm < 1e-8).map(|r| (*v, r.total_power_w)))
        .collect();
    for (v, p) in &power {
        println!("V={v:5.1} m/s  P={p:9.1} W");
    }
    assert_eq!(power.len(), speeds.len(), "every speed trims");
    let hover = power[0].1;
    let top = power[power.len() - 1].1;
    let (vmin, pmin) = power.iter().copied().fold((0.0, f64::INFINITY), |a, b| if b.1 < a.1 { b } else { a });
    println!("hover {hover:.1} W, min {pmin:.1} W at {vmin} m/s, {vtop} m/s {top:.1} W");
    assert!(pmin < hover && pmin < top && vmin > 0.0 && vmin < vtop);
    // A bucket, not a saw: power falls monotonically to the minimum and rises after it
    // (a bump would be a trim landing on a distant local solution).
    for w in power.windows(2) {
        let ((v0, p0), (v1, p1)) = (w[0], w[1]);
        if v1 <= vmin {
            assert!(p1 <= p0, "power rises from {p0:.1} W at {v0} m/s to {p1:.1} W at {v1} m/s before the bucket");
        } else {
            assert!(p1 >= p0, "power falls from {p0:.1} W at {v0} m/s to {p1:.1} W at {v1} m/s after the bucket");
        }
    }
}

/// Vertical climb and descent (γ = ±90°) of every VTOL example, the helicopter included:
/// sideslip is then solved for (its trim roll for the tail rotor would otherwise tilt the
/// path), the path is exactly vertical, the accelerations vanish, and the lift+cruise
/// aircraft flies level (the reference attitude in vertical flight). Momentum theory orders
/// the powers of the lift+cruise aircraft (performance-model rotors, momentum inflow):
/// climbing at V_c costs the climb power T·V_c on top of a smaller induced power, so more
/// than hover; a slow descent (V_c/v_h well inside the normal working state) costs less.
#[test]
fn every_vtol_example_trims_in_vertical_climb_and_descent() {
    let env = Environment::default();
    for file in ["quadrotor.toml", "quad_lift_cruise.toml", "lift_cruise.toml", "tandem_tilt.toml", "helicopter.toml"] {
        let ac = load(file).unwrap();
        let mut power = Vec::new();
        for rate in [3.0, 0.0, -3.0] {
            let cond = if rate == 0.0 { FlightCondition::level(0.0) } else { FlightCondition::with_climb_rate(3.0, rate) };
            let r = trim(&ac, &cond, &env, &TrimOptions::default()).unwrap_or_else(|e| panic!("{file} vertical {rate} m/s: {e}"));
            assert!(r.residual_norm < 1e-8, "{file} {rate}: residual {:e}", r.residual_norm);
            let v = RigidBody::read(&r.state).velocity_ned();
            // Exactly vertical to the trim's accuracy: horizontal speed 1e-9 m/s (the path
            // equations are zeroed to 1e-10 in units of g, i.e. ~3e-11 m/s at 3 m/s).
            assert!(v.x.hypot(v.y) < 1e-9, "{file} {rate}: horizontal {} m/s", v.x.hypot(v.y));
            assert!((-v.z - rate).abs() < 1e-9, "{file} {rate}: climb rate {}", -v.z);
            check_state(&ac, &r, &env, 1e-8);
            if file == "lift_cruise.toml" {
                assert!(r.pitch_rad.abs() < 0.5f64.to_radians(), "{file} {rate}: pitch {} deg", r.pitch_rad.to_degrees());
            }
            println!(
                "{file} vertical {rate:+} m/s: pitch {:.3} roll {:.3} alpha {:.3} sideslip {:.3} deg, power {:.1} kW ({} it)",
                r.pitch_rad.to_degrees(),
                r.roll_rad.to_degrees(),
                r.alpha_rad.to_degrees(),
                r.condition.sideslip_rad.to_degrees(),
                r.total_power_w / 1e3,
                r.iterations
            );
            power.push(r.total_power_w);
        }
        if file == "lift_cruise.toml" {
            assert!(power[0] > power[1] && power[1] > power[2], "{file}: climb, hover, descent powers {power:?}");
        }
    }
}

/// A sweep at a constant climb rate: the climb angle follows the speed (γ = asin(rate / V),
/// vertical at V = rate), a speed below the rate is refused with its reason and does not
/// stop the continuation; each trimmed point climbs at exactly the rate (1e-9 m/s: the
/// trim residual tolerance is far below it).
#[test]
fn a_sweep_at_constant_climb_rate_follows_the_climb_angle_and_refuses_too_slow_speeds() {
    let ac = quadrotor();
    let env = Environment::default();
    let rate = 3.0;
    let base = FlightCondition::level(0.0);
    let speeds = [0.0, 2.0, 3.0, 10.0];
    let results = trim_sweep_by(&ac, &speeds, |v| base.at_speed_climbing(v, rate), &env, &TrimOptions::default());
    assert!(matches!(&results[1], Err(TrimError::NoSteadyFlight { what }) if what.contains("at least 3 m/s")), "{:?}", results[1]);
    assert!(matches!(&results[0], Err(TrimError::NoSteadyFlight { .. })), "a hover cannot climb at 3 m/s");
    for (r, v) in results.iter().zip(speeds).skip(2) {
        let r = r.as_ref().unwrap_or_else(|e| panic!("V={v}: {e}"));
        let climb = -RigidBody::read(&r.state).velocity_ned().z;
        assert!((climb - rate).abs() < 1e-9, "V={v}: climbs at {climb} m/s");
    }
    assert!((base.at_speed_climbing(3.0, 3.0).unwrap().climb_angle_rad - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
    assert_eq!(base.at_speed_climbing(0.0, 0.0).unwrap().climb_angle_rad, 0.0, "a hover is level");
    assert!(base.at_speed_climbing(f64::NAN, 1.0).is_err());
}

/// The trim nearest a start ([`TrimOptions::nearest_to_start`]): from a trim, that trim; and
/// continued from one start along the speed, a smooth function of the speed (second
/// differences of the power on a 0.1 m/s grid at the level of its curvature: measured 1.8e-3
/// of the first differences, tested 5e-3), where the reference-seeking trims of the over-actuated Lift+Cruise,
/// each stopping somewhere on the manifold of its trims, are not smooth to that level.
#[test]
fn the_trim_nearest_a_start_is_smooth_along_the_speed() {
    let ac = load("lift_cruise.toml").unwrap();
    let env = Environment::default();
    let near = TrimOptions { nearest_to_start: true, ..Default::default() };
    let start = trim(&ac, &FlightCondition::level(50.0), &env, &TrimOptions::default()).unwrap();
    let same = trim_from(&ac, &start.condition, &env, &near, &start).unwrap();
    assert!(same.iterations <= 1, "{} iterations", same.iterations);
    for (i, e) in ac.effectors.iter().enumerate() {
        assert!((same.effectors[i] - start.effectors[i]).abs() < 1e-9 * (e.max - e.min), "{}", e.name);
    }
    let power = |k: usize| trim_from(&ac, &FlightCondition::level(50.0 + 0.1 * k as f64), &env, &near, &start).unwrap().total_power_w;
    let p: Vec<f64> = (1..6).map(power).collect();
    for w in p.windows(3) {
        let (d1, d2) = (w[2] - w[0], w[2] - 2.0 * w[1] + w[0]);
        assert!(d2.abs() < 5e-3 * d1.abs(), "{p:?}");
    }
}
