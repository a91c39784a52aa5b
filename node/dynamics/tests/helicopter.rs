//! The conventional helicopter example (`aircraft/helicopter.toml`, Bo-105 class, BEMT main
//! and tail rotors): trim from hover to beyond 60 m/s, the vortex-ring-state properties
//! of the paper's Figure 10 with Johnson's VRS inflow, and the contrasting
//! behaviour of Young's VRS curve.

use vtol_dynamics::description;
use vtol_dynamics::dynamics::{rigid_derivative, Environment};
use vtol_dynamics::linearize::linearize;
use vtol_dynamics::model::{ActuatorMode, Aircraft};
use vtol_dynamics::modes::modes;
use vtol_dynamics::state::{RigidBody, RIGID_STATES};
use vtol_dynamics::trim::{trim_sweep, FlightCondition, TrimControls, TrimOptions};

fn load() -> Aircraft {
    load_with_main_rotor_inflow("johnson_vrs")
}

/// The helicopter with the main rotor's inflow law replaced (the file's is "johnson_vrs").
fn load_with_main_rotor_inflow(law: &str) -> Aircraft {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../aircraft/helicopter.toml");
    let text = std::fs::read_to_string(path).expect("aircraft/helicopter.toml");
    assert_eq!(text.matches("inflow = \"johnson_vrs\"").count(), 1);
    let text = text.replace("inflow = \"johnson_vrs\"", &format!("inflow = \"{law}\""));
    let loaded = description::parse(&text, path, &[]).unwrap_or_else(|e| panic!("{e}"));
    Aircraft::build(&loaded, ActuatorMode::External).unwrap_or_else(|e| panic!("{e}"))
}

/// Level trims with the four helicopter controls (hover mixers) and free roll and pitch,
/// every 5 m/s from hover to 65 m/s: residual < 1e-8 (the issue asks ≥ 60 m/s), power with
/// the classic bucket (lower at 30 m/s than in hover and at 65 m/s), nose-down pitch growing
/// with speed (the rotor is tilted forward by the fuselage to make the propulsive force).
#[test]
fn helicopter_trims_from_hover_to_65_m_s() {
    let ac = load();
    let env = Environment::default();
    let opts = TrimOptions { controls: TrimControls::Mixers(vec!["hover".into()]), ..Default::default() };
    let speeds: Vec<f64> = (0..=13).map(|k| 5.0 * k as f64).collect();
    let results = trim_sweep(&ac, &speeds, &FlightCondition::level(0.0), &env, &opts);
    let mut power = Vec::new();
    let mut pitch = Vec::new();
    for (v, r) in speeds.iter().zip(&results) {
        let r = r.as_ref().unwrap_or_else(|e| panic!("{v} m/s: {e}"));
        let e = |i: usize| ac.effectors[i].from_si(r.effectors[i]);
        println!(
            "V {v:4.0} m/s: residual {:.1e}, pitch {:6.2}°, roll {:5.2}°, collective {:5.2}°, θ1c {:5.2}°, θ1s {:5.2}°, tail {:5.2}°, power {:6.1} kW",
            r.residual_norm,
            r.pitch_rad.to_degrees(),
            r.roll_rad.to_degrees(),
            e(1),
            e(2),
            e(3),
            e(5),
            r.total_power_w / 1e3
        );
        assert!(r.residual_norm < 1e-8, "{v} m/s: residual {}", r.residual_norm);
        assert!(r.at_limits.is_empty(), "{v} m/s: at limits {:?}", r.at_limits);
        power.push(r.total_power_w);
        pitch.push(r.pitch_rad);
    }
    // Hover power of a 2.2 t Bo-105 class helicopter: 250-400 kW (figure of merit ~0.7).
    assert!((250e3..400e3).contains(&power[0]), "hover power {}", power[0]);
    assert!(power[6] < 0.8 * power[0] && power[6] < 0.8 * power[13], "no power bucket: {power:?}");
    assert!(pitch[13] < pitch[0] - 5f64.to_radians(), "{pitch:?}");
}

/// Trim in a vertical descent at `rate` m/s (NED velocity (0, 0, rate), still air): Newton on
/// the six body accelerations for the four helicopter controls (collective, θ1c, θ1s, tail
/// collective, rad) and roll and pitch, Jacobian by central differences. (The engine's trim
/// takes the flight path through α and a climb-angle equation, which has a double root at
/// exactly ±90°; this square problem has none.) Returns the unknowns and the state.
/// Unknowns, state and effectors of a vertical-descent trim.
type DescentTrim = ([f64; 6], Vec<f64>, Vec<f64>);

