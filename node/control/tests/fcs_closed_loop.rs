//! The FCS in a closed loop without the bus (`vtol_control::closed_loop`): FCS core →
//! allocation → engine with internal actuators, RK4 at dt = 1 ms, on the 17-effector
//! Lift+Cruise in hover at 50 m (the default session, sessions/default.toml).

use vtol_control::closed_loop::{ClosedLoop, Sample};
use vtol_control::fcs::FcsOptions;
use vtol_control::laws::{Axis, Law, LawSelection};
use vtol_control::{parse_aircraft, PilotValues};
use vtol_dynamics::model::{ActuatorMode, Aircraft};

/// Prints a trace every 0.25 s when FCS_TRACE is set (debugging aid).
fn trace(samples: &[Sample]) {
    if std::env::var_os("FCS_TRACE").is_none() {
        return;
    }
    for s in samples.iter().step_by(250) {
        println!(
            "t {:6.2} th {:7.3} ph {:7.3} psi {:8.3} r {:7.3} rref {:7.3} vz {:7.3} pos {:7.2} {:7.2} {:7.2} M {:9.1} {:9.1} {:9.1} Fz {:9.1}",
            s.t, s.euler[1].to_degrees(), s.euler[0].to_degrees(), s.euler[2].to_degrees(), s.rates[2].to_degrees(), s.refs.rates[2].to_degrees(), -s.velocity_ned[2],
            s.position_ned[0], s.position_ned[1], s.position_ned[2], s.demand.moment_body[0], s.demand.moment_body[1], s.demand.moment_body[2], s.demand.force_body[2]
        );
    }
}

const DT: f64 = 1e-3;

/// The Lift+Cruise with external actuators (the model the FCS sees in a session).
fn lift_cruise() -> Aircraft {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../aircraft/lift_cruise.toml");
    let text = std::fs::read_to_string(path).expect("aircraft file");
    parse_aircraft(&text, path, &[], ActuatorMode::External).expect("aircraft").aircraft
}

/// Centred sticks, the lever at its centre.
fn centred_pilot() -> PilotValues {
    PilotValues::default()
}

fn hover(laws: LawSelection) -> (ClosedLoop, FcsOptions) {
    let options = FcsOptions { laws, ..Default::default() };
    let cl = ClosedLoop::hover(&lift_cruise(), 50.0, &options, DT).expect("closed loop");
    (cl, options)
}

/// A pilot input giving the commands (SI) of each axis under `options`' laws.
fn pilot_for(options: &FcsOptions, pitch: f64, roll: f64, yaw: f64, vertical: f64) -> PilotValues {
    let s = options.scaling;
    let l = options.laws;
    let mut p = centred_pilot();
    p.pitch = s.command_to_stick(Axis::Pitch, l.pitch, pitch);
    p.roll = s.command_to_stick(Axis::Roll, l.roll, roll);
    p.yaw = s.command_to_stick(Axis::Yaw, l.yaw, yaw);
    p.throttle = s.command_to_stick(Axis::Vertical, l.vertical, vertical);
    p
}

fn deg(v: f64) -> f64 {
    v.to_radians()
}

/// The design at the default session's trim: every channel the hover uses (Fz, L, M, N)
/// gets the lift motors' 0.2 s lag (the control surfaces have no authority without
/// airspeed; Fx only the pusher's 0.3 s), every loop is stable in its design model.
#[test]
fn design_at_the_hover_trim() {
    let (cl, _) = hover(LawSelection::default());
    let d = cl.fcs.design();
    println!("{d}");
    for ch in [2, 3, 4, 5] {
        assert_eq!(d.channel_tau_s[ch], 0.2, "channel {ch}");
        assert!(d.channel_authority[ch] > 0.0);
    }
    let rhos =
        d.attitude.iter().map(|l| l.rho).chain([d.height.rho]).chain(d.rate.iter().map(|l| l.rho)).chain([d.forward.rho, d.lateral.rho]);
    for rho in rhos {
        assert!(rho < 1.0, "spectral radius {rho}");
    }
    // The trim wrench carries the weight: Fz = −m g within the trim residual.
    assert!((d.trim_force.z + d.mass * 9.80665).abs() < 1e-3 * d.mass, "{:?}", d.trim_force);
}

