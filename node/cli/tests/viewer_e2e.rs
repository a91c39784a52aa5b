//! The live Foxglove viewer (docs/viewer.md), seen by clients no one here wrote:
//!
//! - a stock Foxglove WebSocket client (`@foxglove/ws-protocol` over `ws`, run by the
//!   machine's Node.js: `tests/node/foxglove_client.mjs`) subscribes to a running session's
//!   scene and state channels, counts their messages over a wall-clock window against the
//!   configured rate and decodes each with its channel's JSON schema;
//! - `vtol replay --view` serves a recording to the same client;
//! - every topic the live layout (`recordings/foxglove_layout_live.json`) names is a channel
//!   of the live viewer and of every reference recording (`recordings/*.mcap`, each under its
//!   own session name), and every message path names a field of its topic's type.
//!
//! The session and replay tests start processes: run it under `flock /tmp/vtol-e2e.lock`.

mod common;

use std::collections::BTreeSet;
use std::net::{TcpListener, TcpStream};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use common::{root, VTOL};
use serde_json::Value;

/// The session name the layout is written for (its topics are `vtol/default/...`).
const LAYOUT_SESSION: &str = "default";

fn layout() -> Value {
    let path = root().join("recordings/foxglove_layout_live.json");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Every topic a layout names: in message paths (`"vtol/s/aircraft/state".euler[0]`), topic
/// paths and the 3-D panel's topic keys, i.e. every `vtol/...` in a key or a string.
fn layout_topics(v: &Value) -> BTreeSet<String> {
    fn topic_in(s: &str) -> Option<String> {
        let start = s.find("vtol/")?;
        let rest = &s[start..];
        let end = rest.find('"').unwrap_or(rest.len());
        Some(rest[..end].to_string())
    }
    fn walk(v: &Value, out: &mut BTreeSet<String>) {
        match v {
            Value::String(s) => out.extend(topic_in(s)),
            Value::Array(a) => a.iter().for_each(|x| walk(x, out)),
            Value::Object(o) => {
                for (k, x) in o {
                    out.extend(topic_in(k));
                    walk(x, out);
                }
            }
            _ => {}
        }
    }
    let mut out = BTreeSet::new();
    walk(v, &mut out);
    out
}

/// Every channel topic of an MCAP file (bus channels and Foxglove JSON channels).
fn recording_topics(path: &Path) -> BTreeSet<String> {
    let buf = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut out = BTreeSet::new();
    vtol_bridges::recorder::file::scan(&buf, &mut |item| {
        if let vtol_bridges::recorder::file::Item::Channel(c) = item {
            out.insert(c.topic.clone());
        }
        Ok(())
    })
    .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    out
}

fn reference_recordings() -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(root().join("recordings"))
        .expect("recordings/")
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "mcap"))
        .collect();
    files.sort();
    files
}

