//! Shared transport test bodies: every transport must pass the same checks.
#![allow(dead_code)]

use std::process::{Child, Command};
use std::time::{Duration, Instant};

use vtol_bus::auth::{Credentials, SessionKeys};
use vtol_bus::connect_with_credentials;
use vtol_bus::{connect, Bus, ReceiveError, TransportConfig};
use vtol_messages::{topics, EffectorCommand, RejectReason, Session, Stamper, Topic};

pub const N: usize = 200;

pub fn session(test: &str) -> Session {
    Session::new(&format!("t-{test}-{}", std::process::id())).unwrap()
}

/// A free loopback TCP port (bound then released: good enough for tests).
pub fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port()
}

pub fn command(i: usize, stamper: &mut Stamper) -> EffectorCommand {
    let mut m = EffectorCommand { effector_count: 64, ..EffectorCommand::default() };
    for (j, v) in m.value.iter_mut().enumerate() {
        *v = (i * 100 + j) as f64 * 0.5 - 3.0;
    }
    m.value[1] = -0.0;
    m.value[2] = f64::from_bits(0x7ff8_0000_0000_0000 | i as u64); // NaN payload (transport only)
    stamper.stamp(&mut m, i as u64, i as f64 * 1e-3);
    m
}

pub fn same(a: &EffectorCommand, b: &EffectorCommand) -> bool {
    use vtol_messages::Field;
    a.bits_eq(b)
}

/// Publisher on one bus in a thread, subscriber on another bus here: all N arrive, in order,
/// bit-exact. Flow control by acknowledgement, not by sleeping: the publisher sends a batch
/// well below the queue depth and waits until the subscriber has taken all of it, so a
/// subscriber descheduled on a loaded machine cannot make the queue overflow (iceoryx2 then
/// drops the oldest samples, which is its documented behaviour, not what this test checks).
pub fn pub_sub_between_threads(pub_cfg: TransportConfig, sub_cfg: TransportConfig, s: &Session) {
    const BATCH: usize = 16;
    let sub_bus = connect(&sub_cfg, s, "sub").unwrap();
    let topic = vtol_messages::topics::effector_command(s);
    let sub = sub_bus.subscriber(&topic).unwrap();
    let (s2, t2) = (s.clone(), topic.clone());
    let (ack, acked) = std::sync::mpsc::channel::<usize>();
    let publisher = std::thread::spawn(move || {
        let bus = connect(&pub_cfg, &s2, "pub").unwrap();
        let p = bus.publisher(&t2).unwrap();
        assert!(p.wait_for_subscribers(Duration::from_secs(10)), "no subscriber matched");
        // zenoh: matching is known a little before data flows both ways; give it a moment.
        std::thread::sleep(Duration::from_millis(200));
        let mut st = Stamper::new(s2.id(), 1, 1, 42);
        for i in 0..N {
            p.publish(&command(i, &mut st)).unwrap();
            if i % BATCH == BATCH - 1 || i == N - 1 {
                let got = acked.recv_timeout(Duration::from_secs(20));
                assert_eq!(got, Ok(i), "subscriber did not acknowledge message {i}");
            }
        }
    });
    let mut expect = Stamper::new(s.id(), 1, 1, 42);
    let deadline = Instant::now() + Duration::from_secs(30);
    for i in 0..N {
        let m = sub.wait_next_until(deadline).unwrap().unwrap_or_else(|| panic!("message {i} not received"));
        assert!(same(&m, &command(i, &mut expect)), "message {i} differs (received step {})", m.header.step);
        if i % BATCH == BATCH - 1 || i == N - 1 {
            ack.send(i).unwrap();
        }
    }
    publisher.join().unwrap();
    assert!(sub.try_next().unwrap().is_none());
    assert_eq!(sub.dropped(), 0);
}

