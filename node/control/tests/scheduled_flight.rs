//! The controllers re-designed along the trajectory ([`vtol_control::controllers::schedule`]):
//! the Lift+Cruise accelerates from hover to 30 m/s and brakes to a hover again under LQR,
//! with a design every 5 m/s of airspeed and blended commands at each switch.

use vtol_control::controllers::flight::{fly, FlightOptions, FlightReport};
use vtol_control::controllers::schedule::command_rates;
use vtol_control::controllers::waypoints::WaypointPlan;
use vtol_control::controllers::{ControllerKind, Limits};
use vtol_dynamics::dynamics::Environment;
use vtol_dynamics::model::{ActuatorMode, Aircraft};

fn root(rel: &str) -> String {
    format!("{}/../../{rel}", env!("CARGO_MANIFEST_DIR"))
}

fn lift_cruise() -> Aircraft {
    let path = root("aircraft/lift_cruise.toml");
    vtol_control::parse_aircraft(&std::fs::read_to_string(&path).unwrap(), &path, &[], ActuatorMode::External).unwrap().aircraft
}

fn transition(options: &FlightOptions) -> FlightReport {
    let wp = root("waypoints/lift_cruise_transition.toml");
    let plan = WaypointPlan::parse(&std::fs::read_to_string(&wp).unwrap(), &wp).unwrap();
    let r = fly(&lift_cruise(), &Environment::default(), &plan, options).unwrap();
    let fastest = r.samples.iter().map(|s| glam::DVec3::from(s.velocity_ned).length()).fold(0.0, f64::max);
    println!(
        "schedule {:?}: completed {} in {:.1} s, fastest {fastest:.1} m/s, outside limits {}\n{}",
        options.schedule.is_some(),
        r.completed,
        r.end_time_s,
        r.steps_outside_limits,
        r.summary()
    );
    r
}

/// Largest |Δu| between consecutive controller steps of each effector, as a fraction of its
/// rate bound × period.
/// Largest distance from the guidance reference over the flight, m.
fn worst_deviation(r: &FlightReport) -> f64 {
    let d = |s: &vtol_control::controllers::flight::FlightSample| {
        (glam::DVec3::from(s.position_ned) - glam::DVec3::from(s.reference.position_ned)).length()
    };
    r.samples.iter().map(d).fold(0.0, f64::max)
}

fn largest_steps(r: &FlightReport, limits: &Limits, period_s: f64) -> Vec<f64> {
    let rates = command_rates(limits);
    let mut worst = vec![0.0f64; rates.len()];
    for w in r.samples.windows(2) {
        for (j, rate) in rates.iter().enumerate() {
            worst[j] = worst[j].max((w[1].commands[j] - w[0].commands[j]).abs() / (rate * period_s));
        }
    }
    worst
}

/// With the schedule, the LQR flies the transition within the tolerances, switching through
/// every design up to 30 m/s and back; every effector command moves between consecutive
/// controller steps by at most its rate (or, for a rotor, its actuator's full-range initial
/// rate) × the period, switches included.
///
/// Without it, see `the_single_hover_design_on_the_same_set`.
#[test]
fn lqr_with_the_schedule_flies_hover_to_cruise_and_back() {
    let options = FlightOptions::new(ControllerKind::Lqr);
    let r = transition(&options);
    assert!(r.completed, "{:?}", r.waypoints);
    for w in &r.waypoints {
        assert!(w.closest_m <= w.tolerance_m, "{w:?}");
    }
    assert_eq!(r.steps_outside_limits, 0);
    let fastest = r.samples.iter().map(|s| glam::DVec3::from(s.velocity_ned).length()).fold(0.0, f64::max);
    assert!(fastest >= 30.0, "fastest {fastest} m/s");
    assert_eq!(r.design_airspeeds_m_s, vec![0.0, 5.0, 10.0, 15.0, 20.0, 25.0, 30.0]);
    assert!(r.switches.iter().any(|s| s.to_m_s == 30.0), "{:?}", r.switches);
    assert_eq!(r.switches.last().map(|s| s.to_m_s), Some(0.0), "back to the hover design: {:?}", r.switches);
    println!("worst deviation from the reference {:.2} m", worst_deviation(&r));
    let steps = largest_steps(&r, &Limits::of(&lift_cruise()), options.period_s);
    println!("largest step / bound per effector: {steps:.3?}");
    for (j, s) in steps.iter().enumerate() {
        assert!(*s <= 1.0 + 1e-9, "effector {} steps by {s} of its bound", r.effector_names[j]);
    }
}

/// What the single design about the starting hover does on the same set (measured, with the
/// schedule's flight beside it): it reaches the waypoints too — the hover LQR flies the
/// Lift+Cruise as a multicopter with a pusher up to 30 m/s — but strays from the reference
/// 2.5 times as far (9.2 m against 3.6 m, altitude 8.9 m against 1.4 m): the hover model's
/// drag and wing lift are those of hover, so the feedback, not the trim, carries the speed.
#[test]
fn the_single_hover_design_on_the_same_set() {
    let single = transition(&FlightOptions { schedule: None, ..FlightOptions::new(ControllerKind::Lqr) });
    let scheduled = transition(&FlightOptions::new(ControllerKind::Lqr));
    assert_eq!(single.design_airspeeds_m_s, vec![0.0]);
    assert!(single.switches.is_empty());
    let (a, b) = (worst_deviation(&single), worst_deviation(&scheduled));
    println!("worst deviation from the reference: single design {a:.2} m, schedule {b:.2} m");
    assert!(single.completed);
    assert!(a > 2.0 * b && a > 5.0, "single {a} m, scheduled {b} m");
}
