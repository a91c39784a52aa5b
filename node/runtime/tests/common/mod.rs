//! Test harness: starts `vtol-node` as a real process (or, for the in-process transport, as
//! a thread of the test process), and drives it as a client over the bus.
//!
//! Every test gets its own session (test name + process id) and zenoh port; every process
//! is stopped on drop (SIGTERM, then SIGKILL after a bound); every loop is bounded in count
//! and time.
#![allow(dead_code, clippy::field_reassign_with_default)]

use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use vtol_bus::{self as bus, Bus, Publisher, Subscriber, TransportConfig, ZenohConfig};
use vtol_messages::{
    new_epoch, topics, topics::publisher_id, AircraftState, EffectorCommand, Health, Loads, Session, SimCommand, SimControl, Stamper,
    TrimPoint,
};
use vtol_node::{NodeConfig, StopReason, Summary};

pub const TRANSPORTS: [&str; 3] = ["iceoryx2", "zenoh", "inprocess"];

pub fn repo_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

pub fn quadrotor() -> PathBuf {
    repo_root().join("aircraft/quadrotor.toml")
}

/// A session name unique to this test and process: `[A-Za-z0-9_-]`, at most 64 characters.
pub fn session_name(test: &str) -> String {
    let clean: String = test.chars().map(|c| if c.is_ascii_alphanumeric() || c == '-' { c } else { '-' }).collect();
    let pid = std::process::id();
    let mut s = format!("{clean}-{pid}");
    if s.len() > 64 {
        s = format!("{}-{pid}", &clean[..64 - 1 - pid.to_string().len()]);
    }
    s
}

/// A free loopback TCP port (bound and released: the node binds it next).
pub fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port()
}

/// A running node: a child process, or a thread for the in-process transport.
pub struct NodeHandle {
    pub transport: String,
    pub session: String,
    /// zenoh: the node's listen endpoint.
    pub endpoint: Option<String>,
    child: Option<Child>,
    thread: Option<JoinHandle<Result<Summary, vtol_node::NodeError>>>,
    stop: Arc<AtomicBool>,
}

/// Options beyond the defaults of the tests: lockstep, external actuators, hover trim.
pub fn node_args(pacing: &str, actuators: &str) -> Vec<String> {
    vec!["--pacing".into(), pacing.into(), "--actuators".into(), actuators.into()]
}

impl NodeHandle {
    /// Starts a node on `transport` for `session` with extra flags (vtol-node syntax).
    pub fn start(transport: &str, session: &str, extra: &[String]) -> NodeHandle {
        Self::start_with_env(transport, session, extra, &[])
    }

    /// [`NodeHandle::start`] with environment variables for the node process. Without
    /// credentials in `env` the node runs an open bus (`--open-bus`), as the tests' clients
    /// have none.
    pub fn start_with_env(transport: &str, session: &str, extra: &[String], env: &[(&str, &std::path::Path)]) -> NodeHandle {
        let credentials = env.iter().any(|(k, _)| k.starts_with("VTOL_CREDENTIALS"));
        Self::spawn(transport, session, extra, env, !credentials)
    }

    /// A node process as a user starts it by hand: no `--open-bus` added.
    pub fn start_by_hand(transport: &str, session: &str, extra: &[String], env: &[(&str, &std::path::Path)]) -> NodeHandle {
        Self::spawn(transport, session, extra, env, false)
    }

    fn spawn(transport: &str, session: &str, extra: &[String], env: &[(&str, &std::path::Path)], open_bus: bool) -> NodeHandle {
        let mut endpoint = None;
        if transport == "inprocess" {
            let mut c = NodeConfig { aircraft: quadrotor(), session: session.into(), ..Default::default() };
            c.bus.transport = vtol_bus::TransportKind::InProcess;
            apply_flags(&mut c, extra);
            let stop = Arc::new(AtomicBool::new(false));
            let s2 = stop.clone();
            let thread = std::thread::spawn(move || vtol_node::run_until(c, &s2));
            return NodeHandle { transport: transport.into(), session: session.into(), endpoint, child: None, thread: Some(thread), stop };
        }
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_vtol-node"));
        cmd.arg("--aircraft").arg(quadrotor()).args(["--session", session, "--transport", transport]);
        if transport == "zenoh" {
            let e = format!("tcp/127.0.0.1:{}", free_port());
            cmd.args(["--listen", &e]);
            endpoint = Some(e);
        }
        cmd.envs(env.iter().copied());
        if open_bus {
            cmd.arg("--open-bus");
        }
        cmd.args(extra).arg("--json").stdin(Stdio::null()).stdout(Stdio::piped()).stderr(Stdio::piped());
        let child = cmd.spawn().expect("start vtol-node");
        NodeHandle {
            transport: transport.into(),
            session: session.into(),
            endpoint,
            child: Some(child),
            thread: None,
            stop: Arc::new(AtomicBool::new(false)),
        }
    }