/// `wait_next` with nothing published returns `None` after the timeout, not much later.
/// "Much later" is 2 s: a wait that ignored its timeout (the bug this catches) blocks for ever,
/// while a loaded 2-core VM can deschedule the waiter for hundreds of milliseconds.
pub fn wait_timeout_in_bounds(bus: &Bus) {
    let topic: Topic<EffectorCommand> = Topic::custom(bus.session(), "silent").unwrap();
    let sub = bus.subscriber(&topic).unwrap();
    for timeout_ms in [1u64, 20, 100] {
        let t0 = Instant::now();
        assert!(sub.wait_next(Duration::from_millis(timeout_ms)).unwrap().is_none());
        let dt = t0.elapsed();
        assert!(dt >= Duration::from_millis(timeout_ms), "returned early: {dt:?}");
        assert!(dt < Duration::from_millis(timeout_ms + 2000), "returned late: {dt:?}");
    }
    assert!(sub.try_next().unwrap().is_none());
}

/// Two sessions on one transport: a subscriber of session B receives nothing that session A
/// publishes on the same topic suffix.
pub fn no_cross_talk(a_pub: &Bus, a_sub: &Bus, b_sub: &Bus) {
    assert_ne!(a_pub.session(), b_sub.session());
    let ta = vtol_messages::topics::effector_command(a_pub.session());
    let tb = vtol_messages::topics::effector_command(b_sub.session());
    let sa = a_sub.subscriber(&ta).unwrap();
    let sb = b_sub.subscriber(&tb).unwrap();
    let p = a_pub.publisher(&ta).unwrap();
    assert!(p.wait_for_subscribers(Duration::from_secs(10)));
    std::thread::sleep(Duration::from_millis(200));
    let mut st = Stamper::new(a_pub.session().id(), 1, 1, 0);
    for i in 0..10 {
        p.publish(&command(i, &mut st)).unwrap();
    }
    for i in 0..10 {
        let m = sa.wait_next(Duration::from_secs(5)).unwrap().unwrap_or_else(|| panic!("A lost {i}"));
        assert_eq!(m.header.session_id, a_pub.session().id());
    }
    assert!(sb.wait_next(Duration::from_millis(300)).unwrap().is_none(), "session B received A's message");
}

/// The example echo process (`examples/bus_ping.rs --role echo`).
pub fn spawn_echo(transport: &str, s: &Session, base_port: u16) -> Child {
    let exe = std::env::current_exe().unwrap();
    let path = exe.parent().unwrap().parent().unwrap().join("examples").join("bus_ping");
    assert!(path.exists(), "{} not built (cargo test builds examples)", path.display());
    Command::new(path)
        .args(["--role", "echo", "--transport", transport, "--session", s.name()])
        .args(["--base-port", &base_port.to_string(), "--idle-exit-s", "20"])
        .spawn()
        .unwrap()
}

/// Ping-pong with a child echo process: every message comes back bit-exact.
pub fn ping_child(bus: &Bus, count: usize) {
    let s = bus.session();
    let ping: Topic<EffectorCommand> = Topic::custom(s, "bench/ping").unwrap();
    let pong: Topic<EffectorCommand> = Topic::custom(s, "bench/pong").unwrap();
    let sub = bus.subscriber(&pong).unwrap();
    let p = bus.publisher(&ping).unwrap();
    assert!(p.wait_for_subscribers(Duration::from_secs(20)), "echo process did not subscribe");
    let mut st = Stamper::new(s.id(), 1, 1, 0);
    // Handshake until the echo's pong publisher reaches us.
    let mut ok = false;
    for _ in 0..200 {
        p.publish(&command(0, &mut st)).unwrap();
        if sub.wait_next(Duration::from_millis(50)).unwrap().is_some() {
            ok = true;
            break;
        }
    }
    assert!(ok, "no pong");
    std::thread::sleep(Duration::from_millis(100));
    while sub.try_next().unwrap().is_some() {}
    for i in 1..=count {
        let m = command(i, &mut st);
        p.publish(&m).unwrap();
        let back = loop {
            let b = sub.wait_next(Duration::from_secs(5)).unwrap().unwrap_or_else(|| panic!("pong {i} lost"));
            if b.header.sequence == m.header.sequence {
                break b;
            }
        };
        assert!(same(&back, &m), "pong {i} differs");
    }
}

/// Kills a child by its id and reaps it.
pub fn kill(mut child: Child) {
    let _ = child.kill();
    let _ = child.wait();
}

