//! An FCS outside the project on the bus: `sessions/outside_fcs.toml` leaves the fcs's place
//! empty (`[processes.fcs] external = true`), and the Python example
//! `examples/python/outside_fcs.py` (eclipse-zenoh and pycdr2 only, no project code) takes it.
//! And the waits that must never be silent: the session's processes say they wait for the
//! outside fcs (Health `Waiting`, the console), a lockstep node without a controller says
//! what it waits for.
//!
//! The session runs end to end with processes: under `flock /tmp/vtol-e2e.lock` when run
//! beside other end-to-end tests (tests/run runs them one file at a time).

mod common;
#[path = "../../../tests/support/python.rs"]
mod python;

use std::io::Read;
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use common::{root, VTOL};
use serde_json::Value;

/// The zenoh ports of the test session (node 7880, pilot 7881, the outside fcs 7882,
/// allocation 7883, actuators 7884, the launcher's monitor 7885): apart from the other tests'.
const BASE_PORT: u16 = 7880;

/// Collects what a child writes on one stream, as it comes (a test reads it while the child
/// runs).
fn collect(mut stream: impl Read + Send + 'static) -> Arc<Mutex<String>> {
    let text = Arc::new(Mutex::new(String::new()));
    let t = text.clone();
    std::thread::spawn(move || {
        let mut buf = [0u8; 4096];
        while let Ok(n) = stream.read(&mut buf) {
            if n == 0 {
                break;
            }
            t.lock().unwrap().push_str(&String::from_utf8_lossy(&buf[..n]));
        }
    });
    text
}

/// A child process that is stopped by its id when the test ends, however it ends: SIGTERM
/// (a `vtol run` then stops what it started), SIGKILL after `grace`, and then every
/// process of the session by its pid file.
struct Guard {
    child: Child,
    name: &'static str,
    grace: Duration,
    pids: Option<PathBuf>,
}

impl Guard {
    /// Waits at most `limit` for the child to exit; its exit status, or None.
    fn wait(&mut self, limit: Duration) -> Option<std::process::ExitStatus> {
        let deadline = Instant::now() + limit;
        while Instant::now() < deadline {
            if let Some(s) = self.child.try_wait().expect("child status") {
                return Some(s);
            }
            std::thread::sleep(Duration::from_millis(50));
        }
        None
    }
}

impl Drop for Guard {
    fn drop(&mut self) {
        if self.child.try_wait().ok().flatten().is_none() {
            eprintln!("test: stopping {} (pid {})", self.name, self.child.id());
            let _ = Command::new("kill").args(["-TERM", &self.child.id().to_string()]).status();
            if self.wait(self.grace).is_none() {
                let _ = self.child.kill();
                let _ = self.child.wait();
            }
        }
        for pid in self.pids.iter().flat_map(|d| std::fs::read_dir(d).into_iter().flatten().flatten()) {
            if let Ok(p) = std::fs::read_to_string(pid.path()) {
                if common::runs(p.trim()) {
                    let _ = Command::new("kill").args(["-KILL", p.trim()]).status();
                }
            }
        }
    }
}

