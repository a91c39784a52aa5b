//! A client no one here wrote: the Python `eclipse-zenoh` script in tests/python/ subscribes
//! to the node's state, decodes it with rosbags' stock CDR codec from the published
//! `.msg` schema text, and sends one SimControl (installed by tests/run).
#![allow(clippy::field_reassign_with_default)]

mod common;
#[path = "../../../tests/support/python.rs"]
mod python;

use std::time::Duration;

use common::*;
use vtol_messages::{MessageKind, FORMAT_VERSION};

#[test]
fn python_eclipse_zenoh_client_decodes_state_and_sends_simcontrol() {
    let mut python = python::python_with(&["zenoh", "rosbags"]);
    let session = session_name("python-client");
    let node = NodeHandle::start("zenoh", &session, &node_args("realtime", "internal"));
    let dir = std::env::temp_dir().join(&session);
    std::fs::create_dir_all(&dir).unwrap();
    for kind in [MessageKind::AircraftState, MessageKind::SimControl] {
        std::fs::write(dir.join(format!("{}.msg", kind.ros_name())), kind.mcap_schema_text()).unwrap();
    }
    let script = repo_root().join("tests/python/node_client.py");
    let child = python
        .arg(&script)
        .args(["--endpoint", node.endpoint.as_deref().unwrap(), "--session", &session])
        .arg("--schemas")
        .arg(&dir)
        .args(["--format-version", &FORMAT_VERSION.to_string(), "--timeout", "40"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("the Python client starts");
    let out = python::finish_within(child, Duration::from_secs(60), "the Python client");
    let _ = std::fs::remove_dir_all(&dir);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "python client failed: {}\n{}", stdout, String::from_utf8_lossy(&out.stderr));
    assert!(stdout.contains("\"wind_ned\": [1.5, -0.5, 0.0]"), "{stdout}");
    println!("python client: {stdout}");
    let summary = node.stop();
    assert!(summary.contains("\"controls_accepted\":"), "{summary}");
    assert!(!summary.contains("\"controls_accepted\":0"), "{summary}");
}
