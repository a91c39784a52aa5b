//! A node with credentials on zenoh, and an intruder without (tests/python/intruder.py, a
//! Python eclipse-zenoh client): its EffectorCommands under the actuators' publisher id and
//! its SimControl Pause are refused and counted by reason, the node keeps stepping at trim;
//! then the Python client with the session's operator credentials (tests/python/node_client.py
//! --credentials) is obeyed, so the test fails if the node refuses everyone as well.
#![allow(clippy::field_reassign_with_default)]

mod common;
#[path = "../../../tests/support/python.rs"]
mod python;

use std::path::Path;
use std::process::{Output, Stdio};
use std::time::{Duration, Instant};

use common::*;
use vtol_bus::auth::{SessionKeys, CREDENTIALS_ENV};
use vtol_messages::{MessageKind, ProcessState, RejectReason, Session, FORMAT_VERSION};

fn python(script: &str, args: &[String]) -> Output {
    let child = python::python_with(&["zenoh", "rosbags"])
        .arg(repo_root().join("tests/python").join(script))
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the Python client starts");
    let out = python::finish_within(child, Duration::from_secs(60), script);
    assert!(out.status.success(), "{script} failed: {}\n{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    out
}

#[test]
fn an_intruder_without_credentials_is_refused_and_counted_and_the_operator_is_obeyed() {
    let session = session_name("auth-intruder");
    let dir = std::env::temp_dir().join(&session);
    std::fs::create_dir_all(&dir).unwrap();
    for kind in [MessageKind::AircraftState, MessageKind::SimControl, MessageKind::EffectorCommand] {
        std::fs::write(dir.join(format!("{}.msg", kind.ros_name())), kind.mcap_schema_text()).unwrap();
    }
    let keys = SessionKeys::generate(&Session::new(&session).unwrap()).unwrap();
    let operator = keys.write_files(&dir.join("credentials"), &["node", "actuators"]).unwrap();
    let node_creds = dir.join("credentials/node.json");
    let node =
        NodeHandle::start_with_env("zenoh", &session, &node_args("realtime", "external"), &[(CREDENTIALS_ENV, Path::new(&node_creds))]);
    // An observer on an open bus: it hears everything (nothing is encrypted) but is obeyed
    // by no one.
    let client = Client::connect(&node, "auth-observer");
    let trim = client.trim_effectors();
    let endpoint = node.endpoint.clone().unwrap();
    let common = |extra: &[&str]| -> Vec<String> {
        let mut a: Vec<String> = ["--endpoint", &endpoint, "--session", &session, "--schemas"].iter().map(|s| s.to_string()).collect();
        a.push(dir.to_string_lossy().into_owned());
        a.extend(["--format-version".to_string(), FORMAT_VERSION.to_string()]);
        a.extend(extra.iter().map(|s| s.to_string()));
        a
    };
    let out = python("intruder.py", &common(&["--effectors", &trim.len().to_string(), "--speed", &trim[0].to_string(), "--scale", "0.8"]));
    let sent = String::from_utf8_lossy(&out.stdout).replace(' ', "");
    let commands = json_u64(&sent, "commands");
    let controls = json_u64(&sent, "controls");
    assert!(commands > 100 && controls >= 10, "{sent}");
    // Every command carries the actuators' id: unauthenticated (no tag or a wrong one). Half
    // the Pauses carry the operator's id (unauthenticated), half the intruder's own
    // (unauthorized). Nothing is lost on zenoh's reliable links, so all are counted.
    let h = client.health_until("the intruder's messages counted", |h| {
        h.rejections(RejectReason::Unauthenticated) >= commands + controls / 2 && h.rejections(RejectReason::Unauthorized) >= controls / 2
    });
    assert_ne!(h.state, ProcessState::Paused as u32, "the intruder's Pause was obeyed: {h:?}");
    assert_eq!(h.rejections(RejectReason::Unauthenticated), commands + controls / 2);
    assert_eq!(h.rejections(RejectReason::Unauthorized), controls / 2);
    // Still at trim: 0.8 of the hover rotor speed for the ~0.5 s of the attack would have
    // left the quadrotor sinking at over 1 m/s.
    client.drain_states();
    let s = client.state.wait_next(WAIT).unwrap().expect("a state after the attack");
    assert!(s.header.step > h.step);
    assert!(s.velocity_ned[2].abs() < 0.05, "vertical speed {} m/s: a forged command was applied", s.velocity_ned[2]);

    let out = python("node_client.py", &common(&["--timeout", "40", "--credentials", &operator.to_string_lossy()]));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("\"wind_ned\": [1.5, -0.5, 0.0]"), "{stdout}");
    let summary = node.stop();
    let _ = std::fs::remove_dir_all(&dir);
    assert_eq!(json_u64(&summary, "commands_accepted"), 0, "{summary}");
    assert!(json_u64(&summary, "controls_accepted") >= 1, "the operator's SetWind: {summary}");
    println!("intruder sent {sent}; node summary {summary}");
}

/// A node started by hand with no credentials does not run an open bus: it draws the
/// session's credentials next to its claim (mode 0700 directory, 0600 files), refuses an
/// unsigned command, obeys the holder of the actuators' credentials, and removes them when
/// it stops.
#[test]
fn a_node_started_by_hand_draws_credentials_and_obeys_only_their_holders() {
    use std::os::unix::fs::PermissionsExt;
    let session = session_name("auth-by-hand");
    let claims = std::env::temp_dir().join(format!("{session}-claims"));
    let _ = std::fs::remove_dir_all(&claims);
    let node = NodeHandle::start_by_hand("iceoryx2", &session, &node_args("lockstep", "external"), &[("VTOL_SESSION_DIR", &claims)]);
    let dir = claims.join(format!("{session}.credentials"));
    let deadline = Instant::now() + WAIT;
    while !dir.join("operator.json").exists() {
        assert!(Instant::now() < deadline, "no credentials in {} within {WAIT:?}", dir.display());
        std::thread::sleep(Duration::from_millis(20));
    }
    let mode = |p: &Path| std::fs::metadata(p).unwrap().permissions().mode() & 0o777;
    assert_eq!(mode(&dir), 0o700, "{}", dir.display());
    assert_eq!(mode(&dir.join("actuators.json")), 0o600);

    // Unsigned, under the actuators' name: heard (nothing is encrypted), never obeyed.
    let mut intruder = Client::connect(&node, "actuators");
    let trim = intruder.trim_effectors();
    for _ in 0..20 {
        intruder.send_command(0, &trim);
    }
    let h = intruder.health_until("the unsigned commands counted", |h| h.rejections(RejectReason::Unauthenticated) >= 20);
    assert_eq!(h.step, 0, "the node stepped on an unsigned command: {h:?}");
    drop(intruder);

    let creds = vtol_bus::auth::Credentials::load(&dir.join("actuators.json")).unwrap();
    let mut actuators = Client::connect_with_credentials(&node, "actuators", Some(creds));
    let states = actuators.lockstep(0, 10, |_, _| trim.clone());
    assert_eq!(states.last().unwrap().header.step, 10);
    let summary = node.stop();
    // Ten steps obeyed; the command answering the tenth state may arrive before the stop
    // signal does (accepted, never stepped), so 11 is the same outcome.
    assert_eq!(json_u64(&summary, "steps"), 10, "{summary}");
    assert!((10..=11).contains(&json_u64(&summary, "commands_accepted")), "{summary}");
    assert!(!dir.exists(), "the node left its credentials behind in {}", dir.display());
    let _ = std::fs::remove_dir_all(&claims);
}
