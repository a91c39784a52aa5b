//! The plots of docs/validation.md, "Rotor fidelity": BEMT from the UIUC geometry with one
//! airfoil fitted on the APC 10x7 sweeps (as `vtol-dynamics/tests/bemt_uiuc.rs`), CT and CP
//! versus J against the measured sweeps of each propeller, one PNG per propeller.
//!
//! Written to a scratch folder (checked: four PNG files); with `VTOL_WRITE_DOCS=1` into
//! `docs/validation/` (the committed plots were made so:
//! `VTOL_WRITE_DOCS=1 cargo test --release -p vtol-cli --test rotor_validation_plots`).

#[allow(dead_code)]
#[path = "../src/plot.rs"]
mod plot;

use std::path::PathBuf;

use plot::{line_plot, Series};
use vtol_dynamics::aero::AnalyticAirfoil;
use vtol_dynamics::rotor::bemt_fit::{coefficients, fit_propeller_airfoil, mean_relative_errors, PropellerPoint, PROPELLER_PARAMS};
use vtol_dynamics::rotor::{parse_uiuc_table, BemtInflow, BemtModel, BladeSection, Rotor, RotorModel, Spin};

const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data/uiuc_propellers/");

fn read(name: &str) -> String {
    std::fs::read_to_string(format!("{DATA}{name}")).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// (name, diameter in inches, sweep files with their rpm), as in bemt_uiuc.rs.
const PROPS: [(&str, f64, [&str; 7]); 4] = [
    ("9x6", 9.0, ["rd0988_4003", "rd0989_5013", "rd0990_5000", "rd0991_6038", "rd0992_6015", "rd0993_6701", "rd0994_6715"]),
    ("10x5", 10.0, ["pg0820_4005", "kt0821_5000", "kt0822_4993", "kt0823_6005", "kt0824_6018", "kt0825_6707", "kt0826_6710"]),
    ("10x7", 10.0, ["pg0812_4007", "pg0813_5018", "pg0814_5001", "pg0815_6020", "pg0816_6015", "pg0817_6531", "pg0818_6519"]),
    ("11x7", 11.0, ["kt0535_3003", "kt0536_3998", "kt0537_3995", "kt0538_4997", "kt0539_4997", "kt0540_5988", "kt0541_6003"]),
];

fn rotor(name: &str, diameter_in: f64, airfoil: AnalyticAirfoil, reynolds_lift_exponent: f64) -> Rotor {
    let sections: Vec<BladeSection> = read(&format!("apce_{name}_geom.txt"))
        .lines()
        .skip(1)
        .filter_map(|l| {
            let v: Vec<f64> = l.split_whitespace().filter_map(|x| x.parse().ok()).collect();
            (v.len() == 3).then(|| BladeSection { r_over_radius: v[0], chord_over_radius: v[1], twist_deg: v[2] })
        })
        .collect();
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
        pts.extend((0..j.len()).map(|k| PropellerPoint { rpm, j: j[k], ct: ct[k], cp: cp[k] }));
    }
    pts
}

#[test]
fn uiuc_ct_cp_plots() {
    let start = AnalyticAirfoil {
        angle_of_attack_no_lift_deg: -4.0,
        lift_slope_per_rad: 5.5,
        friction_drag: 0.02,
        linear_lift_range_deg: 12.0,
        drag_bucket_drop: 0.02,
        linear_range_flatness: 4.0,
        relative_thickness: 0.10,
        ..AnalyticAirfoil::symmetric(0.10)
    };
    let fitted = fit_propeller_airfoil(&rotor("10x7", 10.0, start, 0.0), &sweeps("10x7", &PROPS[2].2), &PROPELLER_PARAMS, 0.02).unwrap();
    let RotorModel::Bemt(m) = &fitted.model else { unreachable!() };
    let airfoil = m.airfoil.clone();
    let out = if std::env::var_os("VTOL_WRITE_DOCS").is_some() {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../docs/validation")
    } else {
        std::env::temp_dir().join(format!("vtol-rotor-plots-{}", std::process::id()))
    };
    std::fs::create_dir_all(&out).unwrap();
    for (name, d, files) in PROPS {
        let r = rotor(name, d, airfoil.clone(), m.reynolds_lift_exponent);
        let mut pts = sweeps(name, &files);
        pts.sort_by(|a, b| a.j.total_cmp(&b.j));
        let (et, ep, n) = mean_relative_errors(&r, &pts, 0.02);
        // Model curves at the lowest and highest sweep rpm (the Reynolds scaling of lift
        // makes the coefficients depend on rpm at a fixed J).
        let jmax = pts.iter().map(|p| p.j).fold(0.0, f64::max);
        let curve = |rpm: f64| -> Vec<(f64, (f64, f64))> {
            (0..=40).map(|k| jmax * k as f64 / 40.0).map(|j| (j, coefficients(&r, rpm, j))).collect()
        };
        let (lo, hi) = (pts.iter().map(|p| p.rpm).fold(f64::INFINITY, f64::min), pts.iter().map(|p| p.rpm).fold(0.0, f64::max));
        let (c_lo, c_hi) = (curve(lo), curve(hi));
        let model =
            |c: &[(f64, (f64, f64))], ct: bool| -> Vec<(f64, f64)> { c.iter().map(|(j, v)| (*j, if ct { v.0 } else { v.1 })).collect() };
        let series = [
            Series { name: "CT measured".into(), points: pts.iter().map(|p| (p.j, p.ct)).collect() },
            Series { name: format!("CT BEMT ({lo:.0} rpm)"), points: model(&c_lo, true) },
            Series { name: format!("CT BEMT ({hi:.0} rpm)"), points: model(&c_hi, true) },
            Series { name: "CP measured".into(), points: pts.iter().map(|p| (p.j, p.cp)).collect() },
            Series { name: format!("CP BEMT ({lo:.0} rpm)"), points: model(&c_lo, false) },
            Series { name: format!("CP BEMT ({hi:.0} rpm)"), points: model(&c_hi, false) },
        ];
        let png = out.join(format!("uiuc_apc_{}_ct_cp.png", name));
        let title = format!("APC {name}E: mean |error| CT {:.1} %, CP {:.1} % ({n} points, CT > 0.02)", 100.0 * et, 100.0 * ep);
        line_plot(&png, &title, "advance ratio J", "CT, CP", &series).unwrap();
        let bytes = std::fs::read(&png).unwrap();
        assert!(bytes.starts_with(&[0x89, b'P', b'N', b'G']), "{}", png.display());
        println!("{}: {title}", png.display());
    }
}
