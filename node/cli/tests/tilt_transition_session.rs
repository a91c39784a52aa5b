//! The tandem tilt-rotor's conversion session (`sessions/tilt_transition.toml`): hover at
//! 50 m, accelerate to 24 m/s while the schedule tilts the wing-tip rotors forward along the
//! conversion corridor (the lift rotors unloaded, stopped and parked), hold, decelerate
//! while they tilt back, hover. `vtol run` in lockstep over iceoryx2 (its own session name
//! and base port 7730); the checks read the `summary.json` it writes. Run under
//! `flock /tmp/vtol-e2e.lock` beside the other end-to-end tests.

mod common;

use std::time::Duration;

use common::{assert_tracked_within_bands, distance_flown_m, run_session};

#[test]
fn tilt_transition_session_passes_its_bands_in_lockstep() {
    // 150 s simulated take 35 to 65 s here; 600 s is a hung session.
    let (s, out, describe) = run_session("tilt_transition.toml", None, Duration::from_secs(600));
    let bands = assert_tracked_within_bands(&s, &["altitude", "sideslip", "saturation", "speed"], &describe);
    // Measured on this machine: altitude 0.011 m, sideslip 0.01 deg, no saturation, the
    // airspeed within 0.033 m/s of its command 5 s after it; 1.77 km flown.
    let worst = |name: &str| bands.iter().find(|b| b["band"] == name).unwrap()["worst"].as_f64().unwrap();
    assert!(worst("altitude") < 1.0, "{bands:?}");
    assert!(worst("speed") < 0.5, "{bands:?}");
    assert!(distance_flown_m(&s) > 1500.0, "{}", s["last_position_ned"]);
    let _ = std::fs::remove_dir_all(&out);
}