#[test]
fn every_topic_of_the_live_layout_is_a_live_channel_and_in_every_reference_recording() {
    let topics = layout_topics(&layout());
    let prefix = format!("vtol/{LAYOUT_SESSION}/");
    assert!(topics.len() >= 6, "the layout names too few topics: {topics:?}");
    for t in &topics {
        assert!(t.starts_with(&prefix), "{t}: the layout is written for session `{LAYOUT_SESSION}`");
    }
    // 3-D scene, attitude and rates, rotor speeds, FCS demands.
    for needed in ["foxglove/scene", "foxglove/transform", "aircraft/state", "aircraft/loads", "control/demand"] {
        assert!(topics.contains(&format!("{prefix}{needed}")), "the layout has no {needed}: {topics:?}");
    }
    // Each message path names a field of its topic's message type (`"<topic>".<field>...`).
    let text = serde_json::to_string(&layout()).unwrap();
    let mut paths = 0;
    for piece in text.split("\\\"vtol/").skip(1) {
        let (topic, rest) = piece.split_once("\\\"").expect("closing quote of a topic");
        let Some(path) = rest.strip_prefix('.') else { continue };
        let suffix = topic.strip_prefix(&format!("{LAYOUT_SESSION}/")).unwrap_or(topic);
        let kind = vtol_messages::topics::ALL
            .iter()
            .find(|(s, _)| *s == suffix)
            .map(|(_, k)| *k)
            .unwrap_or_else(|| panic!("vtol/{topic}: a message path on a topic that is not a bus topic"));
        let field: String = path.chars().take_while(|c| c.is_ascii_alphanumeric() || *c == '_').collect();
        let declares = kind.msg_text().lines().any(|l| l.split_whitespace().nth(1) == Some(field.as_str()));
        assert!(declares, "vtol/{topic}.{field}: {} has no field {field}", kind.ros_name());
        paths += 1;
    }
    assert!(paths >= 20, "only {paths} message paths in the layout");
    let live: BTreeSet<String> = vtol_bridges::viewer::channel_topics(LAYOUT_SESSION).into_iter().collect();
    let not_live: Vec<&String> = topics.difference(&live).collect();
    assert!(not_live.is_empty(), "layout topics the live viewer does not serve: {not_live:?}");
    let files = reference_recordings();
    assert!(files.len() >= 2, "{files:?}");
    for f in files {
        let recorded = recording_topics(&f);
        // The layout is for session `default`; a recording of session N is opened with
        // `vtol/default/` replaced by `vtol/N/` (docs/viewer.md).
        let session = recorded.iter().find_map(|t| t.strip_suffix("/aircraft/state")).expect("a state channel").to_string();
        let topics: BTreeSet<String> = topics.iter().map(|t| t.replacen(&prefix, &format!("{session}/"), 1)).collect();
        let missing: Vec<&String> = topics.difference(&recorded).collect();
        assert!(missing.is_empty(), "{}: layout topics not in the recording: {missing:?}", f.display());
    }
}

/// The Node.js client folder; fails with the install command when its packages are missing.
fn node_client() -> PathBuf {
    let dir = root().join("tests/node");
    assert!(
        dir.join("node_modules/@foxglove/ws-protocol/package.json").is_file() && dir.join("node_modules/ws/package.json").is_file(),
        "the Node.js clients are not installed: run `npm ci --prefix {}` (tests/run does it)",
        dir.display()
    );
    dir
}

fn free_port() -> u16 {
    TcpListener::bind("127.0.0.1:0").expect("a free port").local_addr().unwrap().port()
}

