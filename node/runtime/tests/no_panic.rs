//! Properties of the node's entry points: its configuration file, its flags and the
//! `SimControl` values it receives. Each gives Ok or a clear error naming the key or flag,
//! never a panic, a hang or a divergence. Seeded and bounded in count (and each wait in
//! time); the node itself runs in-process, its session named for this test and process.

mod common;

use std::process::Command;
use std::time::Duration;

use clap::Parser;
use common::*;
use vtol_dynamics::mutate::{mutate, SplitMix64, EXTREME_FLOATS};
use vtol_messages::{Pacing as WirePacing, RejectReason, SimCommand, APPLY_NEXT_STEP};
use vtol_node::cli::NodeArgs;
use vtol_node::NodeConfig;

/// The durations the node derives from a configuration, all of which must fit a Duration
/// once the configuration validated.
fn assert_durations_fit(c: &NodeConfig, what: &str) {
    for (key, v) in [
        ("command_timeout_s", c.command_timeout_s),
        ("1/health_hz", 1.0 / c.health_hz),
        ("announce_s", c.announce_s),
        ("max_wall_s", c.max_wall_s),
        ("dt_s/realtime_factor", c.dt_s / c.realtime_factor),
    ] {
        assert!(Duration::try_from_secs_f64(v).is_ok(), "{what}: {key} = {v} validated");
    }
    assert!(c.dt_s / c.realtime_factor >= 1e-9, "{what}: a pacer period under 1 ns validated");
}

#[test]
fn node_config_files_with_mutated_values_validate_or_are_refused_clearly() {
    let text = r#"
        aircraft = "quadrotor.toml"
        session = "s"
        name = "node"
        dt_s = 0.001
        pacing = "lockstep"
        actuators = "internal"
        state_every = 1
        loads_every = 10
        health_hz = 10.0
        command_timeout_s = 0.5
        failsafe = "trim"
        max_catch_up = 50
        realtime_factor = 1.0
        announce_s = 0.1
        steps = 0
        max_wall_s = 0.0
        physics = true
        [initial]
        airspeed_m_s = 0.0
        climb_rate_m_s = 0.0
        altitude_m = 0.0
        turn_rate_deg_s = 0.0
        sideslip_deg = 0.0
        [bus]
        transport = "zenoh"
        listen = ["tcp/127.0.0.1:20001"]
        queue_depth = 64
    "#;
    let base: NodeConfig = vtol_dynamics::toml_located::from_str(text).unwrap();
    base.validate().unwrap();
    let mut rng = SplitMix64(0xC0F1);
    let (mut ok, mut refused) = (0, 0);
    for case in 0..500 {
        let count = 1 + rng.below(3);
        let mutated = mutate(text, count, &mut || rng.next_u64());
        let what = format!("case {case}");
        match vtol_dynamics::toml_located::from_str::<NodeConfig>(&mutated) {
            Err(e) => {
                refused += 1;
                assert!(e.describe().len() < 2_000, "{what}: {}", e.describe().len());
            }
            Ok(c) => match c.validate() {
                Err(e) => {
                    refused += 1;
                    assert!(e.to_string().len() < 2_000, "{what}: {e}");
                }
                Ok(()) => {
                    ok += 1;
                    assert_durations_fit(&c, &what);
                }
            },
        }
    }
    assert!(ok > 20 && refused > 100, "ok {ok}, refused {refused}");
}

#[derive(Parser)]
struct Flags {
    #[command(flatten)]
    node: NodeArgs,
}

#[test]
fn node_flags_with_any_values_validate_or_are_refused_naming_the_flag() {
    let flags = [
        "--dt",
        "--realtime-factor",
        "--timeout",
        "--max-wall",
        "--airspeed",
        "--climb-rate",
        "--altitude",
        "--queue-depth",
        "--state-every",
        "--steps",
        "--max-catch-up",
    ];
    let words = ["nan", "inf", "-inf", "abc", "", "-1", "0", "18446744073709551615", "1e-300", "1e300"];
    let mut rng = SplitMix64(0xF1A9);
    let (mut ok, mut refused) = (0, 0);
    for case in 0..500 {
        let mut argv = vec!["vtol-node".to_string(), "--aircraft".into(), "a.toml".into()];
        let mut chosen = Vec::new();
        for _ in 0..1 + rng.below(3) {
            let f = flags[rng.below(flags.len())];
            let v = if rng.below(2) == 0 {
                words[rng.below(words.len())].to_string()
            } else {
                format!("{}", EXTREME_FLOATS[rng.below(EXTREME_FLOATS.len())])
            };
            argv.push(format!("{f}={v}"));
            chosen.push(f);
        }
        let what = format!("case {case}: {argv:?}");
        let Ok(parsed) = Flags::try_parse_from(&argv) else {
            refused += 1; // clap's own error, naming the flag
            continue;
        };
        match parsed.node.to_config().and_then(|c| c.validate().map(|()| c)) {
            Err(e) => {
                refused += 1;
                let e = e.to_string();
                // A flag's own range error names the flag, not the file key.
                if e.contains(" is outside [") && !e.contains("queue_depth") && !e.contains("state_every") {
                    assert!(chosen.iter().any(|f| e.contains(f)), "{what}: {e}");
                }
            }
            Ok(c) => {
                ok += 1;
                assert_durations_fit(&c, &what);
            }
        }
    }
    assert!(ok > 20 && refused > 100, "ok {ok}, refused {refused}");
}

