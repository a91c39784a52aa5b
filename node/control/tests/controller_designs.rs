//! The designs of the paper's controllers (section 8) on every shipped example, in hover
//! (where the aircraft hovers) and at its cruise speed:
//! - the LQR gains equal python-control's `lqr` (a maintained solver no one here wrote:
//!   SciPy's Schur-vector CARE solver under it) to 1e-8 relative (Frobenius norm);
//! - the LMI decay-rate feedback's certificate checked again here from K and P alone, with
//!   nalgebra's eigenvalues: P ≻ 0 and (A + BK)ᵀP + P(A + BK) + 2αP ≺ 0 with its margin;
//!   with the `sdp` feature (K and P from clarabel's PSD cone) the SDP's point also equals
//!   the shifted-Riccati point, its optimum in theory, to 1e-3 relative (up to 9e-4 seen, on
//!   the helicopter in cruise: the SDP's tolerance on an ill-conditioned P).

use std::process::Command;

use nalgebra::DMatrix;
use vtol_control::controllers::lmi::{self, DEFAULT_DECAY_RATE_PER_S};
use vtol_control::controllers::lqr::{self, Weights};
use vtol_control::controllers::Plant;
use vtol_dynamics::dynamics::Environment;
use vtol_dynamics::model::ActuatorMode;
use vtol_dynamics::trim::FlightCondition;

#[path = "../../../tests/support/python.rs"]
mod python;

/// With the `sdp` feature: the SDP's gain against the Riccati point's (relative).
const LMI_CROSS_CHECK: f64 = 1e-3;

const EXAMPLES: [&str; 6] = ["helicopter", "lift_cruise", "quad_lift_cruise", "quadrotor", "tandem_tilt", "fixed_wing"];

fn root() -> String {
    format!("{}/../..", env!("CARGO_MANIFEST_DIR"))
}

/// Hover (when the envelope starts at 0 m/s) and cruise plants of an example.
fn plants(name: &str) -> Vec<(String, Plant)> {
    let path = format!("{}/aircraft/{name}.toml", root());
    let ac = vtol_control::parse_aircraft(&std::fs::read_to_string(&path).unwrap(), &path, &[], ActuatorMode::External).unwrap().aircraft;
    let env = ac.description.envelope.clone();
    let mut speeds = vec![];
    if env.min_speed_m_s == 0.0 {
        speeds.push(0.0);
    }
    speeds.push(env.cruise_speed_m_s);
    speeds
        .into_iter()
        .map(|v| {
            let fc = FlightCondition { altitude_m: env.altitude_m, ..FlightCondition::level(v) };
            let plant = Plant::trimmed(&ac, &fc, &Environment::default()).unwrap_or_else(|e| panic!("{name} at {v} m/s: {e}"));
            (format!("{name} at {v} m/s"), plant)
        })
        .collect()
}

fn write(path: &std::path::Path, m: &DMatrix<f64>) {
    let text: String = m.row_iter().map(|r| r.iter().map(|v| format!("{v:.17e}")).collect::<Vec<_>>().join(" ") + "\n").collect();
    std::fs::write(path, text).unwrap();
}

fn read(path: &std::path::Path, rows: usize, cols: usize) -> DMatrix<f64> {
    let v: Vec<f64> = std::fs::read_to_string(path).unwrap().split_whitespace().map(|s| s.parse().unwrap()).collect();
    assert_eq!(v.len(), rows * cols, "{}", path.display());
    DMatrix::from_row_slice(rows, cols, &v)
}

#[test]
fn lqr_gains_equal_python_control() {
    let python = python::python_with(&["control", "numpy"]);
    let dir = std::env::temp_dir().join(format!("vtol-lqr-check-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut cases = vec![];
    for name in EXAMPLES {
        for (what, plant) in plants(name) {
            let d = lqr::design(&plant, &Weights::default()).unwrap_or_else(|e| panic!("{what}: {e}"));
            let case = dir.join(what.replace(' ', "_"));
            std::fs::create_dir_all(&case).unwrap();
            write(&case.join("A.txt"), &plant.linear.a);
            write(&case.join("B.txt"), &plant.linear.b);
            write(&case.join("Q.txt"), &d.q);
            write(&case.join("R.txt"), &d.r);
            cases.push((what, case, d.k));
        }
    }
    let script = format!("{}/tests/python/lqr_check.py", root());
    for (what, case, k) in &cases {
        let out = Command::new(python.get_program()).arg(&script).arg(case).output().expect("run python-control");
        assert!(out.status.success(), "{what}: {}", String::from_utf8_lossy(&out.stderr));
        let reference = read(&case.join("K.txt"), k.nrows(), k.ncols());
        let rel = (k - &reference).norm() / reference.norm();
        println!("{what}: ‖K − K_python-control‖/‖K‖ = {rel:.2e} ({}×{})", k.nrows(), k.ncols());
        assert!(rel <= 1e-8, "{what}: LQR gain differs from python-control's by {rel:.2e} (relative)");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn lmi_certificate_holds_on_every_example() {
    for name in EXAMPLES {
        for (what, plant) in plants(name) {
            let d = lmi::design(&plant, &Weights::default(), DEFAULT_DECAY_RATE_PER_S).unwrap_or_else(|e| panic!("{what}: {e}"));
            // Again, from K and P only, independently of how they were found.
            let (a, b, k, p) = (&plant.linear.a, &plant.linear.b, &d.k, &d.p);
            let ps = (p + p.transpose()) * 0.5;
            let p_min = ps.clone().symmetric_eigenvalues().min();
            let acl = a + b * k;
            let l = acl.transpose() * &ps + &ps * &acl + &ps * (2.0 * DEFAULT_DECAY_RATE_PER_S);
            let l_max = ((&l + l.transpose()) * 0.5).symmetric_eigenvalues().max();
            let p_max = ps.symmetric_eigenvalues().max();
            println!(
                "{what}: λmin(P) = {p_min:.3e}, λmax(L) = {l_max:.3e}, λmax(P) = {p_max:.3e}, SDP gain vs Riccati point {:?}",
                d.riccati_difference
            );
            if let Some(rel) = d.riccati_difference {
                assert!(rel <= LMI_CROSS_CHECK, "{what}: the SDP's gain differs from the Riccati point's by {rel:.2e}");
            }
            assert!(p_min > 0.0, "{what}: P not positive definite");
            assert!(l_max < -lmi::CERTIFICATE_MARGIN * p_max, "{what}: Lyapunov inequality fails");
            let slowest = acl.complex_eigenvalues().iter().map(|c| c.re).fold(f64::NEG_INFINITY, f64::max);
            assert!(slowest <= -DEFAULT_DECAY_RATE_PER_S * (1.0 - 1e-9), "{what}: a mode decays slower than α: {slowest}");
        }
    }
}
