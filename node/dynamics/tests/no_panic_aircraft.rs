//! Property: an aircraft file with any values (a few leaves of each example replaced by
//! extreme or ill-typed values, `vtol_dynamics::mutate`) parses and builds, or is refused
//! with an error that names the file; never a panic. What builds is evaluated once (f(x, u)
//! at rest, effectors at their minimum) without a panic. Bounded: a fixed number of seeded
//! cases per file, each a fraction of a millisecond.

use std::path::PathBuf;

use vtol_dynamics::description;
use vtol_dynamics::dynamics::{evaluate, Diagnostics, Environment};
use vtol_dynamics::model::{ActuatorMode, Aircraft};
use vtol_dynamics::mutate::{mutate, SplitMix64};
use vtol_dynamics::state::RigidBody;

const CASES_PER_FILE: usize = 150;

fn aircraft_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../aircraft")
}

#[test]
fn aircraft_files_with_mutated_values_build_or_are_refused_clearly() {
    let mut refused = 0;
    let mut built = 0;
    for file in ["quadrotor.toml", "lift_cruise.toml", "helicopter.toml", "tandem_tilt.toml"] {
        let text = std::fs::read_to_string(aircraft_dir().join(file)).unwrap();
        let mut rng = SplitMix64(0x5EED ^ file.len() as u64);
        for case in 0..CASES_PER_FILE {
            let count = 1 + rng.below(3);
            let mutated = mutate(&text, count, &mut || rng.next_u64());
            // Description errors name the file; build errors (mass properties of the whole)
            // are prefixed with it by the callers, as `vtol check` does.
            let outcome = description::parse(&mutated, file, &[])
                .map_err(|e| e.to_string())
                .and_then(|d| Aircraft::build(&d, ActuatorMode::External).map_err(|e| format!("{file}: {e}")));
            match outcome {
                Err(e) => {
                    refused += 1;
                    assert!(e.contains(file), "case {case} of {file}: the error does not name the file: {e}");
                    // A 100 kB string value is not echoed back whole.
                    assert!(e.len() < 20_000, "case {case} of {file}: a {} byte message: {}", e.len(), &e[..e.len().min(600)]);
                }
                Ok(ac) => {
                    built += 1;
                    let mut x = vec![0.0; ac.n_states()];
                    RigidBody::at_rest().write(&mut x);
                    let u: Vec<f64> = ac.effectors.iter().map(|e| e.min).collect();
                    let mut dx = vec![0.0; x.len()];
                    let mut diag = Diagnostics::new(&ac);
                    evaluate(&ac, &x, &u, &Environment::default(), &mut dx, &mut diag);
                }
            }
        }
    }
    // Both outcomes occur: the mutations reach the checks, and not only the syntax.
    assert!(refused > 100 && built > 10, "refused {refused}, built {built}");
}

/// A file on which toml_edit's own parser panics (found by the `aircraft` fuzz target,
/// minimized by libFuzzer; kept as bytes, read as the fuzz entry reads them) is refused as a
/// syntax error of that file, with no panic.
#[test]
fn a_file_the_toml_parser_itself_panics_on_is_a_syntax_error() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/toml_edit_panic.bin");
    let bytes = std::fs::read(&path).unwrap();
    let text = String::from_utf8_lossy(&bytes);
    let parsed = std::panic::catch_unwind(|| description::parse(&text, "crash.toml", &[]).map(|_| ()));
    let err = parsed.expect("no panic").expect_err("not an aircraft");
    let message = err.to_string();
    assert!(message.contains("crash.toml"), "{message}");
    assert!(matches!(err, description::DescriptionError::Syntax { .. }), "{message}");
}
