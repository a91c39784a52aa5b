//! Stability sweep over the lift-rotor cant of the quad lift+cruise in hover (paper section 7,
//! Figures 17-18).

use vtol_dynamics::analysis::sweep::{build_with, parse_range, sweep, StabilityPoint};
use vtol_dynamics::atmosphere::AirState;
use vtol_dynamics::dynamics::Environment;
use vtol_dynamics::linearize::linearize;
use vtol_dynamics::loads::ElementFlow;
use vtol_dynamics::model::{ActuatorMode, ElementModel};
use vtol_dynamics::rotor::RotorOperating;
use vtol_dynamics::trim::{FlightCondition, TrimOptions};

fn quad_lift_cruise() -> String {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../aircraft/quad_lift_cruise.toml");
    std::fs::read_to_string(&path).unwrap()
}

/// The real part of the one mode labelled `name` (panics if there is not exactly one).
fn only(s: &StabilityPoint, name: &str, cant: f64) -> f64 {
    let m: Vec<_> = s.modes.iter().filter(|m| m.label == name).collect();
    assert_eq!(
        m.len(),
        1,
        "cant {cant}: {name} modes {:?}",
        s.modes.iter().map(|m| (&m.label, m.eigenvalue_re, m.eigenvalue_im)).collect::<Vec<_>>()
    );
    m[0].eigenvalue_re
}

