//! Benchmarks of the node (BENCHMARKS.md, "Node"), in the spirit of zenoh's `z_ping`:
//!
//! ```text
//! cargo run --release -p vtol-node --example node_bench -- roundtrip [N]   # per transport
//! cargo run --release -p vtol-node --example node_bench -- lockstep [N]    # physics on
//! cargo run --release -p vtol-node --example node_bench -- realtime [SECONDS]
//! ```
//!
//! `roundtrip`: a client sends an EffectorCommand for step k and waits for the
//! AircraftState of step k+1, (a) against a raw echo that does nothing but receive and
//! publish on the same transport, (b) against `vtol-node --no-physics` in lockstep (its
//! whole I/O path: validation, command gate, control drain, health, state). Rounds of the
//! two alternate in one run so that machine load affects both alike.
//! `lockstep`: steps per second of the node with physics, one client answering each state.
//! `realtime`: the node at 1 kHz for SECONDS (default 60) beside a bare absolute-deadline
//! sleep loop measured in the same run: lateness p50/p99/max, overruns, skipped steps.
#![allow(clippy::field_reassign_with_default)]

use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use vtol_bus::{self as bus, Bus, TransportConfig, ZenohConfig};
use vtol_messages::{new_epoch, topics, topics::publisher_id, AircraftState, EffectorCommand, Session, Stamper};
use vtol_node::pacing::LatenessHistogram;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn node_exe() -> PathBuf {
    let me = std::env::current_exe().unwrap();
    me.parent().unwrap().parent().unwrap().join("vtol-node")
}

fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port()
}

struct Peer {
    child: Option<Child>,
    thread: Option<std::thread::JoinHandle<()>>,
    stop: Arc<AtomicBool>,
    endpoint: Option<String>,
}

impl Drop for Peer {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::SeqCst);
        if let Some(mut c) = self.child.take() {
            let _ = Command::new("kill").args(["-TERM", &c.id().to_string()]).status();
            let t = Instant::now();
            while t.elapsed() < Duration::from_secs(5) {
                if let Ok(Some(_)) = c.try_wait() {
                    break;
                }
                std::thread::sleep(Duration::from_millis(10));
            }
            let _ = c.kill();
            let _ = c.wait();
        }
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

fn transport(kind: &str, listen: Option<String>, connect: Option<String>) -> TransportConfig {
    match kind {
        "iceoryx2" => TransportConfig::Iceoryx2(Default::default()),
        "zenoh" => TransportConfig::Zenoh(ZenohConfig {
            listen: listen.into_iter().collect(),
            connect: connect.into_iter().collect(),
            ..Default::default()
        }),
        _ => TransportConfig::InProcess(Default::default()),
    }
}

/// The raw echo: receive a command, publish a state of the next step. Nothing else.
fn raw_echo(bus: &Bus, session: &Session, stop: &AtomicBool) {
    let sub = bus.subscriber(&topics::effector_command(session)).unwrap();
    let publ = bus.publisher(&topics::aircraft_state(session)).unwrap();
    let mut st = Stamper::new(session.id(), publisher_id("echo"), new_epoch(), 0);
    let mut s = AircraftState::default();
    s.quaternion = [1.0, 0.0, 0.0, 0.0];
    while !stop.load(Ordering::Relaxed) {
        // An Err is a wait interrupted by SIGTERM (iceoryx2 reports EINTR): loop to the flag.
        if let Ok(Some(c)) = sub.wait_next(Duration::from_millis(20)) {
            st.stamp(&mut s, c.header.step + 1, 0.0);
            publ.publish(&s).unwrap();
        }
    }
}

