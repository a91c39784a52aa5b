//! `vtol fmu` and an FMI host no one here wrote: FMPy (tests/python/fmu_check.py) validates the
//! FMU, simulates a rotor-speed step through it and runs two instances side by side. The
//! result equals `vtol simulate` of the same input: the FMU steps the same front door with the
//! same RK4 steps (communication step = engine step), so the tolerance, 1e-12 relative (the
//! issue's), is in fact met bit for bit here.

mod common;
#[path = "../../../tests/support/python.rs"]
mod python;

use std::process::Stdio;
use std::time::Duration;

use common::{aircraft, vtol, Scratch};
use vtol_dynamics::simulation::Simulation;

#[test]
fn fmpy_validates_the_fmu_and_its_rotor_speed_step_equals_vtol_simulate() {
    let dir = Scratch::new("fmu");
    let quad = aircraft("quadrotor.toml");
    let fmu = dir.path("quadrotor.fmu").display().to_string();
    let made = vtol(&["fmu", &quad, "--output", &fmu, "--json"]).ok().json();
    assert_eq!(made["inputs"], 7, "4 rotor speeds and 3 wind components: {made}");

    // +50 rpm on motor_1 at 1 s, in SI as the engine converts it.
    let sim = Simulation::from_file(&quad, &[], 0.004).unwrap();
    let i = sim.effector_index("motor_1").unwrap();
    let delta = sim.aircraft().effectors[i].to_si(50.0);
    let child = python::python_with(&["fmpy", "numpy"])
        .arg(common::root().join("tests/python/fmu_check.py"))
        .arg(&fmu)
        .args(["--input", "motor_1_cmd", "--delta", &format!("{delta:?}"), "--step-time", "1", "--stop-time", "10"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the FMPy client starts");
    let out = python::finish_within(child, Duration::from_secs(120), "fmu_check.py");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "fmu_check.py failed: {stdout}\n{}", String::from_utf8_lossy(&out.stderr));
    let r: serde_json::Value = serde_json::from_str(stdout.lines().last().unwrap_or_default()).expect("one JSON line");
    assert_eq!(r["problems"], serde_json::json!([]), "FMPy's validation of the FMU");
    assert_eq!(r["time"], 10.0);
    assert_eq!(r["independent"], true, "two instances in one process do not interfere");

    let csv = dir.path("history.csv").display().to_string();
    vtol(&["simulate", &quad, "--speed", "0", "--dt", "0.004", "--duration", "10", "--step", "motor_1=50@1", "-o", &csv]).ok();
    let text = std::fs::read_to_string(&csv).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let last: Vec<f64> = text.lines().last().unwrap().split(',').map(|f| f.parse().unwrap()).collect();
    let column = |name: &str| last[header.iter().position(|h| *h == name).unwrap_or_else(|| panic!("no column {name}"))];
    let pairs = [
        ("north_m", "north_m"),
        ("east_m", "east_m"),
        ("down_m", "down_m"),
        ("vn_m_s", "vn_m_s"),
        ("vd_m_s", "vd_m_s"),
        ("qw", "qw"),
        ("qx", "qx"),
        ("p_rad_s", "p_rad_s"),
        ("r_rad_s", "r_rad_s"),
        ("rotor_1_thrust_n", "rotor_1_thrust_n"),
    ];
    for (fmu_name, csv_name) in pairs {
        let (got, want) = (r["final"][fmu_name].as_f64().unwrap(), column(csv_name));
        assert!((got - want).abs() <= 1e-12 * want.abs().max(1e-12), "{fmu_name}: FMU {got}, vtol simulate {want}");
    }
}

#[test]
fn a_bad_aircraft_or_a_missing_library_is_refused_with_its_name() {
    let dir = Scratch::new("fmu-bad");
    let out = dir.path("x.fmu").display().to_string();
    let run = vtol(&["fmu", "/nonexistent/aircraft.toml", "--output", &out]).failed();
    assert!(run.stderr.contains("/nonexistent/aircraft.toml"), "{}", run.stderr);
    let run = vtol(&["fmu", &aircraft("quadrotor.toml"), "--output", &out, "--library", "/nonexistent/libvtol_capi.so"]).failed();
    assert!(run.stderr.contains("/nonexistent/libvtol_capi.so"), "{}", run.stderr);
    assert!(!dir.path("x.fmu").exists(), "no FMU is left behind");
}