/// Hover, cant −10°…+10° by 1° (the README's `vtol sweep` line): labelled modes and power.
///
/// **Power.** A fixed-pitch rotor in hover has T = CT ρn²D⁴ and P = CP ρn³D⁵, so
/// P ∝ T^(3/2)·CP/CT^(3/2): the paper's P ∝ T^(3/2) (momentum theory) holds when CT and CP do
/// not change with rpm. The BEMT's Reynolds scalings (CL ∝ Re^0.243, CD ∝ Re^−0.5) make CT
/// rise with rpm, so P ∝ T^k with k < 3/2. The canted thrusts' side components cancel (mirror
/// symmetry), so each rotor's thrust is (1/cos d) times its uncanted one and
/// ΔP/P0 = (cos d)^(−k) − 1. k is measured on the file's rotor itself (two static points
/// ±2 % around the hover speed): ≈ 1.37, so ΔP/P0 is ~9 % below the (cos d)^(−3/2) − 1 of the
/// paper. Asserted: within 10 % of (cos d)^(−3/2) − 1 from 2° to 10° (the issue's must-show),
/// and within 2 % of (cos d)^(−k) − 1 (what is left: the tilted reaction torques' small trim
/// change front/aft and the finite-difference k, both well below 1 %).
///
/// **Modes** (BEMT rotors: heave damping from the inflow, speed damping X_u = Y_v ≈ −0.035 s⁻¹
/// from the H-force, rate damping from differential thrust and hub moments). Every point has
/// 12 eigenvalues: 4 position/heading ones (x_N, y_E, heading at 0, altitude at −0.006 s⁻¹
/// from the density gradient) and 8 from the paper's vocabulary. Asserted as the model gives
/// them, with the paper's findings where they agree:
/// * heave stable, and with the longitudinal modes (phugoid, pitch subsidence) barely moved by
///   the cant (within 5 % over ±10°, while the roll subsidence moves by > 30 %): paper agrees.
/// * phugoid unstable at every cant: paper agrees (rotor H-force above the CG, M_u > 0).
/// * dihedral (negative) cant: roll subsidence more stable than uncanted (−0.76 → −1.03 s⁻¹ at
///   −5°), growing with |cant|: paper agrees.
/// * **Differs from the paper: the spiral.** The paper keeps the spiral unstable at every cant
///   (less so with dihedral). Here no real lateral root is unstable from −10° to +1°. The
///   hover lateral cubic (below) has the product of its roots g·L_v, so its real root has
///   the sign of L_v = ∂ṗ/∂v (asserted from A at every cant): L_v < 0 up to +1° (the rotors
///   sit above the CG; their H-forces and, with dihedral cant, the extra thrust of the rotor
///   the sideslip blows into roll the aircraft away from the sideslip), and that real root
///   is the stable roll subsidence. L_v changes sign at +2°, where a divergence led by the
///   bank angle (the spiral by participation) appears and grows with the cant (outboard:
///   asserted from +3°). The fourth lateral root is a yaw-rate subsidence (participation of
///   r ≥ 0.9), stable at every cant. For the paper's spiral to stay unstable at −5° its
///   aircraft must have L_v > 0 there: its rotors nearer the CG, or a fuselage and tail in
///   the downwash that this model does not have.
/// * **Differs from the paper**: the lateral phugoid is unstable at 0° and more so with dihedral
///   cant (Re 0.12 → 0.26 s⁻¹ at −5°), where the paper keeps it stable at −5°. Why, in this
///   model: dihedral cant adds a rolling moment away from sideslip (the rotor on the side the
///   aircraft slips towards meets the flow along its tilted axis, gains thrust, and rolls the
///   aircraft away), L_v < 0, on top of the H-forces' (the rotors are above the CG). In the
///   hover cubic λ³ − (Y_v + L_p)λ² + Y_v L_p λ − g L_v = 0 (the hover lateral cubic, e.g.
///   Padfield, *Helicopter Flight Dynamics*, ch. 4) the oscillation is stable only if −(Y_v + L_p)·Y_v L_p > −g L_v;
///   with the small Y_v of a rotor's H-force (0.035 s⁻¹) the left side is ~0.01 s⁻³ against
///   g|L_v| ≈ 0.16 s⁻³ at 0°, and a larger |L_v| only worsens it; L_v > 0 (outboard cant)
///   turns it into the real divergence instead. The paper's aircraft must have more lateral
///   damping (Y_v, e.g. from its fuselage in the downwash) or its rotors nearer the CG.
#[test]
fn cant_sweep_in_hover_gives_the_hover_modes_and_the_power_law() {
    let text = quad_lift_cruise();
    let (param, values) = parse_range("lift_rotors.cant_deg=-10:10:1").unwrap();
    let points = sweep(
        &text,
        "quad_lift_cruise.toml",
        &[],
        &param,
        &values,
        &FlightCondition::level(0.0),
        &Environment::default(),
        &TrimOptions::default(),
    )
    .unwrap();
    assert_eq!(points.len(), 21);
    let ok: Vec<_> = points.iter().map(|p| p.outcome.as_ref().unwrap_or_else(|e| panic!("cant {}: {e}", p.value))).collect();
    let zero = 10;
    assert_eq!(points[zero].value, 0.0);
    let p0 = ok[zero].total_power_w;

    // The power exponent of the file's rotor in hover, P ∝ T^k, from two static points.
    let ac = build_with(&text, "q", &[], &param, 0.0, ActuatorMode::External).unwrap();
    let rotor = ac
        .elements
        .iter()
        .find_map(|e| match &e.model {
            ElementModel::Rotor(b) if e.name == "lift_rotor_1" => Some(&b.rotor),
            _ => None,
        })
        .unwrap();
    let omega = ok[zero].trim.effectors[0];
    let at = |w: f64| {
        rotor.evaluate(
            &ElementFlow { velocity: glam::DVec3::ZERO, angular_velocity: glam::DVec3::ZERO, air: AirState::sea_level() },
            &RotorOperating::at_speed(w),
        )
    };
    let (lo, hi) = (at(0.98 * omega), at(1.02 * omega));
    let k = (hi.power_w / lo.power_w).ln() / (hi.thrust_n / lo.thrust_n).ln();
    eprintln!("hover {:.0} rpm, P ∝ T^{k:.4}", omega * 60.0 / std::f64::consts::TAU);
    // The Reynolds scalings bend it below 3/2, not by more than 0.2 (CT ∝ n^0.22 here).
    assert!(k < 1.5 && k > 1.3, "exponent {k}");

    let paper = ["roll subsidence", "pitch subsidence", "phugoid", "lateral phugoid", "spiral", "heave", "yaw"];
    for (p, s) in points.iter().zip(&ok) {
        let c = p.value;
        assert!(s.trim.residual_norm < 1e-6, "cant {c}: residual {}", s.trim.residual_norm);
        assert_eq!(s.eigenvalue_count, 12, "cant {c}: 12 rigid-body states with external actuators");
        eprintln!(
            "cant {c:+5.1} deg: P = {:.2} W; {}",
            s.total_power_w,
            s.modes.iter().map(|m| format!("{}({:.3}{:+.3}i)", m.label, m.eigenvalue_re, m.eigenvalue_im)).collect::<Vec<_>>().join(", ")
        );
        let fixed: usize = s
            .modes
            .iter()
            .filter(|m| m.label == "position" || m.label == "heading")
            .map(|m| if m.eigenvalue_im > 0.0 { 2 } else { 1 })
            .sum();
        assert_eq!(fixed, 4, "cant {c}: x_N, y_E, heading and altitude");
        for m in s.modes.iter().filter(|m| m.label != "position" && m.label != "heading") {
            assert!(
                paper.contains(&m.label.as_str()),
                "cant {c}: {} ({} {:+}i) not in the paper's vocabulary",
                m.label,
                m.eigenvalue_re,
                m.eigenvalue_im
            );
        }
        // Heave: one real, stable mode, barely moved by the cant.
        let heave = only(s, "heave", c);
        assert!(heave < -0.1, "cant {c}: heave {heave}");
        assert!((heave / only(ok[zero], "heave", 0.0) - 1.0).abs() < 0.05, "cant {c}: heave {heave}");
        assert!((only(s, "pitch subsidence", c) / only(ok[zero], "pitch subsidence", 0.0) - 1.0).abs() < 0.05, "cant {c}");
        let phugoid = only(s, "phugoid", c);
        assert!(phugoid > 0.0 && (phugoid / only(ok[zero], "phugoid", 0.0) - 1.0).abs() < 0.1, "cant {c}: phugoid {phugoid}");
        let spiral: Vec<f64> = s.modes.iter().filter(|m| m.label == "spiral").map(|m| m.eigenvalue_re).collect();
        // The hover lateral cubic's product of roots is g·L_v: its real root has the sign of
        // the rolling acceleration per sideslip speed L_v = A[p, v].
        let ac = build_with(&text, "q", &[], &param, c, ActuatorMode::External).unwrap();
        let lin = linearize(&ac, &s.trim.state, &s.trim.effectors, &Environment::default());
        let (iv, ip) = (4, 9);
        assert_eq!((lin.state_names[iv].as_str(), lin.state_names[ip].as_str()), ("v", "p"));
        let l_v = lin.a[(ip, iv)];
        eprintln!("cant {c:+5.1} deg: L_v = {l_v:+.4} 1/(m s)");
        let yaw = s.modes.iter().find(|m| m.label == "yaw").unwrap();
        if c <= 1.0 {
            // Dihedral: L_v < 0, a stable roll subsidence, more stable than uncanted; no
            // unstable real lateral root, so no spiral (the paper: unstable at every cant).
            // The fourth lateral root is a yaw-rate subsidence (participation of r ≥ 0.9),
            // stable: the root the paper would call the spiral is stable in this model.
            assert!(l_v < 0.0, "cant {c}: L_v {l_v}");
            let roll = only(s, "roll subsidence", c);
            assert!(spiral.is_empty(), "cant {c}: spiral {spiral:?}");
            assert!(yaw.eigenvalue_re < 0.0 && yaw.participation[0].0 == "r" && yaw.participation[0].1 >= 0.9, "cant {c}: {yaw:?}");
            let real_lateral_unstable = s
                .modes
                .iter()
                .filter(|m| m.eigenvalue_im == 0.0 && (m.group == "roll" || m.group == "yaw") && m.eigenvalue_re > 0.0)
                .count();
            assert_eq!(real_lateral_unstable, 0, "cant {c}");
            if c < 0.0 {
                assert!(roll < only(ok[zero], "roll subsidence", 0.0), "cant {c}: roll subsidence {roll}");
            }
        }
        if c >= 3.0 {
            // Outboard: L_v > 0, and the real root is an unstable divergence led by the bank
            // angle: the spiral.
            assert!(l_v > 0.0, "cant {c}: L_v {l_v}");
            assert!(spiral.len() == 1 && spiral[0] > 0.0, "cant {c}: spiral {spiral:?}");
        }

        let law = (c.to_radians().cos().powf(-1.5)) - 1.0;
        let model = (c.to_radians().cos().powf(-k)) - 1.0;
        let dp = s.total_power_w / p0 - 1.0;
        if c.abs() >= 2.0 {
            assert!((dp - law).abs() < 0.10 * law, "cant {c}: dP/P0 {dp} vs (cos d)^-1.5 - 1 = {law}");
            assert!((dp - model).abs() < 0.02 * model, "cant {c}: dP/P0 {dp} vs (cos d)^-k - 1 = {model}");
        }
    }
    // Dihedral: roll subsidence grows with |cant| (paper: enhanced by −5°), > 30 % at −10°.
    let roll: Vec<f64> = ok[..=zero].iter().zip(&points).map(|(s, p)| only(s, "roll subsidence", p.value)).collect();
    assert!(roll.windows(2).all(|w| w[0] < w[1]), "{roll:?}");
    assert!(roll[0] < 1.3 * roll[zero], "{roll:?}");
    // Outboard: the spiral grows with the cant; the lateral phugoid is stable there.
    let spiral: Vec<f64> = ok[zero + 3..].iter().zip(&points[zero + 3..]).map(|(s, p)| only(s, "spiral", p.value)).collect();
    assert!(spiral.windows(2).all(|w| w[0] < w[1]), "{spiral:?}");
    assert!(ok[zero + 3..].iter().zip(&points[zero + 3..]).all(|(s, p)| only(s, "lateral phugoid", p.value) < 0.0));
    // Where the model differs from the paper (see above): the lateral phugoid is unstable
    // at 0° and more so with dihedral cant.
    let lat: Vec<f64> = ok[..=zero].iter().zip(&points).map(|(s, p)| only(s, "lateral phugoid", p.value)).collect();
    assert!(lat.iter().all(|r| *r > 0.0) && lat.windows(2).all(|w| w[0] > w[1]), "{lat:?}");
    // Power symmetric in the cant sign (mirror configuration), within 1e-6.
    assert!((ok[0].total_power_w - ok[20].total_power_w).abs() < 1e-6 * p0);
}