fn out_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("vtol-outside-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// The Python outside FCS flies the default session's hover and its first commands within
/// their bands. `vtol run sessions/outside_fcs.toml` (21 s of the default pilot script: pitch
/// −5°, roll +10°, yaw rate +15°/s, climb +1 m/s, 5 s each, and the returns to zero;
/// lockstep over zenoh, credentials on) waits
/// for the fcs, and says so; then the example connects, signs its demands with the fcs's key
/// and flies. The bands are the session's own (docs/sessions.md, "The summary"): every
/// command settled within 3 s in attitude ±1°, yaw rate ±2°/s and climb rate ±0.2 m/s (what
/// the project's FCS is held to in the default session), and the height 5 ± 1 m above the
/// start at the end: 5 s at +1 m/s (a lost height hold would drift
/// further while the aircraft pitches, rolls and yaws on the shared lift rotors).
#[test]
fn the_python_outside_fcs_flies_the_default_session_within_its_bands() {
    let mut python = python::python_with(&["zenoh", "pycdr2"]);
    let root = root();
    let out = out_dir("session");
    let name = format!("e2e-outside-{}", std::process::id());
    let session = root.join("sessions/outside_fcs.toml");
    let port = BASE_PORT.to_string();
    let out_s = out.display().to_string();
    let mut run = Command::new(VTOL)
        .args(["run", session.to_str().unwrap(), "--session-name", &name, "--base-port", &port, "--duration", "21"])
        .args(["--output-dir", &out_s])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start vtol run");
    let run_out = collect(run.stdout.take().unwrap());
    let run_err = collect(run.stderr.take().unwrap());
    let mut run = Guard { child: run, name: "vtol run", grace: Duration::from_secs(10), pids: Some(out.join("pids")) };
    let console = || format!("{}{}", run_out.lock().unwrap(), run_err.lock().unwrap());

    // Before the outside fcs: the launcher says what it expects, and that the loop waits.
    let topic = format!("vtol/{name}/control/demand");
    let waiting = format!("vtol run: waiting for an outside fcs on topic {topic}");
    let deadline = Instant::now() + Duration::from_secs(90);
    while Instant::now() < deadline && !console().contains(&waiting) {
        std::thread::sleep(Duration::from_millis(200));
    }
    let text = console();
    assert!(text.contains(&waiting), "no waiting line on the console:\n{text}");
    assert!(text.contains("the fcs is an outside process (external = true)"), "{text}");
    assert!(text.contains(&format!("listen on tcp/127.0.0.1:{}", BASE_PORT + 2)), "{text}");
    // And each waiting process says it in its log (the node 2 s after its start).
    let node_line = format!("node: waiting for vtol/{name}/effector/command of step 0 (lockstep: each step waits for the command answering its state); no message on it yet; the loop is waiting for an outside fcs on topic {topic}");
    let alloc_line = format!("allocation: waiting for {topic} (no step yet); the loop is waiting for an outside fcs on topic {topic}");
    for (log, line) in [("node", &node_line), ("allocation", &alloc_line)] {
        let path = out.join("logs").join(format!("{log}.log"));
        let read = || std::fs::read_to_string(&path).unwrap_or_default();
        let deadline = Instant::now() + Duration::from_secs(30);
        while Instant::now() < deadline && !read().contains(line.as_str()) {
            std::thread::sleep(Duration::from_millis(200));
        }
        assert!(read().contains(line.as_str()), "the {log}'s log does not say what it waits for:\n{}", read());
    }

    // The outside fcs, with the test's interpreter: no project code on its path.
    let example = root.join("examples/python/outside_fcs.py");
    let fcs = python
        .arg(&example)
        .args(["--session", &name, "--run-dir", &out_s, "--base-port", &port])
        .current_dir(std::env::temp_dir())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start the Python outside fcs");
    let mut fcs = Guard { child: fcs, name: "outside_fcs.py", grace: Duration::from_secs(3), pids: None };
    let fcs_out = collect(fcs.child.stdout.take().unwrap());
    let fcs_err = collect(fcs.child.stderr.take().unwrap());
    let fcs_text = || format!("{}{}", fcs_out.lock().unwrap(), fcs_err.lock().unwrap());

    let status = run.wait(Duration::from_secs(300));
    let text = console();
    assert!(status.is_some(), "vtol run did not end within 300 s:\n{text}\noutside fcs:\n{}", fcs_text());
    // The example ends by itself once the states stop (5 s).
    let fcs_status = fcs.wait(Duration::from_secs(30));
    let fcs_log = fcs_text();
    assert!(fcs_status.is_some_and(|s| s.success()), "the outside fcs did not end well:\n{fcs_log}");
    assert!(fcs_log.contains("refused 0 messages"), "{fcs_log}");
    assert!(text.contains("vtol run: the outside fcs is heard: the loop runs"), "{text}");

    let summary: Value = serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).expect("summary.json")).unwrap();
    assert!(status.unwrap().success(), "vtol run failed:\n{text}\noutside fcs:\n{fcs_log}");
    assert_eq!(summary["completed"], true, "{text}");
    assert_eq!(summary["ok"], true, "{}", summary["reasons"]);
    assert_eq!(summary["rejected_total"], 0, "every demand of the outside fcs authenticated and accepted");
    let tracking = summary["tracking"].as_array().expect("tracking rows");
    let commanded = tracking.iter().filter(|t| t["command"].as_f64().unwrap().abs() > 1e-9).count();
    assert!(commanded >= 4, "pitch, roll, yaw-rate and climb commands: {tracking:?}");
    for t in tracking {
        assert_eq!(t["pass"], true, "not within its band: {t}\n{text}");
        // The steady-state error of every stretch long enough to settle (3 s; the session's
        // last, zero-length stretch has none).
        if t["to_s"].as_f64().unwrap() - t["from_s"].as_f64().unwrap() >= 3.0 {
            assert!(t["steady_state_error"].as_f64().unwrap().abs() <= t["band"].as_f64().unwrap(), "{t}");
        }
    }
    let z = |key: &str| summary[key][2].as_f64().unwrap();
    let climbed = z("first_position_ned") - z("last_position_ned");
    assert!((climbed - 5.0).abs() < 1.0, "the height did not follow the VRC commands (+5 m expected): climbed {climbed} m");
    // Health said Waiting while the fcs was missing, Running after.
    for p in ["node", "allocation"] {
        let seen = summary["processes"].as_array().and_then(|ps| ps.iter().find(|x| x["name"] == p)).map(|x| x["states_seen"].to_string());
        let seen = seen.unwrap_or_default();
        assert!(seen.contains("Waiting") && seen.contains("Running"), "{p}: states seen {seen}");
    }
    drop(fcs);
    drop(run);
    let _ = std::fs::remove_dir_all(&out);
}

