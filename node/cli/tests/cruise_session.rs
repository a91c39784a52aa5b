//! The cruise session (`sessions/cruise.toml`): the default Lift+Cruise session started at
//! 40 m/s with its FCS designs and allocators scheduled on airspeed from hover to 40 m/s.
//! `vtol run` in lockstep over iceoryx2; the checks read the `summary.json` it writes and the
//! bridges' logs. Run under `flock /tmp/vtol-e2e.lock` beside the other end-to-end tests.

mod common;

use std::process::Command;
use std::time::Duration;

use common::{root, run_session, VTOL};

#[test]
fn cruise_session_with_the_schedule_passes_every_band_in_lockstep() {
    // 30 s simulated in lockstep take about 3 s here; 300 s is a hung session.
    let (s, out, describe) = run_session("cruise.toml", None, Duration::from_secs(300));
    let tracking = s["tracking"].as_array().expect("tracking");
    // The turn (roll 3°, heading rate 0.7°/s) and the climb and descent at 0.5 m/s.
    let commanded = tracking.iter().filter(|t| t["command"].as_f64().unwrap().abs() > 1e-9).count();
    assert!(commanded >= 4, "{}", serde_json::to_string_pretty(tracking).unwrap());
    for t in tracking {
        assert_eq!(t["pass"], true, "command not tracked: {t}\n{describe}");
    }
    // Both bridges designed over the five grid points and said what it cost.
    for bridge in ["fcs", "allocation"] {
        let log = std::fs::read_to_string(out.join("logs").join(format!("{bridge}.log"))).unwrap_or_default();
        assert!(log.contains("schedule on airspeed [0.0, 10.0, 20.0, 30.0, 40.0] m/s: 5 points"), "{bridge}.log:\n{log}");
    }
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn an_unsorted_grid_or_one_beyond_the_envelope_is_refused_before_any_process_starts() {
    let dir = std::env::temp_dir().join(format!("vtol-e2e-cruise-bad-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string(root().join("sessions/cruise.toml")).unwrap();
    let sessions = root().join("sessions");
    let edit = |from: &str, to: &str| {
        text.replace(from, to)
            .replace("\"../aircraft/lift_cruise.toml\"", &format!("{:?}", root().join("aircraft/lift_cruise.toml")))
            .replace("\"cruise_pilot.toml\"", &format!("{:?}", sessions.join("cruise_pilot.toml")))
    };
    let cases = [
        (edit("airspeeds_m_s = [0, 10, 20, 30, 40]", "airspeeds_m_s = [0, 30, 20]"), "schedule.airspeeds_m_s: 20 m/s after 30 m/s"),
        (edit("airspeeds_m_s = [0, 10, 20, 30, 40]", "airspeeds_m_s = [0, 40, 90]"), "90 m/s is outside the aircraft's envelope"),
    ];
    for (i, (session, needle)) in cases.iter().enumerate() {
        let path = dir.join(format!("bad_{i}.toml"));
        std::fs::write(&path, session).unwrap();
        let o = Command::new(VTOL).arg("run").arg(&path).arg("--output-dir").arg(dir.join(format!("out_{i}"))).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && err.contains(needle), "{err}");
        assert!(!dir.join(format!("out_{i}")).join("logs").join("node.log").exists(), "a process started");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