fn vertical_descent_trim(ac: &Aircraft, env: &Environment, rate: f64, start: [f64; 6]) -> Result<DescentTrim, String> {
    let idx = ["collective", "cyclic_cos", "cyclic_sin", "tail_collective"].map(|n| ac.effector_index(n).expect("helicopter effector"));
    let build = |z: &[f64; 6]| {
        let mut u: Vec<f64> = ac.effectors.iter().map(|e| e.reference).collect();
        for (k, &i) in idx.iter().enumerate() {
            u[i] = z[k];
        }
        let q = RigidBody::attitude_from_euler(z[4], z[5], 0.0);
        let rb = RigidBody { attitude: q, velocity_body: q.inverse() * glam::DVec3::new(0.0, 0.0, rate), ..RigidBody::at_rest() };
        let mut x = vec![0.0; RIGID_STATES];
        rb.write(&mut x);
        (x, u)
    };
    let f = |z: &[f64; 6]| {
        let (x, u) = build(z);
        let mut dx = vec![0.0; RIGID_STATES];
        rigid_derivative(ac, &x, &u, None, env, &mut dx, None);
        [dx[3], dx[4], dx[5], dx[10], dx[11], dx[12]]
    };
    let norm = |r: &[f64; 6]| r.iter().map(|v| v * v).sum::<f64>().sqrt();
    let mut z = start;
    let mut r = f(&z);
    for _ in 0..40 {
        if norm(&r) < 1e-10 {
            let (x, u) = build(&z);
            return Ok((z, x, u));
        }
        let mut j = nalgebra::SMatrix::<f64, 6, 6>::zeros();
        for k in 0..6 {
            let h = 1e-7;
            let (mut zp, mut zm) = (z, z);
            zp[k] += h;
            zm[k] -= h;
            let (fp, fm) = (f(&zp), f(&zm));
            for i in 0..6 {
                j[(i, k)] = (fp[i] - fm[i]) / (2.0 * h);
            }
        }
        let Some(step) = j.lu().solve(&nalgebra::SVector::<f64, 6>::from_column_slice(&r)) else {
            return Err(format!("singular Jacobian at {rate} m/s"));
        };
        let mut t = 1.0;
        loop {
            let mut zn = z;
            for k in 0..6 {
                zn[k] -= t * step[k];
            }
            let rn = f(&zn);
            if norm(&rn) < norm(&r) || t < 1e-3 {
                z = zn;
                r = rn;
                break;
            }
            t *= 0.5;
        }
    }
    Err(format!("vertical descent at {rate} m/s: residual {:e}", norm(&r)))
}

/// The linearised heave eigenvalue: that of the vertical dynamics alone, λ = Z_w = ∂ẇ/∂w
/// (Padfield, *Helicopter Flight Dynamics*, 2nd ed., §4.3.1: the heave subsidence of the
/// uncoupled vertical motion), the (w, w) entry of A. Also returns the real eigenvalue of the
/// full A nearest to it (the coupled heave mode; heave couples with yaw through the main
/// rotor torque, which moves it near the turning points of the collective curve).
fn heave_eigenvalue(ac: &Aircraft, env: &Environment, x: &[f64], u: &[f64]) -> (f64, f64) {
    let lin = linearize(ac, x, u, env);
    let zw = lin.a[(5, 5)];
    let coupled = modes(&lin)
        .iter()
        .filter(|m| m.eigenvalue_im == 0.0)
        .map(|m| m.eigenvalue_re)
        .min_by(|a, b| (a - zw).abs().total_cmp(&(b - zw).abs()))
        .unwrap_or(f64::NAN);
    (zw, coupled)
}