/// Starts the raw echo (its own process, except in-process: a thread).
fn start_echo(kind: &str, session: &Session) -> Peer {
    let stop = Arc::new(AtomicBool::new(false));
    if kind == "inprocess" {
        let s = stop.clone();
        let session = session.clone();
        let thread = std::thread::spawn(move || {
            let bus = bus::connect(&transport("inprocess", None, None), &session, "echo").unwrap();
            raw_echo(&bus, &session, &s);
        });
        return Peer { child: None, thread: Some(thread), stop, endpoint: None };
    }
    let endpoint = (kind == "zenoh").then(|| format!("tcp/127.0.0.1:{}", free_port()));
    let me = std::env::current_exe().unwrap();
    let mut cmd = Command::new(me);
    cmd.args(["echo", kind, session.name()]);
    if let Some(e) = &endpoint {
        cmd.arg(e);
    }
    let child = cmd.stdin(Stdio::null()).spawn().unwrap();
    Peer { child: Some(child), thread: None, stop, endpoint }
}

/// Starts `vtol-node` with `args` (in-process: a thread of this process).
fn start_node(kind: &str, session: &Session, args: &[&str]) -> Peer {
    let stop = Arc::new(AtomicBool::new(false));
    let aircraft = repo().join("aircraft/quadrotor.toml");
    if kind == "inprocess" {
        let mut c = vtol_node::NodeConfig { aircraft, session: session.name().into(), ..Default::default() };
        c.bus.transport = vtol_bus::TransportKind::InProcess;
        let mut it = args.iter();
        while let Some(a) = it.next() {
            match *a {
                "--pacing" => c.pacing = it.next().unwrap().parse().unwrap(),
                "--actuators" => c.actuators = it.next().unwrap().parse().unwrap(),
                "--no-physics" => c.physics = false,
                "--timeout" => c.command_timeout_s = it.next().unwrap().parse().unwrap(),
                "--max-wall" => c.max_wall_s = it.next().unwrap().parse().unwrap(),
                "--loads-every" => c.loads_every = it.next().unwrap().parse().unwrap(),
                other => panic!("{other}"),
            }
        }
        let s = stop.clone();
        let thread = std::thread::spawn(move || {
            vtol_node::run_until(c, &s).unwrap();
        });
        return Peer { child: None, thread: Some(thread), stop, endpoint: None };
    }
    let endpoint = (kind == "zenoh").then(|| format!("tcp/127.0.0.1:{}", free_port()));
    let mut cmd = Command::new(node_exe());
    // The benchmark's clients hold no credentials: an open bus (docs/security.md).
    cmd.arg("--aircraft").arg(aircraft).args(["--session", session.name(), "--transport", kind, "--open-bus"]);
    if let Some(e) = &endpoint {
        cmd.args(["--listen", e]);
    }
    let child = cmd.args(args).stdin(Stdio::null()).stderr(Stdio::null()).spawn().unwrap();
    Peer { child: Some(child), thread: None, stop, endpoint }
}

/// Client side of a ping-pong with one peer, resumable so that two peers can be measured
/// in alternating batches.
struct Pinger {
    publ: vtol_bus::Publisher<EffectorCommand>,
    sub: vtol_bus::Subscriber<AircraftState>,
    st: Stamper,
    c: EffectorCommand,
    step: u64,
    out: Vec<u64>,
}

impl Pinger {
    fn new(bus: &Bus, session: &Session, values: &[f64]) -> Pinger {
        let publ = bus.publisher(&topics::effector_command(session)).unwrap();
        let sub = bus.subscriber(&topics::aircraft_state(session)).unwrap();
        assert!(publ.wait_for_subscribers(Duration::from_secs(30)));
        // The node announces its state of step 0 while waiting; find the current step.
        let mut step = 0u64;
        let t = Instant::now();
        while t.elapsed() < Duration::from_millis(300) {
            if let Some(s) = sub.wait_next(Duration::from_millis(50)).unwrap() {
                step = s.header.step;
            }
        }
        let st = Stamper::new(session.id(), publisher_id("ping"), new_epoch(), bus_hash(session));
        let mut c = EffectorCommand::default();
        c.effector_count = values.len() as u32;
        c.value[..values.len()].copy_from_slice(values);
        Pinger { publ, sub, st, c, step, out: Vec::new() }
    }