/// A node with credentials hears a signed actuators bridge, and refuses an intruder without
/// credentials that stamps the actuators' publisher id (unauthenticated) or its own
/// (unauthorized). `configs`: node, actuators, intruder.
pub fn refuses_the_intruder_and_hears_the_actuators(configs: [TransportConfig; 3], s: &Session) {
    let dir = std::env::temp_dir().join(format!("{}-credentials", s.name()));
    SessionKeys::generate(s).unwrap().write_files(&dir, &["node", "actuators"]).unwrap();
    let creds = |p: &str| Some(Credentials::load(&dir.join(format!("{p}.json"))).unwrap());
    let [n, a, i] = configs;
    let node = connect_with_credentials(&n, s, "node", creds("node")).unwrap();
    let actuators = connect_with_credentials(&a, s, "actuators", creds("actuators")).unwrap();
    let intruder = connect_with_credentials(&i, s, "intruder", None).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    assert!(node.is_authenticated() && !intruder.is_authenticated());
    let topic = topics::effector_command(s);
    let sub = node.subscriber(&topic).unwrap();
    let real = actuators.publisher(&topic).unwrap();
    let fake = intruder.publisher(&topic).unwrap();
    assert!(real.wait_for_subscribers(Duration::from_secs(10)) && fake.wait_for_subscribers(Duration::from_secs(10)));
    let next = || {
        let deadline = Instant::now() + Duration::from_secs(10);
        loop {
            assert!(Instant::now() < deadline, "nothing arrived in 10 s");
            match sub.wait_next(Duration::from_millis(100)) {
                Ok(None) => continue,
                other => return other,
            }
        }
    };
    let refused = |r: Result<Option<EffectorCommand>, ReceiveError>| match r {
        Err(e) => e.reject_reason(),
        Ok(m) => panic!("delivered: {m:?}"),
    };
    let mut as_actuators = Stamper::new(s.id(), topics::publisher_id("actuators"), 1, 0);
    let mut as_intruder = Stamper::new(s.id(), topics::publisher_id("intruder"), 1, 0);
    // zenoh links come up in the background: the first real message may be lost until then.
    for round in 0..3 {
        fake.publish(&command(round, &mut as_actuators)).unwrap();
        assert_eq!(refused(next()), Some(RejectReason::Unauthenticated), "forged actuators id, round {round}");
        fake.publish(&command(round, &mut as_intruder)).unwrap();
        assert_eq!(refused(next()), Some(RejectReason::Unauthorized), "intruder's own id, round {round}");
        let m = command(round, &mut as_actuators);
        real.publish(&m).unwrap();
        let got = next().expect("the real actuators are heard").expect("a message");
        // Bits: the test's values include a NaN, which is not equal to itself.
        assert_eq!(got.value.map(f64::to_bits), m.value.map(f64::to_bits));
        assert_eq!(got.header, m.header);
    }
}

/// An observer ([`Bus::observer`]) gets every message; `newest` takes the queue and returns
/// only its last message, counting the older ones skipped.
pub fn observer_takes_the_newest(publisher: &Bus, observer: &Bus) {
    let t = vtol_messages::topics::effector_command(publisher.session());
    let sub = observer.observer(&t).unwrap();
    let p = publisher.publisher(&t).unwrap();
    assert!(p.wait_for_subscribers(Duration::from_secs(10)));
    std::thread::sleep(Duration::from_millis(200));
    let mut st = Stamper::new(publisher.session().id(), 1, 1, 0);
    for i in 0..10 {
        p.publish(&command(i, &mut st)).unwrap();
    }
    // It waits (by polling) for the first.
    let first = sub.wait_next(Duration::from_secs(5)).unwrap().expect("the first message");
    assert_eq!(first.header.sequence, 0);
    let deadline = std::time::Instant::now() + Duration::from_secs(5);
    let mut skipped = 0;
    let mut last = None;
    while last.as_ref().is_none_or(|m: &vtol_messages::EffectorCommand| m.header.sequence < 9) && std::time::Instant::now() < deadline {
        let (m, s) = sub.newest().unwrap();
        skipped += s;
        last = m.or(last);
        std::thread::sleep(Duration::from_millis(20));
    }
    assert_eq!(last.map(|m| m.header.sequence), Some(9), "the newest is the last published");
    assert!(skipped >= 1, "older messages are skipped, not returned");
    assert_eq!(sub.newest().unwrap(), (None, 0), "nothing left");
}