/// Vertical descent from 0 to 2.5 v_h (v_h = √(W/(2ρA)) = 10.8 m/s) with Johnson's VRS
/// inflow: the paper's Figure 10 as checkable properties.
/// * Collective versus descent rate is non-monotonic between V_z/v_h = 0.3 and 1.5: it
///   falls, then rises over a range inside [0.3, 1.5] (the VRS increment of the total flow
///   through the disc between Johnson's points N, 0.45, and X, 1.5), then falls again.
/// * The linearised heave eigenvalue is positive where the collective rises with the descent
///   rate (a faster descent needs more collective: at fixed collective, the thrust drops
///   as the descent grows, the unstable middle branch of the three equilibria) and
///   negative at every point outside [0.3, 1.5].
#[test]
fn helicopter_vortex_ring_state_in_vertical_descent() {
    let ac = load();
    let env = Environment::default();
    let w = ac.mass_kg * env.gravity;
    let area = std::f64::consts::PI * 4.91f64.powi(2);
    let vh = (w / (2.0 * 1.225 * area)).sqrt();
    let mut z = [8f64.to_radians(), 0.0, 0.0, 8f64.to_radians(), 0.0, 0.05];
    let ratios: Vec<f64> = (0..=25).map(|k| 0.1 * k as f64).collect();
    let mut collective = Vec::new();
    let mut heave = Vec::new();
    for &k in &ratios {
        let (zz, x, u) = vertical_descent_trim(&ac, &env, k * vh, z).unwrap_or_else(|e| panic!("{e}"));
        z = zz;
        let (lam, coupled) = heave_eigenvalue(&ac, &env, &x, &u);
        println!(
            "Vz/vh {k:.1}: collective {:6.3}°, pitch {:5.2}°, heave eigenvalue Z_w {lam:+.4} 1/s (nearest eigenvalue of the full A {coupled:+.4})",
            z[0].to_degrees(),
            z[5].to_degrees()
        );
        collective.push(z[0]);
        heave.push(lam);
    }
    // Slope sign of the collective between neighbouring points (midpoints).
    let rising: Vec<(f64, bool)> =
        (1..ratios.len()).map(|i| (0.5 * (ratios[i] + ratios[i - 1]), collective[i] > collective[i - 1])).collect();
    let rise: Vec<f64> = rising.iter().filter(|r| r.1).map(|r| r.0).collect();
    println!("collective rises with descent rate at Vz/vh midpoints {rise:?}");
    assert!(!rise.is_empty(), "collective is monotonic in descent rate");
    assert!(rise.iter().all(|&m| (0.3..=1.5).contains(&m)), "the rise lies within 0.3…1.5 v_h: {rise:?}");
    assert!(rising.iter().any(|r| !r.1 && r.0 < 0.3) && rising.iter().any(|r| !r.1 && r.0 > 1.5), "falls on both sides");
    for (i, &k) in ratios.iter().enumerate() {
        // Points whose both neighbouring slopes rise are inside the unstable branch.
        let inside = i > 0 && i + 1 < ratios.len() && rising[i - 1].1 && rising[i].1;
        if inside {
            assert!(heave[i] > 0.0, "Vz/vh {k:.1}: heave eigenvalue {} should be unstable", heave[i]);
        }
        if !(0.3..=1.5).contains(&k) {
            assert!(heave[i] < 0.0, "Vz/vh {k:.1}: heave eigenvalue {} should be stable", heave[i]);
        }
    }
    assert!(heave.iter().any(|&l| l > 0.0));
}

/// The same descent with Young's VRS curve on the main rotor (`inflow = "young_vrs"`), the
/// law that follows Castles & Gray's Table I (`tests/vrs_castles_gray.rs`, where the measured
/// collective at constant thrust is flat up to λ2 ≈ 1.5). Measured: the collective stays
/// within 8.12…8.22° from hover to 1.4 v_h and falls monotonically; Z_w is −0.31 1/s in
/// hover, −0.001…−0.014 1/s from 0.1 to 1.4 v_h (only the fuselage's drag is left: the net
/// flow through the disc does not change with descent rate) and −0.64…−0.82 1/s beyond
/// 1.5. So: heave damping is lost in the vortex-ring state, but there is no instability,
/// unlike Johnson's model (the test above).
#[test]
fn helicopter_with_young_vrs_loses_heave_damping_without_instability() {
    let ac = load_with_main_rotor_inflow("young_vrs");
    let env = Environment::default();
    let w = ac.mass_kg * env.gravity;
    let area = std::f64::consts::PI * 4.91f64.powi(2);
    let vh = (w / (2.0 * 1.225 * area)).sqrt();
    let mut z = [8f64.to_radians(), 0.0, 0.0, 8f64.to_radians(), 0.0, 0.05];
    let mut rows = Vec::new();
    for k in (0..=25).map(|k| 0.1 * k as f64) {
        let (zz, x, u) = vertical_descent_trim(&ac, &env, k * vh, z).unwrap_or_else(|e| panic!("{e}"));
        z = zz;
        let (zw, _) = heave_eigenvalue(&ac, &env, &x, &u);
        println!("Young: Vz/vh {k:.1}: collective {:6.3}°, Z_w {zw:+.4} 1/s", z[0].to_degrees());
        rows.push((k, z[0].to_degrees(), zw));
    }
    let hover_zw = rows[0].2;
    assert!(hover_zw < -0.2, "hover heave damping {hover_zw}");
    assert!(rows.windows(2).all(|w| w[1].1 <= w[0].1 + 1e-9), "collective falls monotonically");
    for &(k, collective, zw) in &rows {
        assert!(zw < 0.0, "Vz/vh {k:.1}: Z_w {zw} (no instability)");
        if (0.1..1.45).contains(&k) {
            // Flat within 0.15° (C&G: 8.5–8.8° over the same range), damping < 1/10 of hover's.
            assert!((collective - rows[0].1).abs() < 0.15, "Vz/vh {k:.1}: collective {collective}°");
            assert!(zw > 0.1 * hover_zw, "Vz/vh {k:.1}: Z_w {zw} against {hover_zw} in hover");
        }
        if k > 1.55 {
            assert!(zw < 0.5 * hover_zw, "Vz/vh {k:.1}: Z_w {zw} (windmill side, damped)");
        }
    }
}
