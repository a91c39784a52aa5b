//! Raw transport ping-pong round trip (like zenoh's `z_ping`): an `EffectorCommand`
//! (584 bytes in memory, 588 in CDR) goes out on `vtol/<session>/bench/ping`, an echo process
//! (or thread, in-process) sends it back on `.../bench/pong`, blocking waits on both sides.
//!
//! ```text
//! cargo run --release -p vtol-bus --example bus_ping -- --transport iceoryx2
//! cargo run --release -p vtol-bus --example bus_ping -- --transport zenoh --base-port 7460
//! cargo run --release -p vtol-bus --example bus_ping -- --transport in_process
//! taskset -c 0 cargo run ...            # both processes on one core (the child inherits it)
//! ```
//! `--role echo` runs only the echo side (the ping side spawns it by default for the
//! inter-process transports, with the same executable, and stops it at the end).
//! Options: `--count N` (10000), `--warmup N` (1000), `--session NAME`, `--base-port P`
//! (zenoh: ping listens on P, echo on P+1, each connects to the other), `--idle-exit-s S`
//! (echo: exit after S s without a ping, 30), `--markdown` (one table row).

use std::process::{Child, Command};
use std::time::{Duration, Instant};

use vtol_bus::{connect, TransportConfig};
use vtol_bus::{mesh_endpoints, Iceoryx2Config, InProcessConfig, ZenohConfig};
use vtol_messages::{EffectorCommand, Session, Stamper, Topic};

const STOP_STEP: u64 = u64::MAX;

struct Args {
    transport: String,
    role: String,
    session: String,
    count: usize,
    warmup: usize,
    base_port: u16,
    idle_exit: Duration,
    markdown: bool,
}

fn parse() -> Args {
    let mut a = Args {
        transport: "in_process".into(),
        role: "ping".into(),
        session: format!("bench-{}", std::process::id()),
        count: 10_000,
        warmup: 1_000,
        base_port: 7460,
        idle_exit: Duration::from_secs(30),
        markdown: false,
    };
    let mut it = std::env::args().skip(1);
    while let Some(k) = it.next() {
        let mut v = || it.next().unwrap_or_else(|| panic!("{k} needs a value"));
        match k.as_str() {
            "--transport" => a.transport = v(),
            "--role" => a.role = v(),
            "--session" => a.session = v(),
            "--count" => a.count = v().parse().expect("--count"),
            "--warmup" => a.warmup = v().parse().expect("--warmup"),
            "--base-port" => a.base_port = v().parse().expect("--base-port"),
            "--idle-exit-s" => a.idle_exit = Duration::from_secs_f64(v().parse().expect("--idle-exit-s")),
            "--markdown" => a.markdown = true,
            other => panic!("unknown argument {other}"),
        }
    }
    a
}

fn config(a: &Args, index: usize) -> TransportConfig {
    match a.transport.as_str() {
        "in_process" => TransportConfig::InProcess(InProcessConfig::default()),
        "iceoryx2" => TransportConfig::Iceoryx2(Iceoryx2Config::default()),
        "zenoh" => {
            let (listen, connect) = mesh_endpoints(a.base_port, index, 2);
            TransportConfig::Zenoh(ZenohConfig { listen, connect, ..ZenohConfig::default() })
        }
        other => panic!("unknown transport {other} (in_process, iceoryx2, zenoh)"),
    }
}

fn topics(session: &Session) -> (Topic<EffectorCommand>, Topic<EffectorCommand>) {
    (Topic::custom(session, "bench/ping").unwrap(), Topic::custom(session, "bench/pong").unwrap())
}

/// Echo side: returns the number of messages echoed.
fn echo(cfg: &TransportConfig, session: &Session, idle_exit: Duration) -> u64 {
    let bus = connect(cfg, session, "echo").expect("connect");
    let (ping_t, pong_t) = topics(session);
    let sub = bus.subscriber(&ping_t).expect("ping subscriber");
    let publ = bus.publisher(&pong_t).expect("pong publisher");
    let mut echoed = 0;
    let mut last = Instant::now();
    loop {
        match sub.wait_next(Duration::from_millis(200)).expect("receive") {
            Some(m) if m.header.step == STOP_STEP => break,
            Some(m) => {
                publ.publish(&m).expect("publish");
                echoed += 1;
                last = Instant::now();
            }
            None if last.elapsed() > idle_exit => break,
            None => {}
        }
    }
    echoed
}

fn spawn_echo(a: &Args) -> Child {
    let exe = std::env::current_exe().expect("current exe");
    Command::new(exe)
        .args(["--role", "echo", "--transport", &a.transport, "--session", &a.session])
        .args(["--base-port", &a.base_port.to_string(), "--idle-exit-s", "10"])
        .spawn()
        .expect("spawn echo")
}

