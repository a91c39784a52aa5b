//! BEMT from the UIUC geometry files against the measured APC Thin Electric propellers
//! (Brandt & Selig, AIAA 2011-1255):
//! one airfoil parameter set fitted on the APC 10x7 advance-ratio sweeps only, then all
//! four propellers predicted. Error metric: mean |model − measured|/measured over the points
//! with measured CT > 0.02; static (J = 0) thrust: mean relative error over the static file.
//!
//! Thresholds (the issue's): 8% CT, 12% CP, 10% static for every propeller. **Met**
//! (measured 2026-12-20, this model: 16 radial elements, Reynolds scaling of drag and lift):
//! 10x7 (training) 3.2% / 3.5% / 4.9%; 9x6 7.1% / 7.3% / 6.0%; 10x5 5.2% / 4.6% / 4.3%;
//! 11x7 6.5% / 7.3% / 5.0% (CT / CP / static). Asserted: the thresholds for all four, and
//! CT, CP ≤ 5% on the training propeller. Before the Reynolds scaling of lift the same test
//! gave 9x6 9.3% / 8.3% / 10.1% (not met): the error grew as rpm fell at a fixed J (9x6
//! at 4003 rpm up to +23% in CT at J 0.4–0.55, at 6701 rpm within ±9%), as on every
//! propeller, the 10x7 included, which a Reynolds-independent lift cannot follow.
//!
//! Model: 2 blades, hub at the first section (r/R = 0.15), 16 radial elements, 1 azimuth
//! (axial flow is axisymmetric), Prandtl tip/hub loss, per-annulus momentum (classical
//! propeller BEMT), QPROP-style drag Reynolds scaling (Re/1e5)^−0.5 and a lift scaling
//! (Re/1e5)^m with m fitted with the airfoil on the 10x7 sweeps (`PROPELLER_PARAMS`).

mod uiuc;

use uiuc::{read, rotor, start_airfoil, sweeps, PROPS};
use vtol_dynamics::rotor::bemt_fit::{coefficients, fit_propeller_airfoil, mean_relative_errors, PROPELLER_PARAMS};
use vtol_dynamics::rotor::{parse_uiuc_static, RotorModel};

#[test]
fn uiuc_propellers_fit_on_10x7_and_predict_all_four() {
    let (_, _, _, files) = PROPS[2];
    let train = sweeps("10x7", &files);
    let fitted = fit_propeller_airfoil(&rotor("10x7", 10.0, start_airfoil(), 0.0), &train, &PROPELLER_PARAMS, 0.02).unwrap();
    let RotorModel::Bemt(m) = &fitted.model else { unreachable!() };
    let airfoil = m.airfoil.clone();
    eprintln!("fitted airfoil: {airfoil:?}, Reynolds lift exponent {:.3}", m.reynolds_lift_exponent);
    // Lift must rise with Re (the 10x7 gains CT with rpm at a fixed J): a physical sign.
    assert!(m.reynolds_lift_exponent > 0.05, "{}", m.reynolds_lift_exponent);
    let mut failures = Vec::new();
    eprintln!("| propeller | points | CT mean err | CP mean err | static T mean err | static max |");
    for (name, d, stat, files) in PROPS {
        let r = rotor(name, d, airfoil.clone(), m.reynolds_lift_exponent);
        let pts = sweeps(name, &files);
        let (et, ep, n) = mean_relative_errors(&r, &pts, 0.02);
        let (rpm, ct, _) = parse_uiuc_static(&read(stat)).unwrap();
        let mut errs = Vec::new();
        for k in 0..rpm.len() {
            let (m_ct, _) = coefficients(&r, rpm[k], 0.0);
            errs.push(((m_ct - ct[k]) / ct[k]).abs());
        }
        let es = errs.iter().sum::<f64>() / errs.len() as f64;
        let emax = errs.iter().cloned().fold(0.0, f64::max);
        eprintln!("| APC {name} | {n} | {:.1}% | {:.1}% | {:.1}% | {:.1}% |", 100.0 * et, 100.0 * ep, 100.0 * es, 100.0 * emax);
        assert!(n >= 20, "{name}: only {n} points with CT > 0.02");
        // The thresholds; the training propeller also within 5% in CT and CP.
        let (lim_t, lim_p, lim_s) = if name == "10x7" { (0.05, 0.05, 0.10) } else { (0.08, 0.12, 0.10) };
        if !(et <= lim_t && ep <= lim_p && es <= lim_s) {
            failures.push(format!("{name}: CT {et:.3} CP {ep:.3} static {es:.3}"));
        }
    }
    assert!(failures.is_empty(), "{failures:?}");
}
