//! Laws engaged in flight (`vtol_control::fcs::engage`): the bus-free closed loop (FCS →
//! allocation → engine with internal actuators, RK4 at 1 ms) on the Lift+Cruise, the
//! pilot asking for another law through its mode (`PilotInput.mode`) as a session's pilot
//! script does.
//!
//! The measure of a transient: each switch is made while the old law holds a response (an
//! attitude, a yaw rate, the hover) and the pilot asks the new law to hold the same (its
//! command is what the aircraft does at the switch). Any motion of the aircraft after the
//! switch is then the transient: the largest change of roll and pitch attitude, of the
//! held rate and of the vertical speed over the 3 s after it (the monitor's settling
//! time). The bound is a quarter of the monitor's bands (attitude ±1°, rates ±2°/s,
//! vertical speed ±0.2 m/s): 0.25°, 0.5°/s, 0.05 m/s, so that a switch made with the
//! response in its band leaves it well inside.

use vtol_control::closed_loop::{ClosedLoop, Sample};
use vtol_control::fcs::{encode_mode, FcsOptions};
use vtol_control::laws::{Axis, Law, LawSelection};
use vtol_control::{parse_aircraft, PilotValues};
use vtol_dynamics::model::{ActuatorMode, Aircraft};

const DT: f64 = 1e-3;
/// The transient bounds (module doc).
const ATTITUDE_BOUND_DEG: f64 = 0.25;
const RATE_BOUND_DEG_S: f64 = 0.5;
const VERTICAL_BOUND_M_S: f64 = 0.05;
/// The window a transient is measured over, s.
const WINDOW_S: f64 = 3.0;

fn lift_cruise() -> Aircraft {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../aircraft/lift_cruise.toml");
    let text = std::fs::read_to_string(path).expect("aircraft file");
    parse_aircraft(&text, path, &[], ActuatorMode::External).expect("aircraft").aircraft
}

/// A scripted flight: the laws engaged from each time on, and the commands (SI, in the
/// units of the law in force) of each axis (pitch, roll, yaw, vertical) as a function of t.
struct Flight {
    session: LawSelection,
    engaged: Vec<(f64, LawSelection)>,
    commands: fn(f64) -> [f64; 4],
}

impl Flight {
    fn laws_at(&self, t: f64) -> LawSelection {
        self.engaged.iter().take_while(|(at, _)| t >= at - 1e-9).last().map_or(self.session, |(_, l)| *l)
    }

    /// The pilot's input at t: sticks in the units of the law in force, and its mode (0 =
    /// the session's laws, as a script without a law event sends).
    fn pilot(&self, options: &FcsOptions, t: f64) -> PilotValues {
        let laws = self.laws_at(t);
        let c = (self.commands)(t);
        let s = options.scaling;
        let mut p = PilotValues::default();
        p.pitch = s.command_to_stick(Axis::Pitch, laws.pitch, c[0]);
        p.roll = s.command_to_stick(Axis::Roll, laws.roll, c[1]);
        p.yaw = s.command_to_stick(Axis::Yaw, laws.yaw, c[2]);
        p.throttle = s.command_to_stick(Axis::Vertical, laws.vertical, c[3]);
        p.mode = if laws == self.session { 0 } else { encode_mode(&laws) };
        p
    }
}

fn fly(airspeed_m_s: f64, flight: &Flight, duration_s: f64) -> Vec<Sample> {
    let options = FcsOptions { laws: flight.session, ..Default::default() };
    let mut cl = ClosedLoop::level(&lift_cruise(), airspeed_m_s, 50.0, &options, DT).expect("closed loop");
    let samples = cl.run((duration_s / DT).round() as u64, |t| flight.pilot(&options, t)).expect("flight");
    assert_eq!(cl.fcs.laws(), flight.laws_at(duration_s), "the laws in force at the end");
    samples
}

/// The largest changes after the switch at `at_s` over [`WINDOW_S`]: roll and pitch
/// attitude (deg), yaw rate r (deg/s), vertical speed (m/s); and the largest step of the
/// moment demand at the switch and the largest in the 0.1 s before it.
struct Transient {
    attitude_deg: f64,
    yaw_rate_deg_s: f64,
    vertical_m_s: f64,
    /// The largest moment demand step at the switch, and in the 0.1 s before it, N·m.
    moment_step: [f64; 2],
}

fn transient(samples: &[Sample], at_s: f64) -> Transient {
    let k0 = samples.iter().position(|s| s.t >= at_s - 1e-9).expect("switch inside the flight");
    let s0 = &samples[k0];
    let after = samples[k0..].iter().take_while(|s| s.t <= at_s + WINDOW_S);
    let mut t = Transient { attitude_deg: 0.0, yaw_rate_deg_s: 0.0, vertical_m_s: 0.0, moment_step: [0.0; 2] };
    for s in after {
        let da = (s.euler[0] - s0.euler[0]).abs().max((s.euler[1] - s0.euler[1]).abs());
        t.attitude_deg = t.attitude_deg.max(da.to_degrees());
        t.yaw_rate_deg_s = t.yaw_rate_deg_s.max((s.rates[2] - s0.rates[2]).abs().to_degrees());
        t.vertical_m_s = t.vertical_m_s.max((s.velocity_ned[2] - s0.velocity_ned[2]).abs());
    }
    // The demand across the switch step, against its steps just before (continuity).
    let step = |a: &Sample, b: &Sample| (0..3).map(|i| (b.demand.moment_body[i] - a.demand.moment_body[i]).abs()).fold(0.0, f64::max);
    let before = samples[k0 - 100..k0].windows(2).map(|w| step(&w[0], &w[1])).fold(0.0, f64::max);
    t.moment_step = [step(&samples[k0 - 1], &samples[k0]), before];
    println!(
        "switch at {at_s} s: attitude {:.4} deg, yaw rate {:.4} deg/s, vertical speed {:.4} m/s over {WINDOW_S} s; moment step at the switch {:.2} N m (largest in the 0.1 s before {:.2})",
        t.attitude_deg,
        t.yaw_rate_deg_s,
        t.vertical_m_s,
        step(&samples[k0 - 1], &samples[k0]),
        before
    );
    t
}

