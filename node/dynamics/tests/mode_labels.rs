//! Mode labels against participation factors (paper section 7; Pérez-Arriaga, Verghese &
//! Schweppe, "Selective modal analysis", IEEE Trans. PAS-101, 1982), over every example
//! aircraft in every regime it trims in: hover, transition, cruise, climb and descent.
//!
//! The participation factors are computed here independently of `modes`: for each simple
//! eigenvalue λ the smallest singular triple of A − λI gives the right eigenvector (the right
//! singular vector) and the left one (the conjugate of the left singular vector), and
//! p_i = |l_i r_i| / Σ_j |l_j r_j|. A label must name a mode of the state group (heave w;
//! pitch u, θ, q; roll v, φ, p; yaw r, ψ; position N, E, altitude; actuators; element
//! states) with the largest participation: an unstable heave root is `heave`, whatever its
//! eigenvector's largest component.

use nalgebra::{Complex, DMatrix};
use vtol_dynamics::description;
use vtol_dynamics::dynamics::Environment;
use vtol_dynamics::linearize::{linearize, LinearModel};
use vtol_dynamics::model::{ActuatorMode, Aircraft};
use vtol_dynamics::modes::{modes, Mode};
use vtol_dynamics::trim::{trim, FlightCondition, TrimOptions};

const FILES: [&str; 7] = [
    "quadrotor.toml",
    "quad_lift_cruise.toml",
    "lift_cruise.toml",
    "tandem_tilt.toml",
    "fixed_wing.toml",
    "helicopter.toml",
    "tilt_wing.toml",
];

fn load(file: &str) -> Aircraft {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../aircraft").join(file);
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let loaded = description::parse(&text, file, &[]).unwrap_or_else(|e| panic!("{e}"));
    Aircraft::build(&loaded, ActuatorMode::External).unwrap_or_else(|e| panic!("{file}: {e}"))
}

/// The regimes of an aircraft: (name, condition). VTOLs (minimum speed 0) hover, fly a
/// transition at 35 % of their cruise speed, descend vertically at 3 m/s and at 8 m/s
/// with 3 m/s forward (near the vortex-ring state); every aircraft
/// cruises, climbs and descends at its cruise speed on a 5 % slope.
fn regimes(ac: &Aircraft) -> Vec<(&'static str, FlightCondition)> {
    let e = &ac.description.envelope;
    let v = e.cruise_speed_m_s;
    let mut out = Vec::new();
    if e.min_speed_m_s == 0.0 {
        out.push(("hover", FlightCondition::level(0.0)));
        out.push(("transition", FlightCondition::level(0.35 * v)));
        out.push(("vertical descent", FlightCondition::level(0.0).at_velocity(0.0, -3.0).unwrap()));
        out.push(("steep descent", FlightCondition::level(0.0).at_velocity(3.0, -8.0).unwrap()));
    }
    out.push(("cruise", FlightCondition::level(v)));
    out.push(("climb", FlightCondition::with_climb_rate(v, 0.05 * v)));
    out.push(("descent", FlightCondition::with_climb_rate(v, -0.05 * v)));
    out
}

type C = Complex<f64>;

/// Participation factors of the simple eigenvalue `lam` of `a`, from the SVD of A − λI.
fn participation(a: &DMatrix<f64>, lam: C) -> Vec<f64> {
    let n = a.nrows();
    let m = DMatrix::from_fn(n, n, |i, j| C::new(a[(i, j)], 0.0) - if i == j { lam } else { C::new(0.0, 0.0) });
    let svd = m.svd(true, true);
    let k = svd.singular_values.imin();
    let (u, v_t) = (svd.u.unwrap(), svd.v_t.unwrap());
    // A − λI = U Σ V^H: r = V e_k (the conjugate of row k of V^H), l = conj(U e_k);
    // |l_i r_i| = |U_ik| |V^H_ki|.
    let p: Vec<f64> = (0..n).map(|i| u[(i, k)].norm() * v_t[(k, i)].norm()).collect();
    let total: f64 = p.iter().sum();
    p.iter().map(|x| x / total).collect()
}

