//! The default session across the envelope and with laws engaged in flight, `vtol run` in
//! lockstep over iceoryx2 (each run its own session name and zenoh base port); the checks
//! read the `summary.json` it writes, the fcs bridge's log and its result. Run under
//! `flock /tmp/vtol-e2e.lock` beside the other end-to-end tests.
//!
//! - `sessions/default_20.toml`, `default_30.toml` and `cruise.toml` (40 m/s): the default
//!   session's laws (ACAH pitch and roll about the trim attitude, RCHH, VRC) with the FCS
//!   and the allocation scheduled on airspeed, each flown through commands of its regime
//!   (the files say which). Bands: every command settles within 3 s in the monitor's band
//!   (attitude ±1° about trim, heading rate ±2°/s, climb rate ±0.2 m/s) and stays there;
//!   at 40 m/s the centred pitch stick holds the trim attitude (7.5° nose up) within 1°.
//! - `sessions/law_switch.toml`: the hover session with ATT engaged in pitch and SAS in yaw
//!   and back by the pilot script; every row (the new laws' included) passes, and the fcs
//!   log and result list the four switches.

mod common;

use std::path::PathBuf;
use std::time::Duration;

use common::run_session;
use serde_json::Value;

/// Runs `session` under its own name and base port ([`run_session`], 300 s at most: each
/// takes a few seconds here).
fn run(session: &str, port: u16) -> (Value, PathBuf, String) {
    run_session(session, Some(port), Duration::from_secs(300))
}

fn tracking(s: &Value) -> &Vec<Value> {
    s["tracking"].as_array().expect("tracking")
}

fn every_row_passes(s: &Value, session: &str, describe: &str) {
    for t in tracking(s) {
        assert_eq!(t["pass"], true, "{session}: command not tracked: {t}\n{describe}");
    }
}

#[test]
fn the_default_session_at_20_30_and_40_m_s_passes_the_bands_of_its_regime() {
    for (session, port) in [("default_20.toml", 7860), ("default_30.toml", 7870), ("cruise.toml", 7880)] {
        let (s, out, describe) = run(session, port);
        every_row_passes(&s, session, &describe);
        let rows = tracking(&s);
        // Every axis flew its law and was commanded (the turn, the climb; pitch off trim
        // at 20 and 30 m/s).
        let commanded = |axis: &str| rows.iter().any(|t| t["axis"] == axis && t["command"].as_f64().unwrap().abs() > 1e-9);
        for axis in ["roll", "yaw", "vertical"] {
            assert!(commanded(axis), "{session}: no {axis} command");
        }
        assert_eq!(commanded("pitch"), session != "cruise.toml", "{session}");
        assert!(rows.iter().all(|t| t["axis"] != "pitch" || t["law"] == "acah"), "{session}: ACAH in pitch");
        // At 40 m/s, the centred stick: the trim attitude held about its datum (a pitch
        // error measured from level would be 7.5°).
        if session == "cruise.toml" {
            let pitch = rows.iter().find(|t| t["axis"] == "pitch").unwrap();
            assert!(pitch["max_error_after_limit"].as_f64().unwrap() < 1.0, "{pitch}");
        }
        let _ = std::fs::remove_dir_all(&out);
    }
}

#[test]
fn laws_engaged_in_flight_by_the_pilot_script_are_tracked_logged_and_reported() {
    let session = "law_switch.toml";
    let (s, out, describe) = run(session, 7890);
    every_row_passes(&s, session, &describe);
    let rows = tracking(&s);
    let row = |axis: &str, law: &str, from_s: f64| {
        rows.iter().find(|t| t["axis"] == axis && t["law"] == law && (t["from_s"].as_f64().unwrap() - from_s).abs() < 1e-6)
    };
    // The new laws' rows, in their own units; ATT holds the attitude ACAH left (rate 0).
    let att = row("pitch", "att", 6.0).unwrap_or_else(|| panic!("no ATT row: {rows:?}"));
    assert_eq!(att["unit"], "deg/s");
    assert!(att["max_error_after_limit"].as_f64().unwrap() < 0.5, "{att}");
    assert!(row("pitch", "acah", 11.0).is_some() && row("yaw", "sas", 16.0).is_some() && row("yaw", "rchh", 23.0).is_some(), "{rows:?}");
    let switches = [
        "step 6000 (6.000 s) pitch acah -> att",
        "step 11000 (11.000 s) pitch att -> acah",
        "step 16000 (16.000 s) yaw rchh -> sas",
        "step 23000 (23.000 s) yaw sas -> rchh",
    ];
    let log = std::fs::read_to_string(out.join("logs/fcs.log")).unwrap_or_default();
    let result = std::fs::read_to_string(out.join("results/fcs.json")).unwrap_or_default();
    for sw in switches {
        assert!(log.contains(&format!("fcs: engaged {sw} (bumpless transfer)")), "fcs.log:\n{log}");
        assert!(result.contains(sw), "results/fcs.json:\n{result}");
    }
    assert!(result.contains("4 law switches in flight"), "{result}");
    let _ = std::fs::remove_dir_all(&out);
}
