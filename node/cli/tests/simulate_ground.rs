//! `vtol simulate` on the ground (DESIGN.md, the engine; `vtol_dynamics::ground`):
//! `--ground-height` puts the plane under the gear, `--on-ground` starts at rest on it.

mod common;

use common::{aircraft, vtol};

/// The tilt-wing (it has gear) started on a plane 3 m up stays on it: its CG starts and
/// ends within a metre above the plane (the gear's length, its springs' sag) after 2 s; without
/// the plane the same start sinks (its rotors at their references do not carry it).
#[test]
fn simulate_starts_on_the_ground_and_stays_on_it() {
    let tw = aircraft("tilt_wing.toml");
    let args = ["simulate", &tw, "--ground-height", "3", "--on-ground", "--dt", "0.002", "--steps", "1000", "--json"];
    let v = vtol(&args).ok().json();
    assert!(v["start"].as_str().unwrap().contains("on the ground"), "{v}");
    let z = v["final"]["position_ned_m"][2].as_f64().unwrap();
    assert!(z < -3.0 && z > -4.0, "CG at NED z {z} m, the plane at z = -3 m");
    // Without the plane the same start falls through.
    let free = vtol(&["simulate", &tw, "--altitude", "3", "--dt", "0.002", "--steps", "1000", "--json"]).ok().json();
    let fallen = free["final"]["position_ned_m"][2].as_f64().unwrap();
    assert!(fallen > z + 0.5, "free: NED z {fallen} m, on the ground {z} m");
    // `--on-ground` needs a plane.
    vtol(&["simulate", &tw, "--on-ground", "--steps", "10"]).failed();
}
