//! A session whose FCS bridge flies waypoints with one of the paper's controllers (section
//! 8; `[fcs] controller = "lqr"`, `[fcs] waypoints`): `vtol run sessions/waypoints_lqr.toml`
//! in lockstep, every process separate, checked from what the session writes: the summary
//! (completed, ok, the last position on the last waypoint) and the FCS's result (every
//! waypoint reached). Run under `flock /tmp/vtol-e2e.lock` with the other end-to-end tests
//! (it pins its processes to one core); its own session name; bounded to 180 s.

mod common;

use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use common::{root, VTOL};
use serde_json::Value;

#[test]
fn the_fcs_bridge_flies_the_lift_cruise_box_with_lqr() {
    let out = std::env::temp_dir().join(format!("vtol-e2e-{}-waypoints-lqr", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let session = root().join("sessions/waypoints_lqr.toml");
    let name = format!("e2e-{}-waypoints-lqr", std::process::id());
    let mut child = Command::new(VTOL)
        .args(["run", &session.display().to_string(), "--session-name", &name, "--output-dir", &out.display().to_string(), "--quiet"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start vtol run");
    let deadline = Instant::now() + Duration::from_secs(180);
    while child.try_wait().expect("vtol run").is_none() {
        if Instant::now() > deadline {
            let _ = Command::new("kill").args(["-TERM", &child.id().to_string()]).status();
            std::thread::sleep(Duration::from_secs(8));
            let _ = child.kill();
            break;
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    let o = child.wait_with_output().expect("vtol run output");
    let log = format!("stdout:\n{}\nstderr:\n{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr));
    assert!(o.status.success(), "{log}");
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
