//! Chaos: a lockstep session of the default aircraft, recorded, in which a seeded random
//! schedule SIGKILLs the bridges (pilot, fcs, allocation, actuators) while the loop runs;
//! the launcher restarts them (`restart = true`). The node must never crash or restart,
//! the session must end within a bound (completed, or stopped with a reason), the recording
//! must read back whole with our reader (`vtol recording info`) and with the stock Python
//! `mcap` reader, and no process and no iceoryx2 node or service of the session may be left.
//!
//! Starts whole sessions: run under the machine-wide e2e lock (see the README).

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use serde_json::Value;

mod common;
#[path = "../../../tests/support/python.rs"]
mod python;
#[path = "robustness/rng.rs"]
mod rng;
use common::{root, runs_in_session, VTOL};
use rng::Rng;

const BRIDGES: [&str; 4] = ["pilot", "fcs", "allocation", "actuators"];
/// Simulated duration of the session, s.
const DURATION_S: f64 = 60.0;

fn pid_of(out: &Path, name: &str) -> Option<u32> {
    std::fs::read_to_string(out.join("pids").join(name)).ok().and_then(|p| p.trim().parse().ok())
}

fn kill9(pid: u32) -> bool {
    Command::new("kill").args(["-KILL", &pid.to_string()]).stderr(Stdio::null()).status().is_ok_and(|s| s.success())
}