    /// Stops the node (SIGTERM / stop flag) and returns its summary line (JSON) or the
    /// thread's summary rendered as JSON.
    pub fn stop(mut self) -> String {
        self.stop_inner().unwrap_or_default()
    }

    fn stop_inner(&mut self) -> Option<String> {
        if let Some(mut child) = self.child.take() {
            let _ = Command::new("kill").args(["-TERM", &child.id().to_string()]).status();
            let deadline = Instant::now() + Duration::from_secs(10);
            loop {
                match child.try_wait() {
                    Ok(Some(status)) => {
                        let out = child.wait_with_output().ok()?;
                        let stdout = String::from_utf8_lossy(&out.stdout).to_string();
                        let stderr = String::from_utf8_lossy(&out.stderr).to_string();
                        assert!(status.success(), "vtol-node exited with {status}: {stderr}");
                        return Some(stdout);
                    }
                    Ok(None) if Instant::now() < deadline => std::thread::sleep(Duration::from_millis(10)),
                    _ => {
                        let _ = child.kill();
                        let _ = child.wait();
                        panic!("vtol-node did not stop within 10 s of SIGTERM");
                    }
                }
            }
        }
        if let Some(t) = self.thread.take() {
            self.stop.store(true, Ordering::SeqCst);
            let summary = t.join().expect("node thread panicked").expect("node failed");
            assert_eq!(summary.stop, StopReason::Signal);
            return Some(summary.to_json());
        }
        None
    }

    /// The process id (for signal tests).
    pub fn pid(&self) -> Option<u32> {
        self.child.as_ref().map(|c| c.id())
    }

    /// True while the node runs.
    pub fn alive(&mut self) -> bool {
        match (&mut self.child, &self.thread) {
            (Some(c), _) => matches!(c.try_wait(), Ok(None)),
            (None, Some(t)) => !t.is_finished(),
            _ => false,
        }
    }
}

impl Drop for NodeHandle {
    fn drop(&mut self) {
        if let Some(mut child) = self.child.take() {
            let _ = Command::new("kill").args(["-TERM", &child.id().to_string()]).status();
            let deadline = Instant::now() + Duration::from_secs(5);
            while Instant::now() < deadline {
                if let Ok(Some(_)) = child.try_wait() {
                    return;
                }
                std::thread::sleep(Duration::from_millis(10));
            }
            let _ = child.kill();
            let _ = child.wait();
        }
        if let Some(t) = self.thread.take() {
            self.stop.store(true, Ordering::SeqCst);
            let _ = t.join();
        }
    }
}

/// The flags the tests use, applied to a library config (in-process nodes).
fn apply_flags(c: &mut NodeConfig, flags: &[String]) {
    let mut it = flags.iter();
    while let Some(f) = it.next() {
        let mut v = || it.next().expect("flag value").clone();
        match f.as_str() {
            "--pacing" => c.pacing = v().parse().unwrap(),
            "--actuators" => c.actuators = v().parse().unwrap(),
            "--failsafe" => c.failsafe = v().parse().unwrap(),
            "--timeout" => c.command_timeout_s = v().parse().unwrap(),
            "--loads-every" => c.loads_every = v().parse().unwrap(),
            "--state-every" => c.state_every = v().parse().unwrap(),
            "--steps" => c.steps = v().parse().unwrap(),
            "--max-catch-up" => c.max_catch_up = v().parse().unwrap(),
            "--no-physics" => c.physics = false,
            "--name" => c.name = v(),
            other => panic!("apply_flags: unknown flag {other}"),
        }
    }
}

