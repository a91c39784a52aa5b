//! Third-party parsers behind a guard. Some assert on malformed input that they should
//! reject, found by the fuzz targets in `fuzz/`: toml_edit 0.23 ("setting a key should set a
//! prefix", `parser/document.rs`, on aircraft files) and mcap 0.26 (an attachment record
//! shorter than its own header, `read.rs`, on recordings). A reader of users' files answers
//! such a file with an error, so those parses run under `catch_unwind`, with the panic's
//! message kept off stderr (the user gets the error, not a panic report).

use std::cell::Cell;
use std::panic::{self, AssertUnwindSafe};
use std::sync::Once;

thread_local! {
    /// Set while this thread runs a guarded parse: its panic is an answer, not a crash.
    static GUARDED: Cell<bool> = const { Cell::new(false) };
}

/// Installs, once per process, a panic hook that stays silent for guarded parses and hands
/// every other panic to the hook that was there before (the default, a test harness's,
/// libFuzzer's).
fn install_hook() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        let previous = panic::take_hook();
        panic::set_hook(Box::new(move |info| {
            if !GUARDED.with(Cell::get) {
                previous(info);
            }
        }));
    });
}

/// Runs the parse `f`; a panic inside it becomes `Err` with the panic's message.
pub fn parse_without_panics<T>(f: impl FnOnce() -> T) -> Result<T, String> {
    install_hook();
    let was = GUARDED.with(|g| g.replace(true));
    let result = panic::catch_unwind(AssertUnwindSafe(f));
    GUARDED.with(|g| g.set(was));
    result.map_err(|payload| match (payload.downcast_ref::<&str>(), payload.downcast_ref::<String>()) {
        (Some(s), _) => s.to_string(),
        (_, Some(s)) => s.clone(),
        _ => "a panic without a message".to_string(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_panic_in_the_parse_is_an_error_and_the_rest_is_unchanged() {
        assert_eq!(parse_without_panics(|| 1 + 1), Ok(2));
        let e = parse_without_panics(|| -> u32 { panic!("setting a key should set a prefix") });
        assert_eq!(e, Err("setting a key should set a prefix".to_string()));
        // A panic outside a guarded parse still reaches the previous hook and unwinds.
        assert!(std::panic::catch_unwind(|| panic!("outside")).is_err());
        assert_eq!(parse_without_panics(|| "ok"), Ok("ok"), "the guard is reset after a panic");
    }
}
