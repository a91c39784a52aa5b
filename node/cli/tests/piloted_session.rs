//! A person at the controls of a session (docs/sessions.md, "Piloting from the keyboard or a
//! game controller"): `vtol run` with the keyboard pilot under a pseudo-terminal, keys typed
//! and the aircraft answering, Esc ending the session; keyboard input with lockstep pacing
//! refused when the session is read; the session plot's effector panel and failure marker.
//!
//! Sessions here start processes: run them under `flock /tmp/vtol-e2e.lock`. They run one
//! at a time (a mutex): each pins its processes to one core.

mod common;

#[path = "../../../tests/support/python.rs"]
mod python;

use std::path::Path;
use std::sync::Mutex;
use std::time::{Duration, Instant};

use common::{root, runs, Scratch, VTOL};
use serde_json::Value;

static ONE_AT_A_TIME: Mutex<()> = Mutex::new(());

/// The default session (its aircraft, laws and processes) with `edits` (key, value) applied
/// to its top-level and `[pilot]` keys, written into `dir`.
fn session_file(dir: &Scratch, file: &str, name: &str, edits: &[(&str, &str)]) -> std::path::PathBuf {
    let stock = std::fs::read_to_string(root().join("sessions/default.toml")).unwrap();
    let mut text = stock.replace("\"../aircraft/", &format!("\"{}/aircraft/", root().display()));
    text = text.replace("name = \"default\"", &format!("name = \"{name}\""));
    text =
        text.replace("script = \"default_pilot.toml\"", &format!("script = \"{}\"", root().join("sessions/default_pilot.toml").display()));
    for (key, value) in edits {
        let line = text.lines().find(|l| l.starts_with(&format!("{key} = "))).unwrap_or_else(|| panic!("no {key} in the session"));
        text = text.replacen(line, &format!("{key} = {value}"), 1);
    }
    dir.write(file, &text)
}

/// The pids the launcher wrote for the session in `out` whose process still runs (and
/// still names `out` on its command line: a reused pid is not one of them).
fn still_running(out: &Path) -> Vec<String> {
    let mut alive = Vec::new();
    for f in std::fs::read_dir(out.join("pids")).into_iter().flatten().flatten() {
        let pid = std::fs::read_to_string(f.path()).unwrap_or_default().trim().to_string();
        let ours =
            std::fs::read(format!("/proc/{pid}/cmdline")).is_ok_and(|c| String::from_utf8_lossy(&c).contains(&*out.to_string_lossy()));
        if runs(&pid) && ours {
            alive.push(format!("{} (pid {pid})", f.file_name().to_string_lossy()));
        }
    }
    alive
}

fn axis<'a>(summary: &'a Value, name: &str) -> &'a Value {
    summary["axis_stats"]
        .as_array()
        .and_then(|a| a.iter().find(|s| s["axis"] == name))
        .unwrap_or_else(|| panic!("no {name} statistics: {summary}"))
}

