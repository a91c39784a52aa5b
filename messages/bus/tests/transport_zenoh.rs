//! zenoh transport: peers on loopback, threads and a child process; loopback enforcement.
mod common;
use common::*;
use std::time::{Duration, Instant};
use vtol_bus::{mesh_endpoints, ZenohConfig};

use vtol_bus::connect_with_credentials;
use vtol_bus::{connect, ConnectError, TransportConfig};

fn mesh(base: u16, index: usize, count: usize) -> TransportConfig {
    let (listen, connect) = mesh_endpoints(base, index, count);
    TransportConfig::Zenoh(ZenohConfig { listen, connect, ..ZenohConfig::default() })
}

/// `count` consecutive free ports (retry until a run of them is free).
fn free_base(count: u16) -> u16 {
    loop {
        let base = free_port();
        if base < u16::MAX - count && (1..count).all(|i| std::net::TcpListener::bind(("127.0.0.1", base + i)).is_ok()) {
            return base;
        }
    }
}

#[test]
fn publish_subscribe_between_threads() {
    let base = free_base(2);
    pub_sub_between_threads(mesh(base, 0, 2), mesh(base, 1, 2), &session("z-threads"));
}

#[test]
fn wait_next_timeout_is_bounded() {
    let bus = connect(&mesh(free_base(1), 0, 1), &session("z-timeout"), "waiter").unwrap();
    wait_timeout_in_bounds(&bus);
}

#[test]
fn sessions_do_not_cross_talk() {
    // Worst case: all four peers in one mesh; only the key expressions keep sessions apart.
    let base = free_base(3);
    let (a, b) = (session("z-a"), session("z-b"));
    let a_pub = connect(&mesh(base, 0, 3), &a, "p").unwrap();
    let a_sub = connect(&mesh(base, 1, 3), &a, "s").unwrap();
    let b_sub = connect(&mesh(base, 2, 3), &b, "s").unwrap();
    no_cross_talk(&a_pub, &a_sub, &b_sub);
}

#[test]
fn ping_pong_with_a_child_process() {
    let base = free_base(2);
    let s = session("z-proc");
    let child = spawn_echo("zenoh", &s, base);
    let bus = connect(&mesh(base, 0, 2), &s, "ping").unwrap();
    ping_child(&bus, 200);
    kill(child);
}

#[test]
fn non_loopback_endpoints_need_a_config_file() {
    let s = session("z-loop");
    for ep in ["tcp/0.0.0.0:7447", "tcp/192.168.1.2:7447", "udp/127.0.0.1:7447", "tcp/[::]:7447"] {
        let c = TransportConfig::Zenoh(ZenohConfig { listen: vec![ep.into()], ..ZenohConfig::default() });
        let e = connect(&c, &s, "x").unwrap_err();
        assert!(matches!(e, ConnectError::NonLoopbackEndpoint { .. }), "{ep}: {e}");
    }
    let c = TransportConfig::Zenoh(ZenohConfig { config_file: Some("/nonexistent/zenoh.json5".into()), ..ZenohConfig::default() });
    assert!(matches!(connect(&c, &s, "x").unwrap_err(), ConnectError::ZenohConfigFile { .. }));
}

#[test]
fn zenoh_bus_refuses_an_intruder() {
    let base = free_base(3);
    refuses_the_intruder_and_hears_the_actuators([mesh(base, 0, 3), mesh(base, 1, 3), mesh(base, 2, 3)], &session("auth-zenoh"));
}

/// A raw zenoh peer (zenoh's defaults: gossip on, auto-connect to the peers it learns of)
/// that connects to one process of a three-process mesh stays linked to that one only: the
/// mesh does not gossip its other endpoints.
#[test]
fn a_peer_connecting_to_one_process_is_not_gossiped_into_the_mesh() {
    use zenoh::Wait;
    let base = free_base(3);
    let s = session("auth-gossip");
    let buses: Vec<_> = (0..3).map(|i| connect_with_credentials(&mesh(base, i, 3), &s, &format!("p{i}"), None).unwrap()).collect();
    let mut config = zenoh::Config::default();
    config.insert_json5("mode", "\"peer\"").unwrap();
    config.insert_json5("scouting/multicast/enabled", "false").unwrap();
    config.insert_json5("listen/endpoints", "[]").unwrap();
    config.insert_json5("connect/endpoints", &format!("[\"tcp/127.0.0.1:{base}\"]")).unwrap();
    let outsider = zenoh::open(config).wait().unwrap();
    let peers = || outsider.info().peers_zid().wait().count();
    let deadline = Instant::now() + Duration::from_secs(10);
    while peers() == 0 {
        assert!(Instant::now() < deadline, "the outsider never reached the process it connected to");
        std::thread::sleep(Duration::from_millis(20));
    }
    // Gossip and auto-connect take well under a second on loopback; watch for 3 s.
    let watch = Instant::now() + Duration::from_secs(3);
    while Instant::now() < watch {
        assert_eq!(peers(), 1, "the outsider was told of the other processes and linked to them");
        std::thread::sleep(Duration::from_millis(50));
    }
    outsider.close().wait().unwrap();
    drop(buses);
}
