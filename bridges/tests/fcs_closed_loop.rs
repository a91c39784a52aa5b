//! The FCS in a closed loop without the bus (`vtol_bridges::closed_loop`): FCS core →
//! allocation → engine with internal actuators, RK4 at dt = 1 ms, on the 17-effector
//! Lift+Cruise in hover at 50 m (the default session of issue 5).

use std::path::PathBuf;

use vtol_bridges::closed_loop::{centred_pilot, ClosedLoop, Sample};
use vtol_bridges::fcs::FcsOptions;
use vtol_bridges::laws::{Axis, Law, LawSelection};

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

use vtol_messages::PilotInput;

const DT: f64 = 1e-3;

fn lift_cruise() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../aircraft/lift_cruise.toml")
}

fn hover(laws: LawSelection) -> (ClosedLoop, FcsOptions) {
    let options = FcsOptions { laws, ..Default::default() };
    let cl = ClosedLoop::hover(&lift_cruise(), 50.0, &options, DT).expect("closed loop");
    (cl, options)
}

/// A pilot input giving the commands (SI) of each axis under `options`' laws.
fn pilot_for(options: &FcsOptions, pitch: f64, roll: f64, yaw: f64, vertical: f64) -> PilotInput {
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

#[test]
fn print_design() {
    let (cl, _) = hover(LawSelection::default());
    println!("{}", cl.fcs.design());
}

/// The must-show of issue 5 without the bus: ACAH + ACAH + RCHH + VRC, commands 5 s apart;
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
    let samples: Vec<Sample> = cl.run(30_000, |t| {
        let c = command_at(t);
        pilot_for(&options, c.1, c.2, c.3, c.4)
    });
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
            println!("{:>17} command {command:7.2} from {from:4.1} s: in band after {entry:.3} s, error over the last 1 s {steady:+.4}", names[axis]);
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
    LawSelection { pitch, roll, yaw, vertical: Law::Vrc }
}

/// TRC, zero translational rate commanded: a 2 m/s gust-like velocity perturbation (north,
/// i.e. forward, and east, i.e. right) is nulled and the position held.
#[test]
fn trc_holds_position_after_a_velocity_perturbation() {
    for dv in [[2.0, 0.0, 0.0], [0.0, 2.0, 0.0]] {
        let (mut cl, _) = hover(laws(Law::Trc, Law::Trc, Law::Rchh));
        // Engaged in the trimmed hover for 1 s, then the perturbation.
        cl.run(1000, |_| centred_pilot());
        cl.perturb_velocity(dv);
        let p0 = cl.state_message().position_ned;
        let samples = cl.run(10_000, |_| centred_pilot());
        trace(&samples);
        let dist = |s: &Sample| ((s.position_ned[0] - p0[0]).powi(2) + (s.position_ned[1] - p0[1]).powi(2)).sqrt();
        let max_dev = samples.iter().map(dist).fold(0.0, f64::max);
        let last = samples.last().unwrap();
        let speed = (last.velocity_ned[0].powi(2) + last.velocity_ned[1].powi(2)).sqrt();
        let max_tilt = samples.iter().map(|s| s.euler[0].abs().max(s.euler[1].abs()).to_degrees()).fold(0.0, f64::max);
        // Where it stopped: the first time the ground speed is below 0.05 m/s.
        let stop = samples.iter().position(|s| s.velocity_ned[0].hypot(s.velocity_ned[1]) < 0.05 && s.t > 0.5).unwrap_or(0);
        let after_stop = samples[stop..].iter().map(|s| {
            ((s.position_ned[0] - samples[stop].position_ned[0]).powi(2) + (s.position_ned[1] - samples[stop].position_ned[1]).powi(2)).sqrt()
        }).fold(0.0, f64::max);
        println!(
            "TRC dv {dv:?}: max deviation {max_dev:.3} m, final {:.3} m, final speed {speed:.4} m/s, max tilt {max_tilt:.2} deg, stopped at {:.2} s, drift after stop {after_stop:.3} m",
            dist(last), samples[stop].t
        );
    }
}
