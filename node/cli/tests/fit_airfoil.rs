//! End-to-end: `vtol fit-airfoil` on the Sheldahl–Klimas NACA 0012 Re 2e6 full-range polar
//! (`../shared/data/airfoils/NACA0012_2e6.dat`) writes the parameters, residuals and PNG,
//! and `--json` prints the 13 parameters and RMS errors within the bounds (CL ≤ 0.08,
//! CD ≤ 0.06; the library test `airfoil_fit` measures 0.039 and 0.036 on this table);
//! a file with no polar rows is a clean error naming the file.

mod common;

use std::path::PathBuf;
use std::process::Command;

use common::{Scratch, VTOL};

#[test]
fn fit_airfoil_json_files_and_errors() {
    let scratch = Scratch::new("fit-airfoil");
    let dir = scratch.0.clone();
    let polar = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data/airfoils/NACA0012_2e6.dat");
    // The polar in a data folder of its own; outputs go under runs/fit-airfoil/<polar stem>
    // (reference data folders are often read-only), never into the working directory itself.
    std::fs::create_dir_all(dir.join("data")).unwrap();
    let copy = dir.join("data").join("naca0012.dat");
    std::fs::copy(&polar, &copy).expect("the shared NACA 0012 polar");
    let out = Command::new(VTOL).args(["fit-airfoil", copy.to_str().unwrap(), "--json"]).current_dir(&dir).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON on stdout");
    let p = j["parameters"].as_object().unwrap();
    assert_eq!(p.len(), 13);
    for k in ["cn1", "drag_at_90", "friction_drag", "lift_slope_per_rad", "linear_range_center_deg"] {
        assert!(p[k].as_f64().is_some_and(f64::is_finite), "{k}");
    }
    let (rms_cl, rms_cd) = (j["rms_cl"].as_f64().unwrap(), j["rms_cd"].as_f64().unwrap());
    println!("RMS CL {rms_cl:.4}, CD {rms_cd:.4}");
    assert!(rms_cl <= 0.08 && rms_cd <= 0.06, "{rms_cl} {rms_cd}");
    // Lift slope of a NACA 0012 at Re 2e6: 5.5-7 per rad.
    assert!((5.5..7.0).contains(&p["lift_slope_per_rad"].as_f64().unwrap()));
    // The three files, under runs/ by default.
    let runs = dir.join("runs/fit-airfoil/naca0012");
    let toml_text = std::fs::read_to_string(runs.join("airfoil.toml")).unwrap();
    assert!(toml_text.contains("[airfoil]") && toml_text.contains("rms_cl = "));
    let csv = std::fs::read_to_string(runs.join("residuals.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + j["points"].as_u64().unwrap() as usize);
    let png = std::fs::read(runs.join("fit.png")).unwrap();
    assert!(png.starts_with(&[0x89, b'P', b'N', b'G']));
    let written: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(written.len(), 2, "only data/ and runs/ in the working directory: {written:?}");
    assert_eq!(std::fs::read_dir(dir.join("data")).unwrap().count(), 1, "nothing written beside the polar");
    // --output-dir puts them elsewhere; --output (or its old name --out) names one file.
    let elsewhere = dir.join("elsewhere");
    let named = dir.join("named.toml");
    let args = ["fit-airfoil", copy.to_str().unwrap(), "--output-dir", elsewhere.to_str().unwrap(), "--out", named.to_str().unwrap()];
    let out = Command::new(VTOL).args(args).current_dir(&dir).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(named.is_file() && elsewhere.join("residuals.csv").is_file() && elsewhere.join("fit.png").is_file());
    assert!(!elsewhere.join("airfoil.toml").exists(), "the named file is not also written to the directory");

    let bad = dir.join("empty.txt");
    std::fs::write(&bad, "no numbers here\n").unwrap();
    let out = Command::new(VTOL).args(["fit-airfoil", bad.to_str().unwrap()]).current_dir(&dir).output().unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("empty.txt") && err.contains("no rows"), "{err}");
}