/// Waits until something listens on `port`, at most `limit`.
fn wait_listening(port: u16, limit: Duration) -> bool {
    let deadline = Instant::now() + limit;
    while Instant::now() < deadline {
        if TcpStream::connect(("127.0.0.1", port)).is_ok() {
            return true;
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    false
}

#[test]
fn a_stock_foxglove_client_receives_the_scene_and_state_of_a_live_session_at_the_configured_rate() {
    let client_dir = node_client();
    let port = free_port();
    let name = format!("viewer-e2e-{}", std::process::id());
    let out = std::env::temp_dir().join(format!("vtol-{name}"));
    let _ = std::fs::remove_dir_all(&out);
    let rate_hz = 20.0;
    // Realtime at 1 kHz: a state every millisecond, the viewer sends the newest at the rate.
    let session = out.join("session.toml");
    std::fs::create_dir_all(&out).unwrap();
    let text = std::fs::read_to_string(root().join("sessions/default.toml")).unwrap();
    let text = text
        .replace("aircraft = \"../aircraft/", &format!("aircraft = \"{}/aircraft/", root().display()))
        .replace("script = \"default_pilot.toml\"", &format!("script = \"{}/sessions/default_pilot.toml\"", root().display()));
    std::fs::write(&session, format!("{text}\n[viewer]\nrate_hz = {rate_hz}\n")).unwrap();
    let addr = format!("127.0.0.1:{port}");
    let mut run = Command::new(VTOL)
        .args(["run", session.to_str().unwrap(), "--session-name", &name, "--pacing", "realtime", "--duration", "12"])
        .args(["--view", &addr, "--output-dir", out.to_str().unwrap(), "--quiet"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start vtol run");
    let stop_run = |run: &mut std::process::Child| {
        let _ = Command::new("kill").args(["-TERM", &run.id().to_string()]).status();
        let _ = run.wait();
    };
    if !wait_listening(port, Duration::from_secs(60)) {
        stop_run(&mut run);
        panic!("the viewer never listened on {addr}");
    }
    let topic = |s: &str| format!("vtol/{name}/{s}");
    let wanted = ["foxglove/scene", "aircraft/state", "foxglove/transform", "aircraft/loads", "control/demand"].map(topic);
    let (warmup_s, window_s) = (1.5, 4.0);
    let client = Command::new("/usr/bin/node")
        .current_dir(&client_dir)
        .args(["foxglove_client.mjs", &format!("ws://{addr}"), &warmup_s.to_string(), &window_s.to_string(), &wanted.join(",")])
        .output()
        .expect("run the Node.js client");
    let run_out = run.wait_with_output().expect("vtol run output");
    let stdout = String::from_utf8_lossy(&client.stdout);
    let describe = format!(
        "client: {}\nstdout: {stdout}\nstderr: {}\nvtol run stdout: {}\nvtol run stderr: {}",
        client.status,
        String::from_utf8_lossy(&client.stderr),
        String::from_utf8_lossy(&run_out.stdout),
        String::from_utf8_lossy(&run_out.stderr)
    );
    assert!(client.status.success(), "{describe}");
    assert!(run_out.status.success(), "the session failed\n{describe}");
    let r: Value = serde_json::from_str(stdout.trim()).unwrap_or_else(|e| panic!("client output: {e}\n{describe}"));
    assert_eq!(r["errors"].as_array().map(Vec::len), Some(0), "decoding errors: {}", r["errors"]);

    // Every channel is JSON with a JSON schema; the layout's topics are all advertised.
    let channels = r["channels"].as_array().expect("channels");
    for c in channels {
        assert_eq!(c["encoding"], "json", "{c}");
        assert_eq!(c["schemaEncoding"], "jsonschema", "{c}");
    }
    let advertised: BTreeSet<String> = channels.iter().map(|c| c["topic"].as_str().unwrap().to_string()).collect();
    let ours = layout_topics(&layout())
        .into_iter()
        .map(|t| t.replacen(&format!("vtol/{LAYOUT_SESSION}/"), &format!("vtol/{name}/"), 1))
        .collect::<BTreeSet<_>>();
    let missing: Vec<&String> = ours.difference(&advertised).collect();
    assert!(missing.is_empty(), "layout topics not advertised: {missing:?}\n{describe}");
    let schema_of = |t: &str| channels.iter().find(|c| c["topic"] == t).map(|c| c["schemaName"].as_str().unwrap().to_string());
    assert_eq!(schema_of(&topic("foxglove/scene")).as_deref(), Some("foxglove.SceneUpdate"));
    assert_eq!(schema_of(&topic("foxglove/transform")).as_deref(), Some("foxglove.FrameTransform"));
    assert_eq!(schema_of(&topic("aircraft/state")).as_deref(), Some("vtol_msgs/msg/AircraftState"));

    // The rate: messages in the window against rate × window. The scene and the frames are
    // sent at every frame: within 20 % (a loaded 2-core machine delays frames; never more
    // than the rate). A state is sent when a new one came since the last frame: at least
    // half the rate (a realtime node on a loaded machine stalls for tens of ms).
    let expected = rate_hz * window_s;
    for (t, low) in [(topic("foxglove/scene"), 0.8), (topic("foxglove/transform"), 0.8), (topic("aircraft/state"), 0.5)] {
        let n = r["counts"][&t].as_f64().unwrap_or(0.0);
        assert!(
            n >= low * expected && n <= 1.05 * expected + 1.0,
            "{t}: {n} messages in {window_s} s, expected {expected} ({rate_hz} Hz)\n{describe}"
        );
    }

    // Decoded fields: the state in SI with the bus's names, the scene's aircraft, the frames.
    let last = &r["last"];
    let state = &last[topic("aircraft/state")];
    assert_eq!(state["euler"].as_array().map(Vec::len), Some(3), "{state}");
    assert!(state["header"]["step"].as_u64().unwrap() > 0, "{state}");
    let altitude = state["altitude"].as_f64().unwrap();
    assert!((40.0..60.0).contains(&altitude), "hovering near 50 m: {altitude}");
    let scene = &last[topic("foxglove/scene")];
    let body = scene["entities"].as_array().unwrap().iter().find(|e| e["id"] == "aircraft").expect("the aircraft entity");
    assert_eq!(body["frame_id"], "body_flu");
    // 13 rotor discs and 6 booms of the Lift+Cruise; its fuselage, wings, tails, surfaces.
    assert_eq!(body["cylinders"].as_array().unwrap().len(), 19, "{body}");
    assert!(body["cubes"].as_array().unwrap().len() >= 10, "{body}");
    let transform = &last[topic("foxglove/transform")];
    assert_eq!((transform["parent_frame_id"].as_str(), transform["child_frame_id"].as_str()), (Some("world_enu"), Some("body_flu")));
    assert!((transform["translation"]["z"].as_f64().unwrap() - altitude).abs() < 1.0, "ENU z is the altitude: {transform}");
    let loads = &last[topic("aircraft/loads")];
    assert!(loads["rotor_speed"][0].as_f64().unwrap() > 50.0, "lift rotors turn in hover: {}", loads["rotor_speed"]);

    let viewer_log = std::fs::read_to_string(out.join("logs/viewer.log")).unwrap_or_default();
    assert!(viewer_log.contains(&format!("ws://{addr}")), "the viewer says where it serves: {viewer_log}");
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn vtol_replay_view_serves_a_recording_to_a_stock_foxglove_client() {
    let client_dir = node_client();
    let port = free_port();
    let addr = format!("127.0.0.1:{port}");
    let file = root().join("recordings/default.mcap");
    // In-process: the replay and its viewer share this process's bus; at half the simulated
    // speed the 3 s recording lasts 6 s.
    let mut replay = Command::new(VTOL)
        .args(["replay", file.to_str().unwrap(), "--transport", "inprocess", "--pace", "sim", "--speed", "0.5", "--view", &addr])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start vtol replay");
    if !wait_listening(port, Duration::from_secs(30)) {
        let _ = replay.kill();
        panic!("the replay's viewer never listened on {addr}");
    }
    let wanted = ["foxglove/scene", "aircraft/state"].map(|s| format!("vtol/default/{s}"));
    let client = Command::new("/usr/bin/node")
        .current_dir(&client_dir)
        .args(["foxglove_client.mjs", &format!("ws://{addr}"), "0.5", "2", &wanted.join(",")])
        .output()
        .expect("run the Node.js client");
    let out = replay.wait_with_output().expect("vtol replay output");
    let stdout = String::from_utf8_lossy(&client.stdout);
    let describe = format!(
        "client: {stdout}\n{}\nreplay stdout: {}\nreplay stderr: {}",
        String::from_utf8_lossy(&client.stderr),
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(client.status.success() && out.status.success(), "{describe}");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains(&format!("live view on ws://{addr}")), "{describe}");
    let r: Value = serde_json::from_str(stdout.trim()).unwrap_or_else(|e| panic!("client output: {e}\n{describe}"));
    assert_eq!(r["errors"].as_array().map(Vec::len), Some(0), "{describe}");
    // 30 Hz (the default) over 2 s: the scene at every frame, the states as they come.
    assert!(r["counts"][&wanted[0]].as_f64().unwrap() >= 0.8 * 60.0, "{describe}");
    assert!(r["counts"][&wanted[1]].as_f64().unwrap() >= 0.5 * 60.0, "{describe}");
    let altitude = r["last"][&wanted[1]]["altitude"].as_f64().unwrap();
    assert!((45.0..55.0).contains(&altitude), "the recorded hover at 50 m: {altitude}");
}
