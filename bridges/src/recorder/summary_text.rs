//! What `vtol recording info` prints of a recording: size and completeness, durations,
//! the session metadata, the channels, the recorder's counts and attachments.

use std::fmt::Write;
use std::path::Path;

use super::file::RecordingSummary;
use super::{COMPLETENESS_METADATA, COUNTS_METADATA, SESSION_METADATA};

impl RecordingSummary {
    /// The summary as text, the file named `path`.
    pub fn text(&self, path: &Path) -> String {
        let s = self;
        let mut o = String::new();
        let _ = writeln!(o, "{}: {} bytes, {} messages on {} channels", path.display(), s.file_bytes, s.messages, s.channels.len());
        match (&s.complete, &s.scan.stopped_by) {
            (true, _) => {
                let _ = writeln!(o, "complete: yes (summary section and footer: indexed readers open it)");
            }
            (false, Some(why)) => {
                let _ = writeln!(o, "complete: no, truncated or damaged ({why}); `vtol recording repair` rewrites it");
            }
            (false, None) => {
                let _ = writeln!(o, "complete: no (no summary); `vtol recording repair` rewrites it");
            }
        }
        let _ = writeln!(o, "duration: {:.3} s simulated, {:.3} s wall clock", s.sim_duration_s, s.wall_duration_s);
        if let Some(m) = s.metadata.get(SESSION_METADATA) {
            let _ = writeln!(o, "session:");
            for (k, v) in m {
                if k.ends_with("_text") {
                    let _ = writeln!(o, "  {k:<16} ({} lines)", v.lines().count());
                } else {
                    let _ = writeln!(o, "  {k:<16} {v}");
                }
            }
        }
        let _ = writeln!(o, "channels:");
        let _ = writeln!(o, "  {:>3} {:<44} {:<34} {:<5} {:>9} {:>10}", "id", "topic", "schema", "enc", "messages", "sim s");
        for c in &s.channels {
            let sim = c.publish_time_ns.map(|(a, b)| format!("{:.3}", (b - a) as f64 * 1e-9)).unwrap_or_default();
            let _ = writeln!(o, "  {:>3} {:<44} {:<34} {:<5} {:>9} {:>10}", c.id, c.topic, c.schema, c.encoding, c.messages, sim);
        }
        match s.metadata.get(COUNTS_METADATA) {
            Some(m) => {
                let _ = writeln!(o, "recorder counts (per channel, publisher id, epoch):");
                for (k, v) in m {
                    let _ = writeln!(o, "  {k}: {v}");
                }
            }
            None => {
                let _ = writeln!(o, "recorder counts: none (the recorder did not stop cleanly)");
            }
        }
        if let Some(m) = s.metadata.get(COMPLETENESS_METADATA) {
            match m.get("complete").map(String::as_str) {
                Some("true") => {
                    let _ = writeln!(o, "whole session recorded: yes");
                }
                _ => {
                    let reasons = m.get("reasons").map_or(String::new(), |r| r.replace('\n', "; "));
                    let _ = writeln!(o, "whole session recorded: NO ({reasons})");
                }
            }
        }
        if let Some(m) = s.metadata.get("repair") {
            let _ = writeln!(o, "repaired: {}", m.iter().map(|(k, v)| format!("{k}={v}")).collect::<Vec<_>>().join(" "));
        }
        for (name, media, bytes) in &s.attachments {
            let _ = writeln!(o, "attachment: {name} ({media}, {bytes} bytes)");
        }
        o
    }
}
