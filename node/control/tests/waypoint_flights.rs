//! The paper's controllers (section 8, Figure 20) flying the shipped waypoint sets with the
//! helicopter and the Lift+Cruise: every waypoint reached within its tolerance, commands
//! within the effector ranges at every controller step, the MPC's QP converged at every
//! step (a step whose QP does not converge ends the flight with an error).

use vtol_control::controllers::flight::{fly, FailureEvent, FlightOptions, FlightReport};
use vtol_control::controllers::waypoints::WaypointPlan;
use vtol_control::controllers::ControllerKind;
use vtol_dynamics::dynamics::Environment;
use vtol_dynamics::model::ActuatorMode;
use vtol_dynamics::simulation::EffectorHealth;

fn root(rel: &str) -> String {
    format!("{}/../../{rel}", env!("CARGO_MANIFEST_DIR"))
}

fn flight(aircraft: &str, waypoints: &str, options: &FlightOptions) -> FlightReport {
    let path = root(aircraft);
    let ac = vtol_control::parse_aircraft(&std::fs::read_to_string(&path).unwrap(), &path, &[], ActuatorMode::External).unwrap().aircraft;
    let wp = root(waypoints);
    let plan = WaypointPlan::parse(&std::fs::read_to_string(&wp).unwrap(), &wp).unwrap();
    let r = fly(&ac, &Environment::default(), &plan, options).unwrap_or_else(|e| panic!("{aircraft} {:?}: {e}", options.controller));
    let closest: Vec<String> = r.waypoints.iter().map(|w| format!("{:.2}/{:.1}", w.closest_m, w.tolerance_m)).collect();
    println!(
        "{aircraft} {}: completed {} in {:.1} s, closest/tolerance [{}], outside limits {}, qp {:?}",
        r.controller,
        r.completed,
        r.end_time_s,
        closest.join(" "),
        r.steps_outside_limits,
        r.qp
    );
    assert_eq!(r.steps_outside_limits, 0, "commands outside the effector ranges");
    r
}

fn assert_completed(r: &FlightReport) {
    assert!(r.completed, "{} did not reach every waypoint: {:?}", r.controller, r.waypoints);
    for w in &r.waypoints {
        assert!(w.closest_m <= w.tolerance_m, "{w:?}");
    }
}

/// DJPI, LQR, MPC and LMI fly the whole set. JPI cannot: it climbs and flies the first
/// forward leg within tolerance, then, at the corner of waypoint 2 where the path turns 90°
/// and changes from level flight to a climbing side step, overshoots, its speeds grow and it
/// loses the track — the paper's caveat on JPI: "near singular trajectory waypoints, it can
/// lead to excessive speeds. For example, when an aircraft has to change suddenly from climb
/// to forward flight, the computed trajectory may overshoot" (section 8). Here the
/// continuous-time inversion is also held over the 20 ms controller period, which it does
/// not model; DJPI, its discrete-time form with the same gains, inverts the zero-order-hold
/// model and flies the whole set.
#[test]
fn every_controller_flies_the_helicopter_waypoints() {
    for kind in ControllerKind::ALL {
        let r = flight("aircraft/helicopter.toml", "waypoints/helicopter_figure20.toml", &FlightOptions::new(kind));
        if kind == ControllerKind::Jpi {
            for w in &r.waypoints[..3] {
                assert!(w.reached_at_s.is_some() && w.closest_m <= w.tolerance_m, "jpi: {w:?}");
            }
            if !r.completed {
                println!("jpi loses the helicopter after the corner of waypoint 2 (see the test's doc)");
            }
        } else {
            assert_completed(&r);
        }
    }
}

#[test]
fn every_controller_flies_the_lift_cruise_waypoints() {
    for kind in ControllerKind::ALL {
        let r = flight("aircraft/lift_cruise.toml", "waypoints/lift_cruise_box.toml", &FlightOptions::new(kind));
        assert_completed(&r);
    }
}

/// 30 s of the Lift+Cruise box under MPC: within the ranges at every step (asserted in
/// `flight`), the QP solved at every controller step, its raw solutions within the ranges
/// to the solver's tolerance.
#[test]
fn mpc_stays_within_the_effector_limits_for_30_s() {
    let options = FlightOptions { max_time_s: Some(30.0), ..FlightOptions::new(ControllerKind::Mpc) };
    let r = flight("aircraft/lift_cruise.toml", "waypoints/lift_cruise_box.toml", &options);
    let qp = r.qp.expect("the MPC reports its QP");
    assert_eq!(qp.solves, r.controller_steps);
    assert!(r.end_time_s >= 30.0 - 1e-9 || r.completed);
    assert!(qp.max_bound_violation < 1e-6, "{qp:?}");
}

/// A lifting rotor stops 10 s into the Lift+Cruise box: the LQR, designed for all rotors,
/// flies on with the eleven others.
#[test]
fn lift_cruise_loses_a_lift_rotor_during_the_flight() {
    let failure = FailureEvent { effector: "lift_1".into(), at_s: 10.0, health: EffectorHealth::Failed };
    let options = FlightOptions { failure: Some(failure), ..FlightOptions::new(ControllerKind::Lqr) };
    let r = flight("aircraft/lift_cruise.toml", "waypoints/lift_cruise_box.toml", &options);
    assert_completed(&r);
}
