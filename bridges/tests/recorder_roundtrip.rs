//! The recorder over the in-process transport: the test publishes known values with known
//! sequence numbers on five topics (3000 steps: 4 × 3000 + 300 messages, Loads every 10
//! steps), stops the recorder, and reads the file back (a) with the mcap crate: every message
//! there, in order, CDR bytes identical to what was published, metadata and attachments; and
//! (b) with the stock Python readers (`mcap` + `mcap-ros2-support`): same counts, order,
//! sequence numbers and field bits.

mod recorder_common;

use std::collections::BTreeMap;

use recorder_common::*;
use vtol_bridges::recorder::{self, file};
use vtol_messages::{AircraftState, Message};

const STEPS: u64 = 3000;

/// (MCAP sequence, log time, publish time, payload) per topic.
type Read = BTreeMap<String, Vec<(u32, u64, u64, Vec<u8>)>>;

#[test]
fn in_process_recording_reads_back_bit_exact_with_rust_and_stock_python() {
    let dir = temp_dir("rec-roundtrip");
    let name = format!("rec_roundtrip_{}", std::process::id());
    let (session_path, report, sent) = record_in_process(&dir, &name, STEPS, "");
    println!("{report}");
    let path = dir.join("rec.mcap");
    assert_eq!(report.path, path);
    let expected = by_topic(&sent);

    // The recorder's own counts: every message, no gaps, one stream per topic.
    for (topic, msgs) in &expected {
        let streams: Vec<_> = report.counts.streams.iter().filter(|((t, _, _), _)| t == topic).collect();
        assert_eq!(streams.len(), 1, "{topic}: one (publisher, epoch)");
        let c = streams[0].1;
        assert_eq!(c.messages, msgs.len() as u64, "{topic}: counted");
        assert_eq!((c.first_sequence, c.last_sequence, c.gaps), (0, msgs.len() as u64 - 1, 0), "{topic}");
    }

    // (a) the mcap crate.
    let buf = std::fs::read(&path).unwrap();
    assert!(file::is_complete(&buf), "the file has its summary and footer");
    let mut got: Read = BTreeMap::new();
    let mut last_log = 0;
    let mut pose = 0;
    let mut scene = 0u64;
    for m in mcap::MessageStream::new(&buf).unwrap() {
        let m = m.unwrap();
        assert!(m.log_time > last_log, "log_time strictly increasing in file order");
        last_log = m.log_time;
        if m.channel.message_encoding == "json" {
            if m.channel.topic.ends_with("foxglove/scene") {
                scene += 1;
            } else {
                pose += 1;
            }
            continue;
        }
        let schema = m.channel.schema.as_ref().expect("schema");
        assert_eq!(schema.encoding, "ros2msg");
        assert_eq!(m.channel.message_encoding, "cdr");
        got.entry(m.channel.topic.clone()).or_default().push((m.sequence, m.log_time, m.publish_time, m.data.to_vec()));
    }
    for (topic, msgs) in &expected {
        let g = got.get(topic).unwrap_or_else(|| panic!("{topic} missing"));
        assert_eq!(g.len(), msgs.len(), "{topic}: count");
        for (i, (r, e)) in g.iter().zip(msgs).enumerate() {
            assert_eq!(r.0 as u64, e.seq, "{topic} #{i}: order");
            assert_eq!(r.2, e.step * 1_000_000, "{topic} #{i}: publish_time");
            assert_eq!(r.3, e.cdr, "{topic} #{i}: bytes");
        }
    }
    // A state decodes to the published one, bit for bit (NaN payload and -0.0 included).
    let state_topic = &publisher_topic(&expected, "aircraft/state");
    let first = AircraftState::decode_cdr(&got[state_topic][2].3).unwrap();
    assert_eq!(first.position_ned[0].to_bits(), val(2, 0).to_bits());
    // Pose channels: both, every 10th state step.
    assert_eq!(pose, 2 * STEPS / 10);
    // The live viewer's scene (docs/viewer.md), every 100th state step.
    assert_eq!(scene, STEPS.div_ceil(100));

    let summary = file::summarize(&buf).unwrap();
    assert!(summary.complete);
    assert!((summary.sim_duration_s - (STEPS - 1) as f64 * 1e-3).abs() < 1e-9, "sim duration {}", summary.sim_duration_s);
    let meta = &summary.metadata[recorder::SESSION_METADATA];
    assert_eq!(meta["session_text"], std::fs::read_to_string(&session_path).unwrap());
    assert_eq!(meta["aircraft_text"], std::fs::read_to_string(aircraft()).unwrap());
    assert_eq!(meta["transport"], "in_process");
    assert_eq!(meta["dt_ns"], "1000000");
    assert_eq!(summary.metadata[recorder::COUNTS_METADATA]["total_gaps"], "0");
    let names: Vec<&str> = summary.attachments.iter().map(|a| a.0.as_str()).collect();
    assert_eq!(names, ["quadrotor.toml", "pilot.toml"]);

    // (b) the stock Python readers, indexed (the file is complete).
    let py = python_read(&path, false);
    assert_eq!(py["has_summary"], true);
    assert!(py["error"].is_null(), "{}", py["error"]);
    for (topic, msgs) in &expected {
        check_python_channel(&py, topic, msgs, true);
    }
    assert_eq!(py["channels"][format!("vtol/{name}/foxglove/transform")]["count"].as_u64(), Some(STEPS / 10));
    let _ = std::fs::remove_dir_all(&dir);
}

fn publisher_topic(expected: &BTreeMap<String, Vec<Sent>>, suffix: &str) -> String {
    expected.keys().find(|k| k.ends_with(suffix)).cloned().unwrap()
}
