//! `vtol recording info` and `vtol recording repair` on a real recording (made in-process by
//! the recorder, many small chunks: `flush_s = 0.001`) and on a copy cut in the middle of
//! its data section: info says complete / not complete with the right counts; repair
//! recovers a prefix of every channel and writes a file the stock Python indexed reader
//! (`mcap` + `mcap-ros2-support`) opens with its summary, values bit-exact.

#[path = "../../../bridges/tests/recorder_common/mod.rs"]
mod recorder_common;

use std::process::Command;

use recorder_common::*;
use serde_json::Value;

fn vtol(args: &[&std::ffi::OsStr]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_vtol")).args(args).output().expect("vtol");
    (out.status.success(), String::from_utf8_lossy(&out.stdout).into_owned(), String::from_utf8_lossy(&out.stderr).into_owned())
}

#[test]
fn info_and_repair_of_a_complete_and_a_truncated_recording() {
    let dir = temp_dir("rec-cli");
    let name = format!("rec_cli_{}", std::process::id());
    let steps = 1000;
    let (_, _, sent) = record_in_process(&dir, &name, steps, "flush_s = 0.001\n");
    let expected = by_topic(&sent);
    let path = dir.join("rec.mcap");

    let (ok, text, err) = vtol(&["recording".as_ref(), "info".as_ref(), path.as_os_str()]);
    assert!(ok, "{err}");
    println!("{text}");
    assert!(text.contains("complete: yes"), "{text}");
    assert!(text.contains(&format!("vtol/{name}/aircraft/state")), "{text}");
    assert!(text.contains("total_gaps: 0"), "{text}");
    let (ok, json, err) = vtol(&["recording".as_ref(), "info".as_ref(), path.as_os_str(), "--json".as_ref()]);
    assert!(ok, "{err}");
    let info: Value = serde_json::from_str(&json).unwrap();
    for (topic, msgs) in &expected {
        let ch = info["channels"].as_array().unwrap().iter().find(|c| &c["topic"] == topic).expect("channel");
        assert_eq!(ch["messages"].as_u64(), Some(msgs.len() as u64), "{topic}");
    }
    assert!((info["sim_duration_s"].as_f64().unwrap() - (steps - 1) as f64 * 1e-3).abs() < 1e-9);

    // Cut in the middle: what a recorder killed mid-write leaves (or worse: mid-chunk).
    let buf = std::fs::read(&path).unwrap();
    let cut = dir.join("cut.mcap");
    std::fs::write(&cut, &buf[..buf.len() * 6 / 10]).unwrap();
    let (ok, text, err) = vtol(&["recording".as_ref(), "info".as_ref(), cut.as_os_str()]);
    assert!(ok, "{err}");
    assert!(text.contains("complete: no"), "{text}");

    let fixed = dir.join("fixed.mcap");
    let (ok, text, err) = vtol(&["recording".as_ref(), "repair".as_ref(), cut.as_os_str(), "-o".as_ref(), fixed.as_os_str()]);
    assert!(ok, "{err}");
    println!("{text}");
    assert!(text.contains("recovered"), "{text}");
    let (ok, text, _) = vtol(&["recording".as_ref(), "info".as_ref(), fixed.as_os_str()]);
    assert!(ok && text.contains("complete: yes"), "{text}");
    // Repairing onto the input is refused.
    let (ok, _, err) = vtol(&["recording".as_ref(), "repair".as_ref(), cut.as_os_str(), "-o".as_ref(), cut.as_os_str()]);
    assert!(!ok && err.contains("is the input"), "{err}");

    let py = python_read(&fixed, false);
    assert_eq!(py["has_summary"], true);
    assert!(py["error"].is_null(), "{}", py["error"]);
    for (topic, msgs) in &expected {
        let n = check_python_channel(&py, topic, msgs, false);
        assert!(n > 0 && n < msgs.len(), "{topic}: {n} of {} recovered from 60 % of the file", msgs.len());
    }
    let _ = std::fs::remove_dir_all(&dir);
}
