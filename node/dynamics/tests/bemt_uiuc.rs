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

use vtol_dynamics::aero::AnalyticAirfoil;
use vtol_dynamics::rotor::bemt_fit::{coefficients, fit_propeller_airfoil, mean_relative_errors, PropellerPoint, PROPELLER_PARAMS};
use vtol_dynamics::rotor::{parse_uiuc_static, parse_uiuc_table, BemtInflow, BemtModel, BladeSection, Rotor, RotorModel, Spin};

const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data/uiuc_propellers/");

fn read(name: &str) -> String {
    std::fs::read_to_string(format!("{DATA}{name}")).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// Propellers: (name, diameter in inches, static file, sweep files with their rpm).
const PROPS: [(&str, f64, &str, [&str; 7]); 4] = [
    (
        "9x6",
        9.0,
        "apce_9x6_static_rd0987.txt",
        ["rd0988_4003", "rd0989_5013", "rd0990_5000", "rd0991_6038", "rd0992_6015", "rd0993_6701", "rd0994_6715"],
    ),
    (
        "10x5",
        10.0,
        "apce_10x5_static_pg0819.txt",
        ["pg0820_4005", "kt0821_5000", "kt0822_4993", "kt0823_6005", "kt0824_6018", "kt0825_6707", "kt0826_6710"],
    ),
    (
        "10x7",
        10.0,
        "apce_10x7_static_pg0811.txt",
        ["pg0812_4007", "pg0813_5018", "pg0814_5001", "pg0815_6020", "pg0816_6015", "pg0817_6531", "pg0818_6519"],
    ),
    (
        "11x7",
        11.0,
        "apce_11x7_static_kt0534.txt",
        ["kt0535_3003", "kt0536_3998", "kt0537_3995", "kt0538_4997", "kt0539_4997", "kt0540_5988", "kt0541_6003"],
    ),
];

pub fn rotor(name: &str, diameter_in: f64, airfoil: AnalyticAirfoil, reynolds_lift_exponent: f64) -> Rotor {
    let geom = read(&format!("apce_{name}_geom.txt"));
    let sections: Vec<BladeSection> = geom
        .lines()
        .skip(1)
        .filter_map(|l| {
            let v: Vec<f64> = l.split_whitespace().filter_map(|x| x.parse().ok()).collect();
            (v.len() == 3).then(|| BladeSection { r_over_radius: v[0], chord_over_radius: v[1], twist_deg: v[2] })
        })
        .collect();
    assert_eq!(sections.len(), 18, "{name}");
    Rotor {
        radius_m: 0.5 * diameter_in * 0.0254,
        blades: 2,
        spin: Spin::Ccw,
        spin_inertia_kg_m2: 0.0,
        model: RotorModel::Bemt(BemtModel {
            sections,
            airfoil,
            radial_elements: 16,
            azimuthal_elements: 1,
            hub_r_over_radius: None,
            tip_loss: true,
            inflow: BemtInflow::Annulus,
            inflow_passes: 3,
            vrs: Default::default(),
            young_vrs: Default::default(),
            reynolds_drag_exponent: -0.5,
            reynolds_lift_exponent,
            reynolds_reference: 1.0e5,
        }),
    }
}

fn sweeps(name: &str, files: &[&str]) -> Vec<PropellerPoint> {
    let mut pts = Vec::new();
    for f in files {
        let rpm: f64 = f.rsplit('_').next().unwrap().parse().unwrap();
        let (j, ct, cp) = parse_uiuc_table(&read(&format!("apce_{name}_{f}.txt"))).unwrap();
        for k in 0..j.len() {
            pts.push(PropellerPoint { rpm, j: j[k], ct: ct[k], cp: cp[k] });
        }
    }
    pts
}

/// Starting airfoil: a thin cambered low-Reynolds section (Clark Y / NACA 4412-like at
/// Re ~ 1e5: α₀ ≈ −4°, slope ≈ 5.5/rad, CD ≈ 0.02).
fn start_airfoil() -> AnalyticAirfoil {
    AnalyticAirfoil {
        angle_of_attack_no_lift_deg: -4.0,
        lift_slope_per_rad: 5.5,
        friction_drag: 0.02,
        linear_lift_range_deg: 12.0,
        drag_bucket_drop: 0.02,
        linear_range_flatness: 4.0,
        relative_thickness: 0.10,
        ..AnalyticAirfoil::symmetric(0.10)
    }
}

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