/// The client's bus configuration for a node.
pub fn client_transport(node: &NodeHandle) -> TransportConfig {
    match node.transport.as_str() {
        "iceoryx2" => TransportConfig::Iceoryx2(Default::default()),
        "zenoh" => TransportConfig::Zenoh(ZenohConfig {
            listen: vec![format!("tcp/127.0.0.1:{}", free_port())],
            connect: vec![node.endpoint.clone().unwrap()],
            queue_depth: 4096,
            ..Default::default()
        }),
        _ => TransportConfig::InProcess(bus::InProcessConfig { queue_depth: 4096 }),
    }
}

/// A test client: the FCS/actuators side of the loop.
pub struct Client {
    pub bus: Bus,
    pub session: Session,
    pub state: Subscriber<AircraftState>,
    pub trim_sub: Subscriber<TrimPoint>,
    pub health: Subscriber<Health>,
    pub loads: Subscriber<Loads>,
    pub ack: Subscriber<SimControl>,
    pub command: Publisher<EffectorCommand>,
    pub control: Publisher<SimControl>,
    pub cmd_stamper: Stamper,
    pub ctl_stamper: Stamper,
    pub trim: TrimPoint,
    pub aircraft_hash: u64,
    last_command: Option<EffectorCommand>,
    pub resent: u64,
}

pub const WAIT: Duration = Duration::from_secs(30);

impl Client {
    /// Connects as process `name` and waits for the node's TrimPoint.
    pub fn connect(node: &NodeHandle, name: &str) -> Client {
        Self::connect_with_credentials(node, name, None)
    }

    /// [`Client::connect`] signing with `credentials` (`None`: an open bus).
    pub fn connect_with_credentials(node: &NodeHandle, name: &str, credentials: Option<vtol_bus::auth::Credentials>) -> Client {
        let session = Session::new(&node.session).unwrap();
        let bus = bus::connect_with_credentials(&client_transport(node), &session, name, credentials).expect("client bus");
        let state = bus.subscriber(&topics::aircraft_state(&session)).unwrap();
        let trim_sub = bus.subscriber(&topics::trim_point(&session)).unwrap();
        let health = bus.subscriber(&topics::health(&session)).unwrap();
        let loads = bus.subscriber(&topics::loads(&session)).unwrap();
        let ack = bus.subscriber(&topics::sim_control_ack(&session)).unwrap();
        let command = bus.publisher(&topics::effector_command(&session)).unwrap();
        let control = bus.publisher(&topics::sim_control(&session)).unwrap();
        let deadline = Instant::now() + WAIT;
        let trim = loop {
            assert!(Instant::now() < deadline, "no TrimPoint from the node within {WAIT:?}");
            if let Some(t) = trim_sub.wait_next(Duration::from_millis(100)).unwrap() {
                break t;
            }
        };
        assert!(command.wait_for_subscribers(WAIT), "the node's command subscriber is not visible");
        assert!(control.wait_for_subscribers(WAIT), "the node's control subscriber is not visible");
        let me = publisher_id(name);
        let epoch = new_epoch();
        let hash = trim.header.aircraft_hash;
        Client {
            cmd_stamper: Stamper::new(session.id(), me, epoch, hash),
            ctl_stamper: Stamper::new(session.id(), me, epoch, 0),
            bus,
            session,
            state,
            trim_sub,
            health,
            loads,
            ack,
            command,
            control,
            trim,
            aircraft_hash: hash,
            last_command: None,
            resent: 0,
        }
    }

    pub fn trim_effectors(&self) -> Vec<f64> {
        self.trim.effector_value[..self.trim.effector_count as usize].to_vec()
    }

    /// A stamped command for `step`.
    pub fn make_command(&mut self, step: u64, values: &[f64]) -> EffectorCommand {
        let mut c = EffectorCommand::default();
        c.effector_count = values.len() as u32;
        c.value[..values.len()].copy_from_slice(values);
        self.cmd_stamper.stamp(&mut c, step, step as f64 * 1e-3);
        c
    }

    pub fn send_command(&mut self, step: u64, values: &[f64]) {
        let c = self.make_command(step, values);
        self.send_raw(&c);
        self.last_command = Some(c);
    }

    pub fn send_raw(&self, c: &EffectorCommand) {
        self.command.publish(c).unwrap();
    }

