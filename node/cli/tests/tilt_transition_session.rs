//! The tandem tilt-rotor's conversion session (`sessions/tilt_transition.toml`): hover at
//! 50 m, accelerate to 24 m/s while the schedule tilts the wing-tip rotors forward along the
//! conversion corridor (the lift rotors unloaded, stopped and parked), hold, decelerate
//! while they tilt back, hover. `vtol run` in lockstep over iceoryx2 (its own session name
//! and base port 7730); the checks read the `summary.json` it writes. Run under
//! `flock /tmp/vtol-e2e.lock` beside the other end-to-end tests.

mod common;

use std::time::Duration;

use common::run_session;

#[test]
fn tilt_transition_session_passes_its_bands_in_lockstep() {
    // 150 s simulated take 35 to 65 s here; 600 s is a hung session.
    let (s, out, describe) = run_session("tilt_transition.toml", None, Duration::from_secs(600));
    for t in s["tracking"].as_array().expect("tracking") {
        assert_eq!(t["pass"], true, "command not tracked: {t}\n{describe}");
    }
    let bands = s["bands"].as_array().expect("bands");
    let names: Vec<&str> = bands.iter().map(|b| b["band"].as_str().unwrap()).collect();
    assert_eq!(names, ["altitude", "sideslip", "saturation", "speed"], "{bands:?}");
    for b in bands {
        assert_eq!(b["pass"], true, "band left: {b}\n{describe}");
    }
    // Measured on this machine: altitude 0.011 m, sideslip 0.01 deg, no saturation, the
    // airspeed within 0.033 m/s of its command 5 s after it; 1.77 km flown.
    let worst = |name: &str| bands.iter().find(|b| b["band"] == name).unwrap()["worst"].as_f64().unwrap();
    assert!(worst("altitude") < 1.0, "{bands:?}");
    assert!(worst("speed") < 0.5, "{bands:?}");
    let p = s["last_position_ned"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect::<Vec<_>>();
    assert!(p[0].hypot(p[1]) > 1500.0, "{p:?}");
    let _ = std::fs::remove_dir_all(&out);
}
