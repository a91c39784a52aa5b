//! Shared by the recorder tests: session files in a temp dir, a test publisher that puts
//! known values with known sequence numbers on several topics, and the stock Python reader.

#![allow(dead_code)]
// Messages are large fixed-size structs: filling a default one field by field is clearer.
#![allow(clippy::field_reassign_with_default)]

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde_json::{json, Value};
use vtol_bridges::io::Output;
use vtol_bus::launcher::{PlanContext, ProcessPlan, RecorderPlan, RecordingOptions};
use vtol_bus::{Bus, TransportKind};
use vtol_messages::{topics, AircraftState, EffectorCommand, EffectorStatus, Loads, Message, Pacing, PilotInput};

#[path = "../../../tests/support/python.rs"]
mod python;

/// A fresh directory under the system temp dir.
pub fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("vtol-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

/// The repository root (this file is shared by tests of several crates).
pub fn repo_root() -> PathBuf {
    let mut d = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    while !d.join("aircraft/quadrotor.toml").exists() {
        assert!(d.pop(), "repository root not found above {}", env!("CARGO_MANIFEST_DIR"));
    }
    d
}

/// The quadrotor of the repository (the recorder only reads and hashes it).
pub fn aircraft() -> PathBuf {
    repo_root().join("aircraft/quadrotor.toml")
}

/// Writes `dir/session.toml` (and a pilot script beside it) recording to `dir/rec.mcap`.
pub fn write_session(dir: &Path, name: &str, transport: &str, extra: &str) -> PathBuf {
    std::fs::write(dir.join("pilot.toml"), "# test pilot script: the recorder attaches it\n").unwrap();
    let text = format!(
        "name = \"{name}\"\naircraft = \"{}\"\nduration_s = 3.0\npacing = \"realtime\"\n\
         [transport]\nkind = \"{transport}\"\nqueue_depth = 1024\n\
         [pilot]\nscript = \"pilot.toml\"\n\
         [recording]\nenabled = true\npath = \"rec.mcap\"\n{extra}",
        aircraft().display()
    );
    let path = dir.join("session.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// The recorder's plan for the session file `session_path` written by [`write_session`]: what
/// the launcher (`vtol_node::session`) would write for it.
pub fn recorder_plan(session_path: &Path) -> ProcessPlan<RecorderPlan> {
    /// The tables of the session file the recorder's plan takes.
    #[derive(serde::Deserialize)]
    struct Tables {
        name: String,
        duration_s: f64,
        transport: Transport,
        recording: RecordingOptions,
    }
    #[derive(serde::Deserialize)]
    struct Transport {
        kind: TransportKind,
        queue_depth: Option<usize>,
    }
    let text = std::fs::read_to_string(session_path).unwrap();
    let v: Tables = vtol_dynamics::toml_located::from_str(&text).unwrap();
    let dir = session_path.parent().unwrap();
    let transport = v.transport.kind;
    let mut recording = v.recording;
    recording.path = recording.path.map(|p| dir.join(p));
    let queue_depth = v.transport.queue_depth;
    // An iceoryx2 session that records gets the recorded queue depth (the session file's rule).
    let queue_depth = queue_depth.or((transport == TransportKind::Iceoryx2).then_some(1024));
    ProcessPlan {
        process: "recorder".into(),
        result: None,
        context: PlanContext {
            session: v.name,
            transport,
            listen: Vec::new(),
            connect: Vec::new(),
            queue_depth,
            zenoh_config: None,
            pacing: Pacing::Realtime,
            dt_s: 1e-3,
            aircraft: aircraft(),
            set: Vec::new(),
            outside: Vec::new(),
        },
        options: RecorderPlan {
            recording,
            session_file: session_path.to_path_buf(),
            session_text: text.clone(),
            duration_s: v.duration_s,
            pilot_script: Some(dir.join("pilot.toml")),
            state_every: 1,
        },
    }
}

/// Writes the recorder's plan ([`recorder_plan`]) beside the session file; returns its path.
pub fn write_recorder_plan(session_path: &Path) -> PathBuf {
    let path = session_path.with_file_name("recorder-plan.toml");
    recorder_plan(session_path).write(&path).unwrap();
    path
}

/// The context of process `process` in the session of `plan`.
pub fn context_of(plan: &ProcessPlan<RecorderPlan>, process: &str) -> vtol_bridges::BridgeContext {
    vtol_bridges::launch::context(&plan.context, process).unwrap()
}

/// Floats as the hex of their little-endian bytes (as the Python script prints them).
pub fn hx(v: f64) -> Value {
    Value::String(v.to_le_bytes().iter().map(|b| format!("{b:02x}")).collect())
}

fn hxs(v: &[f64]) -> Value {
    Value::Array(v.iter().map(|&x| hx(x)).collect())
}

/// A value for field `i` of `step` that exercises bit-exactness: signed zero, subnormal,
/// a NaN with a payload, and ordinary fractions.
pub fn val(step: u64, i: usize) -> f64 {
    match (step as usize + i) % 9 {
        0 => -0.0,
        1 => 5e-324,
        2 => f64::from_bits(0x7ff8_0000_0000_1234),
        3 => -1.0e300,
        _ => step as f64 * 1e-3 + i as f64 / 3.0,
    }
}

/// One published message: its topic, the exact CDR bytes, and what the Python reader must
/// print for it.
#[derive(Clone, Debug)]
pub struct Sent {
    /// Topic.
    pub topic: String,
    /// Sequence number.
    pub seq: u64,
    /// CDR bytes (what a subscriber gets).
    pub cdr: Vec<u8>,
    /// The fields the Python script prints.
    pub fields: Value,
    /// Step.
    pub step: u64,
}

fn sent<M: Message>(topic: &str, m: &M, fields: Value) -> Sent {
    Sent { topic: topic.to_string(), seq: m.header().sequence, cdr: m.encode_cdr(), fields, step: m.header().step }
}

/// The test's publishers: AircraftState, PilotInput, EffectorCommand, EffectorStatus every
/// step, Loads every 10 steps.
pub struct TestPublisher {
    state: Output<AircraftState>,
    pilot: Output<PilotInput>,
    command: Output<EffectorCommand>,
    status: Output<EffectorStatus>,
    loads: Output<Loads>,
    names: [String; 5],
}

/// Aircraft hash the test messages carry (the recorder does not check it).
pub const HASH: u64 = 0x0123_4567_89ab_cdef;

impl TestPublisher {
    /// Publishers on `bus`.
    pub fn new(bus: &Bus) -> Self {
        let s = bus.session();
        TestPublisher {
            state: Output::new(bus, &topics::aircraft_state(s), HASH).unwrap(),
            pilot: Output::new(bus, &topics::pilot_input(s), 0).unwrap(),
            command: Output::new(bus, &topics::effector_command(s), HASH).unwrap(),
            status: Output::new(bus, &topics::effector_status(s), HASH).unwrap(),
            loads: Output::new(bus, &topics::loads(s), HASH).unwrap(),
            names: [
                topics::aircraft_state(s).name().to_string(),
                topics::pilot_input(s).name().to_string(),
                topics::effector_command(s).name().to_string(),
                topics::effector_status(s).name().to_string(),
                topics::loads(s).name().to_string(),
            ],
        }
    }

    /// True once the recorder subscribes to every topic.
    pub fn connected(&self) -> bool {
        self.state.has_subscribers()
            && self.pilot.has_subscribers()
            && self.command.has_subscribers()
            && self.status.has_subscribers()
            && self.loads.has_subscribers()
    }

    /// The topics, in publishing order.
    pub fn topics(&self) -> &[String; 5] {
        &self.names
    }

    /// Publishes the messages of `step`; returns them.
    pub fn step(&mut self, step: u64) -> Vec<Sent> {
        let t = step as f64 * 1e-3;
        let mut out = Vec::new();

        let mut s = AircraftState::default();
        s.position_ned = [val(step, 0), val(step, 1), -50.0 - step as f64 * 1e-4];
        s.velocity_ned = [val(step, 2), val(step, 3), val(step, 4)];
        // A unit quaternion turning with the step (the pose channels use it).
        let a = step as f64 * 1e-3;
        s.quaternion = [(a / 2.0).cos(), 0.0, 0.0, (a / 2.0).sin()];
        s.body_rates = [val(step, 5), val(step, 6), 1.0];
        s.airspeed = val(step, 7);
        s.alpha = val(step, 8);
        self.state.publish(&mut s, step, t).unwrap();
        out.push(sent(
            &self.names[0],
            &s,
            json!({"position_ned": hxs(&s.position_ned), "velocity_ned": hxs(&s.velocity_ned),
                   "quaternion": hxs(&s.quaternion), "body_rates": hxs(&s.body_rates),
                   "airspeed": hx(s.airspeed), "alpha": hx(s.alpha)}),
        ));

        let mut p = PilotInput::default();
        p.mode = (step % 4) as u32;
        p.roll = val(step, 10);
        p.pitch = val(step, 11);
        p.yaw = val(step, 12);
        p.throttle = 0.5;
        for (i, v) in p.aux.iter_mut().enumerate() {
            *v = val(step, 13 + i);
        }
        self.pilot.publish(&mut p, step, t).unwrap();
        out.push(sent(
            &self.names[1],
            &p,
            json!({"mode": p.mode, "roll": hx(p.roll), "pitch": hx(p.pitch), "yaw": hx(p.yaw),
                   "throttle": hx(p.throttle), "aux": hxs(&p.aux)}),
        ));

        let mut c = EffectorCommand::default();
        c.effector_count = 4;
        for (i, v) in c.value.iter_mut().take(4).enumerate() {
            *v = 400.0 + val(step, 30 + i);
        }
        self.command.publish(&mut c, step, t).unwrap();
        out.push(sent(&self.names[2], &c, json!({"effector_count": 4, "value": hxs(&c.value)})));

        let mut st = EffectorStatus::default();
        st.effector_count = 4;
        st.health[(step % 4) as usize] = (step % 3) as u8;
        st.value[1] = val(step, 40);
        self.status.publish(&mut st, step, t).unwrap();
        out.push(sent(&self.names[3], &st, json!({"effector_count": 4, "health": st.health.to_vec(), "value": hxs(&st.value)})));

        if step.rem_euclid(10) == 0 {
            let mut l = Loads::default();
            l.rotor_count = 4;
            for (i, v) in l.rotor_thrust.iter_mut().take(4).enumerate() {
                *v = 10.0 + val(step, 50 + i);
            }
            l.total_force_body = [val(step, 60), 0.0, -40.0];
            l.total_power = 1234.5 + step as f64;
            self.loads.publish(&mut l, step, t).unwrap();
            out.push(sent(
                &self.names[4],
                &l,
                json!({"rotor_count": 4, "rotor_thrust": hxs(&l.rotor_thrust),
                       "total_force_body": hxs(&l.total_force_body), "total_power": hx(l.total_power)}),
            ));
        }
        out
    }
}

/// Sent messages per topic, in order.
pub fn by_topic(sent: &[Sent]) -> BTreeMap<String, Vec<Sent>> {
    let mut m: BTreeMap<String, Vec<Sent>> = BTreeMap::new();
    for s in sent {
        m.entry(s.topic.clone()).or_default().push(s.clone());
    }
    m
}

/// Runs tests/python/read_recording.py on `file` (`--linear`: the non-indexed reader).
pub fn python_read(file: &Path, linear: bool) -> Value {
    python_read_with(file, if linear { &["--linear"] } else { &[] })
}

/// Runs tests/python/read_recording.py on `file` with the options `args`.
#[allow(dead_code)] // not every test binary that includes this module uses it
pub fn python_read_with(file: &Path, args: &[&str]) -> Value {
    let script = repo_root().join("tests/python/read_recording.py");
    let mut cmd = python::python_with(&["mcap", "mcap_ros2"]);
    cmd.arg(&script).arg(file).args(args);
    let out = cmd.output().expect("the Python reader starts");
    assert!(out.status.success(), "read_recording.py failed:\n{}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).expect("JSON from read_recording.py")
}

/// Checks that the Python reader's channel `topic` holds exactly `expected[..n]`, where n is
/// what it read (all of `expected` when `all`): same count, order, sequence numbers, steps,
/// publish times and field bits. Returns n.
pub fn check_python_channel(py: &Value, topic: &str, expected: &[Sent], all: bool) -> usize {
    let ch = &py["channels"][topic];
    let msgs = ch["messages"].as_array().unwrap_or_else(|| panic!("no channel {topic} in the Python output"));
    if all {
        assert_eq!(msgs.len(), expected.len(), "{topic}: message count");
    }
    assert!(msgs.len() <= expected.len(), "{topic}: more messages than published");
    let mut last_log = 0u64;
    for (i, (m, e)) in msgs.iter().zip(expected).enumerate() {
        assert_eq!(m["seq"].as_u64(), Some(e.seq), "{topic} #{i}: sequence (order)");
        assert_eq!(m["step"].as_u64(), Some(e.step), "{topic} #{i}: step");
        assert_eq!(m["publish_time"].as_u64(), Some(e.step * 1_000_000), "{topic} #{i}: publish_time = step * dt");
        assert_eq!(m["time"], hx(e.step as f64 * 1e-3), "{topic} #{i}: header.time");
        assert_eq!(m["f"], e.fields, "{topic} #{i}: values");
        let log = m["log_time"].as_u64().unwrap();
        assert!(log > last_log, "{topic} #{i}: log_time increasing");
        last_log = log;
    }
    msgs.len()
}

/// Records `steps` steps of [`TestPublisher`] over the in-process transport with the
/// recorder as a thread: writes the session (`extra` appended to its `[recording]`), waits
/// for the recorder to subscribe, publishes as fast as possible, stops the recorder.
/// Returns the session file, the report and what was published.
pub fn record_in_process(dir: &Path, name: &str, steps: u64, extra: &str) -> (PathBuf, vtol_bridges::recorder::RecorderReport, Vec<Sent>) {
    use std::sync::atomic::{AtomicBool, Ordering};
    use std::time::{Duration, Instant};
    use vtol_bridges::recorder;

    let session_path = write_session(dir, name, "in_process", extra);
    let plan = recorder_plan(&session_path);
    let ctx = context_of(&plan, "recorder");
    let stop = AtomicBool::new(false);
    let (report, sent) = std::thread::scope(|scope| {
        let rec = scope.spawn(|| recorder::run(&ctx, &plan.options, &stop));
        let bus = context_of(&plan, "testpub").connect().unwrap();
        let mut publisher = TestPublisher::new(&bus);
        let deadline = Instant::now() + Duration::from_secs(20);
        while !publisher.connected() {
            assert!(Instant::now() < deadline, "the recorder never subscribed");
            assert!(!rec.is_finished(), "the recorder stopped early");
            std::thread::sleep(Duration::from_millis(5));
        }
        let mut sent = Vec::new();
        for step in 0..steps {
            sent.extend(publisher.step(step));
        }
        stop.store(true, Ordering::SeqCst);
        (rec.join().expect("recorder thread").expect("recorder"), sent)
    });
    (session_path, report, sent)
}