/// The group sums, named as [`Mode::group`], largest first.
fn groups(lin: &LinearModel, p: &[f64]) -> Vec<(&'static str, f64)> {
    let n_act = lin.state_names.iter().skip(12).take_while(|s| lin.input_names.contains(s)).count();
    let s = |idx: &[usize]| idx.iter().map(|&i| p[i]).sum::<f64>();
    let mut g = vec![
        ("position", s(&[0, 1, 2])),
        ("heave", s(&[5])),
        ("pitch", s(&[3, 7, 10])),
        ("roll", s(&[4, 6, 9])),
        ("yaw", s(&[8, 11])),
        ("actuator", p.iter().skip(12).take(n_act).sum()),
        ("element", p.iter().skip(12 + n_act).sum()),
    ];
    g.sort_by(|x, y| y.1.total_cmp(&x.1));
    g
}

/// The groups a label may come from.
fn allowed(label: &str) -> &'static [&'static str] {
    match label {
        "heave" => &["heave"],
        "short period" | "phugoid" => &["heave", "pitch"],
        "pitch subsidence" => &["pitch"],
        "roll subsidence" => &["roll"],
        "lateral phugoid" | "dutch roll" | "spiral" => &["roll", "yaw"],
        "yaw" | "heading" => &["yaw"],
        "position" => &["position"],
        "motor/actuator" => &["actuator"],
        "inflow" => &["element"],
        other => panic!("label {other} not in the vocabulary"),
    }
}

fn describe(ms: &[Mode]) -> String {
    ms.iter()
        .map(|m| {
            let p: Vec<String> = m.participation.iter().map(|(s, w)| format!("{s} {w:.2}")).collect();
            format!("  {}/{} ({:.4} {:+.4}i) [{}]", m.label, m.group, m.eigenvalue_re, m.eigenvalue_im, p.join(", "))
        })
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn every_label_names_the_group_with_the_largest_participation() {
    let env = Environment::default();
    let mut checked = 0;
    let mut trimmed = Vec::new();
    for file in FILES {
        let ac = load(file);
        for (regime, c) in regimes(&ac) {
            let Ok(t) = trim(&ac, &c, &env, &TrimOptions::default()) else {
                eprintln!("{file} {regime}: no trim");
                continue;
            };
            if t.residual_norm > 1e-6 {
                eprintln!("{file} {regime}: residual {}", t.residual_norm);
                continue;
            }
            trimmed.push(format!("{file} {regime}"));
            let lin = linearize(&ac, &t.state, &t.effectors, &env);
            let ms = modes(&lin);
            eprintln!("{file} {regime} ({} m/s):\n{}", c.airspeed_m_s, describe(&ms));
            if file == "helicopter.toml" && regime == "steep descent" {
                // Near the vortex-ring state the heave root turns unstable (Z_w > 0, paper
                // Figures 9-10): its participation is the vertical speed's, so it is heave.
                assert!(ms.iter().any(|m| m.label == "heave" && m.eigenvalue_re > 0.1), "{}", describe(&ms));
            }
            for m in &ms {
                assert!(allowed(&m.label).contains(&m.group.as_str()), "{file} {regime}: {} from group {}", m.label, m.group);
                // Central differences leave round-off of ~1e-8 where A has exact zeros, which
                // splits the Jordan chains of a drag-free hover into spurious modes of size
                // up to ~5e-3 s⁻¹: their eigenvectors are round-off too.
                if m.participation.is_empty() || m.natural_frequency_rad_s < 0.01 {
                    continue;
                }
                let p = participation(&lin.a, C::new(m.eigenvalue_re, m.eigenvalue_im));
                let g = groups(&lin, &p);
                // A near tie between two groups is decided by round-off: skip it.
                if g[0].1 - g[1].1 < 0.02 {
                    continue;
                }
                assert_eq!(
                    m.group, g[0].0,
                    "{file} {regime}: {} ({} {:+}i) labelled from {}, participation {g:?}",
                    m.label, m.eigenvalue_re, m.eigenvalue_im, m.group
                );
                checked += 1;
            }
        }
    }
    eprintln!("{checked} modes checked over {} trimmed regimes", trimmed.len());
    assert!(trimmed.len() >= 20, "{trimmed:?}");
    assert!(checked >= 150, "{checked}");
}
