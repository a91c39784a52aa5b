//! The plots of docs/validation.md, "Rotor fidelity": BEMT from the UIUC geometry with one
//! airfoil fitted on the APC 10x7 sweeps (as `vtol-dynamics/tests/bemt_uiuc.rs`), CT and CP
//! versus J against the measured sweeps of each propeller, one PNG per propeller.
//!
//! Written to a scratch folder (checked: four PNG files); with `VTOL_WRITE_DOCS=1` into
//! `docs/validation/` (the committed plots were made so:
//! `VTOL_WRITE_DOCS=1 cargo test --workspace --release --test rotor_validation_plots`).

use std::path::PathBuf;

use vtol_plot::{line_plot, Series};
#[path = "../../dynamics/tests/uiuc/mod.rs"]
mod uiuc;

use uiuc::{rotor, start_airfoil, sweeps, PROPS};
use vtol_dynamics::rotor::bemt_fit::{coefficients, fit_propeller_airfoil, mean_relative_errors, PROPELLER_PARAMS};
use vtol_dynamics::rotor::RotorModel;

#[test]
fn uiuc_ct_cp_plots() {
    let start = start_airfoil();
    let fitted = fit_propeller_airfoil(&rotor("10x7", 10.0, start, 0.0), &sweeps("10x7", &PROPS[2].3), &PROPELLER_PARAMS, 0.02).unwrap();
    let RotorModel::Bemt(m) = &fitted.model else { unreachable!() };
    let airfoil = m.airfoil.clone();
    let out = if std::env::var_os("VTOL_WRITE_DOCS").is_some() {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../docs/validation")
    } else {
        std::env::temp_dir().join(format!("vtol-rotor-plots-{}", std::process::id()))
    };
    std::fs::create_dir_all(&out).unwrap();
    for (name, d, _, files) in PROPS {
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