/// A lockstep node with no controller says what it waits for, on its standard error and
/// in its Health, instead of waiting silently until it is stopped.
#[test]
fn a_lockstep_node_without_a_controller_says_what_it_waits_for() {
    let name = format!("e2e-node-wait-{}", std::process::id());
    let aircraft = common::aircraft("quadrotor.toml");
    let out = Command::new(VTOL)
        .args(["node", "--aircraft", &aircraft, "--session-name", &name, "--transport", "inprocess", "--pacing", "lockstep"])
        .args(["--open-bus", "--max-wall", "3"])
        .current_dir(std::env::temp_dir())
        .output()
        .expect("run vtol node");
    let err = String::from_utf8_lossy(&out.stderr);
    let line = format!("node: waiting for vtol/{name}/effector/command of step 0 (lockstep: each step waits for the command answering its state); no message on it yet; is a controller (fcs, allocation, actuators) running on this session?");
    assert!(err.contains(&line), "stderr:\n{err}");
}

/// A session whose outside fcs never comes ends at its wall-clock limit, and its summary
/// says what the loop waited for instead of only "stopped after 0 steps".
#[test]
fn a_session_whose_outside_fcs_never_comes_says_what_it_waited_for() {
    let root = root();
    let out = out_dir("never");
    std::fs::create_dir_all(&out).unwrap();
    let text = std::fs::read_to_string(root.join("sessions/outside_fcs.toml")).unwrap();
    let sessions = root.join("sessions").display().to_string();
    let text = text
        .replace("\"../aircraft/", &format!("\"{sessions}/../aircraft/"))
        .replace("\"default_pilot.toml\"", &format!("\"{sessions}/default_pilot.toml\""))
        .replace("max_wall_s = 600.0", "max_wall_s = 6.0");
    let file = out.join("never.toml");
    std::fs::write(&file, text).unwrap();
    let name = format!("e2e-outside-never-{}", std::process::id());
    let port = (BASE_PORT + 10).to_string();
    let run = Command::new(VTOL)
        .args(["run", file.to_str().unwrap(), "--session-name", &name, "--base-port", &port, "--quiet"])
        .args(["--output-dir", out.to_str().unwrap()])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start vtol run");
    let mut run = Guard { child: run, name: "vtol run", grace: Duration::from_secs(10), pids: Some(out.join("pids")) };
    let status = run.wait(Duration::from_secs(120));
    assert!(status.is_some_and(|s| !s.success()), "vtol run should fail at its wall-clock limit: {status:?}");
    let summary: Value = serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).expect("summary.json")).unwrap();
    let reason = summary["reasons"][0].as_str().unwrap_or_default().to_string();
    let want =
        format!("after 0 of 30000 steps; actuators, allocation, node waiting for an outside fcs on topic vtol/{name}/control/demand");
    assert!(reason.contains("did not run to its end") && reason.contains(&want), "{reason}");
    drop(run);
    let _ = std::fs::remove_dir_all(&out);
}