    /// `n` round trips; recorded when `record`.
    fn run(&mut self, n: usize, record: bool) {
        for _ in 0..n {
            self.st.stamp(&mut self.c, self.step, 0.0);
            let t0 = Instant::now();
            self.publ.publish(&self.c).unwrap();
            loop {
                match self.sub.wait_next(Duration::from_secs(2)).unwrap() {
                    Some(s) if s.header.step == self.step + 1 => break,
                    Some(_) => continue,
                    // Lost (zenoh start-up): send again with a new sequence number.
                    None => {
                        self.st.stamp(&mut self.c, self.step, 0.0);
                        self.publ.publish(&self.c).unwrap();
                    }
                }
            }
            if record {
                self.out.push(t0.elapsed().as_nanos() as u64);
            }
            self.step += 1;
        }
    }
}

static HASH: std::sync::OnceLock<u64> = std::sync::OnceLock::new();

fn bus_hash(_: &Session) -> u64 {
    *HASH.get_or_init(|| {
        let text = std::fs::read_to_string(repo().join("aircraft/quadrotor.toml")).unwrap();
        vtol_dynamics::description::parse(&text, "quadrotor.toml", &[]).unwrap().hash.short()
    })
}

fn trim_values() -> Vec<f64> {
    let text = std::fs::read_to_string(repo().join("aircraft/quadrotor.toml")).unwrap();
    let (_, ac) = vtol_node::engine::load_aircraft(&text, "q", &[], vtol_dynamics::model::ActuatorMode::External).unwrap();
    let e = vtol_node::engine::Engine::new(
        ac,
        Default::default(),
        1e-3,
        &vtol_node::engine::Initial::Trim(vtol_dynamics::trim::FlightCondition::level(0.0)),
    )
    .unwrap();
    e.trim_point().effectors.clone()
}

fn median(v: &mut [u64]) -> f64 {
    v.sort_unstable();
    v[v.len() / 2] as f64
}

fn quantile(v: &[u64], q: f64) -> f64 {
    v[((v.len() - 1) as f64 * q) as usize] as f64
}

fn client_bus(kind: &str, session: &Session, peer: &Peer, name: &str) -> Bus {
    let cfg = transport(kind, Some(format!("tcp/127.0.0.1:{}", free_port())), peer.endpoint.clone());
    bus::connect(&cfg, session, name).unwrap()
}

fn roundtrip(n: usize) {
    let trim = trim_values();
    println!("| transport | round trips each | raw ping-pong p50 (µs) | node no-physics p50 (µs) | overhead p50 | raw p90 | node p90 | raw p99 | node p99 |");
    println!("|---|---|---|---|---|---|---|---|---|");
    for kind in ["iceoryx2", "zenoh", "inprocess"] {
        // Both peers up at once; batches of 100 round trips alternate between them, so that
        // scheduling and load affect both alike.
        let pid = std::process::id();
        let s_raw = Session::new(&format!("bench-raw-{kind}-{pid}")).unwrap();
        let s_node = Session::new(&format!("bench-node-{kind}-{pid}")).unwrap();
        let echo = start_echo(kind, &s_raw);
        let node = start_node(
            kind,
            &s_node,
            &["--pacing", "lockstep", "--actuators", "external", "--no-physics", "--timeout", "30", "--loads-every", "0"],
        );
        let bus_raw = client_bus(kind, &s_raw, &echo, "ping");
        let bus_node = client_bus(kind, &s_node, &node, "ping");
        let mut raw = Pinger::new(&bus_raw, &s_raw, &trim);
        let mut nod = Pinger::new(&bus_node, &s_node, &trim);
        raw.run(n / 10, false);
        nod.run(n / 10, false);
        for _ in 0..n / 100 {
            raw.run(100, true);
            nod.run(100, true);
        }
        let (r, m) = (median(&mut raw.out) / 1e3, median(&mut nod.out) / 1e3);
        println!(
            "| {kind} | {} | {r:.1} | {m:.1} | {:+.1} % | {:.1} | {:.1} | {:.1} | {:.1} |",
            raw.out.len(),
            (m / r - 1.0) * 100.0,
            quantile(&raw.out, 0.9) / 1e3,
            quantile(&nod.out, 0.9) / 1e3,
            quantile(&raw.out, 0.99) / 1e3,
            quantile(&nod.out, 0.99) / 1e3
        );
        drop((raw, nod, bus_raw, bus_node));
        drop((echo, node));
    }
}