    /// The state of `step`. A re-announced state of an earlier step (the node did not get
    /// our command) makes us re-send the last command with a new sequence number.
    pub fn state_of(&mut self, step: u64) -> AircraftState {
        let deadline = Instant::now() + WAIT;
        loop {
            assert!(Instant::now() < deadline, "no state of step {step} within {WAIT:?}");
            let Some(s) = self.state.wait_next(Duration::from_millis(200)).unwrap() else { continue };
            if s.header.step == step {
                return s;
            }
            if s.header.step + 1 == step {
                if let Some(mut c) = self.last_command {
                    if c.header.step == s.header.step {
                        let seq = self.cmd_stamper.next_sequence();
                        let time = c.header.time;
                        self.cmd_stamper.stamp(&mut c, s.header.step, time);
                        assert_eq!(c.header.sequence, seq);
                        self.send_raw(&c);
                        self.resent += 1;
                    }
                }
            }
        }
    }

    /// Lockstep from the state of `from`: for each step, `command(step, &state)`, send it and
    /// take the next state. Returns the states of steps from..=from+n.
    pub fn lockstep(&mut self, from: u64, n: u64, mut command: impl FnMut(u64, &AircraftState) -> Vec<f64>) -> Vec<AircraftState> {
        let mut out = Vec::with_capacity(n as usize + 1);
        let mut s = self.state_of(from);
        out.push(s);
        for k in from..from + n {
            let u = command(k, &s);
            self.send_command(k, &u);
            s = self.state_of(k + 1);
            out.push(s);
        }
        out
    }

    /// The next Health of the node published after `after` (a step), within the wait bound.
    pub fn health_after(&self, after: u64, node_name: &str) -> Health {
        let me = publisher_id(node_name);
        let deadline = Instant::now() + WAIT;
        loop {
            assert!(Instant::now() < deadline, "no node Health after step {after} within {WAIT:?}");
            if let Some(h) = self.health.wait_next(Duration::from_millis(200)).unwrap() {
                if h.header.publisher_id == me && h.step > after {
                    return h;
                }
            }
        }
    }

    /// Waits for a node Health satisfying `pred`.
    pub fn health_until(&self, what: &str, pred: impl Fn(&Health) -> bool) -> Health {
        let me = publisher_id("node");
        let deadline = Instant::now() + WAIT;
        loop {
            assert!(Instant::now() < deadline, "no node Health with {what} within {WAIT:?}");
            if let Some(h) = self.health.wait_next(Duration::from_millis(200)).unwrap() {
                if h.header.publisher_id == me && pred(&h) {
                    return h;
                }
            }
        }
    }

    /// Sends a SimControl built by `f` (command set by the caller), applied at `at_step`.
    pub fn send_control(&mut self, command: SimCommand, at_step: u64, f: impl FnOnce(&mut SimControl)) -> SimControl {
        let mut m = SimControl::default();
        m.command = command.code();
        m.apply_at_step = at_step;
        m.realtime_factor = 1.0;
        f(&mut m);
        self.ctl_stamper.stamp(&mut m, at_step.min(1 << 40), 0.0);
        self.control.publish(&m).unwrap();
        m
    }

    /// The acknowledgement of `sent`.
    pub fn ack_of(&self, sent: &SimControl) -> SimControl {
        let deadline = Instant::now() + WAIT;
        loop {
            assert!(Instant::now() < deadline, "no acknowledgement within {WAIT:?}");
            if let Some(a) = self.ack.wait_next(Duration::from_millis(200)).unwrap() {
                if a.ack_publisher_id == sent.header.publisher_id && a.ack_sequence == sent.header.sequence {
                    return a;
                }
            }
        }
    }

    /// Drops every queued state.
    pub fn drain_states(&self) {
        while self.state.try_next().unwrap().is_some() {}
    }
}

/// A copy of a state with the run-specific header fields (session, epoch) zeroed, for
/// bit-wise comparison across runs and transports.
pub fn comparable(s: &AircraftState) -> AircraftState {
    let mut c = *s;
    c.header.session_id = 0;
    c.header.publisher_epoch = 0;
    c
}

pub fn bits_eq(a: &AircraftState, b: &AircraftState) -> bool {
    use vtol_messages::Field;
    comparable(a).bits_eq(&comparable(b))
}

/// A number field of the node's one-line JSON summary.
pub fn json_u64(summary: &str, key: &str) -> u64 {
    let pat = format!("\"{key}\":");
    let i = summary.find(&pat).unwrap_or_else(|| panic!("no {key} in {summary}")) + pat.len();
    summary[i..].split([',', '}']).next().unwrap().parse().unwrap()
}
