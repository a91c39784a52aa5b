//! `vtol resim` and `vtol replay` (issue 6, "Replay") on recordings made here: the node
//! (lockstep, external actuators) and the recorder bridge run as threads of this test over
//! the in-process bus (the same code `vtol node` and `vtol bridge recorder` run), and the
//! test is the actuators: it answers each AircraftState step k with an EffectorCommand of
//! step k (trim values, a step change of one rotor at step 300) and schedules a SimControl
//! SetWind at step 150 (the node acknowledges it; resim must apply it at that step).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use vtol_bridges::launch;
use vtol_bridges::recorder;
use vtol_bridges::session::Session as SessionFile;
use vtol_messages::bus::{self, InProcessConfig, TransportConfig};
use vtol_messages::topics::{self, publisher_id};
use vtol_messages::{new_epoch, AircraftState, EffectorCommand, Health, Session, SimCommand, SimControl, Stamper, TrimPoint};

fn repo_root() -> PathBuf {
    let mut d = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    while !d.join("aircraft/quadrotor.toml").exists() {
        assert!(d.pop(), "repository root not found");
    }
    d
}

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("vtol-replay-resim-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

fn vtol(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_vtol")).args(args).output().expect("run vtol")
}

fn text(o: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr))
}

/// Steps of the test recording (0.6 s at 1 ms).
const STEPS: u64 = 600;
/// Step of the SetWind request.
const WIND_STEP: u64 = 150;
/// Step of the rotor step change.
const KICK_STEP: u64 = 300;

/// Records a lockstep session of the quadrotor to `dir/rec.mcap` under session `name`.
fn record(dir: &Path, name: &str) -> PathBuf {
    let aircraft = repo_root().join("aircraft/quadrotor.toml");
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
        let ctx = launch::context(&session_file, "recorder", &[], &[]).unwrap();
        std::thread::spawn(move || recorder::run(&ctx, &session_file, &stop))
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
            transport: Some("inprocess".into()),
            pacing: Some("lockstep".into()),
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

    // 1 % heavier: diverges; named step and field; non-zero exit.
    let bad = vtol(&["resim", file, "--set", "mass.mass_kg=1.1716"]);
    let out = text(&bad);
    println!("{out}");
    assert!(!bad.status.success(), "a perturbed aircraft must not reproduce: {out}");
    assert!(out.contains("does not reproduce: first divergence at step "), "{out}");
    assert!(out.contains("the aircraft differs from the recorded one"), "{out}");
    // The heavier aircraft is trimmed again, but flown with the recorded (lighter) commands:
    // it sinks from the first step.
    let j = vtol(&["resim", file, "--set", "mass.mass_kg=1.1716", "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&j.stdout).expect("json");
    let first = v["first_difference"]["step"].as_u64().expect("a first difference");
    assert!(first <= 1, "the first step already differs: {first}");
    assert!(v["fields"].as_array().unwrap().iter().any(|f| f["field"] == "position_ned" && f["max_abs"].as_f64().unwrap() > 0.0));

    // A perturbed yaw inertia: the rotor step's yaw moment accelerates it differently.
    let j = vtol(&["resim", file, "--set", "mass.inertia_kg_m2.izz=0.008", "--json"]);
    assert!(!j.status.success());
    let v: serde_json::Value = serde_json::from_slice(&j.stdout).expect("json");
    assert_eq!(v["pass"], false);
    let first = v["first_difference"]["step"].as_u64().expect("a first difference");
    println!("inertia perturbation: first difference at step {first} in {}", v["first_difference"]["field"]);
    let yaw = v["fields"].as_array().unwrap().iter().find(|f| f["field"] == "angular_acceleration_body").unwrap();
    assert!(yaw["max_abs"].as_f64().unwrap() > 0.0);

    // A tolerance accepts a deviation below it.
    let tol = vtol(&["resim", file, "--set", "mass.inertia_kg_m2.izz=0.008", "--tolerance", "1e3"]);
    assert!(tol.status.success(), "{}", text(&tol));
}
