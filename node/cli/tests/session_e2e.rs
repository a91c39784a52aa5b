//! End-to-end ESSENCE sessions (the paper's section 8): `vtol run` starts the node and every bridge as
//! separate processes on a real bus; the checks read the `summary.json` it writes.
//!
//! Sessions of this file run one at a time (a mutex): they pin their processes to one core
//! and a realtime session must not share it with a lockstep one.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use common::{root, runs, wait_bounded, VTOL};
use serde_json::Value;

static ONE_AT_A_TIME: Mutex<()> = Mutex::new(());

fn out_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("vtol-e2e-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

struct Run {
    ok: bool,
    stdout: String,
    stderr: String,
    summary: Option<Value>,
    out: PathBuf,
}

fn spawn_session(session: &str, name: &str, extra: &[&str]) -> (Child, PathBuf) {
    let out = out_dir(name);
    let mut args = vec!["run".to_string(), root().join(session).display().to_string()];
    args.extend(["--session-name".into(), format!("e2e-{}-{name}", std::process::id())]);
    args.extend(["--output-dir".into(), out.display().to_string(), "--quiet".into()]);
    args.extend(extra.iter().map(|s| s.to_string()));
    let child = Command::new(VTOL).args(&args).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().expect("start vtol run");
    (child, out)
}

fn run_session(session: &str, name: &str, extra: &[&str], limit: Duration) -> Run {
    let (child, out) = spawn_session(session, name, extra);
    let (ok, stdout, stderr) = wait_bounded(child, limit, &out);
    let summary = std::fs::read_to_string(out.join("summary.json")).ok().and_then(|t| serde_json::from_str(&t).ok());
    Run { ok, stdout, stderr, summary, out }
}

fn describe(r: &Run) -> String {
    format!("stdout:\n{}\nstderr:\n{}", r.stdout, r.stderr)
}

/// Every command of the default session settles in its band within 3 s and stays there.
fn check_default_tracking(s: &Value, r: &Run) {
    assert_eq!(s["completed"], true, "{}", describe(r));
    let tracking = s["tracking"].as_array().expect("tracking");
    // pitch −5°, roll +10°, yaw rate 15°/s, climb ±1 m/s, and the returns to zero.
    let commanded = tracking.iter().filter(|t| t["command"].as_f64().unwrap().abs() > 1e-9).count();
    assert!(commanded >= 5, "{}", serde_json::to_string_pretty(tracking).unwrap());
    for t in tracking {
        assert_eq!(t["pass"], true, "command not tracked: {t}\n{}", describe(r));
        // Steady-state error inside the band (what the issue asks to be reported).
        assert!(t["steady_state_error"].as_f64().unwrap().abs() <= t["band"].as_f64().unwrap(), "{t}");
    }
    assert!(s["png"].as_str().is_some_and(|p| Path::new(p).is_file()), "no PNG");
}

fn lockstep_twice(transport: &str, base_port: &str) {
    let _guard = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let limit = Duration::from_secs(240);
    let a = run_session("sessions/default.toml", &format!("{transport}-a"), &["--transport", transport, "--base-port", base_port], limit);
    let sa = a.summary.as_ref().unwrap_or_else(|| panic!("no summary\n{}", describe(&a)));
    assert!(a.ok, "{}", describe(&a));
    check_default_tracking(sa, &a);
    assert_eq!(sa["transport"], transport);
    assert_eq!(sa["states_received"].as_u64().unwrap(), sa["steps_expected"].as_u64().unwrap() + 1);
    let b = run_session("sessions/default.toml", &format!("{transport}-b"), &["--transport", transport, "--base-port", base_port], limit);
    let sb = b.summary.as_ref().unwrap_or_else(|| panic!("no summary\n{}", describe(&b)));
    assert!(b.ok, "{}", describe(&b));
    assert_eq!(sa["state_stream_hash"], sb["state_stream_hash"], "the two lockstep runs differ");
    assert_eq!(sa["last_position_ned"], sb["last_position_ned"]);
    for r in [&a, &b] {
        let _ = std::fs::remove_dir_all(&r.out);
    }
}

#[test]
fn default_session_lockstep_over_iceoryx2_tracks_every_command_and_is_bit_identical() {
    lockstep_twice("iceoryx2", "7600");
}

#[test]
fn default_session_lockstep_over_zenoh_tracks_every_command_and_is_bit_identical() {
    lockstep_twice("zenoh", "7700");
}

#[test]
fn default_session_in_realtime_at_1_khz_completes_and_reports_lateness() {
    let _guard = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let r = run_session("sessions/default.toml", "realtime", &["--pacing", "realtime"], Duration::from_secs(120));
    let s = r.summary.as_ref().unwrap_or_else(|| panic!("no summary\n{}", describe(&r)));
    assert!(r.ok, "{}", describe(&r));
    assert_eq!(s["completed"], true);
    assert_eq!(s["pacing"], "realtime");
    // At realtime pacing the factor is 1 up to the stalls the node counts.
    let rtf = s["realtime_factor"].as_f64().unwrap();
    assert!(rtf > 0.8 && rtf < 1.05, "real-time factor {rtf}");
    assert!(s["deadline_misses"].is_u64() && s["lateness_max_s"].is_f64());
    assert!(r.stdout.contains("deadline misses"), "{}", describe(&r));
    let _ = std::fs::remove_dir_all(&r.out);
}

#[test]
fn rotor_failure_under_trc_stays_within_two_metres() {
    let _guard = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let r = run_session("sessions/rotor_failure.toml", "failure", &[], Duration::from_secs(240));
    let s = r.summary.as_ref().unwrap_or_else(|| panic!("no summary\n{}", describe(&r)));
    assert!(r.ok, "{}", describe(&r));
    let f = &s["failures"][0];
    assert_eq!(f["effector"], "lift_3", "{}", describe(&r));
    assert!((f["at_s"].as_f64().unwrap() - 5.0).abs() < 0.01, "{f}");
    assert_eq!(f["window_s"], 10.0);
    let h = f["max_horizontal_m"].as_f64().unwrap();
    let d = f["max_distance_m"].as_f64().unwrap();
    assert!(d < 2.0 && h <= d, "{f}");
    assert!(r.stdout.contains("failure of lift_3"), "{}", describe(&r));
    // The failure is the actuators bridge's to apply: nobody refuses it (the node leaves it
    // to the bridge instead of counting it invalid).
    assert_eq!(s["rejected_total"], 0, "{}", describe(&r));
    let _ = std::fs::remove_dir_all(&r.out);
}

#[test]
fn killed_allocation_triggers_the_node_failsafe_and_the_restart_resumes_the_loop() {
    let _guard = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let (child, out) = spawn_session("sessions/default.toml", "kill", &["--duration", "120"]);
    // Kill the allocation once the loop runs: its pid file appears at start, and the node's
    // first states follow within seconds.
    let pid_file = out.join("pids/allocation");
    let deadline = Instant::now() + Duration::from_secs(60);
    while !pid_file.is_file() && Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(50));
    }
    std::thread::sleep(Duration::from_secs(4));
    let pid: i32 = std::fs::read_to_string(&pid_file).expect("allocation pid").trim().parse().unwrap();
    let killed = Command::new("kill").args(["-9", &pid.to_string()]).status().unwrap();
    assert!(killed.success());
    let (ok, stdout, stderr) = wait_bounded(child, Duration::from_secs(300), &out);
    let r = Run { ok, stdout, stderr, summary: None, out: out.clone() };
    let s: Value = serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).expect("summary")).unwrap();
    assert!(r.ok, "{}", describe(&r));
    assert_eq!(s["completed"], true, "{}", describe(&r));
    assert!(r.stdout.contains("allocation") && r.stdout.contains("signal 9"), "{}", describe(&r));
    let restarts = s["restarts"].as_array().unwrap();
    assert!(restarts.iter().any(|x| x[0] == "allocation" && x[1].as_u64().unwrap() >= 1), "{restarts:?}");
    let procs = s["processes"].as_array().unwrap();
    let node = procs.iter().find(|p| p["name"] == "node").unwrap();
    assert!(node["states_seen"].as_array().unwrap().iter().any(|x| x == "Failsafe"), "{node}");
    assert!(!node["failsafes_seen"].as_array().unwrap().is_empty(), "{node}");
    let alloc = procs.iter().find(|p| p["name"] == "allocation").unwrap();
    assert!(alloc["epochs"].as_u64().unwrap() >= 2, "{alloc}");
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn malformed_session_or_pilot_file_fails_before_any_process_starts() {
    let dir = out_dir("malformed");
    std::fs::create_dir_all(&dir).unwrap();
    let aircraft = root().join("aircraft/lift_cruise.toml");
    let good_pilot = dir.join("pilot.toml");
    std::fs::write(&good_pilot, "units = \"command\"\n").unwrap();
    let cases = [
        ("bad_key.toml", format!("name = \"m\"\naircraft = {aircraft:?}\nduration_s = 1.0\nbogus = 3\n[pilot]\nscript = \"pilot.toml\"\n"), "bad_key.toml:4:"),
        ("bad_law.toml", format!("name = \"m\"\naircraft = {aircraft:?}\nduration_s = 1.0\n[pilot]\nscript = \"pilot.toml\"\n[fcs.laws]\npitch = \"rchh\"\nroll = \"acah\"\nyaw = \"rchh\"\nvertical = \"vrc\"\n"), "bad_law.toml:7:"),
        ("bad_pilot.toml", format!("name = \"m\"\naircraft = {aircraft:?}\nduration_s = 1.0\n[pilot]\nscript = \"broken_pilot.toml\"\n"), "broken_pilot.toml:3:"),
    ];
    std::fs::write(dir.join("broken_pilot.toml"), "units = \"command\"\n[[pitch]]\nkind = \"wobble\"\nat_s = 1.0\n").unwrap();
    for (file, text, want) in cases {
        let path = dir.join(file);
        std::fs::write(&path, text).unwrap();
        let out = dir.join(format!("out-{file}"));
        let o = Command::new(VTOL).args(["run", path.to_str().unwrap(), "--output-dir", out.to_str().unwrap()]).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{file} accepted");
        assert!(err.contains(want), "{file}: {err}");
        assert!(!out.join("logs").exists(), "{file}: processes were started");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[path = "../../../bridges/tests/recorder_common/mod.rs"]
mod recorder_common;

/// The whole default session recorded (`vtol run --record`, every
/// process separate, iceoryx2, lockstep) and read back by the stock Python `mcap` reader
/// with the stock `mcap-ros2-support` decoder. Every channel holds, for every process, exactly
/// the messages it says it published at exit (sequence 0..n, in order, nothing else), and
/// the decoded states are bit for bit the ones the node published (its digest of every
/// value of every state, recomputed in Python from the decoded fields).
#[test]
fn recorded_default_session_holds_exactly_what_every_process_published() {
    let _guard = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let out = out_dir("record");
    std::fs::create_dir_all(&out).unwrap();
    let file = out.join("default.mcap");
    let r = run_session("sessions/default.toml", "record", &["--record", file.to_str().unwrap()], Duration::from_secs(240));
    assert!(r.ok, "{}", describe(&r));
    let s = r.summary.as_ref().unwrap_or_else(|| panic!("no summary\n{}", describe(&r)));
    check_default_tracking(s, &r);
    assert_eq!(s["recording"].as_str(), Some(file.to_str().unwrap()));
    let published = s["published"].as_object().expect("published counts");
    for p in ["node", "pilot", "fcs", "allocation", "actuators", "recorder"] {
        assert!(published.contains_key(p), "{p} did not report what it published\n{}", describe(&r));
    }

    let fields = vtol_messages::AircraftState::DIGEST_FIELDS.join(",");
    let digest_arg = format!("--state-digest={fields}");
    let py = recorder_common::python_read_with(&file, &["--compact", &digest_arg]);
    assert_eq!(py["has_summary"], true, "the indexed reader uses the summary section");
    assert!(py["error"].is_null(), "{}", py["error"]);
    let channels = py["channels"].as_object().unwrap();

    // Per (channel, publisher): the sequence numbers in file order.
    let mut in_file: std::collections::BTreeMap<(String, u64), Vec<u64>> = Default::default();
    for (topic, ch) in channels {
        if ch["encoding"] == "json" {
            continue; // the Foxglove pose channels, derived by the recorder
        }
        let mut last_log = 0;
        for m in ch["messages"].as_array().unwrap() {
            let (publisher, seq, log) = (m[0].as_u64().unwrap(), m[1].as_u64().unwrap(), m[2].as_u64().unwrap());
            assert!(log > last_log, "{topic}: log_time strictly increasing in file order");
            last_log = log;
            in_file.entry((topic.clone(), publisher)).or_default().push(seq);
        }
    }
    let mut expected_streams = 0;
    for (process, topics) in published {
        let id = vtol_messages::topics::publisher_id(process);
        for (topic, n) in topics.as_object().unwrap() {
            let n = n.as_u64().unwrap();
            let got = in_file.get(&(topic.clone(), id)).cloned().unwrap_or_default();
            assert_eq!(got.len() as u64, n, "{topic} from {process}: {} in the file, {n} published", got.len());
            assert!(got.iter().copied().eq(0..n), "{topic} from {process}: not 0..{n} in order");
            expected_streams += usize::from(n > 0);
        }
    }
    assert_eq!(in_file.len(), expected_streams, "the file holds messages nobody reported publishing");
    let states = s["steps_expected"].as_u64().unwrap() + 1;
    assert_eq!(published["node"][&format!("vtol/e2e-{}-record/aircraft/state", std::process::id())], states);

    // Values: every state, bit for bit.
    let state = &channels[&format!("vtol/e2e-{}-record/aircraft/state", std::process::id())];
    let node_id = vtol_messages::topics::publisher_id("node").to_string();
    assert_eq!(state["state_digest"][&node_id].as_str(), s["node_state_digest"].as_str(), "decoded states differ from the published ones");
    // And the last one equals what the launcher's own subscriber received.
    let last: Vec<Value> = s["last_position_ned"].as_array().unwrap().iter().map(|v| recorder_common::hx(v.as_f64().unwrap())).collect();
    assert_eq!(state["last"]["f"]["position_ned"], Value::Array(last));
    let _ = std::fs::remove_dir_all(&r.out);
}

/// A recording that cannot be created (under /proc, refused even to root) ends the session
/// at start-up with the recorder's own error, over a real bus and in-process; before the fix
/// the launcher waited the whole connect timeout (60 s) for the dead recorder's Health.
/// Bounded to 40 s: a hang fails the test (the bound is not a timing measurement).
#[test]
fn unwritable_recording_fails_at_start_up_with_the_recorders_error() {
    let _guard = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    for transport in ["iceoryx2", "inprocess"] {
        let r = run_session(
            "sessions/default.toml",
            &format!("unwritable-{transport}"),
            &["--transport", transport, "--duration-s", "0.5", "--record", "/proc/vtol-test.mcap"],
            Duration::from_secs(40),
        );
        assert!(!r.ok, "{transport}: a session whose recording cannot be written completed\n{}", describe(&r));
        assert!(r.stderr.contains("cannot write /proc/vtol-test.mcap"), "{transport}:\n{}", describe(&r));
        assert!(!r.stderr.contains("exceeded"), "{transport}: vtol run hung\n{}", describe(&r));
        let _ = std::fs::remove_dir_all(&r.out);
    }
}

/// A loop process that exits for good while the simulation stands still stops the session
/// at once with an error naming it (not after the 600 s wall-clock limit): the node is
/// paused (SIGSTOP) and the FCS, which this file does not restart, is killed.
#[test]
fn a_process_gone_for_good_while_the_simulation_stands_still_stops_the_session() {
    let _guard = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = out_dir("gone-session");
    std::fs::create_dir_all(&dir).unwrap();
    let sessions = root().join("sessions");
    let text = std::fs::read_to_string(sessions.join("default.toml")).unwrap();
    let text = text
        .replace("\"../aircraft/", &format!("\"{}/aircraft/", root().display()))
        .replace("\"default_pilot.toml\"", &format!("\"{}\"", sessions.join("default_pilot.toml").display()))
        .replace("[processes.fcs]\nrestart = true", "[processes.fcs]\nrestart = false");
    assert!(text.contains("[processes.fcs]\nrestart = false"), "the default session's fcs block changed");
    let session = dir.join("gone.toml");
    std::fs::write(&session, text).unwrap();
    let (child, out) = spawn_session(session.to_str().unwrap(), "gone", &["--duration-s", "120"]);
    let pid = |name: &str| -> Option<String> { std::fs::read_to_string(out.join("pids").join(name)).ok().map(|p| p.trim().to_string()) };
    let deadline = Instant::now() + Duration::from_secs(60);
    while (pid("node").is_none() || pid("fcs").is_none()) && Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(50));
    }
    // The loop runs within a few seconds of the start.
    std::thread::sleep(Duration::from_secs(4));
    let (node, fcs) = (pid("node").expect("node pid"), pid("fcs").expect("fcs pid"));
    assert!(Command::new("kill").args(["-STOP", &node]).status().unwrap().success());
    assert!(Command::new("kill").args(["-KILL", &fcs]).status().unwrap().success());
    let killed_at = Instant::now();
    let (ok, stdout, stderr) = wait_bounded(child, Duration::from_secs(90), &out);
    let took = killed_at.elapsed();
    let _ = Command::new("kill").args(["-CONT", &node]).status();
    let r = Run { ok, stdout, stderr, summary: None, out: out.clone() };
    assert!(!r.ok, "{}", describe(&r));
    assert!(r.stderr.contains("fcs exited and was not restarted"), "{}", describe(&r));
    // 5 s of standstill, then the stop (3 s grace for the paused node before SIGKILL).
    assert!(took < Duration::from_secs(30), "took {took:?}\n{}", describe(&r));
    for name in ["node", "pilot", "fcs", "allocation", "actuators"] {
        if let Some(p) = pid(name) {
            assert!(!Path::new(&format!("/proc/{p}")).exists(), "{name} (pid {p}) still runs");
        }
    }
    let _ = std::fs::remove_dir_all(&out);
    let _ = std::fs::remove_dir_all(&dir);
}

