//! The transition session (`sessions/transition.toml`): the Lift+Cruise from hover at 50 m
//! to 40 m/s on its pusher (lift rotors stopped and parked), a coordinated turn, back to hover,
//! with the wing-borne laws and the allocation weights scheduled on airspeed. `vtol run` in
//! lockstep over iceoryx2 (its own session name and base port 7660); the checks read the
//! `summary.json` it writes. The same session in realtime pacing, shortened to its first
//! 40 s (CI time). Run under `flock /tmp/vtol-e2e.lock` beside the other end-to-end tests.

mod common;

use std::sync::Mutex;
use std::time::Duration;

use common::{assert_tracked_within_bands, distance_flown_m, run_session, run_session_as};

/// The bands of `sessions/transition.toml`, in its order.
const BANDS: [&str; 4] = ["altitude", "sideslip", "saturation", "speed"];

/// One session at a time: both place their loop on core 0, and the realtime one must have
/// that core to itself (not the other test's lockstep loop).
static ONE_AT_A_TIME: Mutex<()> = Mutex::new(());

#[test]
fn transition_session_passes_its_bands_in_lockstep() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    // 160 s simulated take about 20 s here; 600 s is a hung session.
    let (s, out, describe) = run_session("transition.toml", None, Duration::from_secs(600));
    // Every band of the file, checked and passed.
    let bands = assert_tracked_within_bands(&s, &BANDS, &describe);
    // The speed band saw the 40 m/s command (its worst is where the command held longest).
    let speed = bands.iter().find(|b| b["band"] == "speed").unwrap();
    assert!(speed["worst"].as_f64().unwrap() < 1.0, "{speed}");
    // Flew forward: more than 2 km from the start.
    assert!(distance_flown_m(&s) > 2000.0, "{}", s["last_position_ned"]);
    let _ = std::fs::remove_dir_all(&out);
}

/// Realtime pacing (DESIGN.md "Pacing": absolute deadlines, overruns counted): the first
/// 40 s of the profile (hover, then the lever ramped to 28 m/s: the lift rotors slowing, the
/// coordinated-turn blend in), about 41 s of wall clock. What is checked:
/// - it keeps real time: the node's schedule is never moved (no deadline skipped after a
///   stall beyond the catch-up bound) and steps that start more than a period late
///   (overruns) are at most a quarter of the steps (on this shared 2-core VM, under the
///   lead's test load, about 8 % were measured: 3,075 of 40,000, the largest lateness
///   8.6 ms); each bridge answered up to the last step;
/// - it passes the bands it reaches: every band of the file checked and passed, every
///   stick command tracked, and it flew forward (more than 300 m; 436 m measured).
#[test]
fn transition_session_keeps_real_time_and_its_bands_for_40_s() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    const STEPS: u64 = 40_000;
    let args = ["--pacing", "realtime", "--duration-s", "40"];
    let (s, out, describe) = run_session_as("transition.toml", "transition-rt", None, &args, Duration::from_secs(240));
    assert_eq!(s["pacing"], "realtime", "{describe}");
    assert_eq!(s["ok"], true, "{}\n{describe}", s["reasons"]);
    let processes = s["processes"].as_array().expect("processes");
    let node = processes.iter().find(|p| p["name"] == "node").expect("node");
    let overruns = node["overruns"].as_u64().unwrap();
    println!(
        "realtime: {overruns} overruns of {STEPS} steps, {} skipped, largest lateness {:.2} ms",
        s["skipped_steps"],
        s["lateness_max_s"].as_f64().unwrap() * 1e3
    );
    assert_eq!(s["skipped_steps"], 0, "the schedule was moved after a stall: {node}\n{describe}");
    assert!(overruns <= STEPS / 4, "{overruns} overruns: {node}\n{describe}");
    for p in processes {
        assert_eq!(p["step"].as_u64(), Some(STEPS), "{} did not follow to the end: {p}", p["name"]);
    }
    assert_tracked_within_bands(&s, &BANDS, &describe);
    assert!(distance_flown_m(&s) > 300.0, "{}", s["last_position_ned"]);
    let _ = std::fs::remove_dir_all(&out);
}
