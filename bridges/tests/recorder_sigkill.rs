//! A recorder killed with SIGKILL mid-session: the recorder runs as its
//! own process (`vtol-bridge recorder`) on iceoryx2; the test publishes at about 1 kHz for
//! 3 s (5 topics), kills it, and checks that
//! - the stock Python reader reading linearly (no index: the file has no summary) recovers
//!   a contiguous prefix of every topic, in order and bit-exact, that contains every message
//!   published more than 1 s before the kill (the recorder flushes every 0.5 s, so the
//!   margin is the other 0.5 s: a chunk's compression and write, and scheduling);
//! - `recorder::file::repair` (what `vtol recording repair` runs) writes a file the stock
//!   indexed reader opens with its summary, holding the same messages.

mod recorder_common;

use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use recorder_common::*;
use vtol_bridges::recorder::file;

#[test]
fn sigkilled_recorder_leaves_a_file_stock_readers_recover_and_repair_completes() {
    let dir = temp_dir("rec-sigkill");
    let name = format!("rec_sigkill_{}", std::process::id());
    let session_path = write_session(&dir, &name, "iceoryx2", "");
    let plan = recorder_plan(&session_path);
    let plan_path = write_recorder_plan(&session_path);
    let log = std::fs::File::create(dir.join("recorder.log")).unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_vtol-bridge"))
        .arg("recorder")
        .arg("--plan")
        .arg(&plan_path)
        .current_dir(&dir)
        .stdout(Stdio::from(log.try_clone().unwrap()))
        .stderr(Stdio::from(log))
        .spawn()
        .expect("vtol-bridge");

    let bus = context_of(&plan, "testpub").connect().unwrap();
    let mut publisher = TestPublisher::new(&bus);
    let deadline = Instant::now() + Duration::from_secs(30);
    while !publisher.connected() {
        if Instant::now() >= deadline || child.try_wait().unwrap().is_some() {
            let _ = child.kill();
            panic!("the recorder never subscribed: {}", std::fs::read_to_string(dir.join("recorder.log")).unwrap_or_default());
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    // About 1 kHz for 3 s (paced in 10-step bursts: sleeps are coarse here).
    let mut sent: Vec<(Instant, Sent)> = Vec::new();
    let start = Instant::now();
    let steps = 3000u64;
    for step in 0..steps {
        let due = start + Duration::from_millis(step);
        if step % 10 == 0 {
            if let Some(wait) = due.checked_duration_since(Instant::now()) {
                std::thread::sleep(wait);
            }
        }
        let now = Instant::now();
        sent.extend(publisher.step(step).into_iter().map(|s| (now, s)));
    }
    let killed_at = Instant::now();
    child.kill().expect("SIGKILL");
    let _ = child.wait();

    let path = dir.join("rec.mcap");
    let buf = std::fs::read(&path).unwrap();
    assert!(!file::is_complete(&buf), "a killed recorder cannot have written its summary");
    let safe = killed_at - Duration::from_secs(1);
    let all: Vec<Sent> = sent.iter().map(|(_, s)| s.clone()).collect();
    let expected = by_topic(&all);

    // The stock reader, linear.
    let py = python_read(&path, true);
    println!("linear read of the killed recorder's file ended with: {}", py["error"]);
    let mut recovered = Vec::new();
    for (topic, msgs) in &expected {
        let n = check_python_channel(&py, topic, msgs, false);
        let must = sent.iter().filter(|(t, s)| &s.topic == topic && *t < safe).count();
        println!("{topic}: {n} of {} recovered, {must} published more than 1 s before the kill", msgs.len());
        assert!(n >= must, "{topic}: only {n} recovered, {must} were published more than 1 s before the kill");
        assert!(must > 0, "{topic}: the test published nothing early enough");
        recovered.push((topic.clone(), n));
    }

    // Repair, then the stock indexed reader on the result.
    let repaired = dir.join("rec.repaired.mcap");
    let report = file::repair(&buf, &repaired).unwrap();
    println!("repair: {report}");
    let py2 = python_read(&repaired, false);
    assert_eq!(py2["has_summary"], true, "the repaired file is indexed");
    assert!(py2["error"].is_null(), "{}", py2["error"]);
    for (topic, n) in &recovered {
        check_python_channel(&py2, topic, &expected[topic][..*n], true);
    }
    let _ = std::fs::remove_dir_all(&dir);
}