/// A launcher killed with SIGKILL cannot stop its processes: each notices that its parent
/// is gone (`vtol_bus::launcher`) and stops by itself, through its SIGTERM path. Before,
/// the bridges of a lockstep session waited for ever for a node that had stopped.
#[test]
fn a_killed_launcher_leaves_no_process_behind() {
    let _guard = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let (mut child, out) = spawn_session("sessions/default.toml", "orphans", &["--duration-s", "120"]);
    let names = ["node", "pilot", "fcs", "allocation", "actuators"];
    let pid = |name: &str| -> Option<String> { std::fs::read_to_string(out.join("pids").join(name)).ok().map(|p| p.trim().to_string()) };
    let deadline = Instant::now() + Duration::from_secs(60);
    while names.iter().any(|n| pid(n).is_none()) && Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(50));
    }
    let pids: Vec<(&str, String)> = names.iter().map(|n| (*n, pid(n).unwrap_or_else(|| panic!("no pid file for {n}")))).collect();
    // The loop runs within a few seconds of the start.
    std::thread::sleep(Duration::from_secs(3));
    assert!(pids.iter().all(|(_, p)| runs(p)), "a process ended early: {pids:?}");
    child.kill().expect("SIGKILL the launcher");
    let _ = child.wait();
    let killed_at = Instant::now();
    while pids.iter().any(|(_, p)| runs(p)) && killed_at.elapsed() < Duration::from_secs(20) {
        std::thread::sleep(Duration::from_millis(50));
    }
    let left: Vec<_> = pids.iter().filter(|(_, p)| runs(p)).collect();
    for (_, p) in &left {
        let _ = Command::new("kill").args(["-KILL", p]).status();
    }
    let logs: String = names
        .iter()
        .map(|n| format!("--- {n}:\n{}", std::fs::read_to_string(out.join("logs").join(format!("{n}.log"))).unwrap_or_default()))
        .collect();
    assert!(left.is_empty(), "still running 20 s after the launcher was killed: {left:?}\n{logs}");
    // Each said why it stopped (the poll is 0.2 s; the rest is the normal shutdown).
    for n in names {
        let log = std::fs::read_to_string(out.join("logs").join(format!("{n}.log"))).unwrap_or_default();
        assert!(log.contains("the launcher (pid") && log.contains("is gone"), "{n}:\n{log}");
    }
    eprintln!("all stopped {:?} after the launcher was killed", killed_at.elapsed());
    let _ = std::fs::remove_dir_all(&out);
}

