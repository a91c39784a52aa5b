//! In-process transport: threads of one process.
mod common;
use common::*;
use vtol_bus::InProcessConfig;
use vtol_bus::{connect, TransportConfig};
use vtol_messages::{topics, Stamper};

fn cfg() -> TransportConfig {
    TransportConfig::InProcess(InProcessConfig::default())
}

#[test]
fn publish_subscribe_between_threads() {
    pub_sub_between_threads(cfg(), cfg(), &session("ip-threads"));
}

#[test]
fn an_observer_takes_the_newest() {
    let s = session("ip-observer");
    let p = connect(&cfg(), &s, "p").unwrap();
    let o = connect(&cfg(), &s, "o").unwrap();
    observer_takes_the_newest(&p, &o);
}

#[test]
fn wait_next_timeout_is_bounded() {
    let bus = connect(&cfg(), &session("ip-timeout"), "waiter").unwrap();
    wait_timeout_in_bounds(&bus);
}

#[test]
fn sessions_do_not_cross_talk() {
    let (a, b) = (session("ip-a"), session("ip-b"));
    let a_pub = connect(&cfg(), &a, "p").unwrap();
    let a_sub = connect(&cfg(), &a, "s").unwrap();
    let b_sub = connect(&cfg(), &b, "s").unwrap();
    no_cross_talk(&a_pub, &a_sub, &b_sub);
}

#[test]
fn full_queue_drops_oldest_and_counts() {
    let s = session("ip-overflow");
    let bus = connect(&TransportConfig::InProcess(InProcessConfig { queue_depth: 4 }), &s, "x").unwrap();
    let t = topics::effector_command(&s);
    let sub = bus.subscriber(&t).unwrap();
    let p = bus.publisher(&t).unwrap();
    let mut st = Stamper::new(s.id(), 1, 1, 0);
    for i in 0..10 {
        p.publish(&command(i, &mut st)).unwrap();
    }
    assert_eq!(sub.dropped(), 6);
    let first = sub.try_next().unwrap().unwrap();
    assert_eq!(first.header.sequence, 6);
    assert_eq!(sub.latest().unwrap().unwrap().header.sequence, 9);
}

#[test]
fn type_mismatch_on_one_topic_is_an_error() {
    let s = session("ip-types");
    let bus = connect(&cfg(), &s, "x").unwrap();
    let _a = bus.subscriber(&topics::aircraft_state(&s)).unwrap();
    let wrong: vtol_messages::Topic<vtol_messages::Loads> = vtol_messages::Topic::custom(&s, "aircraft/state").unwrap();
    assert!(matches!(bus.publisher(&wrong), Err(vtol_bus::PortError::TypeMismatch { .. })));
}

#[test]
fn in_process_bus_refuses_an_intruder() {
    let c = TransportConfig::InProcess(Default::default());
    refuses_the_intruder_and_hears_the_actuators([c.clone(), c.clone(), c], &session("auth-in_process"));
}