#[test]
fn bad_sweeps_are_errors() {
    let text = quad_lift_cruise();
    let c = FlightCondition::level(0.0);
    let e = Environment::default();
    assert!(sweep(&text, "q", &[], "no_such.field", &[1.0], &c, &e, &TrimOptions::default()).is_err());
    assert!(sweep(&text, "q", &[], "lift_rotors.cant_deg", &[], &c, &e, &TrimOptions::default()).is_err());
    assert!(sweep(&text, "q", &[], "lift_rotors.cant_deg", &[f64::NAN], &c, &e, &TrimOptions::default()).is_err());
}

/// At 8 m/s (transition: lift rotors and wing share the weight) the modes are rigid-body
/// ones: phugoid, short period and a lateral oscillation whose largest participation is the
/// yaw rate's (r 0.37 against roll p + φ 0.33, sideslip 0.28: "dutch roll"), one unstable
/// real lateral root led by the bank angle (about +1 1/s, φ 0.38: "spiral") and the stable
/// roll subsidence. The cant moves them but keeps that structure. (Near
/// 8 m/s the trim also has solutions with a dutch roll and a yaw divergence instead; the
/// file's 3 inflow passes make this sweep land on the family above at every cant, see
/// `aircraft/quad_lift_cruise.toml`.)
#[test]
fn cant_sweep_in_transition_keeps_the_modes() {
    let text = quad_lift_cruise();
    let (param, values) = parse_range("lift_rotors.cant_deg=-10:10:5").unwrap();
    let points = sweep(
        &text,
        "quad_lift_cruise.toml",
        &[],
        &param,
        &values,
        &FlightCondition::level(8.0),
        &Environment::default(),
        &TrimOptions::default(),
    )
    .unwrap();
    let ok: Vec<_> = points.iter().map(|p| p.outcome.as_ref().unwrap_or_else(|e| panic!("cant {}: {e}", p.value))).collect();
    let oscillatory = |s: &StabilityPoint| {
        let mut l: Vec<String> = s.modes.iter().filter(|m| m.eigenvalue_im != 0.0).map(|m| m.label.clone()).collect();
        l.sort();
        l
    };
    // Real roots other than the rigid-body position ones, ascending.
    let real = |s: &StabilityPoint| {
        let mut r: Vec<(f64, String)> = s
            .modes
            .iter()
            .filter(|m| m.eigenvalue_im == 0.0 && m.label != "position")
            .map(|m| (m.eigenvalue_re, m.label.clone()))
            .collect();
        r.sort_by(|a, b| a.0.total_cmp(&b.0));
        r
    };
    for (p, s) in points.iter().zip(&ok) {
        assert_eq!(s.eigenvalue_count, 12, "cant {}", p.value);
        assert_eq!(oscillatory(s), ["dutch roll", "phugoid", "short period"], "cant {}", p.value);
        let r = real(s);
        assert_eq!(r.len(), 2, "cant {}: {r:?}", p.value);
        assert!(r[0].0 < 0.0 && r[0].1 == "roll subsidence", "cant {}: {r:?}", p.value);
        assert!(r[1].0 > 0.0 && r[1].1 == "spiral", "cant {}: {r:?}", p.value);
    }
    // The cant changes the dynamics (the lateral pair moves by > 1e-3 1/s) and the power
    // rises on both sides of 0.
    let pair =
        |s: &StabilityPoint, name: &str| s.modes.iter().find(|m| m.label == name).map(|m| (m.eigenvalue_re, m.eigenvalue_im)).unwrap();
    let (a, b) = (pair(ok[0], "dutch roll"), pair(ok[2], "dutch roll"));
    assert!((a.0 - b.0).hypot(a.1 - b.1) > 1e-3, "{a:?} vs {b:?}");
    assert!(ok[0].total_power_w > ok[2].total_power_w && ok[4].total_power_w > ok[2].total_power_w);
}