/// A copy of a stock session file that runs from `dir`: its relative paths made absolute,
/// then `edit` applied to its text.
fn session_copy(dir: &Path, stock: &str, file: &str, edit: &dyn Fn(String) -> String) -> PathBuf {
    let sessions = root().join("sessions");
    let text = std::fs::read_to_string(sessions.join(stock)).unwrap();
    let text = text
        .replace("\"../aircraft/", &format!("\"{}/aircraft/", root().display()))
        .replace("\"default_pilot.toml\"", &format!("\"{}\"", sessions.join("default_pilot.toml").display()));
    let path = dir.join(file);
    std::fs::write(&path, edit(text)).unwrap();
    path
}

/// `vtol run` with an explicit session name (this file's others prefix theirs with `e2e-`).
fn spawn_named(session: &Path, name: &str, out: &Path, extra: &[&str]) -> Child {
    Command::new(VTOL)
        .arg("run")
        .arg(session)
        .args(["--session-name", name, "--output-dir", out.to_str().unwrap(), "--quiet"])
        .args(extra)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start vtol run")
}

/// The pids of processes `names` of the session writing into `out`, once it has started
/// them all (at most 60 s).
fn started_pids(out: &Path, names: &[&str]) -> Vec<String> {
    let pid = |n: &str| -> Option<String> { std::fs::read_to_string(out.join("pids").join(n)).ok().map(|p| p.trim().to_string()) };
    let deadline = Instant::now() + Duration::from_secs(60);
    while names.iter().any(|n| pid(n).is_none()) && Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(50));
    }
    names.iter().map(|n| pid(n).unwrap_or_else(|| panic!("{n} did not start"))).collect()
}