#[test]
fn huge_flag_values_are_refused_with_a_message_not_a_panic() {
    for (flag, value) in [("--timeout", "1e300"), ("--realtime-factor", "1e-300"), ("--max-wall", "1e300"), ("--dt", "1e-12")] {
        let out = Command::new(env!("CARGO_BIN_EXE_vtol-node"))
            .arg("--aircraft")
            .arg(quadrotor())
            .args([flag, value, "--transport", "inprocess", "--steps", "1"])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        // 2: a usage error, as for any other bad flag value.
        assert_eq!(out.status.code(), Some(2), "{flag} {value}: {err}");
        assert!(err.contains(&format!("{flag} = {value} is outside [")), "{flag} {value}: {err}");
    }
}

/// A random SimControl: any command, fields from the extreme values or spread over decades.
fn random_control(rng: &mut SplitMix64, m: &mut vtol_messages::SimControl) {
    let f = |rng: &mut SplitMix64| {
        if rng.below(2) == 0 {
            EXTREME_FLOATS[rng.below(EXTREME_FLOATS.len())]
        } else {
            let e = rng.below(12) as i32 - 4;
            (rng.below(2000) as f64 / 1000.0 - 1.0) * 10f64.powi(e)
        }
    };
    m.airspeed = f(rng);
    m.flight_path_angle = f(rng);
    m.heading = f(rng);
    m.altitude = f(rng);
    m.realtime_factor = f(rng);
    m.failure_value = f(rng);
    m.wind_ned = [f(rng), f(rng), f(rng)];
    m.effector_index = rng.below(6) as u32;
    m.failure = rng.below(4) as u32;
    m.step_count = [0, 1, 3, u64::MAX][rng.below(4)];
    // Lockstep would wait for effector commands this test does not send.
    m.pacing = [WirePacing::Realtime as u32, WirePacing::Free as u32, 7][rng.below(3)];
}

#[test]
fn simcontrol_values_never_crash_or_diverge_the_node() {
    let node = NodeHandle::start("inprocess", &session_name("valid-simcontrol"), &node_args("free", "internal"));
    let mut c = Client::connect(&node, "fcs");
    let refused = |r: RejectReason| r as u32 + 1;
    // The reported crash and divergence: refused, counted, the node runs on.
    let sent = c.send_control(SimCommand::SetPacing, APPLY_NEXT_STEP, |m| {
        m.pacing = WirePacing::Realtime as u32;
        m.realtime_factor = 1e-300;
    });
    let a = c.ack_of(&sent);
    assert_eq!(a.ack_result, refused(RejectReason::OutOfLimits));
    let sent = c.send_control(SimCommand::SetWind, APPLY_NEXT_STEP, |m| m.wind_ned = [1e300, 0.0, 0.0]);
    let a = c.ack_of(&sent);
    assert_eq!(a.ack_result, refused(RejectReason::OutOfLimits));
    let sent = c.send_control(SimCommand::Reset, APPLY_NEXT_STEP, |m| m.altitude = 1e9);
    let a = c.ack_of(&sent);
    assert_eq!(a.ack_result, refused(RejectReason::OutOfLimits));
    // A Health of a later step than the last refusal's acknowledgement counts all three.
    let h = c.health_after(a.header.step, "node");
    assert!(h.rejected[RejectReason::OutOfLimits as usize] >= 3, "{:?}", h.rejected);

    let codes = [
        SimCommand::Reset,
        SimCommand::Pause,
        SimCommand::Resume,
        SimCommand::SingleStep,
        SimCommand::SetPacing,
        SimCommand::InjectFailure,
        SimCommand::ClearFailure,
        SimCommand::SetWind,
    ];
    let mut rng = SplitMix64(0x51C0);
    let (mut done, mut refusals) = (0, 0);
    for _ in 0..120 {
        let cmd = codes[rng.below(codes.len())];
        let sent = c.send_control(cmd, APPLY_NEXT_STEP, |m| random_control(&mut rng, m));
        let a = c.ack_of(&sent);
        assert!(a.ack_result == 0 || RejectReason::ALL.iter().any(|&r| a.ack_result == refused(r)), "{a:?}");
        if a.ack_result == 0 {
            done += 1;
        } else {
            refusals += 1;
        }
        // Keep the node stepping at full speed for the next request.
        if a.ack_result == 0 && matches!(cmd, SimCommand::Pause | SimCommand::SingleStep | SimCommand::SetPacing) {
            let resume = c.send_control(SimCommand::Resume, APPLY_NEXT_STEP, |_| {});
            c.ack_of(&resume);
            let free = c.send_control(SimCommand::SetPacing, APPLY_NEXT_STEP, |m| m.pacing = WirePacing::Free as u32);
            c.ack_of(&free);
        }
    }
    assert!(done > 10 && refusals > 10, "done {done}, refused {refusals}");
    // Still stepping, with finite states, after every accepted wind, reset and failure.
    let h = c.health_after(0, "node");
    c.health_after(h.step + 100, "node");
    c.drain_states();
    let s = c.state.wait_next(WAIT).unwrap().expect("a state after the requests");
    assert!(s.header.step > h.step);
    assert!(s.position_ned.iter().chain(s.velocity_body.iter()).all(|v| v.is_finite()), "{s:?}");
    node.stop();
}
