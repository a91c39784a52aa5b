//! A session whose FCS bridge flies waypoints with one of the paper's controllers (section
//! 8; `[fcs] controller = "lqr"`, `[fcs] waypoints`): `vtol run sessions/waypoints_lqr.toml`
//! in lockstep, every process separate, checked from what the session writes: the summary
//! (completed, ok, the last position on the last waypoint) and the FCS's result (every
//! waypoint reached). Run under `flock /tmp/vtol-e2e.lock` with the other end-to-end tests
//! (it pins its processes to one core); its own session name; bounded to 180 s.

mod common;

use std::process::{Command, Stdio};
use std::time::Duration;

use common::{root, wait_bounded, VTOL};
use serde_json::Value;

#[test]
fn the_fcs_bridge_flies_the_lift_cruise_box_with_lqr() {
    let out = std::env::temp_dir().join(format!("vtol-e2e-{}-waypoints-lqr", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let session = root().join("sessions/waypoints_lqr.toml");
    let name = format!("e2e-{}-waypoints-lqr", std::process::id());
    let child = Command::new(VTOL)
        .args(["run", &session.display().to_string(), "--session-name", &name, "--output-dir", &out.display().to_string(), "--quiet"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start vtol run");
    let (ok, stdout, stderr) = wait_bounded(child, Duration::from_secs(180), &out);
    let log = format!("stdout:\n{stdout}\nstderr:\n{stderr}");
    assert!(ok, "{log}");
    let summary: Value = serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).expect("summary.json")).unwrap();
    assert_eq!(summary["completed"], true, "{log}");
    assert_eq!(summary["ok"], true, "{}", summary["reasons"]);
    // Home: the box's last waypoint, [0, 0, -50] within its 3 m.
    let last: Vec<f64> = summary["last_position_ned"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
    let miss = (last[0].powi(2) + last[1].powi(2) + (last[2] + 50.0).powi(2)).sqrt();
    assert!(miss <= 3.0, "last position {last:?}, {miss:.2} m from the last waypoint");
    let fcs: Value = serde_json::from_str(&std::fs::read_to_string(out.join("results/fcs.json")).expect("fcs result")).unwrap();
    let report = fcs["report"].as_str().expect("fcs report");
    println!("{report}; home within {miss:.2} m");
    assert!(report.contains("waypoints reached 5/5"), "{report}");
    let _ = std::fs::remove_dir_all(&out);
}