#[test]
fn the_keyboard_pilot_flies_a_realtime_session_from_a_pseudo_terminal() {
    let _guard = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = Scratch::new("keyboard-pilot");
    let name = format!("kbd-{}", std::process::id());
    let session = session_file(
        &dir,
        "keyboard.toml",
        &name,
        &[("duration_s", "6.0"), ("pacing", "\"realtime\""), ("base_port", "7760"), ("input", "\"keyboard\"")],
    );
    let out = dir.path("out");
    let driver = root().join("tests/python/keyboard_pilot.py");
    let started = Instant::now();
    let o = python::python_with(&[])
        .arg(&driver)
        .args([VTOL, session.to_str().unwrap(), out.to_str().unwrap(), &name])
        .output()
        .expect("run the pty driver");
    let report: Value =
        serde_json::from_slice(&o.stdout).unwrap_or_else(|e| panic!("the driver printed no report ({e}):\n{}", common::output_text(&o)));
    let console = report["output"].as_str().unwrap_or_default();
    let what = format!("console:\n{console}\ndriver: {}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(report["ready"], true, "the key map or the start never showed\n{what}");
    assert!(console.contains("keyboard pilot keys: W/S or Up/Down pitch"), "no key map\n{what}");
    // Printed while the pilot holds the terminal in raw mode: output processing is kept, a
    // line still ends at the left margin (the terminal turns "\n" into "\r\n").
    assert!(console.contains("all processes connected\r\n"), "{what}");
    assert_eq!(report["timed_out"], false, "{what}");
    assert_eq!(report["returncode"], 0, "{what}");
    // Raw mode undone: the terminal is line-buffered and echoes again.
    assert_eq!((report["icanon"].as_bool(), report["echo"].as_bool()), (Some(true), Some(true)), "{what}");
    assert!(!console.contains("Exited {"), "{what}");
    let text = std::fs::read_to_string(out.join("summary.json")).expect("summary.json");
    let s: Value = serde_json::from_str(&text).unwrap();
    assert_eq!((s["pilot"].as_str(), s["completed"].as_bool()), (Some("keyboard"), Some(true)), "{what}");
    // W held for a second: the stick pushed (ACAH: a nose-down pitch attitude demand) and
    // the aircraft pitched nose down; the other axes were left alone.
    let pitch = axis(&s, "pitch");
    assert!(pitch["command_range"][0].as_f64().unwrap() < -5.0, "pitch demand {pitch}");
    assert!(pitch["response_range"][0].as_f64().unwrap() < -3.0, "pitch attitude {pitch}");
    assert!(pitch["commands"].as_u64().unwrap() > 10, "{pitch}");
    let roll = axis(&s, "roll");
    assert_eq!(roll["command_range"], serde_json::json!([0.0, 0.0]), "{roll}");
    // A figure per axis, not a row per input change.
    assert_eq!(s["tracking"], serde_json::json!([]));
    assert!(text.len() < 64 * 1024, "summary.json of {} bytes", text.len());
    assert!(console.contains("tracking per axis"), "{what}");
    let left = still_running(&out);
    assert!(left.is_empty(), "still running after the session: {left:?}");
    eprintln!("keyboard session in {:.1} s", started.elapsed().as_secs_f64());
}

#[test]
fn escape_at_the_keyboard_ends_the_session_and_leaves_the_terminal_usable() {
    let _guard = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = Scratch::new("keyboard-quit");
    let name = format!("kbdq-{}", std::process::id());
    let session =
        session_file(&dir, "keyboard.toml", &name, &[("duration_s", "8.0"), ("pacing", "\"realtime\""), ("input", "\"keyboard\"")]);
    let out = dir.path("out");
    let driver = root().join("tests/python/keyboard_pilot.py");
    let o = python::python_with(&[])
        .arg(&driver)
        .args([VTOL, session.to_str().unwrap(), out.to_str().unwrap(), &name, "esc"])
        .output()
        .expect("run the pty driver");
    let report: Value =
        serde_json::from_slice(&o.stdout).unwrap_or_else(|e| panic!("the driver printed no report ({e}):\n{}", common::output_text(&o)));
    let console = report["output"].as_str().unwrap_or_default();
    assert_eq!((report["ready"].as_bool(), report["timed_out"].as_bool()), (Some(true), Some(false)), "{console}");
    assert!(console.contains("the pilot quit at the keyboard"), "{console}");
    assert!(!console.contains("restarted pilot"), "a pilot that quit is not restarted:\n{console}");
    // Not completed: the session did not run its 8 s.
    assert_eq!(report["returncode"], 1, "{console}");
    assert_eq!((report["icanon"].as_bool(), report["echo"].as_bool()), (Some(true), Some(true)), "{console}");
    let left = still_running(&out);
    assert!(left.is_empty(), "still running after the session: {left:?}");
}

#[test]
fn keyboard_input_with_lockstep_pacing_is_refused_before_anything_starts() {
    let dir = Scratch::new("keyboard-lockstep");
    let session = session_file(&dir, "lockstep.toml", "kbd-lockstep", &[("input", "\"keyboard\"")]);
    let started = Instant::now();
    let r = common::vtol(&["run", session.to_str().unwrap(), "--output-dir", dir.path("out").to_str().unwrap()]).failed();
    assert!(started.elapsed() < Duration::from_secs(10), "refused only after {:?}", started.elapsed());
    let all = r.all();
    assert!(
        all.contains("lockstep.toml:14: pacing = \"lockstep\" cannot be flown with pilot.input = \"keyboard\""),
        "the message names the file, line and key:\n{all}"
    );
    assert!(all.contains("set pacing = \"realtime\""), "the message says the fix:\n{all}");
    assert!(!all.contains("started ") && !all.contains("restarted") && !all.contains("Exited {"), "{all}");
    // A realtime file run with --pacing lockstep is held to the same rule.
    let realtime = session_file(&dir, "realtime.toml", "kbd-override", &[("input", "\"keyboard\""), ("pacing", "\"realtime\"")]);
    let r = common::vtol(&["run", realtime.to_str().unwrap(), "--pacing", "lockstep", "--output-dir", dir.path("out2").to_str().unwrap()])
        .failed();
    assert!(r.all().contains("cannot be flown with pilot.input = \"keyboard\""), "{}", r.all());
}

#[test]
fn the_rotor_failure_plot_has_the_effector_panel_and_the_failure_marker() {
    let _guard = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = Scratch::new("failure-plot");
    let out = dir.path("out");
    let session = root().join("sessions/rotor_failure.toml");
    let name = format!("plot-{}", std::process::id());
    let r = common::vtol(&[
        "run",
        session.to_str().unwrap(),
        "--duration",
        "7",
        "--session-name",
        &name,
        "--output-dir",
        out.to_str().unwrap(),
        "--quiet",
    ])
    .ok();
    let s: Value = serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert!(s["png"].as_str().is_some_and(|p| Path::new(p).is_file()), "no PNG\n{}", r.all());
    let panels: Vec<&str> = s["plot"]["panels"].as_array().expect("plot panels").iter().filter_map(Value::as_str).collect();
    // Titles and units per law: under TRC pitch and roll are ground speeds in m/s.
    assert_eq!(panels[0], "pitch: forward ground speed (TRC), m/s", "{panels:?}");
    assert_eq!(panels[1], "roll: lateral ground speed (TRC), m/s", "{panels:?}");
    let saturated = s["saturated_steps"].as_u64().unwrap();
    assert!(saturated > 0, "the redistribution after the failure saturates some rotor");
    assert_eq!(panels.last().copied(), Some(format!("effector demands, fraction of range: {saturated} saturated steps (shaded)").as_str()));
    assert_eq!(s["plot"]["markers"], serde_json::json!(["lift_3 failed at 5.00 s"]), "{}", s["plot"]);
}
