//! Property: a session file with any values (a few leaves of the stock file replaced by
//! extreme or ill-typed values, `vtol_dynamics::mutate`) loads, or is refused with an error
//! that names the file; never a panic. What loads has every duration within what a
//! `Duration` holds and a bounded step count, so nothing downstream can panic on a
//! conversion or loop for ever. Bounded: a fixed number of seeded cases.

use std::path::{Path, PathBuf};
use std::time::Duration;

use vtol_dynamics::limits::MAX_STEPS;
use vtol_dynamics::mutate::{mutate, SplitMix64};
use vtol_node::session::Session;

const CASES: usize = 400;

fn sessions() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../sessions")
}

#[test]
fn session_files_with_mutated_values_load_or_are_refused_clearly() {
    let text = std::fs::read_to_string(sessions().join("default.toml")).unwrap();
    // Every table with its defaults written out, so that every key is mutated.
    let text = format!(
        "{text}\n[recording]\nenabled = true\nflush_s = 0.5\npose_every = 10\nzstd_level = 1\nqueue_depth = 4096\n\
         [supervision]\nconnect_timeout_s = 60.0\nmax_restarts = 3\nprogress_s = 1.0\nmax_wall_s = 0.0\n"
    );
    Session::parse(&text, Path::new("s.toml")).expect("the base text is valid");
    let mut rng = SplitMix64(0x5E55);
    let (mut ok, mut refused) = (0, 0);
    for case in 0..CASES {
        let count = 1 + rng.below(3);
        let mutated = mutate(&text, count, &mut || rng.next_u64());
        match Session::parse(&mutated, Path::new("s.toml")) {
            Err(e) => {
                refused += 1;
                let e = e.to_string();
                assert!(e.starts_with("s.toml"), "case {case}: {e}");
                assert!(!e.starts_with("s.toml:0:"), "case {case}: line 0: {e}");
                assert!(e.len() < 2_000, "case {case}: a {} byte message", e.len());
            }
            Ok(s) => {
                ok += 1;
                let f = &s.file;
                let sv = &f.supervision;
                for (key, v) in [
                    ("duration_s", f.duration_s),
                    ("connect_timeout_s", sv.connect_timeout_s),
                    ("progress_s", sv.progress_s),
                    ("max_wall_s", sv.max_wall_s),
                    ("flush_s", f.recording.flush_s),
                    ("command_timeout_s", f.node.command_timeout_s),
                    ("dt_s / realtime_factor", f.dt_s / f.realtime_factor),
                ] {
                    assert!(Duration::try_from_secs_f64(v).is_ok(), "case {case}: {key} = {v} loaded");
                }
                assert!(s.steps() <= MAX_STEPS, "case {case}: {} steps", s.steps());
            }
        }
    }
    assert!(ok > 10 && refused > 100, "ok {ok}, refused {refused}");
}
