//! iceoryx2 transport: threads, and a child process; crash cleanup; nothing left behind.
mod common;
use std::time::Duration;

use common::*;
use vtol_bus::{cleanup_dead_iceoryx2_nodes, iceoryx2_nodes_with_prefix, iceoryx2_services_with_prefix, Iceoryx2Config};
use vtol_bus::{connect, TransportConfig};
use vtol_messages::topics;

fn cfg() -> TransportConfig {
    TransportConfig::Iceoryx2(Iceoryx2Config::default())
}

fn assert_clean(s: &vtol_messages::Session) {
    let prefix = format!("vtol/{}/", s.name());
    let left = iceoryx2_services_with_prefix(&prefix);
    assert!(left.is_empty(), "iceoryx2 services left behind: {left:?}");
}

#[test]
fn publish_subscribe_between_threads() {
    let s = session("ix-threads");
    pub_sub_between_threads(cfg(), cfg(), &s);
    assert_clean(&s);
}

#[test]
fn wait_next_timeout_is_bounded() {
    let s = session("ix-timeout");
    {
        let bus = connect(&cfg(), &s, "waiter").unwrap();
        wait_timeout_in_bounds(&bus);
    }
    assert_clean(&s);
}

#[test]
fn sessions_do_not_cross_talk() {
    let (a, b) = (session("ix-a"), session("ix-b"));
    {
        let a_pub = connect(&cfg(), &a, "p").unwrap();
        let a_sub = connect(&cfg(), &a, "s").unwrap();
        let b_sub = connect(&cfg(), &b, "s").unwrap();
        no_cross_talk(&a_pub, &a_sub, &b_sub);
    }
    assert_clean(&a);
    assert_clean(&b);
}

#[test]
fn an_observer_without_a_listener_takes_the_newest() {
    let s = session("ix-observer");
    {
        let p = connect(&cfg(), &s, "p").unwrap();
        let o = connect(&cfg(), &s, "o").unwrap();
        observer_takes_the_newest(&p, &o);
    }
    assert_clean(&s);
}

#[test]
fn ping_pong_with_a_child_process_then_crash_cleanup() {
    let s = session("ix-proc");
    let child = spawn_echo("iceoryx2", &s, 0);
    {
        let bus = connect(&cfg(), &s, "ping").unwrap();
        ping_child(&bus, 200);
        // Crash the echo (SIGKILL by id): its node and ports become stale.
        let echo_node = format!("vtol/{}/echo", s.name());
        assert_eq!(iceoryx2_nodes_with_prefix(&echo_node), vec![(echo_node.clone(), "alive")]);
        kill(child);
        assert_eq!(iceoryx2_nodes_with_prefix(&echo_node), vec![(echo_node.clone(), "dead")]);
        let (cleaned, failed) = cleanup_dead_iceoryx2_nodes();
        eprintln!("cleanup: {cleaned} cleaned, {failed} failed");
        assert!(iceoryx2_nodes_with_prefix(&echo_node).is_empty(), "the killed echo's node is still there");
        // The bus keeps working after the peer's crash and cleanup.
        let t = topics::health(&s);
        let sub = bus.subscriber(&t).unwrap();
        let p = bus.publisher(&t).unwrap();
        let mut h = vtol_messages::Health::default();
        vtol_messages::Stamper::new(s.id(), 1, 1, 0).stamp(&mut h, 3, 0.003);
        p.publish(&h).unwrap();
        assert_eq!(sub.wait_next(Duration::from_secs(1)).unwrap().unwrap().header.step, 3);
    }
    assert_clean(&s);
}

#[test]
fn type_mismatch_on_one_topic_is_an_error() {
    let s = session("ix-types");
    {
        let bus = connect(&cfg(), &s, "x").unwrap();
        let _a = bus.subscriber(&topics::aircraft_state(&s)).unwrap();
        let wrong: vtol_messages::Topic<vtol_messages::Loads> = vtol_messages::Topic::custom(&s, "aircraft/state").unwrap();
        let e = bus.publisher(&wrong).unwrap_err();
        assert!(matches!(e, vtol_bus::PortError::TypeMismatch { .. }), "{e}");
    }
    assert_clean(&s);
}

#[test]
fn iceoryx2_bus_refuses_an_intruder() {
    let c = TransportConfig::Iceoryx2(Default::default());
    refuses_the_intruder_and_hears_the_actuators([c.clone(), c.clone(), c], &session("auth-iceoryx2"));
}