/// A recorded default session of 120 s under the name `launch-<pid>-<tag>`: (its directory,
/// recording, name, output directory, launcher), once its node and recorder run.
fn recorded_session(tag: &str) -> (PathBuf, PathBuf, String, PathBuf, Child, Vec<String>) {
    let dir = out_dir(&format!("launch-{tag}"));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join(format!("{tag}.mcap"));
    let name = format!("launch-{}-{tag}", std::process::id());
    let out = dir.join("out");
    let child =
        spawn_named(&root().join("sessions/default.toml"), &name, &out, &["--duration-s", "120", "--record", file.to_str().unwrap()]);
    let pids = started_pids(&out, &["node", "recorder"]);
    // The loop runs within a few seconds of the start.
    std::thread::sleep(Duration::from_secs(3));
    (dir, file, name, out, child, pids)
}

/// A descent (climb rate −1 m/s) starts and runs: the launcher passes `--climb-rate=-1`,
/// which the node's parser cannot take for a flag. While it runs, a second `vtol run` under
/// its name is refused at once, naming the first (pid, output directory) and saying how to
/// run both; so is a node started by hand; the first completes undisturbed.
#[test]
fn a_descent_runs_and_a_second_session_under_its_name_is_refused_at_once() {
    let _guard = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = out_dir("launch-same-name");
    std::fs::create_dir_all(&dir).unwrap();
    let session = session_copy(&dir, "default.toml", "descent.toml", &|t| t.replace("climb_rate_m_s = 0.0", "climb_rate_m_s = -1.0"));
    assert!(std::fs::read_to_string(&session).unwrap().contains("climb_rate_m_s = -1.0"), "the default session's [initial] changed");
    let name = format!("launch-{}-same", std::process::id());
    let (out_a, out_b) = (dir.join("a"), dir.join("b"));
    let first = spawn_named(&session, &name, &out_a, &["--duration-s", "8"]);
    let first_pid = first.id();
    // The claim precedes every process: once the node's pid file is there, it is held.
    started_pids(&out_a, &["node"]);
    let second = spawn_named(&session, &name, &out_b, &["--duration-s", "8"]);
    let (ok_b, _stdout_b, stderr_b) = wait_bounded(second, Duration::from_secs(30), &out_b);
    assert!(!ok_b, "the second session under one name ran");
    assert!(!stderr_b.contains("exceeded"), "the second session was not refused at once:\n{stderr_b}");
    assert!(stderr_b.contains(&format!("session `{name}` is already running")), "{stderr_b}");
    assert!(stderr_b.contains(&format!("pid {first_pid}")) && stderr_b.contains(out_a.to_str().unwrap()), "names the other: {stderr_b}");
    assert!(stderr_b.contains("--session-name"), "says how to run both: {stderr_b}");
    assert!(!out_b.join("logs").exists(), "the refused session started processes");
    // A node started by hand under the name is refused as well.
    let node = Command::new(VTOL)
        .args(["node", "--aircraft", root().join("aircraft/lift_cruise.toml").to_str().unwrap(), "--session", &name])
        .args(["--transport", "iceoryx2", "--steps", "10"])
        .output()
        .unwrap();
    let node_err = String::from_utf8_lossy(&node.stderr);
    assert!(!node.status.success() && node_err.contains("is already running"), "{node_err}");
    let (ok, stdout, stderr) = wait_bounded(first, Duration::from_secs(240), &out_a);
    let r = Run { ok, stdout, stderr, summary: None, out: out_a.clone() };
    assert!(r.ok, "{}", describe(&r));
    let s: Value = serde_json::from_str(&std::fs::read_to_string(out_a.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["completed"], true, "{}", describe(&r));
    assert_eq!(s["ok"], true, "{}", describe(&r));
    assert_eq!(s["rejected_total"], 0, "{}", describe(&r));
    assert_eq!(s["states_received"].as_u64().unwrap(), s["steps_expected"].as_u64().unwrap() + 1);
    let procs = s["processes"].as_array().unwrap();
    assert!(procs.iter().all(|p| p["epochs"] == 1), "no process restarted: {procs:?}");
    // Released with the launcher: the name is free again.
    assert!(vtol_bus::claim::holder(&name).is_none());
    let _ = std::fs::remove_file(vtol_bus::claim::claim_path(&name));
    let _ = std::fs::remove_dir_all(&dir);
}

/// The recorder is never restarted (a new one would start its file anew): killed
/// mid-session, it stops the session, which exits non-zero, not completed, with the reason
/// in summary.json.
#[test]
fn a_killed_recorder_stops_the_session_and_says_so() {
    let _guard = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let (dir, _file, name, out, child, pids) = recorded_session("recorder");
    assert!(Command::new("kill").args(["-KILL", &pids[1]]).status().unwrap().success());
    let (ok, stdout, stderr) = wait_bounded(child, Duration::from_secs(120), &out);
    let r = Run { ok, stdout, stderr, summary: None, out: out.clone() };
    assert!(!r.ok, "a session whose recorder died exited 0\n{}", describe(&r));
    assert!(!r.stderr.contains("exceeded"), "{}", describe(&r));
    let s: Value = serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).expect("summary")).unwrap();
    assert_eq!(s["completed"], false);
    assert_eq!(s["ok"], false);
    let reasons = s["reasons"].as_array().unwrap();
    assert!(reasons.iter().any(|x| x.as_str().unwrap().contains("the recorder stopped during the session (signal 9)")), "{reasons:?}");
    assert!(r.stderr.contains("the recorder stopped"), "{}", describe(&r));
    let _ = std::fs::remove_file(vtol_bus::claim::claim_path(&name));
    let _ = std::fs::remove_dir_all(&dir);
}

