//! End-to-end: `vtol-node` as a real process (in-process: a thread), driven over each
//! transport by a client in the test.
#![allow(clippy::field_reassign_with_default)]

mod common;

use std::time::{Duration, Instant};

use common::*;
use vtol_messages::{FailsafeMode, ProcessState, RejectReason, SimCommand, Stamper, FORMAT_VERSION};

/// One test function per transport.
macro_rules! per_transport {
    ($body:ident: $($name:ident = $t:literal),*) => {
        $( #[test] fn $name() { $body($t, stringify!($name)); } )*
    };
}

// ---- trimmed hover ----------------------------------------------------------------------

fn hover_stays_put(transport: &str, test: &str) {
    let node = NodeHandle::start(transport, &session_name(test), &node_args("lockstep", "internal"));
    let mut c = Client::connect(&node, "fcs");
    let u = c.trim_effectors();
    let states = c.lockstep(0, 10_000, |_, _| u.clone());
    let p0 = states[0].position_ned;
    let p1 = states.last().unwrap().position_ned;
    let drift = ((p1[0] - p0[0]).powi(2) + (p1[1] - p0[1]).powi(2) + (p1[2] - p0[2]).powi(2)).sqrt();
    assert_eq!(states.last().unwrap().header.step, 10_000);
    assert!((states.last().unwrap().header.time - 10.0).abs() < 1e-9);
    assert!(drift < 1e-3, "{transport}: hover drift {drift} m over 10 s");
    let summary = node.stop();
    assert!(summary.contains("\"stop\":\"signal\""), "{summary}");
}

per_transport!(hover_stays_put: hover_iceoryx2 = "iceoryx2", hover_zenoh = "zenoh", hover_inprocess = "inprocess");

// ---- one rotor step: signs of roll/pitch/yaw acceleration --------------------------------

/// PX4 quad X: 1 front-right CCW, 2 rear-left CCW, 3 front-left CW, 4 rear-right CW. More
/// thrust on the right side rolls left (ṗ < 0), at the front pitches up (q̇ > 0); a faster
/// CCW rotor (seen from above) yaws the body clockwise, nose right (ṙ > 0).
const EXPECTED_SIGNS: [[f64; 3]; 4] = [[-1.0, 1.0, 1.0], [1.0, -1.0, 1.0], [1.0, 1.0, -1.0], [-1.0, -1.0, -1.0]];

fn rotor_step_signs(transport: &str, test: &str) {
    let node = NodeHandle::start(transport, &session_name(test), &node_args("lockstep", "external"));
    let mut c = Client::connect(&node, "fcs");
    let trim = c.trim_effectors();
    let mut k = 0;
    for (motor, signs) in EXPECTED_SIGNS.iter().enumerate() {
        // Back to the trim (and acknowledged at the step it took effect).
        let reset = c.send_control(SimCommand::Reset, k, |m| m.airspeed = 0.0);
        let hover = c.lockstep(k, 5, |_, _| trim.clone());
        let ack = c.ack_of(&reset);
        assert_eq!(ack.ack_result, 0, "reset refused");
        assert_eq!(ack.effective_step, k);
        let before = hover.last().unwrap().angular_acceleration_body;
        k += 5;
        let mut u = trim.clone();
        u[motor] *= 1.05;
        let after = c.lockstep(k, 1, |_, _| u.clone())[1].angular_acceleration_body;
        k += 1;
        for axis in 0..3 {
            let change = after[axis] - before[axis];
            assert!(
                change * signs[axis] > 1e-3,
                "{transport}: motor {} up: axis {axis} angular acceleration changed by {change} rad/s², expected sign {}",
                motor + 1,
                signs[axis]
            );
        }
    }
}

per_transport!(rotor_step_signs: rotor_signs_iceoryx2 = "iceoryx2", rotor_signs_zenoh = "zenoh", rotor_signs_inprocess = "inprocess");

// ---- bad input ---------------------------------------------------------------------------

fn bad_input_rejected(transport: &str, test: &str) {
    // Realtime: the node keeps stepping on its own while we feed it garbage.
    let mut args = node_args("realtime", "external");
    args.extend(["--timeout".into(), "30".into(), "--loads-every".into(), "1".into()]);
    let mut node = NodeHandle::start(transport, &session_name(test), &args);
    let mut c = Client::connect(&node, "fcs");
    let mut good = c.trim_effectors();
    good[0] *= 1.01;
    c.send_command(1, &good);
    let base = c.make_command(2, &c.trim_effectors());
    let with = |f: &dyn Fn(&mut vtol_messages::EffectorCommand)| {
        let mut m = base;
        f(&mut m);
        m
    };
    let mut cases = vec![
        (with(&|m| m.header.format_version = FORMAT_VERSION + 1), RejectReason::WrongVersion),
        (with(&|m| m.header.type_id = 6), RejectReason::WrongType),
        (with(&|m| m.value[0] = f64::NAN), RejectReason::NonFinite),
        (with(&|m| m.value[1] = f64::INFINITY), RejectReason::NonFinite),
        (with(&|m| m.value[2] = 1.0e6), RejectReason::OutOfLimits),
        (with(&|m| m.value[3] = -1.0), RejectReason::OutOfLimits),
        (with(&|m| m.effector_count = 3), RejectReason::InvalidValue),
        (with(&|m| m.effector_count = 65), RejectReason::CountAboveCapacity),
        (with(&|m| m.header.session_id ^= 1), RejectReason::ForeignSession),
        (with(&|m| m.header.aircraft_hash ^= 1), RejectReason::ForeignAircraft),
    ];
    // Sequences: `good` had 0, `base` has 1 (never sent valid), `newer` 2 (sent, valid).
    let newer = c.make_command(3, &good);
    c.send_raw(&newer);
    let mut dup = base;
    dup.header.sequence = 2;
    cases.push((dup, RejectReason::DuplicateSequence));
    let mut old = base;
    old.header.sequence = 1;
    cases.push((old, RejectReason::OldSequence));
    let mut stale = base;
    stale.header.publisher_epoch -= 1;
    cases.push((stale, RejectReason::StaleEpoch));
    let h0 = c.health_after(0, "node");
    for (m, _) in &cases {
        c.send_raw(m);
    }
    // zenoh: a payload of the wrong size, as raw bytes on the command topic.
    let mut expected_malformed = 0;
    if transport == "zenoh" {
        expected_malformed = 2;
        zenoh_raw_put(&node, &c, &[0u8, 1, 0, 0, 1, 2, 3]);
        let mut cdr = vtol_messages::Message::encode_cdr(&base);
        cdr.truncate(cdr.len() - 8);
        zenoh_raw_put(&node, &c, &cdr);
    }
    // Counted, by reason, while the node keeps stepping.
    let mut want = [0u64; 16];
    for (_, r) in &cases {
        want[*r as usize] += 1;
    }
    want[RejectReason::Malformed as usize] += expected_malformed;
    let total: u64 = want.iter().sum();
    let h = c.health_until("every rejection counted", |h| h.rejected.iter().sum::<u64>() >= total);
    for r in RejectReason::ALL {
        assert_eq!(h.rejections(r), want[r as usize], "{transport}: rejections for {}", r.name());
    }
    assert!(h.step > h0.step, "{transport}: the node kept stepping ({} -> {})", h0.step, h.step);
    assert_eq!(h.accepted, 2, "{transport}: accepted");
    assert_eq!(h.state, ProcessState::Running as u32);
    // The last valid command is what the node applies (external actuators: rotor speeds).
    let deadline = Instant::now() + WAIT;
    loop {
        assert!(Instant::now() < deadline, "loads with the held command");
        if let Some(l) = c.loads.wait_next(Duration::from_millis(200)).unwrap() {
            if l.header.step > h.step {
                assert_eq!(l.rotor_speed[0], good[0], "{transport}: motor 1 holds the last valid command");
                break;
            }
        }
    }
    assert!(node.alive());
    let summary = node.stop();
    assert!(summary.contains("\"stop\":\"signal\""), "{summary}");
}

/// Puts raw bytes on the command topic through a zenoh session of the test's own.
fn zenoh_raw_put(node: &NodeHandle, c: &Client, bytes: &[u8]) {
    use zenoh::Wait;
    let mut config = zenoh::Config::default();
    config.insert_json5("mode", "\"peer\"").unwrap();
    config.insert_json5("scouting/multicast/enabled", "false").unwrap();
    config.insert_json5("listen/endpoints", "[]").unwrap();
    config.insert_json5("connect/endpoints", &format!("[\"{}\"]", node.endpoint.as_ref().unwrap())).unwrap();
    let z = zenoh::open(config).wait().unwrap();
    let key = vtol_messages::topics::effector_command(&c.session).name().to_string();
    let p = z.declare_publisher(key).wait().unwrap();
    let deadline = Instant::now() + WAIT;
    while p.matching_status().wait().map(|m| !m.matching()).unwrap_or(true) {
        assert!(Instant::now() < deadline, "raw zenoh publisher never matched");
        std::thread::sleep(Duration::from_millis(5));
    }
    p.put(bytes.to_vec()).wait().unwrap();
    std::thread::sleep(Duration::from_millis(50));
    z.close().wait().unwrap();
}

per_transport!(bad_input_rejected: bad_input_iceoryx2 = "iceoryx2", bad_input_zenoh = "zenoh", bad_input_inprocess = "inprocess");

// ---- failsafe and resync with a new epoch ------------------------------------------------

fn failsafe_and_resync(transport: &str, test: &str) {
    let mut args = node_args("lockstep", "external");
    args.extend(["--timeout".into(), "0.3".into(), "--failsafe".into(), "idle".into()]);
    let node = NodeHandle::start(transport, &session_name(test), &args);
    let mut c = Client::connect(&node, "fcs");
    let trim = c.trim_effectors();
    let states = c.lockstep(0, 100, |_, _| trim.clone());
    assert_eq!(states.last().unwrap().header.step, 100);
    // Stop sending: after 0.3 s the failsafe (idle) applies and the node steps on its own.
    let h = c.health_until("failsafe", |h| h.state == ProcessState::Failsafe as u32);
    assert_eq!(h.failsafe, FailsafeMode::Idle as u32);
    let h2 = c.health_after(h.step, "node");
    assert!(h2.step > h.step, "{transport}: the node steps on in failsafe");
    // Idle rotors: the aircraft falls.
    // A restarted publisher (same name, new epoch, sequence from 0) resumes the loop.
    c.cmd_stamper = Stamper::new(c.session.id(), vtol_messages::topics::publisher_id("fcs"), vtol_messages::new_epoch(), c.aircraft_hash);
    c.drain_states();
    let s = c.state.wait_next(WAIT).unwrap().expect("a state in failsafe");
    assert!(s.velocity_ned[2] > 0.0, "{transport}: idle failsafe: descending");
    let k = s.header.step;
    c.send_command(k, &trim);
    let h3 = c.health_until("running again", |h| h.state == ProcessState::Running as u32);
    assert_eq!(h3.failsafe, FailsafeMode::None as u32);
    // Lockstep again from wherever the node now is.
    let now = c.state.wait_next(WAIT).unwrap().map(|s| s.header.step);
    let start = h3.step.max(now.unwrap_or(0));
    let resumed = c.lockstep(start, 50, |_, _| trim.clone());
    assert_eq!(resumed.last().unwrap().header.step, start + 50);
    let summary = node.stop();
    // At least one of each (a slow machine may time out again while the client catches up).
    assert!(json_u64(&summary, "resyncs") >= 1, "{transport}: {summary}");
    assert!(json_u64(&summary, "failsafe_entries") >= 1, "{transport}: {summary}");
}

per_transport!(failsafe_and_resync: failsafe_iceoryx2 = "iceoryx2", failsafe_zenoh = "zenoh", failsafe_inprocess = "inprocess");

// ---- determinism -------------------------------------------------------------------------

/// A lockstep run with varying commands and a wind change, as comparable states.
fn scripted_run(transport: &str, test: &str) -> Vec<vtol_messages::AircraftState> {
    let node = NodeHandle::start(transport, &session_name(test), &node_args("lockstep", "internal"));
    let mut c = Client::connect(&node, "fcs");
    let trim = c.trim_effectors();
    let wind = c.send_control(SimCommand::SetWind, 300, |m| m.wind_ned = [2.0, -1.0, 0.0]);
    let states = c.lockstep(0, 1000, |k, _| {
        let t = k as f64 * 1e-3;
        let mut u = trim.clone();
        u[0] *= 1.0 + 0.02 * (7.0 * t).sin();
        u[2] *= 1.0 - 0.01 * (3.0 * t).cos();
        u
    });
    assert_eq!(c.ack_of(&wind).effective_step, 300);
    drop(c);
    node.stop();
    states
}

#[test]
fn lockstep_is_bit_identical_across_transports_and_runs() {
    let reference = scripted_run("iceoryx2", "determinism-iceoryx2-a");
    assert_eq!(reference[400].wind_ned, [2.0, -1.0, 0.0]);
    for (t, name) in [("iceoryx2", "determinism-iceoryx2-b"), ("zenoh", "determinism-zenoh"), ("inprocess", "determinism-inprocess")] {
        let other = scripted_run(t, name);
        assert_eq!(other.len(), reference.len());
        for (a, b) in reference.iter().zip(&other) {
            assert!(bits_eq(a, b), "{t}: state of step {} differs", a.header.step);
        }
    }
}

// ---- pause, single step, signals ---------------------------------------------------------

#[test]
fn pause_single_step_resume_are_acknowledged_at_their_step() {
    let node = NodeHandle::start("iceoryx2", &session_name("pause"), &node_args("free", "external"));
    let mut c = Client::connect(&node, "fcs");
    let pause = c.send_control(SimCommand::Pause, vtol_messages::APPLY_NEXT_STEP, |_| {});
    let a = c.ack_of(&pause);
    assert_eq!(a.ack_result, 0);
    let h = c.health_until("paused", |h| h.state == ProcessState::Paused as u32);
    assert_eq!(h.step, a.effective_step);
    let one = c.send_control(SimCommand::SingleStep, vtol_messages::APPLY_NEXT_STEP, |m| m.step_count = 3);
    let a1 = c.ack_of(&one);
    let h1 = c.health_until("three steps later", |h| h.step == a1.effective_step + 3);
    std::thread::sleep(Duration::from_millis(200));
    let h2 = c.health_after(0, "node");
    assert_eq!(h2.step, h1.step, "paused again after the single steps");
    let resume = c.send_control(SimCommand::Resume, h2.step, |_| {});
    assert_eq!(c.ack_of(&resume).effective_step, h2.step);
    c.health_until("running", |h| h.state == ProcessState::Running as u32 && h.step > h2.step + 100);
    node.stop();
}

#[test]
fn sigint_ends_the_node_cleanly() {
    let mut node = NodeHandle::start("iceoryx2", &session_name("sigint"), &node_args("realtime", "internal"));
    let c = Client::connect(&node, "fcs");
    c.health_after(10, "node");
    let pid = node.pid().unwrap();
    assert!(std::process::Command::new("kill").args(["-INT", &pid.to_string()]).status().unwrap().success());
    let deadline = Instant::now() + Duration::from_secs(10);
    while node.alive() {
        assert!(Instant::now() < deadline, "vtol-node still running 10 s after SIGINT");
        std::thread::sleep(Duration::from_millis(10));
    }
    // The last Health says it stopped.
    let h = c.health_until("stopping", |h| h.state == ProcessState::Stopping as u32);
    assert!(h.step > 10);
    let summary = node.stop();
    assert!(summary.contains("\"stop\":\"signal\""), "{summary}");
}

#[test]
fn failure_injection_and_pacing_change_take_effect_at_their_step() {
    let node = NodeHandle::start("inprocess", &session_name("failure"), &node_args("lockstep", "internal"));
    let mut c = Client::connect(&node, "fcs");
    let session = c.session.clone();
    let status = c.bus.subscriber(&vtol_messages::topics::effector_status(&session)).unwrap();
    let trim = c.trim_effectors();
    let fail = c.send_control(SimCommand::InjectFailure, 10, |m| {
        m.effector_index = 0;
        m.failure = vtol_messages::EffectorHealth::Failed.code() as u32;
        m.failure_value = 0.0;
    });
    let states = c.lockstep(0, 200, |_, _| trim.clone());
    let ack = c.ack_of(&fail);
    assert_eq!((ack.ack_result, ack.effective_step), (0, 10));
    let deadline = Instant::now() + WAIT;
    let st = loop {
        assert!(Instant::now() < deadline, "no EffectorStatus with the failure");
        if let Some(s) = status.wait_next(Duration::from_millis(200)).unwrap() {
            if s.health[0] == vtol_messages::EffectorHealth::Failed.code() {
                break s;
            }
        }
    };
    assert_eq!(st.header.step, 10);
    // Before the failure step: hover. After: the front-right rotor spins down (its lag), less
    // thrust at the front right rolls right (ṗ > 0) and pitches nose down (q̇ < 0).
    assert!(states[10].body_rates.iter().all(|r| r.abs() < 1e-8), "{:?}", states[10].body_rates);
    let last = states.last().unwrap();
    assert!(last.body_rates[0] > 0.0 && last.body_rates[1] < 0.0, "{:?}", last.body_rates);
    // Lockstep -> free at step 200: the node then runs on its own.
    let free = c.send_control(SimCommand::SetPacing, 200, |m| m.pacing = vtol_messages::Pacing::Free as u32);
    c.send_command(200, &trim);
    assert_eq!(c.ack_of(&free).effective_step, 200);
    c.health_until("free running", |h| h.pacing == vtol_messages::Pacing::Free as u32 && h.step > 5000);
    node.stop();
}

#[test]
fn realtime_stall_is_caught_up_to_the_bound_then_skipped_and_counted() {
    let mut args = node_args("realtime", "internal");
    args.extend(["--max-catch-up".into(), "50".into()]);
    let node = NodeHandle::start("iceoryx2", &session_name("stall"), &args);
    let c = Client::connect(&node, "fcs");
    let before = c.health_after(100, "node");
    // A 400 ms stall, as a VM pause would make: SIGSTOP, then SIGCONT.
    let pid = node.pid().unwrap().to_string();
    assert!(std::process::Command::new("kill").args(["-STOP", &pid]).status().unwrap().success());
    std::thread::sleep(Duration::from_millis(400));
    assert!(std::process::Command::new("kill").args(["-CONT", &pid]).status().unwrap().success());
    let after = c.health_until("a counted stall", |h| h.skipped_steps > before.skipped_steps);
    let skipped = after.skipped_steps - before.skipped_steps;
    // About 400 deadlines missed, 50 caught up: ~350 skipped (give or take the timer).
    assert!((250..=450).contains(&skipped), "skipped {skipped}");
    // The 50 caught-up steps then run back to back, each more than a period late.
    let later = c.health_after(after.step + 100, "node");
    assert!(later.overruns >= before.overruns + 40, "overruns {} -> {}", before.overruns, later.overruns);
    assert!(later.lateness_max <= 0.052, "lateness max {} s beyond the catch-up bound", later.lateness_max);
    node.stop();
}
