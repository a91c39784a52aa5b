//! The pilot bridge's bus loop over the in-process transport, lockstep: PilotInput k for
//! every AircraftState k with the script's values at k·dt, a scripted failure published
//! 200 steps before its step; keyboard input refused under lockstep.

// Bus messages are large fixed-size structs: filling a default one field by field is clearer.
#![allow(clippy::field_reassign_with_default)]

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use vtol_bridges::io::{Input, InputCounters, Output};
use vtol_bridges::pilot::{run, script_for_session};
use vtol_bridges::BridgeContext;
use vtol_bus::{self as bus, InProcessConfig, TransportConfig, TransportKind};
use vtol_control::pilot::PilotOptions;
use vtol_control::plan::PilotPlan;
use vtol_messages::{topics, AircraftState, PilotInput, SimCommand, SimControl};

/// The pilot's context and plan in a lockstep in-process session of the Lift+Cruise.
fn session_in(name: &str, pilot: PilotOptions) -> (BridgeContext, PilotPlan) {
    let aircraft = Path::new(env!("CARGO_MANIFEST_DIR")).join("../aircraft/lift_cruise.toml");
    let ctx = vtol_bridges::testing::context(name, "pilot", &aircraft, TransportKind::InProcess);
    (ctx, PilotPlan { pilot, ..Default::default() })
}

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("vtol-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn lockstep_loop_publishes_script_values_and_events() {
    let dir = temp_dir("pilot-loop");
    std::fs::write(
        dir.join("script.toml"),
        "units = \"command\"\n[[pitch]]\nkind = \"step\"\nat_s = 0.05\nvalue = -5.0\n\
         [[yaw]]\nkind = \"doublet\"\nat_s = 0.02\nwidth_s = 0.03\namplitude = 6.0\n\
         [[event]]\nat_s = 0.3\naction = \"fail\"\neffector = \"lift_3\"\n",
    )
    .unwrap();
    let (ctx, plan) = session_in("pilot-loop-test", PilotOptions { script: Some(dir.join("script.toml")), ..Default::default() });
    let loaded = ctx.load_aircraft().unwrap();
    let script = script_for_session(&plan, &loaded.aircraft).unwrap();
    let hash = loaded.hash;
    let bus = bus::connect(&TransportConfig::InProcess(InProcessConfig::default()), &ctx.session, "test-node").unwrap();
    let s = &ctx.session;
    let mut pilot_in: Input<PilotInput> = Input::new(&bus, &topics::pilot_input(s), hash).unwrap();
    let mut control_in: Input<SimControl> = Input::new(&bus, &topics::sim_control(s), hash).unwrap();
    let mut state_pub: Output<AircraftState> = Output::new(&bus, &topics::aircraft_state(s), hash).unwrap();

    let stop = Arc::new(AtomicBool::new(false));
    let handle = {
        let (ctx, plan, stop) = (ctx.clone(), plan.clone(), stop.clone());
        std::thread::spawn(move || run(&ctx, &plan, &stop))
    };
    let until = |s: f64| Instant::now() + Duration::from_secs_f64(s);
    let mut c = InputCounters::default();
    let dt = ctx.dt_s;
    // Wait until the bridge is subscribed: re-publish state 0 until PilotInput 0 arrives.
    let mut state = AircraftState::default();
    state.quaternion = [1.0, 0.0, 0.0, 0.0];
    let deadline = until(30.0);
    let first = loop {
        assert!(Instant::now() < deadline, "no PilotInput");
        let mut m = state;
        state_pub.publish(&mut m, 0, 0.0).unwrap();
        if let Some(p) = pilot_in.wait_next_until(until(0.1), &mut c).unwrap() {
            break p;
        }
    };
    assert_eq!(first.header.step, 0);
    for k in 1..=120u64 {
        let mut m = state;
        state_pub.publish(&mut m, k, k as f64 * dt).unwrap();
        let p = pilot_in.wait_next_until(until(10.0), &mut c).unwrap().expect("PilotInput");
        assert_eq!(p.header.step, k);
        let want = script.input_at(k as f64 * dt);
        assert_eq!((p.pitch, p.roll, p.yaw, p.throttle), (want.pitch, want.roll, want.yaw, want.throttle), "step {k}");
        if k == 50 {
            assert!((p.pitch + 0.25).abs() < 1e-12);
        }
        if k == 30 {
            assert!((p.yaw - 0.2).abs() < 1e-12, "{}", p.yaw); // +6 °/s of 30 °/s
        }
        if k == 55 {
            assert!((p.yaw + 0.2).abs() < 1e-12, "{}", p.yaw);
        }
        // The failure at 0.3 s (step 300) goes out at step 100, with its SimControl stamped 100.
        if k == 100 {
            let e = control_in.wait_next_until(until(10.0), &mut c).unwrap().expect("SimControl");
            assert_eq!(e.command(), Some(SimCommand::InjectFailure));
            assert_eq!((e.header.step, e.apply_at_step, e.effector_index, e.failure), (100, 300, 2, 1));
            assert_eq!(e.failure_value, 0.0);
        }
    }
    assert!(control_in.try_next(&mut c).unwrap().is_none(), "the event goes out once");
    // A stale state (step 5) gets no PilotInput.
    let mut m = state;
    state_pub.publish(&mut m, 5, 5.0 * dt).unwrap();
    assert!(pilot_in.wait_next_until(until(0.2), &mut c).unwrap().is_none());
    stop.store(true, Ordering::Relaxed);
    let report = handle.join().unwrap().unwrap();
    eprintln!("{report}");
    assert_eq!(report.steps, 121);
    assert_eq!((report.events, report.late_events, report.stale), (1, 0, 1));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn keyboard_is_refused_under_lockstep_and_without_a_terminal() {
    let dir = temp_dir("pilot-keyboard");
    let (ctx, plan) = session_in("pilot-keyboard-test", PilotOptions { input: vtol_control::pilot::PilotSource::Keyboard, script: None });
    let stop = AtomicBool::new(false);
    let e = run(&ctx, &plan, &stop).unwrap_err().to_string();
    assert!(e.contains("realtime") && e.contains("lockstep"), "{e}");
    if !std::io::IsTerminal::is_terminal(&std::io::stdin()) {
        let mut rt = ctx.clone();
        rt.pacing = vtol_messages::Pacing::Realtime;
        let e = run(&rt, &plan, &stop).unwrap_err().to_string();
        assert!(e.contains("not a terminal"), "{e}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