/// A band that fails (a climb of 40 m/s asked of a hovering aircraft) makes the session
/// fail with that row named, though it ran to its end; a run that ends before the launcher
/// has heard from every process (10 free steps) is judged by what it did, not reported as a
/// node that stopped during start-up.
#[test]
fn a_failing_band_fails_the_session_and_a_very_short_run_is_reported_as_it_ran() {
    let _guard = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = out_dir("launch-band");
    std::fs::create_dir_all(&dir).unwrap();
    let pilot = dir.join("climb.toml");
    std::fs::write(&pilot, "units = \"command\"\n[[vertical]]\nkind = \"step\"\nat_s = 0.5\nvalue = 40.0\n").unwrap();
    let session = session_copy(&dir, "default.toml", "climb.toml.session", &|t| {
        t.replace(&format!("\"{}\"", root().join("sessions/default_pilot.toml").display()), &format!("{:?}", pilot.display().to_string()))
            .replace("vertical_speed_m_s = 3.0", "vertical_speed_m_s = 50.0")
    });
    let name = format!("launch-{}-band", std::process::id());
    let out = dir.join("out");
    let (ok, stdout, stderr) = wait_bounded(spawn_named(&session, &name, &out, &["--duration-s", "5"]), Duration::from_secs(180), &out);
    let r = Run { ok, stdout, stderr, summary: None, out: out.clone() };
    let s: Value = serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).expect("summary")).unwrap();
    assert_eq!(s["completed"], true, "{}", describe(&r));
    let failing: Vec<&Value> = s["tracking"].as_array().unwrap().iter().filter(|t| t["pass"] == false).collect();
    assert!(failing.iter().any(|t| t["axis"] == "vertical"), "{}", describe(&r));
    assert!(!r.ok, "a session with a FAIL row exited 0\n{}", describe(&r));
    assert_eq!(s["ok"], false);
    assert!(
        s["reasons"].as_array().unwrap().iter().any(|x| x.as_str().unwrap().starts_with("vertical (vrc) command 40.000 m/s")),
        "{}",
        s["reasons"]
    );

    let out = dir.join("short");
    let short = spawn_named(
        &root().join("sessions/default.toml"),
        &format!("{name}-short"),
        &out,
        &["--pacing", "free", "--duration", "0.01", "--json"],
    );
    let (ok, stdout, stderr) = wait_bounded(short, Duration::from_secs(120), &out);
    let r = Run { ok, stdout, stderr, summary: None, out: out.clone() };
    assert!(!r.stderr.contains("stopped during start-up"), "{}", describe(&r));
    let s: Value = serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).expect("summary")).unwrap();
    // --json: stdout is the summary alone (status lines go to stderr), the same as the file.
    let printed: Value = serde_json::from_str(&r.stdout).unwrap_or_else(|e| panic!("stdout is not one JSON value ({e})\n{}", describe(&r)));
    assert_eq!(printed, s);
    assert_eq!(s["completed"], true, "{}", describe(&r));
    assert_eq!(s["steps_expected"], 10);
    for n in [name.clone(), format!("{name}-short")] {
        let _ = std::fs::remove_file(vtol_bus::claim::claim_path(&n));
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A launcher killed with SIGKILL: its processes stop by themselves at once, and the
/// recorder, asked to stop with them, drains until it has the node's end, so the file holds
/// every state the node published (before, it lacked the last few hundred and said nothing)
/// and says it is whole; had it missed any, its `completeness` record would say so.
#[test]
fn a_recording_whose_launcher_was_killed_holds_every_state_or_says_it_does_not() {
    let _guard = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let (dir, file, name, out, mut child, pids) = recorded_session("orphan");
    let (node, recorder) = (pids[0].clone(), pids[1].clone());
    child.kill().expect("SIGKILL the launcher");
    let _ = child.wait();
    let killed_at = Instant::now();
    while (runs(&node) || runs(&recorder)) && killed_at.elapsed() < Duration::from_secs(20) {
        std::thread::sleep(Duration::from_millis(50));
    }
    for p in [&node, &recorder] {
        if runs(p) {
            let _ = Command::new("kill").args(["-KILL", p]).status();
        }
    }
    // The node's result (`results/node.json`), which it writes at its end without its launcher.
    let node_log = std::fs::read_to_string(out.join("logs/node.log")).unwrap_or_default();
    let summary: Value = std::fs::read_to_string(out.join("results/node.json"))
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok())
        .unwrap_or_else(|| panic!("no result from the node (results/node.json); its log:\n{node_log}"));
    let state_topic = format!("vtol/{name}/aircraft/state");
    let published = summary["published"][&state_topic].as_u64().expect("states published");
    let info = Command::new(VTOL).args(["recording", "info", "--json", file.to_str().unwrap()]).output().unwrap();
    assert!(info.status.success(), "{}", String::from_utf8_lossy(&info.stderr));
    let info: Value = serde_json::from_slice(&info.stdout).unwrap();
    let recorded = info["channels"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["topic"] == state_topic.as_str())
        .map_or(0, |c| c["messages"].as_u64().unwrap());
    let whole = &info["metadata"]["completeness"];
    assert!(whole.is_object(), "no completeness record: {}", info["metadata"]);
    if recorded == published {
        assert_eq!(whole["complete"], "true", "{whole}");
    } else {
        assert_eq!(whole["complete"], "false", "{recorded} of {published} states recorded, and the file says it is whole: {whole}");
    }
    // On this machine the drain has them all.
    assert_eq!(recorded, published, "{whole}\n{}", std::fs::read_to_string(out.join("logs/recorder.log")).unwrap_or_default());
    let _ = std::fs::remove_file(vtol_bus::claim::claim_path(&name));
    let _ = std::fs::remove_dir_all(&dir);
}