#[test]
fn random_bridge_kills_during_a_lockstep_session_never_crash_the_node_and_the_recording_reads_back() {
    let session = format!("chaos-kill-{}", std::process::id());
    let dir = std::env::temp_dir().join(&session);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    // The default session with enough restarts for the schedule (each bridge is killed at
    // most `KILLS` times) and its own name.
    const KILLS: usize = 8;
    let text = std::fs::read_to_string(root().join("sessions/default.toml")).unwrap();
    let sessions = root().join("sessions").canonicalize().unwrap();
    let text = text
        .replace("\"../aircraft/", &format!("\"{}/../aircraft/", sessions.display()))
        .replace("\"default_pilot.toml\"", &format!("\"{}/default_pilot.toml\"", sessions.display()))
        // Long enough in simulated time for the schedule below on a fast loop (one core
        // runs it at about 14,000 steps/s here: 60 s of it in about 4 s of wall clock, with
        // the restarts' stalls on top).
        .replace("duration_s = 30.0", &format!("duration_s = {DURATION_S:.1}"));
    let text = format!("{text}\n[supervision]\nmax_restarts = {}\n", KILLS + 2);
    let file = dir.join("chaos.toml");
    std::fs::write(&file, text).unwrap();
    let out = dir.join("out");
    let mcap = dir.join("chaos.mcap");
    let mut child = Command::new(VTOL)
        .args(["run", file.to_str().unwrap(), "--session-name", &session, "--output-dir", out.to_str().unwrap(), "--quiet"])
        .arg("--record")
        .arg(&mcap)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start vtol run");
    let launcher = child.id();

    // Every pid the session ever had (restarts included), to check that none is left.
    let mut seen: Vec<(String, u32)> = Vec::new();
    let note = |out: &Path, seen: &mut Vec<(String, u32)>| {
        for n in BRIDGES.iter().chain(&["node", "recorder"]) {
            if let Some(p) = pid_of(out, n) {
                if !seen.contains(&(n.to_string(), p)) {
                    seen.push((n.to_string(), p));
                }
            }
        }
    };
    // Wait until the loop runs: every pid file written, then a moment for the first states.
    let deadline = Instant::now() + Duration::from_secs(90);
    while (pid_of(&out, "node").is_none() || BRIDGES.iter().any(|b| pid_of(&out, b).is_none())) && Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(50));
        if child.try_wait().unwrap().is_some() {
            break;
        }
    }
    note(&out, &mut seen);
    let node_pid = pid_of(&out, "node");
    std::thread::sleep(Duration::from_millis(300));

    // The schedule: a bridge and a pause (0.2 to 1 s) per kill, from a fixed seed.
    let mut rng = Rng(0xC4A0_5EED);
    let mut kills: Vec<(String, u32)> = Vec::new();
    for _ in 0..KILLS {
        let name = BRIDGES[(rng.next() % BRIDGES.len() as u64) as usize];
        let pause = Duration::from_millis(200 + rng.next() % 800);
        std::thread::sleep(pause);
        if child.try_wait().unwrap().is_some() {
            break;
        }
        note(&out, &mut seen);
        if let Some(pid) = pid_of(&out, name).filter(|&p| runs_in_session(p, &session)) {
            if kill9(pid) {
                kills.push((name.to_string(), pid));
            }
        }
    }

    // The session ends by itself: bounded, then stopped (and the test fails).
    let deadline = Instant::now() + Duration::from_secs(240);
    let mut stopped_by_test = false;
    while child.try_wait().unwrap().is_none() {
        note(&out, &mut seen);
        if Instant::now() >= deadline {
            stopped_by_test = true;
            let _ = Command::new("kill").args(["-TERM", &launcher.to_string()]).status();
            std::thread::sleep(Duration::from_secs(8));
            let _ = child.kill();
            for (_, p) in &seen {
                if runs_in_session(*p, &session) {
                    kill9(*p);
                }
            }
            break;
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    note(&out, &mut seen);
    let o = child.wait_with_output().unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout).to_string();
    let stderr = String::from_utf8_lossy(&o.stderr).to_string();
    let say = format!("kills {kills:?}\nstdout:\n{stdout}\nstderr:\n{stderr}");
    assert!(!stopped_by_test, "the session did not end within 240 s of the last kill\n{say}");
    assert!(!kills.is_empty(), "no bridge was killed (the session ended first?)\n{say}");

    // The node: one process from start to end, never crashed.
    assert!(node_pid.is_some(), "the node never started\n{say}");
    assert_eq!(pid_of(&out, "node"), node_pid, "the node was restarted\n{say}");
    assert!(!stdout.lines().any(|l| l.starts_with("node (pid") && l.contains("CRASHED")), "the node crashed\n{say}");
    let node_log = std::fs::read_to_string(out.join("logs/node.log")).unwrap_or_default();
    assert!(!node_log.contains("panicked"), "node.log:\n{node_log}");

    // The end: completed, or a failure that says why.
    let summary: Option<Value> = std::fs::read_to_string(out.join("summary.json")).ok().and_then(|t| serde_json::from_str(&t).ok());
    if o.status.success() {
        let s = summary.as_ref().unwrap_or_else(|| panic!("exit 0 without summary.json\n{say}"));
        assert_eq!(s["completed"], true, "{say}");
        assert!((s["sim_time_s"].as_f64().unwrap() - DURATION_S).abs() < 0.01, "{}\n{say}", s["sim_time_s"]);
        let restarts: u64 = s["restarts"].as_array().unwrap().iter().map(|r| r[1].as_u64().unwrap()).sum();
        // A kill during the last instants may end with the session, before its restart.
        assert!(restarts + 1 >= kills.len() as u64 && restarts <= kills.len() as u64, "restarts {restarts}\n{say}");
        let node = s["processes"].as_array().unwrap().iter().find(|p| p["name"] == "node").cloned().unwrap();
        assert_eq!(node["epochs"], 1, "the node's epoch changed: {node}");
        eprintln!("chaos: {} kills, {restarts} restarts, completed in {:.1} s", kills.len(), s["wall_s"]);
    } else {
        assert!(stderr.contains("error") || stderr.contains("vtol"), "a non-zero exit without a reason\n{say}");
        eprintln!("chaos: {} kills; the session stopped: {}", kills.len(), stderr.trim());
    }

    // The recording, by our reader: complete, every channel there.
    let info = Command::new(VTOL).args(["recording", "info", "--json"]).arg(&mcap).output().unwrap();
    assert!(info.status.success(), "vtol recording info: {}", String::from_utf8_lossy(&info.stderr));
    let ours: Value = serde_json::from_slice(&info.stdout).unwrap();
    assert_eq!(ours["complete"], true, "{ours}");
    let our_count = ours["messages"].as_u64().unwrap();
    assert!(our_count > 20_000, "only {our_count} messages recorded");
    // ... and by the stock Python reader, indexed and linear, with the same count.
    for linear in [false, true] {
        let mut cmd = python::python_with(&["mcap", "mcap_ros2"]);
        cmd.arg(root().join("tests/python/read_recording.py")).arg(&mcap).arg("--compact");
        if linear {
            cmd.arg("--linear");
        }
        let py = cmd.output().expect("the Python reader starts");
        assert!(py.status.success(), "read_recording.py: {}", String::from_utf8_lossy(&py.stderr));
        let py: Value = serde_json::from_slice(&py.stdout).unwrap();
        assert!(py["error"].is_null(), "the stock reader stopped: {}", py["error"]);
        let n: u64 = py["channels"].as_object().unwrap().values().map(|c| c["count"].as_u64().unwrap()).sum();
        assert_eq!(n, our_count, "stock reader (linear {linear}) and ours disagree on the message count");
    }

    // Nothing left: no process, no iceoryx2 node or service of the session.
    let limit = Instant::now() + Duration::from_secs(10);
    while seen.iter().any(|(_, p)| runs_in_session(*p, &session)) && Instant::now() < limit {
        std::thread::sleep(Duration::from_millis(100));
    }
    let left: Vec<_> = seen.iter().filter(|(_, p)| runs_in_session(*p, &session)).cloned().collect();
    for (_, p) in &left {
        kill9(*p);
    }
    assert!(left.is_empty(), "processes left behind: {left:?}\n{say}");
    assert!(seen.len() >= 6 + kills.len() - 1, "pids seen {seen:?}, kills {kills:?}");
    vtol_bus::cleanup_dead_iceoryx2_nodes();
    let prefix = format!("vtol/{session}/");
    let nodes = vtol_bus::iceoryx2_nodes_with_prefix(&prefix);
    assert!(nodes.is_empty(), "iceoryx2 nodes left: {nodes:?}");
    let services = vtol_bus::iceoryx2_services_with_prefix(&prefix);
    assert!(services.is_empty(), "iceoryx2 services left: {services:?}");
    let _ = std::fs::remove_dir_all(&dir);
}
