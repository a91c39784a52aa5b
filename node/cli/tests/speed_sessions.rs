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
//!   log and result list the four switches; the same laws engaged by SimControl
//!   (`EngageLaw`, sent by the pilot's `[[event]] action = "engage"`) switch bit for bit as
//!   the pilot's requests do.

mod common;

use std::path::PathBuf;
use std::time::Duration;

use common::{root, run_session, run_session_as};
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

/// The law switches of `sessions/law_switch.toml` made by SimControl instead of the pilot's
/// input: its script with each `[[law]]` table an `[[event]] action = "engage"` (a SimControl
/// `EngageLaw`, published ahead of its step, engaged by the FCS at that step over the pilot's
/// mode, which stays 0). First 17 s of both (three switches: pitch ATT at 6 s, ACAH at 11 s,
/// yaw SAS at 16 s). The node's state streams are identical bit for bit (their digests); the
/// fcs logs and results list the same switches at the same steps, the fcs acknowledges each
/// request, the monitor tracks each axis under the law engaged, and the recording holds the
/// requests and their acknowledgements.
#[test]
fn laws_engaged_by_sim_control_switch_bit_for_bit_as_the_pilots_requests() {
    let dir = std::env::temp_dir().join(format!("vtol-e2e-engage-sim-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let sessions = root().join("sessions");
    let session = std::fs::read_to_string(sessions.join("law_switch.toml")).unwrap();
    let aircraft = root().join("aircraft/lift_cruise.toml");
    let session = session
        .replace("aircraft = \"../aircraft/lift_cruise.toml\"", &format!("aircraft = \"{}\"", aircraft.display()))
        .replace("script = \"law_switch_pilot.toml\"", "script = \"engage_pilot.toml\"");
    let pilot = std::fs::read_to_string(sessions.join("law_switch_pilot.toml")).unwrap();
    assert_eq!(pilot.matches("[[law]]\nat_s = ").count(), 4, "{pilot}");
    // The script's values are in the units of the laws it selects itself: without its
    // `[[law]]` events the 15 deg/s it holds from 12 s stay RCHH's (half pedal), where SAS's
    // (60 deg/s at full pedal) are a quarter pedal from 16 s: written here as 7.5 deg/s of
    // RCHH, the same pedal.
    let engage = pilot.replace("[[law]]\nat_s = ", "[[event]]\naction = \"engage\"\nat_s = ")
        + "\n[[yaw]]\nkind = \"step\"\nat_s = 16.0\nvalue = 7.5\n";
    std::fs::write(dir.join("engage.toml"), session).unwrap();
    std::fs::write(dir.join("engage_pilot.toml"), engage).unwrap();

    let limit = Duration::from_secs(300);
    let (by_pilot, out_pilot, _) = run_session_as("law_switch.toml", "engage-by-pilot", Some(7900), &["--duration-s", "17"], limit);
    let record = dir.join("engage.mcap");
    let args = ["--duration-s", "17", "--record", record.to_str().unwrap()];
    let engage_session = dir.join("engage.toml");
    let (by_sim, out_sim, describe) = run_session_as(engage_session.to_str().unwrap(), "engage-by-sim", Some(7910), &args, limit);
    every_row_passes(&by_sim, "engage.toml", &describe);
    assert_eq!(by_sim["node_state_digest"], by_pilot["node_state_digest"], "the state streams differ\n{describe}");
    assert!(by_sim["node_state_digest"].as_str().is_some_and(|d| !d.is_empty()), "{by_sim}");
    let rows = tracking(&by_sim);
    assert!(rows.iter().any(|t| t["axis"] == "pitch" && t["law"] == "att" && t["unit"] == "deg/s"), "{rows:?}");
    let sas = rows.iter().find(|t| t["axis"] == "yaw" && t["law"] == "sas").unwrap_or_else(|| panic!("{rows:?}"));
    assert!((sas["command"].as_f64().unwrap() - 15.0).abs() < 1e-9, "{sas}");

    let switches =
        ["step 6000 (6.000 s) pitch acah -> att", "step 11000 (11.000 s) pitch att -> acah", "step 16000 (16.000 s) yaw rchh -> sas"];
    let read = |out: &std::path::Path, f: &str| std::fs::read_to_string(out.join(f)).unwrap_or_default();
    let (log, result) = (read(&out_sim, "logs/fcs.log"), read(&out_sim, "results/fcs.json"));
    for sw in switches {
        assert!(log.contains(&format!("fcs: engaged {sw} (bumpless transfer)")), "fcs.log:\n{log}");
        assert!(result.contains(sw) && read(&out_pilot, "results/fcs.json").contains(sw), "results/fcs.json:\n{result}");
    }
    for (step, mode) in [(6000, "0x80000002"), (11000, "0x80000001"), (16000, "0x80000300")] {
        assert!(log.contains(&format!("fcs: step {step}: SimControl engage {mode} (sequence ")), "fcs.log:\n{log}");
    }
    assert!(result.contains("3 SimControl law engagements (0 refused)"), "{result}");

    // Recorded: the three requests on control/sim and the fcs's three acknowledgements.
    let info = common::vtol_output(&["recording", "info", record.to_str().unwrap(), "--json"]);
    let v: Value = serde_json::from_slice(&info.stdout).unwrap_or_else(|e| panic!("{e}: {}", common::output_text(&info)));
    let count = |suffix: &str| {
        v["channels"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["topic"].as_str().unwrap().ends_with(suffix))
            .map(|c| c["messages"].as_u64().unwrap())
    };
    assert_eq!((count("/control/sim"), count("/control/ack")), (Some(3), Some(3)), "{v}");
    for d in [&out_pilot, &out_sim, &dir] {
        let _ = std::fs::remove_dir_all(d);
    }
}