fn lockstep(n: usize) {
    let trim = trim_values();
    println!("| transport | steps | wall (s) | steps/s |");
    println!("|---|---|---|---|");
    for kind in ["iceoryx2", "zenoh", "inprocess"] {
        let s = Session::new(&format!("bench-lockstep-{kind}-{}", std::process::id())).unwrap();
        let node = start_node(kind, &s, &["--pacing", "lockstep", "--actuators", "internal", "--timeout", "30"]);
        let bus = client_bus(kind, &s, &node, "fcs");
        let mut p = Pinger::new(&bus, &s, &trim);
        let t = Instant::now();
        p.run(n, false);
        let wall = t.elapsed().as_secs_f64();
        println!("| {kind} | {n} | {wall:.2} | {:.0} |", n as f64 / wall);
        drop(p);
        drop(bus);
        drop(node);
    }
}

fn realtime(seconds: f64) {
    // Bare loop: absolute deadlines, std::thread::sleep.
    let dt = Duration::from_millis(1);
    let mut h = LatenessHistogram::default();
    let n = (seconds * 1000.0) as u32;
    let t0 = Instant::now();
    for k in 1..=n {
        let deadline = t0 + dt * k;
        let now = Instant::now();
        if deadline > now {
            std::thread::sleep(deadline - now);
        }
        h.record(Instant::now().saturating_duration_since(deadline));
    }
    println!("| loop | steps | lateness p50 (µs) | p99 (µs) | max (µs) | overruns | skipped |");
    println!("|---|---|---|---|---|---|---|");
    println!(
        "| bare sleep loop | {n} | {:.0} | {:.0} | {:.0} | - | - |",
        h.quantile(0.5).as_secs_f64() * 1e6,
        h.quantile(0.99).as_secs_f64() * 1e6,
        h.max().as_secs_f64() * 1e6
    );
    let out = Command::new(node_exe())
        .arg("--aircraft")
        .arg(repo().join("aircraft/quadrotor.toml"))
        .args(["--session", &format!("bench-rt-{}", std::process::id()), "--transport", "iceoryx2"])
        .args(["--pacing", "realtime", "--max-wall", &seconds.to_string(), "--json"])
        .output()
        .unwrap();
    let s = String::from_utf8_lossy(&out.stdout);
    let field = |k: &str| -> f64 {
        let i = s.find(&format!("\"{k}\":")).unwrap_or_else(|| panic!("{k} in {s}")) + k.len() + 3;
        s[i..].split([',', '}']).next().unwrap().parse().unwrap()
    };
    println!(
        "| vtol-node realtime (physics, iceoryx2) | {} | {:.0} | {:.0} | {:.0} | {} | {} |",
        field("steps"),
        field("lateness_p50_s") * 1e6,
        field("lateness_p99_s") * 1e6,
        field("lateness_max_s") * 1e6,
        field("overruns"),
        field("skipped")
    );
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        Some("echo") => {
            let session = Session::new(&args[2]).unwrap();
            let stop = vtol_bus::launcher::stop_flag("echo").unwrap();
            let bus = bus::connect(&transport(&args[1], args.get(3).cloned(), None), &session, "echo").unwrap();
            raw_echo(&bus, &session, &stop);
        }
        Some("roundtrip") => roundtrip(args.get(1).map_or(2000, |s| s.parse().unwrap())),
        Some("lockstep") => lockstep(args.get(1).map_or(20_000, |s| s.parse().unwrap())),
        Some("realtime") => realtime(args.get(1).map_or(60.0, |s| s.parse().unwrap())),
        _ => eprintln!("usage: node_bench roundtrip [N] | lockstep [N] | realtime [SECONDS]"),
    }
}