/// The default session without the bus: ACAH + ACAH + RCHH + VRC, commands 5 s apart;
/// each axis enters its band within 3 s of its own command change and stays in it until its
/// next change (attitude ±1°, yaw rate ±2°/s, vertical speed ±0.2 m/s). Every axis is
/// checked at every step, so the coupling into the uncommanded axes is checked too.
#[test]
fn default_session_bands() {
    let (mut cl, options) = hover(LawSelection::default());
    // (time, pitch, roll, yaw rate, climb rate), SI.
    let schedule = [
        (0.0, 0.0, 0.0, 0.0, 0.0),
        (1.0, deg(-5.0), 0.0, 0.0, 0.0),
        (6.0, 0.0, deg(10.0), 0.0, 0.0),
        (11.0, 0.0, 0.0, deg(15.0), 0.0),
        (16.0, 0.0, 0.0, 0.0, 1.0),
        (21.0, 0.0, 0.0, 0.0, -1.0),
        (26.0, 0.0, 0.0, 0.0, 0.0),
    ];
    let command_at = |t: f64| *schedule.iter().rev().find(|c| c.0 <= t + 1e-9).unwrap();
    let samples: Vec<Sample> = cl
        .run(30_000, |t| {
            let c = command_at(t);
            pilot_for(&options, c.1, c.2, c.3, c.4)
        })
        .expect("the closed loop runs");
    trace(&samples);
    let names = ["pitch (deg)", "roll (deg)", "yaw rate (deg/s)", "climb rate (m/s)"];
    let bands = [1.0, 1.0, 2.0, 0.2];
    let mut failures = Vec::new();
    for axis in 0..4 {
        let cmd_of = |c: &(f64, f64, f64, f64, f64)| [c.1.to_degrees(), c.2.to_degrees(), c.3.to_degrees(), c.4][axis];
        // The segments of this axis: its command is constant from each change to the next.
        let mut changes = vec![0.0];
        for w in schedule.windows(2) {
            if cmd_of(&w[0]) != cmd_of(&w[1]) {
                changes.push(w[1].0);
            }
        }
        changes.push(30.0);
        for seg in changes.windows(2) {
            let (from, to) = (seg[0], seg[1]);
            let command = cmd_of(&command_at(from));
            let mut last_out = None;
            let mut steady: f64 = 0.0;
            for s in samples.iter().filter(|s| s.t >= from - 1e-9 && s.t < to - 1e-9) {
                let response = [s.euler[1].to_degrees(), s.euler[0].to_degrees(), s.rates[2].to_degrees(), -s.velocity_ned[2]][axis];
                let err = response - command;
                if err.abs() > bands[axis] {
                    last_out = Some(s.t);
                }
                if s.t >= to - 1.0 {
                    steady = if err.abs() > steady.abs() { err } else { steady };
                }
            }
            // Time from the command to entering the band for good (0: never out of it).
            let entry = last_out.map_or(0.0, |t| t + DT - from);
            println!(
                "{:>17} command {command:7.2} from {from:4.1} s: in band after {entry:.3} s, error over the last 1 s {steady:+.4}",
                names[axis]
            );
            // At t = 0 the state is the trim: in band from the start.
            let allowed = if from == 0.0 { 0.0 } else { 3.0 };
            if entry > allowed {
                failures.push(format!("{} from {from} s: in band only after {entry:.3} s (allowed {allowed} s)", names[axis]));
            }
        }
    }
    println!("saturated steps: {}", cl.fcs.saturated_steps);
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

fn laws(pitch: Law, roll: Law, yaw: Law) -> LawSelection {
    LawSelection { pitch, roll, yaw, vertical: Law::Vrc, speed: None }
}

/// TRC, zero translational rate commanded: a 2 m/s gust-like velocity perturbation (north,
/// i.e. forward, and east, i.e. right) is nulled and the position held. From 2 m/s the
/// stopping distance is at least v²/(2 g tan θ_max) = 0.56 m at the 20° TRC tilt limit,
/// plus ~0.5 s of attitude response (1 m): holding within 0.5 m of the point of the
/// perturbation is not physically possible, so the 0.5 m band is checked from where the
/// aircraft stops (its velocity along the perturbation reverses) to the end of the 10 s, and the excursion from
/// the perturbation point is bounded (2.5 m) and shrinking at the end (the velocity loop's
/// integral is the position error, so TRC at zero command flies back).
#[test]
fn trc_holds_position_after_a_velocity_perturbation() {
    for dv in [[2.0, 0.0, 0.0], [0.0, 2.0, 0.0]] {
        let (mut cl, _) = hover(laws(Law::Trc, Law::Trc, Law::Rchh));
        // Engaged in the trimmed hover for 1 s, then the perturbation.
        cl.run(1000, |_| centred_pilot()).expect("the closed loop runs");
        cl.perturb_velocity(dv).unwrap();
        let p0 = cl.measured().position_ned;
        let samples = cl.run(10_000, |_| centred_pilot()).expect("the closed loop runs");
        trace(&samples);
        let dist = |s: &Sample| ((s.position_ned[0] - p0[0]).powi(2) + (s.position_ned[1] - p0[1]).powi(2)).sqrt();
        let max_dev = samples.iter().map(dist).fold(0.0, f64::max);
        let last = samples.last().unwrap();
        let speed = (last.velocity_ned[0].powi(2) + last.velocity_ned[1].powi(2)).sqrt();
        let max_tilt = samples.iter().map(|s| s.euler[0].abs().max(s.euler[1].abs()).to_degrees()).fold(0.0, f64::max);
        // Where it stopped: the first time the velocity along the perturbation has reversed.
        // (Not "ground speed below a threshold": the small cross-axis velocity of the
        // response does not vanish at the same instant, so whether the speed's minimum dips
        // under a threshold like 0.05 m/s is decided by round-off in the model.)
        let norm = dv[0].hypot(dv[1]);
        let along = |s: &Sample| (s.velocity_ned[0] * dv[0] + s.velocity_ned[1] * dv[1]) / norm;
        let stop = samples.iter().position(|s| s.t > 0.5 && along(s) <= 0.0).unwrap_or(0);
        let after_stop = samples[stop..]
            .iter()
            .map(|s| {
                ((s.position_ned[0] - samples[stop].position_ned[0]).powi(2) + (s.position_ned[1] - samples[stop].position_ned[1]).powi(2))
                    .sqrt()
            })
            .fold(0.0, f64::max);
        println!(
            "TRC dv {dv:?}: max deviation {max_dev:.3} m, final {:.3} m, final speed {speed:.4} m/s, max tilt {max_tilt:.2} deg, stopped at {:.2} s, drift after stop {after_stop:.3} m",
            dist(last), samples[stop].t
        );
        assert!(stop > 0 && samples[stop].t < 1.0 + 3.0, "not stopped within 3 s: {}", samples[stop].t);
        assert!(after_stop < 0.5, "drift after stopping {after_stop} m");
        assert!(max_dev < 2.5 && dist(last) < max_dev, "excursion {max_dev} m, final {} m", dist(last));
        assert!(speed < 0.05, "final ground speed {speed}");
        assert!(max_tilt < 20.5, "tilt {max_tilt} deg beyond the 20 deg limit");
    }
}

/// ACVH: attitude command while the stick is out (a push for 2 s: −5°), ground speed held
/// when it is centred: 3 s after the release the speed is within 0.2 m/s of its value at the
/// release and stays there to the end (7 s), with the attitude back near the trim.
#[test]
fn acvh_holds_the_speed_at_release() {
    let (mut cl, options) = hover(laws(Law::Acvh, Law::Acvh, Law::Rchh));
    let push = pilot_for(&options, deg(-5.0), 0.0, 0.0, 0.0);
    let samples = cl.run(10_000, |t| if (1.0..3.0).contains(&t) { push } else { centred_pilot() }).expect("the closed loop runs");
    let at = |t: f64| samples.iter().find(|s| s.t >= t - 1e-9).unwrap();
    let pitch_before = at(2.9).euler[1].to_degrees();
    let v_release = at(3.0).velocity_ned[0];
    let mut worst: f64 = 0.0;
    let mut tilt: f64 = 0.0;
    for s in samples.iter().filter(|s| s.t >= 6.0) {
        worst = worst.max((s.velocity_ned[0] - v_release).abs());
        tilt = tilt.max(s.euler[1].to_degrees().abs());
    }
    println!("ACVH: pitch before release {pitch_before:.2} deg, speed at release {v_release:.3} m/s, worst speed change after 3 s {worst:.3} m/s, pitch after {tilt:.2} deg");
    assert!((pitch_before + 5.0).abs() < 1.0, "attitude command: {pitch_before} deg");
    assert!(v_release > 1.0, "the push gave speed: {v_release}");
    assert!(worst < 0.2, "speed not held: {worst} m/s");
    assert!(tilt < 1.0, "attitude after release {tilt} deg");
}

/// ATT: the stick commands a roll rate (+10°/s for 1 s); at release the attitude reached is
/// held: from 2 s after the release to the end it stays within 0.5° of its value then, and
/// that value is the integrated command (10°) within 1.5°.
#[test]
fn att_holds_the_attitude_after_release() {
    let (mut cl, options) = hover(laws(Law::Acah, Law::Att, Law::Rchh));
    let rate = pilot_for(&options, 0.0, deg(10.0), 0.0, 0.0);
    let samples = cl.run(8_000, |t| if (1.0..2.0).contains(&t) { rate } else { centred_pilot() }).expect("the closed loop runs");
    let held = samples.iter().find(|s| s.t >= 4.0).unwrap().euler[0].to_degrees();
    let drift = samples.iter().filter(|s| s.t >= 4.0).map(|s| (s.euler[0].to_degrees() - held).abs()).fold(0.0, f64::max);
    println!("ATT: roll held at {held:.3} deg, drift over 4 s {drift:.4} deg");
    assert!((held - 10.0).abs() < 1.5, "held roll {held}");
    assert!(drift < 0.5, "attitude not held: {drift} deg");
}

/// SAS on pitch and yaw: the commanded body rate is tracked (3°/s pitch for 3 s, 10°/s yaw
/// for 4 s) from 1.5 s after the command within 0.5°/s (pitch), and from 2.5 s within 1°/s,
/// half the issue's ±2°/s yaw-rate band (yaw: authority-limited, 0.11 rad/s² for the command
/// model, and its integrator still removing the rotor-torque disturbance); at release the rate returns to zero
/// and the attitude is not brought back (no attitude hold): the pitch stays near 9°.
#[test]
fn sas_tracks_the_commanded_rate() {
    let (mut cl, options) = hover(laws(Law::Sas, Law::Acah, Law::Sas));
    let q_cmd = pilot_for(&options, deg(3.0), 0.0, 0.0, 0.0);
    let r_cmd = pilot_for(&options, 0.0, 0.0, deg(10.0), 0.0);
    let samples = cl
        .run(12_000, |t| {
            if (1.0..4.0).contains(&t) {
                q_cmd
            } else if (6.0..10.0).contains(&t) {
                r_cmd
            } else {
                centred_pilot()
            }
        })
        .expect("the closed loop runs");
    let q_err = samples.iter().filter(|s| (2.5..4.0).contains(&s.t)).map(|s| (s.rates[1].to_degrees() - 3.0).abs()).fold(0.0, f64::max);
    let r_err = samples.iter().filter(|s| (8.5..10.0).contains(&s.t)).map(|s| (s.rates[2].to_degrees() - 10.0).abs()).fold(0.0, f64::max);
    let q_after = samples.iter().filter(|s| (5.5..6.0).contains(&s.t)).map(|s| s.rates[1].to_degrees().abs()).fold(0.0, f64::max);
    let pitch_after = samples.iter().find(|s| s.t >= 6.0).unwrap().euler[1].to_degrees();
    println!("SAS: pitch-rate error {q_err:.3} deg/s, yaw-rate error {r_err:.3} deg/s, pitch rate 1.5 s after release {q_after:.3} deg/s, pitch kept {pitch_after:.2} deg");
    assert!(q_err < 0.5, "pitch rate error {q_err}");
    assert!(r_err < 1.0, "yaw rate error {r_err}");
    assert!(q_after < 0.5, "pitch rate after release {q_after}");
    assert!((pitch_after - 9.0).abs() < 2.0, "pitch after release {pitch_after}: SAS holds no attitude");
}