fn percentile(sorted: &[u64], p: f64) -> f64 {
    let i = ((sorted.len() as f64 - 1.0) * p).round() as usize;
    sorted[i] as f64 / 1000.0
}

fn ping(a: &Args) {
    let session = Session::new(&a.session).expect("session");
    let cfg = config(a, 0);
    let mut child = None;
    let mut echo_thread = None;
    if a.transport == "in_process" {
        let (c, s) = (cfg.clone(), session.clone());
        echo_thread = Some(std::thread::spawn(move || echo(&c, &s, Duration::from_secs(10))));
    } else {
        child = Some(spawn_echo(a));
    }
    let bus = connect(&cfg, &session, "ping").expect("connect");
    let (ping_t, pong_t) = topics(&session);
    let sub = bus.subscriber(&pong_t).expect("pong subscriber");
    let publ = bus.publisher(&ping_t).expect("ping publisher");
    assert!(publ.wait_for_subscribers(Duration::from_secs(20)), "echo did not subscribe");

    let mut stamper = Stamper::new(session.id(), 1, 1, 0);
    let mut msg = EffectorCommand { effector_count: 64, ..EffectorCommand::default() };
    for (i, v) in msg.value.iter_mut().enumerate() {
        *v = i as f64 * 0.25;
    }
    // Handshake: until the echo's pong publisher is matched with our subscriber.
    let mut ok = false;
    for _ in 0..400 {
        stamper.stamp(&mut msg, 0, 0.0);
        publ.publish(&msg).expect("publish");
        if sub.wait_next(Duration::from_millis(50)).expect("receive").is_some() {
            ok = true;
            break;
        }
    }
    assert!(ok, "no pong within 20 s");
    std::thread::sleep(Duration::from_millis(100));
    while sub.try_next().expect("receive").is_some() {}

    let mut rtt_ns = Vec::with_capacity(a.count);
    let start = Instant::now();
    let mut measured_start = start;
    for i in 0..(a.warmup + a.count) {
        if i == a.warmup {
            measured_start = Instant::now();
        }
        stamper.stamp(&mut msg, i as u64 + 1, 0.0);
        let t0 = Instant::now();
        publ.publish(&msg).expect("publish");
        loop {
            let m = sub.wait_next(Duration::from_secs(2)).expect("receive").expect("pong timeout (2 s)");
            if m.header.sequence == msg.header.sequence {
                break;
            }
        }
        if i >= a.warmup {
            rtt_ns.push(t0.elapsed().as_nanos() as u64);
        }
    }
    let total = measured_start.elapsed();
    msg.header.step = STOP_STEP;
    publ.publish(&msg).expect("publish stop");

    if let Some(mut c) = child {
        let deadline = Instant::now() + Duration::from_secs(5);
        while c.try_wait().expect("wait").is_none() {
            if Instant::now() > deadline {
                let _ = c.kill();
                let _ = c.wait();
                break;
            }
            std::thread::sleep(Duration::from_millis(10));
        }
    }
    if let Some(t) = echo_thread {
        t.join().expect("echo thread");
    }
    rtt_ns.sort_unstable();
    let mean = rtt_ns.iter().sum::<u64>() as f64 / rtt_ns.len() as f64 / 1000.0;
    let rate = a.count as f64 / total.as_secs_f64();
    if a.markdown {
        println!(
            "| {} | {} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {:.0} |",
            a.transport,
            a.count,
            mean,
            percentile(&rtt_ns, 0.5),
            percentile(&rtt_ns, 0.9),
            percentile(&rtt_ns, 0.99),
            *rtt_ns.last().unwrap() as f64 / 1000.0,
            rate
        );
    } else {
        println!(
            "{}: {} round trips, RTT mean {:.1} us, p50 {:.1}, p90 {:.1}, p99 {:.1}, max {:.1}; {:.0} round trips/s",
            a.transport,
            a.count,
            mean,
            percentile(&rtt_ns, 0.5),
            percentile(&rtt_ns, 0.9),
            percentile(&rtt_ns, 0.99),
            *rtt_ns.last().unwrap() as f64 / 1000.0,
            rate
        );
    }
}

fn main() {
    let a = parse();
    match a.role.as_str() {
        "ping" => ping(&a),
        "echo" => {
            let session = Session::new(&a.session).expect("session");
            let n = echo(&config(&a, 1), &session, a.idle_exit);
            eprintln!("echo: {n} messages echoed");
        }
        other => panic!("unknown role {other}"),
    }
}
