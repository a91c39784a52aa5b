//! The analytic full-range airfoil fitted to Sheldahl & Klimas (1981, SAND80-2114) polars
//! over −180°…180°: RMS error ≤ 0.08 in CL and ≤ 0.06 in CD for each
//! of NACA 0012 at Re 2e6 and 5e6 and NACA 0015 at Re 3.6e5, 7e5, 1e6 and 2e6.
//!
//! The thresholds are the issue's. For scale: the tables' CL spans ±1.2 and CD 0.006…1.8,
//! and the stall (a CD jump of 0.1–0.25 within 1°–2°) is sharper than any C¹ model with a
//! few parameters follows, which is what most of the residual is.

use vtol_dynamics::aero::airfoil_fit::{fit_airfoil, parse_cactus_table, parse_foam_polar};

const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data/airfoils/");

fn read(name: &str) -> String {
    std::fs::read_to_string(format!("{DATA}{name}")).unwrap_or_else(|e| panic!("{name}: {e}"))
}

#[test]
fn sheldahl_klimas_full_range_fits() {
    let mut cases: Vec<(String, Vec<[f64; 4]>)> = Vec::new();
    for (file, label) in [("NACA0012_2e6.dat", "NACA 0012 Re 2e6"), ("NACA0012_5e6.dat", "NACA 0012 Re 5e6")] {
        cases.push((label.into(), parse_foam_polar(&read(file)).unwrap()));
    }
    let text = read("NACA_0015.dat");
    for re in [3.6e5, 7e5, 1e6, 2e6] {
        cases.push((format!("NACA 0015 Re {re:e}"), parse_cactus_table(&text, re).unwrap()));
    }
    let mut failures = Vec::new();
    for (label, rows) in &cases {
        // Each table covers the full circle.
        assert!(rows.first().unwrap()[0] <= -179.0 && rows.last().unwrap()[0] >= 179.0, "{label}");
        let fit = fit_airfoil(rows).unwrap();
        eprintln!(
            "{label}: {} points, RMS CL {:.4}, CD {:.4} (max {:.3}, {:.3}); {:?}",
            fit.points, fit.rms_cl, fit.rms_cd, fit.max_cl, fit.max_cd, fit.airfoil
        );
        if !(fit.rms_cl <= 0.08 && fit.rms_cd <= 0.06) {
            failures.push(format!("{label}: RMS CL {:.4}, CD {:.4}", fit.rms_cl, fit.rms_cd));
        }
    }
    assert!(failures.is_empty(), "{failures:?}");
}
