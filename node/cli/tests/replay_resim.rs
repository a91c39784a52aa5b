//! `vtol resim` and `vtol replay` (DESIGN.md "What users do with it", 2) on recordings made here: the node
//! (lockstep, external actuators) and the recorder bridge run as threads of this test over
//! the in-process bus (the same code `vtol node` and `vtol bridge recorder` run), and the
//! test is the actuators: it answers each AircraftState step k with an EffectorCommand of
//! step k (trim values, a step change of one rotor at step 300) and schedules a SimControl
//! SetWind at step 150 (the node acknowledges it; resim must apply it at that step).

mod common;

use std::path::{Path, PathBuf};

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use common::{output_text as text, root, vtol_output as vtol};
use vtol_bridges::launch;
use vtol_bridges::recorder;
use vtol_bus::{self as bus, InProcessConfig, TransportConfig};
use vtol_messages::topics::{self, publisher_id};
use vtol_messages::{new_epoch, AircraftState, EffectorCommand, Health, Session, SimCommand, SimControl, Stamper, TrimPoint};
use vtol_node::session::Session as SessionFile;
use vtol_node::session::SessionPlan;

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("vtol-replay-resim-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

/// Steps of the test recording (0.6 s at 1 ms).
const STEPS: u64 = 600;
/// Step of the SetWind request.
const WIND_STEP: u64 = 150;
/// Step of the rotor step change.
const KICK_STEP: u64 = 300;

/// Records a lockstep session of the quadrotor to `dir/rec.mcap` under session `name`.
fn record(dir: &Path, name: &str) -> PathBuf {
    let aircraft = root().join("aircraft/quadrotor.toml");
    std::fs::write(dir.join("pilot.toml"), "# unused: the test is the pilot and the actuators\n").unwrap();
    let session_path = dir.join("session.toml");
    std::fs::write(
        &session_path,
        format!(
            "name = \"{name}\"\naircraft = \"{}\"\nduration_s = {}\ndt_s = 0.001\npacing = \"lockstep\"\n\
             [initial]\nairspeed_m_s = 0.0\nclimb_rate_m_s = 0.0\naltitude_m = 50.0\n\
             [transport]\nkind = \"in_process\"\nqueue_depth = 1024\n[pilot]\nscript = \"pilot.toml\"\n\
             [recording]\nenabled = true\npath = \"rec.mcap\"\n",
            aircraft.display(),
            STEPS as f64 * 1e-3
        ),
    )
    .unwrap();
    let session_file = SessionFile::load(&session_path).expect("session file");
    let session = Session::new(name).unwrap();
    let transport = TransportConfig::InProcess(InProcessConfig { queue_depth: 1024 });
    let bus = bus::connect(&transport, &session, "actuators").unwrap();
    let health = bus.subscriber(&topics::health(&session)).unwrap();
    let states = bus.subscriber(&topics::aircraft_state(&session)).unwrap();
    let trims = bus.subscriber(&topics::trim_point(&session)).unwrap();
    let commands = bus.publisher(&topics::effector_command(&session)).unwrap();
    let controls = bus.publisher(&topics::sim_control(&session)).unwrap();

    // The recorder first: the bus keeps no history.
    let stop_recorder = Arc::new(AtomicBool::new(false));
    let recorder = {
        let stop = stop_recorder.clone();
        let plan = SessionPlan::new(session_file, dir, 1);
        let ctx = launch::context(&plan.context(&[], &[]), "recorder").unwrap();
        let options = plan.recorder_plan();
        std::thread::spawn(move || recorder::run(&ctx, &options, &stop))
    };
    let deadline = Instant::now() + Duration::from_secs(30);
    let recorder_id = publisher_id("recorder");
    loop {
        assert!(Instant::now() < deadline, "the recorder never reported Health");
        if let Ok(Some(h)) = health.wait_next(Duration::from_millis(50)) {
            let h: Health = h;
            if h.header.publisher_id == recorder_id {
                break;
            }
        }
    }

    let stop_node = Arc::new(AtomicBool::new(false));
    let node = {
        let args = vtol_node::cli::NodeArgs {
            aircraft: Some(aircraft.clone()),
            session: Some(name.into()),
            name: Some("node".into()),
            transport: Some(vtol_bus::TransportKind::InProcess),
            pacing: Some(vtol_messages::Pacing::Lockstep),
            dt: Some(0.001),
            actuators: Some("external".into()),
            airspeed: Some(0.0),
            climb_rate: Some(0.0),
            altitude: Some(50.0),
            steps: Some(STEPS),
            queue_depth: Some(1024),
            max_wall: Some(120.0),
            ..Default::default()
        };
        let cfg = args.to_config().unwrap();
        let stop = stop_node.clone();
        std::thread::spawn(move || vtol_node::run_until(cfg, &stop))
    };

    // The actuators: one command per state step.
    let trim: TrimPoint = loop {
        assert!(Instant::now() < deadline, "no TrimPoint from the node");
        if let Ok(Some(t)) = trims.wait_next(Duration::from_millis(50)) {
            break t;
        }
    };
    let n = trim.effector_count as usize;
    let epoch = new_epoch();
    let mut cmd_stamper = Stamper::new(session.id(), publisher_id("actuators"), epoch, trim.header.aircraft_hash);
    let mut ctl_stamper = Stamper::new(session.id(), publisher_id("pilot"), epoch, 0);
    let mut wind = SimControl::default();
    wind.command = SimCommand::SetWind.code();
    wind.apply_at_step = WIND_STEP;
    wind.wind_ned = [1.5, -0.5, 0.0];
    ctl_stamper.stamp(&mut wind, 0, 0.0);
    controls.publish(&wind).unwrap();
    let mut answered: Option<u64> = None;
    while answered.is_none_or(|k| k < STEPS) {
        assert!(Instant::now() < deadline, "lockstep session stalled at step {answered:?}");
        let Ok(Some(s)) = states.wait_next(Duration::from_millis(50)) else { continue };
        let s: AircraftState = s;
        let k = s.header.step;
        if answered.is_some_and(|a| k <= a) {
            continue; // re-announced
        }
        answered = Some(k);
        if k >= STEPS {
            break;
        }
        let mut c = EffectorCommand::default();
        c.effector_count = n as u32;
        c.value[..n].copy_from_slice(&trim.effector_value[..n]);
        if k >= KICK_STEP {
            c.value[0] *= 1.02;
        }
        cmd_stamper.stamp(&mut c, k, k as f64 * 1e-3);
        commands.publish(&c).unwrap();
    }
    let summary = node.join().unwrap().expect("node run");
    assert_eq!(summary.steps, STEPS);
    assert_eq!(summary.acks, 1, "the node acknowledged the SetWind");
    stop_recorder.store(true, Ordering::SeqCst);
    let report = recorder.join().unwrap().expect("recorder run");
    assert_eq!(report.counts.gaps(), 0, "{report}");
    dir.join("rec.mcap")
}

#[test]
fn resim_of_a_lockstep_recording_is_bit_identical_and_a_perturbed_aircraft_diverges() {
    let dir = temp_dir("resim");
    let rec = record(&dir, "t-resim-lockstep");
    let file = rec.to_str().unwrap();

    let ok = vtol(&["resim", file]);
    let out = text(&ok);
    println!("{out}");
    assert!(ok.status.success(), "{out}");
    assert!(out.contains(&format!("{} states compared", STEPS + 1)), "{out}");
    assert!(out.contains(&format!("{STEPS} commands applied")), "{out}");
    assert!(out.contains(&format!("step {WIND_STEP}: wind")), "the acknowledged SetWind is applied at its step: {out}");
    assert!(out.contains("bit-identical: yes"), "{out}");
    assert!(out.contains("verdict: reproduces"), "{out}");

    // JSON: every field's deviation is exactly zero.
    let j = vtol(&["resim", file, "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&j.stdout).expect("json");
    assert_eq!(v["bit_identical"], true);
    assert_eq!(v["fields"].as_array().unwrap().len(), 14);
    assert!(v["fields"].as_array().unwrap().iter().all(|f| f["max_abs"] == 0.0));

    // Verification with a perturbed aircraft file (no --set): it does not reproduce, names
    // the step and field, and exits non-zero.
    let heavier = dir.join("heavier.toml");
    let text_ac = std::fs::read_to_string(root().join("aircraft/quadrotor.toml")).unwrap();
    assert!(text_ac.contains("mass_kg = 1.16\n"));
    std::fs::write(&heavier, text_ac.replacen("mass_kg = 1.16\n", "mass_kg = 1.1716\n", 1)).unwrap();
    let bad = vtol(&["resim", file, "--aircraft", heavier.to_str().unwrap()]);
    let out = text(&bad);
    println!("{out}");
    assert_eq!(bad.status.code(), Some(1), "a perturbed aircraft must not reproduce: {out}");
    assert!(out.contains("does not reproduce: first divergence at step "), "{out}");
    assert!(out.contains("the aircraft differs from the recorded one"), "{out}");
    assert!(out.contains("verdict: DOES NOT REPRODUCE"), "{out}");

    // A tolerance accepts a deviation below it.
    let tol = vtol(&["resim", file, "--aircraft", heavier.to_str().unwrap(), "--tolerance", "1e3"]);
    assert!(tol.status.success(), "{}", text(&tol));
}

#[test]
fn resim_what_if_reports_how_the_runs_differ_and_exits_0() {
    let dir = temp_dir("whatif");
    let rec = record(&dir, "rs-resim-whatif");
    let file = rec.to_str().unwrap();

    // 1 % heavier: trimmed again, but flown with the recorded (lighter) commands, it sinks
    // from the first step. A what-if: exit 0, the divergence reported.
    let w = vtol(&["resim", file, "--set", "mass.mass_kg=1.1716"]);
    let out = text(&w);
    println!("{out}");
    assert!(w.status.success(), "a what-if exits 0: {out}");
    assert!(
        out.contains("what-if: --set mass.mass_kg=1.1716 against the baseline re-simulation, which reproduces the recording bit for bit"),
        "{out}"
    );
    assert!(out.contains("first divergence: step "), "{out}");
    assert!(out.contains("verdict: what-if reported"), "{out}");
    let j = vtol(&["resim", file, "--set", "mass.mass_kg=1.1716", "--json"]);
    assert!(j.status.success());
    let v: serde_json::Value = serde_json::from_slice(&j.stdout).expect("json");
    assert_eq!(v["mode"], "what-if");
    assert_eq!(v["baseline_reproduces"], true);
    assert_eq!(v["bit_identical"], false);
    let first = v["first_difference"]["step"].as_u64().expect("a first difference");
    assert!(first <= 1, "the first step already differs: {first}");
    assert_eq!(v["final_step"].as_u64(), Some(STEPS), "compared to the end");
    let field = |name: &str| v["fields"].as_array().unwrap().iter().find(|f| f["field"] == name).cloned().unwrap();
    let pos = field("position_ned");
    assert!(pos["max_abs"].as_f64().unwrap() > 0.0 && pos["final_abs"].as_f64().unwrap() > 0.0, "{pos}");
    assert_eq!(field("wind_ned")["max_abs"], 0.0, "the wind is the recorded one in both runs");

    // A perturbed yaw inertia: the rotor step's yaw moment accelerates it differently.
    let j = vtol(&["resim", file, "--set", "mass.inertia_kg_m2.izz=0.008", "--json"]);
    assert!(j.status.success());
    let v: serde_json::Value = serde_json::from_slice(&j.stdout).expect("json");
    let first = v["first_difference"]["step"].as_u64().expect("a first difference");
    println!("inertia perturbation: first difference at step {first} in {}", v["first_difference"]["field"]);
    assert!(field_max(&v, "angular_acceleration_body") > 0.0);

    // Setting the recorded value is no change: the runs are bit-identical.
    let same = vtol(&["resim", file, "--set", "mass.mass_kg=1.16"]);
    let out = text(&same);
    assert!(same.status.success(), "{out}");
    assert!(out.contains("first divergence: none, the runs are bit-identical"), "{out}");
}

fn field_max(v: &serde_json::Value, name: &str) -> f64 {
    v["fields"].as_array().unwrap().iter().find(|f| f["field"] == name).and_then(|f| f["max_abs"].as_f64()).unwrap()
}

// ---- replay ---------------------------------------------------------------------------

/// Recorded session name of the synthetic recording.
const SYNTH_SESSION: &str = "synthetic";
/// States of the synthetic recording (1 kHz for 2 s), Loads every 10th, Health every 100th.
const SYNTH_STATES: u64 = 2000;

/// What the synthetic recording holds, per topic suffix: the sequence numbers in order.
fn synth_expected() -> Vec<(&'static str, Vec<u64>)> {
    vec![
        ("aircraft/state", (0..SYNTH_STATES).collect()),
        ("aircraft/loads", (0..SYNTH_STATES / 10).collect()),
        ("health", (0..SYNTH_STATES / 100).collect()),
    ]
}

/// A recording as a realtime 1 kHz session leaves it: AircraftState every 1 ms of log time,
/// Loads every 10 ms (+0.2 ms), Health every 100 ms (+0.5 ms).
fn synth_recording(dir: &Path) -> PathBuf {
    synth_recording_at(dir, 1)
}

/// The same, with the log times `compress` times closer than the simulated times (a lockstep
/// session whose loop ran `compress` times faster than real time).
fn synth_recording_at(dir: &Path, compress: u64) -> PathBuf {
    use vtol_bridges::recorder::{RecordingWriter, WriterOptions, SESSION_METADATA};
    use vtol_messages::{Loads, Message, MessageKind};
    let path = dir.join(format!("synthetic-{compress}.mcap"));
    let mut w = RecordingWriter::create(&path, &WriterOptions::default()).unwrap();
    w.metadata(SESSION_METADATA, [("session_name".to_string(), SYNTH_SESSION.to_string())].into()).unwrap();
    let root = format!("vtol/{SYNTH_SESSION}");
    let state_ch = w.add_bus_channel(&format!("{root}/aircraft/state"), MessageKind::AircraftState).unwrap();
    let loads_ch = w.add_bus_channel(&format!("{root}/aircraft/loads"), MessageKind::Loads).unwrap();
    let health_ch = w.add_bus_channel(&format!("{root}/health"), MessageKind::Health).unwrap();
    let session = Session::new(SYNTH_SESSION).unwrap();
    let mut st = Stamper::new(session.id(), publisher_id("node"), 7, 0x1234);
    let mut sl = Stamper::new(session.id(), publisher_id("node"), 7, 0x1234);
    let mut sh = Stamper::new(session.id(), publisher_id("node"), 7, 0);
    let t0: u64 = 1_700_000_000_000_000_000;
    for k in 0..SYNTH_STATES {
        let t = t0 + k * 1_000_000 / compress;
        let mut s = AircraftState::default();
        s.quaternion = [1.0, 0.0, 0.0, 0.0];
        s.position_ned = [k as f64 * 1e-3, 0.0, -50.0];
        st.stamp(&mut s, k, k as f64 * 1e-3);
        w.write(state_ch, k as u32, t, k * 1_000_000, &s.encode_cdr()).unwrap();
        if k % 10 == 0 {
            let mut l = Loads::default();
            l.total_power = k as f64;
            sl.stamp(&mut l, k, k as f64 * 1e-3);
            w.write(loads_ch, (k / 10) as u32, t + 200_000 / compress, k * 1_000_000, &l.encode_cdr()).unwrap();
        }
        if k % 100 == 0 {
            let mut h = Health::default();
            sh.stamp(&mut h, k, k as f64 * 1e-3);
            w.write(health_ch, (k / 100) as u32, t + 500_000 / compress, k * 1_000_000, &h.encode_cdr()).unwrap();
        }
    }
    w.finish().unwrap();
    path
}

/// One received message: topic suffix, sequence, arrival time.
type Arrival = (&'static str, u64, Instant);

/// Subscribes to the synthetic topics under `session` and collects what arrives until
/// `expected` messages came or `limit` passed; acknowledges on replay/ack every `ack_every`
/// messages (0: never), sleeping `per_message` after each (a slow consumer).
struct Consumer {
    handle: std::thread::JoinHandle<(Vec<Arrival>, u64)>,
}

impl Consumer {
    fn start(
        transport: TransportConfig,
        session: &str,
        expected: usize,
        ack_every: u64,
        per_message: Duration,
    ) -> (Consumer, Arc<AtomicBool>) {
        let ready = Arc::new(AtomicBool::new(false));
        let r = ready.clone();
        let session = Session::new(session).unwrap();
        let handle = std::thread::spawn(move || {
            let bus = bus::connect(&transport, &session, "consumer").unwrap();
            let state = bus.subscriber(&topics::aircraft_state(&session)).unwrap();
            let loads = bus.subscriber(&topics::loads(&session)).unwrap();
            let health = bus.subscriber(&topics::health(&session)).unwrap();
            let ack_topic = vtol_messages::topics::Topic::<SimControl>::custom(&session, "replay/ack").unwrap();
            let acks = bus.publisher(&ack_topic).unwrap();
            let mut stamper = Stamper::new(session.id(), publisher_id("consumer"), new_epoch(), 0);
            r.store(true, Ordering::SeqCst);
            let mut got: Vec<Arrival> = Vec::with_capacity(expected);
            let limit = Instant::now() + Duration::from_secs(60);
            let ack = |n: u64, stamper: &mut Stamper| {
                let mut a = SimControl::default();
                a.command = SimCommand::Acknowledge.code();
                a.step_count = n;
                stamper.stamp(&mut a, 0, 0.0);
                acks.publish(&a).unwrap();
            };
            let mut last_ack = Instant::now();
            while got.len() < expected && Instant::now() < limit {
                let before = got.len();
                // The state stream is the densest: block on it (arrival time measured there).
                if let Ok(Some(s)) = state.wait_next(Duration::from_millis(2)) {
                    got.push(("aircraft/state", s.header.sequence, Instant::now()));
                }
                while let Ok(Some(s)) = state.try_next() {
                    got.push(("aircraft/state", s.header.sequence, Instant::now()));
                }
                while let Ok(Some(l)) = loads.try_next() {
                    got.push(("aircraft/loads", l.header.sequence, Instant::now()));
                }
                while let Ok(Some(h)) = health.try_next() {
                    if h.header.publisher_id == publisher_id("node") {
                        got.push(("health", h.header.sequence, Instant::now()));
                    }
                }
                if !per_message.is_zero() {
                    std::thread::sleep(per_message * (got.len() - before) as u32);
                }
                let n = got.len() as u64;
                if ack_every > 0 && (n / ack_every > before as u64 / ack_every || last_ack.elapsed() > Duration::from_millis(5)) {
                    ack(n, &mut stamper);
                    last_ack = Instant::now();
                }
            }
            let dropped = state.dropped() + loads.dropped() + health.dropped();
            (got, dropped)
        });
        (Consumer { handle }, ready)
    }
}

/// A zenoh bus on loopback listening on `listen`, connecting to `connect`, 64-deep queues
/// (the bus default).
fn zenoh(listen: u16, connect: u16) -> TransportConfig {
    TransportConfig::Zenoh(vtol_bus::ZenohConfig {
        listen: vec![format!("tcp/127.0.0.1:{listen}")],
        connect: vec![format!("tcp/127.0.0.1:{connect}")],
        config_file: None,
        queue_depth: 64,
    })
}

fn wait_ready(ready: &AtomicBool) {
    let t = Instant::now();
    while !ready.load(Ordering::SeqCst) {
        assert!(t.elapsed() < Duration::from_secs(20), "consumer never subscribed");
        std::thread::sleep(Duration::from_millis(1));
    }
}

/// Every topic's sequence numbers, in arrival order.
fn by_topic(got: &[Arrival]) -> Vec<(&'static str, Vec<u64>)> {
    synth_expected().iter().map(|(t, _)| (*t, got.iter().filter(|g| g.0 == *t).map(|g| g.1).collect())).collect()
}

fn p99(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * 0.99).round() as usize]
}

#[test]
fn replay_at_1x_keeps_counts_order_and_timing() {
    let dir = temp_dir("replay-1x");
    let rec = synth_recording(&dir);
    let session = format!("t-replay-1x-{}", std::process::id());
    let total: usize = synth_expected().iter().map(|(_, s)| s.len()).sum();
    // 1024-deep queues: a consumer stalled by the VM for tens of ms must not overflow.
    let transport = TransportConfig::Iceoryx2(vtol_bus::Iceoryx2Config { queue_depth: 1024, ..Default::default() });
    let (consumer, ready) = Consumer::start(transport, &session, total, 0, Duration::ZERO);
    wait_ready(&ready);
    let out =
        vtol(&["replay", rec.to_str().unwrap(), "--session-name", &session, "--transport", "iceoryx2", "--queue-depth", "1024", "--json"]);
    assert!(out.status.success(), "{}", text(&out));
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
    let (got, dropped) = consumer.handle.join().unwrap();
    assert_eq!(report["published"].as_u64(), Some(total as u64));
    assert_eq!(by_topic(&got), synth_expected(), "every message, in order");
    assert_eq!(dropped, 0);

    // Timing of the state stream (1 ms apart in the recording): inter-arrival error and
    // the error against the absolute schedule from the first arrival.
    let states: Vec<Instant> = got.iter().filter(|g| g.0 == "aircraft/state").map(|g| g.2).collect();
    let inter: Vec<f64> = states.windows(2).map(|w| ((w[1] - w[0]).as_secs_f64() - 1e-3).abs()).collect();
    let absolute: Vec<f64> = states.iter().enumerate().map(|(k, t)| ((*t - states[0]).as_secs_f64() - k as f64 * 1e-3).abs()).collect();
    let late: Vec<usize> = inter.iter().enumerate().filter(|(_, e)| **e > 1e-3).map(|(i, _)| i).collect();
    println!("inter-message errors above 1 ms: {} of {}, at states {:?}", late.len(), inter.len(), &late[..late.len().min(20)]);
    println!(
        "replay 1x over iceoryx2, {} states at 1 kHz: inter-message timing error p99 {:.1} us (max {:.1} us), \
         against the absolute schedule p99 {:.1} us; replay's own lateness p50 {:.1} us, p99 {:.1} us, max {:.1} us",
        states.len(),
        p99(inter.clone()) * 1e6,
        inter.iter().cloned().fold(0.0, f64::max) * 1e6,
        p99(absolute) * 1e6,
        report["lateness_p50_s"].as_f64().unwrap() * 1e6,
        report["lateness_p99_s"].as_f64().unwrap() * 1e6,
        report["lateness_max_s"].as_f64().unwrap() * 1e6,
    );
}

#[test]
fn replay_as_fast_as_possible_into_a_slow_consumer_loses_nothing() {
    let dir = temp_dir("replay-fast");
    let rec = synth_recording(&dir);
    let session = format!("t-replay-fast-{}", std::process::id());
    let total: usize = synth_expected().iter().map(|(_, s)| s.len()).sum();
    // Consumer: 64-deep queues (the default), acknowledges every 8 messages, 20 us per message.
    let transport = zenoh(7951, 7950);
    let (consumer, ready) = Consumer::start(transport, &session, total, 8, Duration::from_micros(20));
    wait_ready(&ready);
    let t = Instant::now();
    let out = vtol(&[
        "replay",
        rec.to_str().unwrap(),
        "--session-name",
        &session,
        "--transport",
        "zenoh",
        "--listen",
        "tcp/127.0.0.1:7950",
        "--connect",
        "tcp/127.0.0.1:7951",
        "--as-fast-as-possible",
        "--window",
        "64",
        "--json",
    ]);
    let wall = t.elapsed();
    assert!(out.status.success(), "{}", text(&out));
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
    let (got, dropped) = consumer.handle.join().unwrap();
    assert_eq!(report["published"].as_u64(), Some(total as u64));
    assert_eq!(dropped, 0, "no subscriber queue overflowed");
    assert_eq!(by_topic(&got), synth_expected(), "every message, in order");
    println!(
        "replay as fast as possible over zenoh (window 64, consumer 20 us/message): {total} messages, {:.0} messages/s, {} waits for acks, {:.2} s with start-up",
        report["messages_per_s"].as_f64().unwrap(),
        report["ack_waits"],
        wall.as_secs_f64()
    );

    // Topic filter and seek: only the states from 1 s of log time on.
    let session = format!("t-replay-seek-{}", std::process::id());
    let transport = zenoh(7953, 7952);
    let (consumer, ready) = Consumer::start(transport, &session, 1000, 8, Duration::ZERO);
    wait_ready(&ready);
    let out = vtol(&[
        "replay",
        rec.to_str().unwrap(),
        "--session-name",
        &session,
        "--transport",
        "zenoh",
        "--listen",
        "tcp/127.0.0.1:7952",
        "--connect",
        "tcp/127.0.0.1:7953",
        "--as-fast-as-possible",
        "--topics",
        "aircraft/st*",
        "--seek-s",
        "1.0",
        "--json",
    ]);
    assert!(out.status.success(), "{}", text(&out));
    let (got, dropped) = consumer.handle.join().unwrap();
    assert_eq!(dropped, 0);
    let seqs: Vec<u64> = got
        .iter()
        .map(|g| {
            assert_eq!(g.0, "aircraft/state");
            g.1
        })
        .collect();
    assert_eq!(seqs, (1000..SYNTH_STATES).collect::<Vec<_>>());
}

/// A lockstep recording whose loop ran 5x faster than real time: paced by wall-clock time it
/// replays in a fifth of its simulated span, paced by simulated time in its simulated span.
/// The spans are the replay's schedule (computed from the file, not measured). The replay
/// runs on the in-process bus, where no other process can subscribe: it says that it waits
/// for subscribers, then that there are none, and replays anyway.
#[test]
fn replay_paced_by_simulated_time_and_telling_the_wait_for_subscribers() {
    let dir = temp_dir("replay-pace");
    let rec = synth_recording_at(&dir, 5);
    let replay = |pace: &str| {
        let out = vtol(&[
            "replay",
            rec.to_str().unwrap(),
            "--session-name",
            "rs-replay-pace",
            "--transport",
            "inprocess",
            "--pace",
            pace,
            "--speed",
            "4",
            "--wait-subscribers-s",
            "1.5",
            "--json",
        ]);
        assert!(out.status.success(), "{}", text(&out));
        let report: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
        (report, String::from_utf8_lossy(&out.stderr).into_owned())
    };
    let (sim, stderr) = replay("sim");
    println!("{stderr}");
    assert!(stderr.contains("vtol replay: waiting for subscribers on "), "{stderr}");
    assert!(stderr.contains("aircraft/state"), "{stderr}");
    assert!(stderr.contains("; replaying anyway"), "{stderr}");
    assert_eq!(sim["pace"], "sim");
    let total: usize = synth_expected().iter().map(|(_, s)| s.len()).sum();
    assert_eq!(sim["published"].as_u64(), Some(total as u64));
    // The last state is of step 1999: 1.999 s simulated, at 4x.
    let span = |r: &serde_json::Value| r["scheduled_s"].as_f64().unwrap();
    assert!((span(&sim) - 1.999 / 4.0).abs() < 1e-9, "{}", span(&sim));
    let (wall, _) = replay("wall");
    assert_eq!(wall["pace"], "wall");
    assert!((span(&wall) - 1.999 / 5.0 / 4.0).abs() < 1e-6, "{}", span(&wall));
}

/// The reference recordings of `recordings/` (recordings/README.md says how each is made):
/// each must re-simulate bit for bit with this build. A change in the physics shows up here
/// naming the first diverging step and state field; a commit that changes the physics on
/// purpose regenerates them and says why.
#[test]
fn reference_recordings_resimulate_bit_identically() {
    let dir = root().join("recordings");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .map(|d| d.filter_map(|e| e.ok()).map(|e| e.path()).filter(|p| p.extension().is_some_and(|x| x == "mcap")).collect())
        .unwrap_or_default();
    files.sort();
    let names: Vec<String> = files.iter().map(|f| f.file_name().unwrap().to_string_lossy().into_owned()).collect();
    assert_eq!(names, ["default.mcap", "rotor_failure.mcap", "transition.mcap"], "the reference recordings of recordings/README.md");
    for f in files {
        let out = vtol(&["resim", f.to_str().unwrap()]);
        let t = text(&out);
        println!("{t}");
        assert!(out.status.success(), "{} does not re-simulate bit for bit:\n{t}", f.display());
        assert!(t.contains("bit-identical: yes"), "{t}");
        // Each is a real session: every state of its duration re-simulated.
        let states: u64 =
            t.split("bit-identical: yes (").nth(1).and_then(|r| r.split(' ').next()).and_then(|n| n.parse().ok()).unwrap_or(0);
        assert!(states >= 3001, "{}: only {states} states re-simulated", f.display());
    }
}

/// `recordings/foxglove_layout.json` names only what `recordings/default.mcap` holds: every
/// message path `"<topic>".<field>...` of its panels is a channel of the file whose message
/// type has that field, and the 3-D panel's frame channel is there. (Foxglove itself cannot
/// run here: this checks the layout against the file, not the rendering.)
#[test]
fn foxglove_layout_refers_to_channels_and_fields_of_the_default_recording() {
    let root = root();
    let layout = std::fs::read_to_string(root.join("recordings/foxglove_layout.json")).unwrap();
    let _: serde_json::Value = serde_json::from_str(&layout).expect("the layout is JSON");
    let buf = std::fs::read(root.join("recordings/default.mcap")).unwrap();
    let summary = recorder::file::summarize(&buf).unwrap();
    let schema_of = |topic: &str| summary.channels.iter().find(|c| c.topic == topic).map(|c| c.schema.clone());
    let mut paths = 0;
    // In the JSON text a path is \"vtol/default/...\".field
    for piece in layout.split("\\\"vtol/").skip(1) {
        let (topic, rest) = piece.split_once("\\\"").expect("closing quote of a topic");
        let topic = format!("vtol/{topic}");
        let schema = schema_of(&topic).unwrap_or_else(|| panic!("{topic}: not a channel of recordings/default.mcap"));
        let Some(path) = rest.strip_prefix('.') else { continue }; // a bare topic (3-D panel, raw messages)
        let field: String = path.chars().take_while(|c| c.is_ascii_alphanumeric() || *c == '_').collect();
        let kind = vtol_messages::MessageKind::ALL
            .iter()
            .find(|k| schema == format!("vtol_msgs/msg/{}", k.ros_name()))
            .unwrap_or_else(|| panic!("{topic}: schema {schema} is not a bus type"));
        let declares = kind.msg_text().lines().any(|l| l.split_whitespace().nth(1) == Some(field.as_str()));
        assert!(declares, "{topic}.{field}: {schema} has no field {field}");
        paths += 1;
    }
    assert!(paths >= 10, "only {paths} message paths found in the layout");
    assert!(layout.contains("vtol/default/foxglove/transform"), "the 3-D panel's frames");
    assert!(schema_of("vtol/default/foxglove/transform").is_some_and(|s| s == "foxglove.FrameTransform"));
}
