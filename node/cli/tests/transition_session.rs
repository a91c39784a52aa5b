//! The transition session (`sessions/transition.toml`): the Lift+Cruise from hover at 50 m
//! to 40 m/s on its pusher (lift rotors stopped and parked), a coordinated turn, back to hover,
//! with the wing-borne laws and the allocation weights scheduled on airspeed. `vtol run` in
//! lockstep over iceoryx2 (its own session name and base port 7660); the checks read the
//! `summary.json` it writes. Run under `flock /tmp/vtol-e2e.lock` beside the other
//! end-to-end tests.

mod common;

use std::time::Duration;

use common::run_session;

#[test]
fn transition_session_passes_its_bands_in_lockstep() {
    // 160 s simulated take about 20 s here; 600 s is a hung session.
    let (s, out, describe) = run_session("transition.toml", None, Duration::from_secs(600));
    for t in s["tracking"].as_array().expect("tracking") {
        assert_eq!(t["pass"], true, "command not tracked: {t}\n{describe}");
    }
    // Every band of the file, checked and passed.
    let bands = s["bands"].as_array().expect("bands");
    let names: Vec<&str> = bands.iter().map(|b| b["band"].as_str().unwrap()).collect();
    assert_eq!(names, ["altitude", "sideslip", "saturation", "speed"], "{bands:?}");
    for b in bands {
        assert_eq!(b["pass"], true, "band left: {b}\n{describe}");
    }
    // The speed band saw the 40 m/s command (its worst is where the command held longest).
    let speed = bands.iter().find(|b| b["band"] == "speed").unwrap();
    assert!(speed["worst"].as_f64().unwrap() < 1.0, "{speed}");
    // Flew forward: more than 2 km from the start.
    let p = s["last_position_ned"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect::<Vec<_>>();
    assert!(p[0].hypot(p[1]) > 2000.0, "{p:?}");
    let _ = std::fs::remove_dir_all(&out);
}
