//! The actuators bridge's bus loop over the in-process transport, lockstep: trim point,
//! demands of steps 0..5, a failure applied at its step with its ack, a refused failure, a
//! clamped demand, a stale demand, a jump forward.

// Bus messages are large fixed-size structs: filling a default one field by field is clearer.
#![allow(clippy::field_reassign_with_default)]

use std::sync::atomic::Ordering;
use std::time::Duration;

use vtol_bridges::actuators::run;
use vtol_bridges::io::{Input, InputCounters, Output};
use vtol_bridges::testing::{until, LoopFixture};
use vtol_control::actuators::ActuatorBank;
use vtol_messages::{
    topics, EffectorCommand, EffectorDemand, EffectorHealth, EffectorStatus, Health, ProcessState, RejectReason, SimCommand, SimControl,
    TrimPoint,
};

#[test]
fn lockstep_loop_steps_the_bank_applies_failures_and_acks() {
    let fx = LoopFixture::new("actuators", "actuators-loop-test", "");
    let (ac, bus, s, hash) = (&fx.loaded.aircraft, &fx.bus, &fx.ctx.session, fx.hash());
    let n = ac.n_effectors();
    let mut health_in: Input<Health> = Input::new(bus, &topics::health(s), hash).unwrap();
    let mut command_in: Input<EffectorCommand> = Input::new(bus, &topics::effector_command(s), hash).unwrap();
    let mut status_in: Input<EffectorStatus> = Input::new(bus, &topics::effector_status(s), hash).unwrap();
    let mut ack_in: Input<SimControl> = Input::new(bus, &topics::sim_control_ack(s), hash).unwrap();
    let mut trim_pub: Output<TrimPoint> = Output::new(bus, &topics::trim_point(s), hash).unwrap();
    let mut demand_pub: Output<EffectorDemand> = Output::new(bus, &topics::effector_demand(s), hash).unwrap();
    let mut control_pub: Output<SimControl> = Output::new(bus, &topics::sim_control(s), hash).unwrap();

    let (stop, handle) = fx.spawn(run);
    let mut c = InputCounters::default();
    let h = health_in.wait_next_until(until(30.0), &mut c).unwrap().expect("actuators health");
    assert_eq!(h.state, ProcessState::Starting.code());

    let trim_values: Vec<f64> = ac.effectors.iter().map(|e| 0.5 * (e.min + e.max)).collect();
    let mut tp = TrimPoint::default();
    tp.converged = 1;
    tp.quaternion = [1.0, 0.0, 0.0, 0.0];
    tp.effector_count = n as u32;
    tp.effector_value[..n].copy_from_slice(&trim_values);
    trim_pub.publish(&mut tp, 0, 0.0).unwrap();

    // Motor 0 fails at step 2; a failure of a non-existent effector is refused.
    let mut fail = SimControl::default();
    fail.command = SimCommand::InjectFailure.code();
    fail.effector_index = 0;
    fail.failure = EffectorHealth::Failed.code() as u32;
    fail.failure_value = 0.0;
    fail.apply_at_step = 2;
    control_pub.publish(&mut fail, 0, 0.0).unwrap();
    let mut bad = fail;
    bad.effector_index = 9;
    bad.apply_at_step = 1;
    control_pub.publish(&mut bad, 0, 0.0).unwrap();
    std::thread::sleep(Duration::from_millis(50));

    let dt = fx.ctx.dt_s;
    let mut bank = ActuatorBank::new(ac, &trim_values).unwrap();
    let demand_of =
        |k: u64| -> Vec<f64> { ac.effectors.iter().map(|e| if k == 1 { e.max * 1.5 } else { e.min + 0.8 * (e.max - e.min) }).collect() };
    let mut publish_demand = |k: u64| {
        let mut m = EffectorDemand::default();
        m.effector_count = n as u32;
        m.value[..n].copy_from_slice(&demand_of(k));
        demand_pub.publish(&mut m, k, k as f64 * dt).unwrap();
    };
    for k in [0u64, 1, 2, 3] {
        publish_demand(k);
        let cmd = command_in.wait_next_until(until(10.0), &mut c).unwrap().expect("EffectorCommand");
        assert_eq!(cmd.header.step, k);
        if k == 2 {
            bank.set_health(0, vtol_control::EffectorHealth::Failed, Some(0.0)).unwrap();
        }
        let want = bank.step(&demand_of(k), dt).unwrap();
        // The same code on the same inputs: bit-identical.
        assert_eq!(cmd.values(), want, "step {k}");
        let st = status_in.wait_next_until(until(10.0), &mut c).unwrap().expect("EffectorStatus");
        assert_eq!(st.header.step, k);
        let h0 = if k >= 2 { EffectorHealth::Failed } else { EffectorHealth::Healthy };
        assert_eq!(st.health_of(0), Some(h0), "step {k}");
        assert_eq!(st.health_of(1), Some(EffectorHealth::Healthy));
    }
    // Acks: the refused one at step 1 (index out of range), the failure at step 2.
    let a1 = ack_in.wait_next_until(until(10.0), &mut c).unwrap().expect("ack");
    assert_eq!(a1.command(), Some(SimCommand::Acknowledge));
    assert_eq!((a1.ack_sequence, a1.effective_step), (bad.header.sequence, 1));
    assert_eq!(a1.ack_result, RejectReason::CountAboveCapacity as u32 + 1);
    let a2 = ack_in.wait_next_until(until(10.0), &mut c).unwrap().expect("ack");
    assert_eq!((a2.ack_sequence, a2.effective_step, a2.ack_result), (fail.header.sequence, 2, 0));
    assert_eq!(a2.ack_publisher_id, fail.header.publisher_id);

    // A stale demand (step 1 again) is skipped; step 5 is a jump forward.
    publish_demand(1);
    publish_demand(5);
    let cmd = command_in.wait_next_until(until(10.0), &mut c).unwrap().expect("EffectorCommand");
    assert_eq!(cmd.header.step, 5);
    // The failed motor spins down with its lag: below its trim value, above 0 after 4 ms.
    assert!(cmd.values()[0] < trim_values[0] && cmd.values()[0] > 0.0);

    stop.store(true, Ordering::Relaxed);
    let report = handle.join().unwrap().unwrap();
    eprintln!("{report}");
    assert_eq!(report.steps, 5);
    assert_eq!(report.trims, 1);
    assert_eq!(report.stale, 1);
    assert_eq!(report.resyncs, 1);
    assert_eq!((report.clamped_demands, report.clamped_values), (1, n as u64));
    assert_eq!((report.failures_applied, report.failures_refused), (1, 1));
    // The clamped demand is counted as OutOfLimits in Health, nothing else is refused.
    assert_eq!(report.rejected, 1);
    let mut last = None;
    while let Some(h) = health_in.wait_next_until(until(0.2), &mut c).unwrap() {
        last = Some(h);
    }
    let last = last.expect("final health");
    assert_eq!(last.state, ProcessState::Stopping.code());
    assert_eq!(last.rejections(RejectReason::OutOfLimits), 1);
}
