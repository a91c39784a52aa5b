//! The default ESSENCE session on the linear-model plant (`[node] plant = "linear"`,
//! `vtol_node::linear`), beside the same session on the nonlinear plant: every bridge runs
//! unchanged on the linear node's states, the session runs to its end and its tracking
//! summary passes; the difference between the two plants is printed and bounded.
//!
//! It starts processes: run it under `flock /tmp/vtol-e2e.lock`.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Duration;

use common::{root, wait_bounded, Scratch, VTOL};
use serde_json::Value;

/// The default session with `node_lines` added to its `[node]` table, written beside a copy
/// of its pilot script in `dir`, the aircraft by its absolute path.
fn session_copy(dir: &Path, name: &str, node_lines: &str) -> PathBuf {
    let sessions = root().join("sessions");
    let text = std::fs::read_to_string(sessions.join("default.toml")).unwrap();
    let aircraft = root().join("aircraft/lift_cruise.toml");
    let text = text
        .replace("aircraft = \"../aircraft/lift_cruise.toml\"", &format!("aircraft = {:?}", aircraft.display().to_string()))
        .replace("[node]\n", &format!("[node]\n{node_lines}"));
    assert!(text.contains(node_lines), "the default session has a [node] table");
    std::fs::copy(sessions.join("default_pilot.toml"), dir.join("default_pilot.toml")).unwrap();
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    path
}

/// `vtol run` of `session` (bounded: [`wait_bounded`]) with `extra`
/// arguments, its summary.
fn run(session: &Path, name: &str, out: &Path, extra: &[String], limit: Duration) -> (Value, String) {
    let mut args = vec![
        "run".to_string(),
        session.display().to_string(),
        "--session-name".into(),
        format!("linplant-{}-{name}", std::process::id()),
        "--output-dir".into(),
        out.display().to_string(),
        "--base-port".into(),
        "7960".into(),
        "--quiet".into(),
    ];
    args.extend(extra.iter().cloned());
    let child = Command::new(VTOL).args(&args).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().expect("start vtol run");
    let (ok, stdout, stderr) = wait_bounded(child, limit, out);
    let log = format!("stdout:\n{stdout}\nstderr:\n{stderr}");
    assert!(ok, "{name}: {log}");
    let text = std::fs::read_to_string(out.join("summary.json")).unwrap_or_else(|e| panic!("{name}: no summary ({e})\n{log}"));
    (serde_json::from_str(&text).unwrap(), log)
}

#[test]
fn default_session_on_the_linear_plant_runs_to_its_end_and_tracks_like_the_nonlinear_one() {
    let dir = Scratch::new("linear-session");
    let limit = Duration::from_secs(300);
    let linear = session_copy(&dir.0, "linear", "plant = \"linear\"\nlinear_airspeeds_m_s = [0.0, 5.0, 10.0]\n");
    let nonlinear = session_copy(&dir.0, "nonlinear", "");
    let recording = dir.0.join("linear.mcap");
    let record = ["--record".to_string(), recording.display().to_string()];
    let (lin, log) = run(&linear, "linear", &dir.0.join("out-linear"), &record, limit);
    let (nl, _) = run(&nonlinear, "nonlinear", &dir.0.join("out-nonlinear"), &[], limit);
    assert_eq!(lin["completed"], true, "{log}");
    let (tl, tn) = (lin["tracking"].as_array().expect("tracking"), nl["tracking"].as_array().expect("tracking"));
    assert_eq!(tl.len(), tn.len());
    for (a, b) in tl.iter().zip(tn) {
        let (ea, eb) = (a["steady_state_error"].as_f64().unwrap(), b["steady_state_error"].as_f64().unwrap());
        eprintln!(
            "{} {}: linear steady-state error {ea:.4}, settled after {} s; nonlinear {eb:.4}, settled after {} s (band {})",
            a["axis"], a["command"], a["settled_after_s"], b["settled_after_s"], a["band"]
        );
        assert_eq!(a["pass"], true, "linear plant: command not tracked: {a}\n{log}");
    }
    // Both drift some 200 m over the session (the pitch and roll commands, then the turn):
    // the linear plant ends within 5 % of that distance of the nonlinear one (measured:
    // 4.6 m apart, 2.3 %); the tracking differs most on the vertical axis through the bank
    // and the turn (the VRC's largest error 0.19 m/s against 0.12, within its 0.2 m/s band).
    let (pl, pn) = (&lin["last_position_ned"], &nl["last_position_ned"]);
    let at = |p: &Value, i: usize| p[i].as_f64().unwrap();
    let gap: f64 = (0..3).map(|i| (at(pl, i) - at(pn, i)).powi(2)).sum::<f64>().sqrt();
    let flown = at(pn, 0).hypot(at(pn, 1));
    eprintln!("last position: linear {pl}, nonlinear {pn}: {gap:.3} m apart after {flown:.1} m");
    assert!(gap < 0.05 * flown, "the plants end {gap} m apart after {flown} m");
    // The recording re-simulates bit for bit: the re-simulation steps the plant the recorded
    // session file names.
    let o = Command::new(VTOL).args(["resim", &recording.display().to_string()]).output().expect("vtol resim");
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success() && text.contains("bit-identical: yes"), "{text}\n{}", String::from_utf8_lossy(&o.stderr));
}
