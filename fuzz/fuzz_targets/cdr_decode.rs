#![no_main]
//! `entries::cdr_decode`: Ok or a clean error for any input; a panic is a crash.

#[allow(dead_code)]
#[path = "../../node/cli/tests/robustness/entries.rs"]
mod entries;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let _ = entries::cdr_decode(data);
});