fn assert_within(t: &Transient, rate_held: bool) {
    // The demand is continuous: no larger step at the switch than the loop's own steps
    // before it (or 1 N·m, against moments of the order of 10⁴ N·m in hover).
    assert!(t.moment_step[0] <= t.moment_step[1].max(1.0), "moment demand steps by {:?} N m", t.moment_step);
    assert!(t.attitude_deg <= ATTITUDE_BOUND_DEG, "attitude transient {} deg", t.attitude_deg);
    assert!(t.vertical_m_s <= VERTICAL_BOUND_M_S, "vertical speed transient {} m/s", t.vertical_m_s);
    if rate_held {
        assert!(t.yaw_rate_deg_s <= RATE_BOUND_DEG_S, "yaw rate transient {} deg/s", t.yaw_rate_deg_s);
    }
}

/// Hover: pitch held 5° below trim by ACAH, then ATT engaged with the stick centred (ATT
/// holds the attitude it takes over): the attitude stays.
#[test]
fn hover_acah_to_att_in_pitch_at_a_held_attitude() {
    let session = LawSelection::default();
    let att = LawSelection { pitch: Law::Att, ..session };
    let flight = Flight {
        session,
        engaged: vec![(6.0, att)],
        commands: |t| [if (1.0..6.0).contains(&t) { (-5f64).to_radians() } else { 0.0 }, 0.0, 0.0, 0.0],
    };
    let s = fly(0.0, &flight, 9.5);
    let theta = s.iter().find(|x| x.t >= 5.99).unwrap().euler[1].to_degrees();
    assert!((theta + 5.0).abs() < 1.0, "ACAH held {theta} deg before the switch");
    assert_within(&transient(&s, 6.0), false);
}

/// Hover: a 15°/s turn under RCHH, then SAS in yaw engaged at the same rate (its command is
/// the body yaw rate): the turn goes on.
#[test]
fn hover_rchh_to_sas_in_yaw_during_a_turn() {
    let session = LawSelection::default();
    let sas = LawSelection { yaw: Law::Sas, ..session };
    let flight =
        Flight { session, engaged: vec![(7.0, sas)], commands: |t| [0.0, 0.0, if t >= 1.0 { 15f64.to_radians() } else { 0.0 }, 0.0] };
    let s = fly(0.0, &flight, 10.5);
    let r = s.iter().find(|x| x.t >= 6.99).unwrap().rates[2].to_degrees();
    assert!((r - 15.0).abs() < 2.0, "RCHH turned at {r} deg/s before the switch");
    assert_within(&transient(&s, 7.0), true);
}

/// Hover: a 5° bank held 1 s to 3 s under ACAH sets the aircraft drifting sideways; once
/// level again, ACVH is engaged on both horizontal axes with the sticks centred: it captures
/// the ground speed it finds and holds it from the attitude ACAH held.
#[test]
fn hover_acah_to_acvh_while_drifting() {
    let session = LawSelection::default();
    let acvh = LawSelection { pitch: Law::Acvh, roll: Law::Acvh, ..session };
    let flight = Flight {
        session,
        engaged: vec![(6.0, acvh)],
        commands: |t| [0.0, if (1.0..3.0).contains(&t) { 5f64.to_radians() } else { 0.0 }, 0.0, 0.0],
    };
    let s = fly(0.0, &flight, 9.5);
    let v = s.iter().find(|x| x.t >= 5.99).unwrap().velocity_ned[1];
    assert!(v.abs() > 0.3, "drifting sideways at {v} m/s at the switch");
    assert_within(&transient(&s, 6.0), true);
}

/// 30 m/s level flight: the pitch attitude held 2° above trim by ACAH, then ATT engaged
/// with the stick centred; later SAS in yaw in place of RCHH, pedals centred.
#[test]
fn level_30_m_s_acah_to_att_in_pitch_and_rchh_to_sas_in_yaw() {
    let session = LawSelection::default();
    let att = LawSelection { pitch: Law::Att, ..session };
    let sas_yaw = LawSelection { yaw: Law::Sas, ..att };
    let flight = Flight {
        session,
        engaged: vec![(5.0, att), (8.5, sas_yaw)],
        commands: |t| [if (1.0..5.0).contains(&t) { 2f64.to_radians() } else { 0.0 }, 0.0, 0.0, 0.0],
    };
    let s = fly(30.0, &flight, 12.0);
    assert_within(&transient(&s, 5.0), true);
    assert_within(&transient(&s, 8.5), true);
}
