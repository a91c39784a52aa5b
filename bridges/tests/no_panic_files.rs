//! Property: a pilot script with any values (a few leaves of the stock files replaced by
//! extreme or ill-typed values, `vtol_dynamics::mutate`) loads, or is refused with an error
//! that names the file; never a panic (the session file's twin is vtol-node's
//! `tests/session_files.rs`). Bounded: a fixed number of seeded cases. And damaged MCAP
//! files found by the fuzzer.

use std::path::{Path, PathBuf};

use vtol_bridges::context::load_aircraft;
use vtol_control::laws::{CommandScaling, Law, LawSelection};
use vtol_control::pilot::script::PilotScript;
use vtol_dynamics::model::ActuatorMode;
use vtol_dynamics::mutate::{mutate, SplitMix64};

const CASES: usize = 400;

fn sessions() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../sessions")
}

#[test]
fn pilot_scripts_with_mutated_values_load_or_are_refused_clearly() {
    // The default session's aircraft and laws (`sessions/default.toml`).
    let aircraft = load_aircraft(&sessions().join("../aircraft/lift_cruise.toml"), &[], ActuatorMode::External).unwrap().aircraft;
    let laws = &LawSelection { pitch: Law::Acah, roll: Law::Acah, yaw: Law::Rchh, vertical: Law::Vrc, speed: None };
    let scaling = &CommandScaling::default();
    let mut rng = SplitMix64(0x9170);
    let (mut ok, mut refused) = (0, 0);
    for file in ["default_pilot.toml", "rotor_failure_pilot.toml"] {
        let text = std::fs::read_to_string(sessions().join(file)).unwrap();
        for case in 0..CASES / 2 {
            let count = 1 + rng.below(3);
            let mutated = mutate(&text, count, &mut || rng.next_u64());
            match PilotScript::parse(&mutated, Path::new("p.toml"), laws, scaling, &aircraft) {
                Err(e) => {
                    refused += 1;
                    let e = e.to_string();
                    assert!(e.starts_with("p.toml"), "case {case} of {file}: {e}");
                    assert!(e.len() < 2_000, "case {case} of {file}: a {} byte message", e.len());
                }
                Ok(s) => {
                    ok += 1;
                    // Sampling the script over the session cannot panic either.
                    for k in 0..50 {
                        let _ = s.input_at(k as f64 * 0.7);
                    }
                }
            }
        }
    }
    assert!(ok > 20 && refused > 50, "ok {ok}, refused {refused}");
}

/// A damaged file of nothing but a header (found by the `mcap` fuzz target): its repair has
/// no message and writes a chunk smaller than a chunk's own header; that file must scan to
/// its end and be complete (the scanner bounded each record by the chunk's uncompressed size
/// alone, and refused it).
#[test]
fn the_repair_of_a_file_with_nothing_recoverable_scans_to_its_end() {
    use vtol_bridges::recorder::file;
    let input = std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/repair_of_a_header_only_file.mcap")).unwrap();
    let out = std::env::temp_dir().join(format!("vtol-repair-header-only-{}.mcap", std::process::id()));
    let report = file::repair(&input, &out).expect("a repair with nothing to recover still writes a file");
    let repaired = std::fs::read(&out).unwrap();
    let _ = std::fs::remove_file(&out);
    let end = file::scan(&repaired, &mut |_| Ok(())).expect("the repaired file is MCAP");
    assert!(end.data_end && end.stopped_by.is_none(), "{end:?} ({report:?})");
    assert!(file::is_complete(&repaired));
}

/// A file with an attachment record shorter than its own header (found by the `mcap` fuzz
/// target; mcap's record parser panicked on it): every reader of recordings refuses it with
/// an error or a scan that stops there, without a panic.
#[test]
fn an_attachment_shorter_than_its_header_stops_the_scan_without_a_panic() {
    use vtol_bridges::recorder::file;
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/attachment_shorter_than_its_header.mcap");
    let input = std::fs::read(path).unwrap();
    let all = std::panic::catch_unwind(|| {
        let end = file::scan(&input, &mut |_| Ok(()));
        let _ = file::is_complete(&input);
        let _ = file::summarize(&input);
        let out = std::env::temp_dir().join(format!("vtol-short-attachment-{}.mcap", std::process::id()));
        let _ = file::repair(&input, &out);
        let _ = std::fs::remove_file(&out);
        end
    });
    let end = all.expect("no panic").expect("an MCAP file");
    assert!(end.stopped_by.is_some(), "the damaged record stops the scan: {end:?}");
}
