//! The bridges' edge between bus messages and the plain types of `vtol-control`: one
//! function per type and direction, field for field (no arithmetic, so a core fed through
//! them computes bit for bit what it computed from the messages).

use vtol_control::actuators::ActuatorError;
use vtol_control::allocation::EffectorState;
use vtol_control::pilot::script::EventAction;
use vtol_control::pilot::ScriptEvent;
use vtol_control::{MeasuredState, PilotValues, TrimReference};
use vtol_messages::{AircraftState, EffectorHealth, EffectorStatus, PilotInput, RejectReason, SimCommand, SimControl, TrimPoint};

/// The measured state of an `AircraftState`.
pub fn measured_state(m: &AircraftState) -> MeasuredState {
    MeasuredState {
        position_ned: m.position_ned,
        velocity_body: m.velocity_body,
        velocity_ned: m.velocity_ned,
        quaternion: m.quaternion,
        euler: m.euler,
        body_rates: m.body_rates,
        altitude: m.altitude,
        angular_acceleration_body: m.angular_acceleration_body,
    }
}

/// The `AircraftState` of a measured state (header unstamped, the other fields at zero).
pub fn aircraft_state(s: &MeasuredState) -> AircraftState {
    let mut m = AircraftState::default();
    m.position_ned = s.position_ned;
    m.velocity_body = s.velocity_body;
    m.velocity_ned = s.velocity_ned;
    m.quaternion = s.quaternion;
    m.euler = s.euler;
    m.body_rates = s.body_rates;
    m.altitude = s.altitude;
    m.angular_acceleration_body = s.angular_acceleration_body;
    m
}

/// The trim reference of a `TrimPoint` (its effector values up to its count).
pub fn trim_reference(tp: &TrimPoint) -> TrimReference {
    let n = (tp.effector_count as usize).min(tp.effector_value.len());
    TrimReference {
        position_ned: tp.position_ned,
        velocity_body: tp.velocity_body,
        quaternion: tp.quaternion,
        body_rates: tp.body_rates,
        effectors: tp.effector_value[..n].to_vec(),
    }
}

/// The pilot values of a `PilotInput`.
pub fn pilot_values(m: &PilotInput) -> PilotValues {
    PilotValues {
        roll: m.roll,
        pitch: m.pitch,
        yaw: m.yaw,
        throttle: m.throttle,
        transition: m.transition,
        buttons: m.buttons,
        mode: m.mode,
    }
}

/// Writes pilot values into a `PilotInput`, clamped to the message's ranges.
pub fn write_pilot_input(v: &PilotValues, m: &mut PilotInput) {
    m.roll = v.roll.clamp(-1.0, 1.0);
    m.pitch = v.pitch.clamp(-1.0, 1.0);
    m.yaw = v.yaw.clamp(-1.0, 1.0);
    m.throttle = v.throttle.clamp(0.0, 1.0);
    m.transition = v.transition.clamp(0.0, 1.0);
    m.buttons = v.buttons;
    m.mode = v.mode;
}

/// The control crate's health of an effector from the wire's.
pub fn effector_health(h: EffectorHealth) -> vtol_control::EffectorHealth {
    match h {
        EffectorHealth::Healthy => vtol_control::EffectorHealth::Healthy,
        EffectorHealth::Failed => vtol_control::EffectorHealth::Failed,
        EffectorHealth::Stuck => vtol_control::EffectorHealth::Stuck,
    }
}

/// The wire's health of an effector from the control crate's.
pub fn health_message(h: vtol_control::EffectorHealth) -> EffectorHealth {
    match h {
        vtol_control::EffectorHealth::Healthy => EffectorHealth::Healthy,
        vtol_control::EffectorHealth::Failed => EffectorHealth::Failed,
        vtol_control::EffectorHealth::Stuck => EffectorHealth::Stuck,
    }
}

/// Fills `out` (one entry per effector) from a status message; entries beyond the
/// message's count, or with an unknown code, are healthy.
pub fn effector_states(status: &EffectorStatus, out: &mut [EffectorState]) {
    let count = (status.effector_count as usize).min(status.value.len());
    for (i, s) in out.iter_mut().enumerate() {
        *s = match status.health_of(i) {
            Some(h) if i < count => EffectorState { health: effector_health(h), value: status.value[i] },
            _ => EffectorState::HEALTHY,
        };
    }
}

/// The `SimControl` that carries a scripted event, applied at `apply_at_step` (header
/// unstamped).
pub fn sim_control(event: &ScriptEvent, apply_at_step: u64) -> SimControl {
    let mut m = SimControl::default();
    m.apply_at_step = apply_at_step;
    match event.action {
        EventAction::Fail { effector, value } | EventAction::Stuck { effector, value } => {
            m.command = SimCommand::InjectFailure.code();
            m.effector_index = effector as u32;
            let h = if matches!(event.action, EventAction::Fail { .. }) { EffectorHealth::Failed } else { EffectorHealth::Stuck };
            m.failure = h.code() as u32;
            m.failure_value = value;
        }
        EventAction::Clear { effector } => {
            m.command = SimCommand::ClearFailure.code();
            m.effector_index = effector as u32;
        }
        EventAction::Wind { wind_ned } => {
            m.command = SimCommand::SetWind.code();
            m.wind_ned = wind_ned;
        }
        EventAction::Engage { axis, law } => {
            m.command = SimCommand::EngageLaw.code();
            m.law_mode = vtol_control::law_mode::axis_mode(axis, law);
        }
    }
    m
}

/// The wire reason of an actuator bank's refusal (acks of `SimControl`).
pub fn reject_reason(e: &ActuatorError) -> RejectReason {
    match e {
        ActuatorError::Count { .. } | ActuatorError::Index(_) | ActuatorError::Model(_) => RejectReason::CountAboveCapacity,
        ActuatorError::Value { .. } => RejectReason::OutOfLimits,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scripted_events_become_sim_controls() {
        let ev = |action| ScriptEvent { at_s: 1.0, action, line: 1 };
        let m = sim_control(&ev(EventAction::Fail { effector: 2, value: 0.0 }), 5000);
        assert_eq!(m.command(), Some(SimCommand::InjectFailure));
        assert_eq!((m.effector_index, m.failure, m.apply_at_step), (2, 1, 5000));
        let m = sim_control(&ev(EventAction::Stuck { effector: 1, value: 62.5 }), 7);
        assert_eq!((m.failure, m.failure_value), (EffectorHealth::Stuck.code() as u32, 62.5));
        assert_eq!(sim_control(&ev(EventAction::Clear { effector: 0 }), 1).command(), Some(SimCommand::ClearFailure));
        let m = sim_control(&ev(EventAction::Engage { axis: vtol_control::laws::Axis::Yaw, law: vtol_control::laws::Law::Sas }), 16000);
        assert_eq!((m.command(), m.law_mode, m.apply_at_step), (Some(SimCommand::EngageLaw), (1 << 31) | (3 << 8), 16000));
        let m = sim_control(&ev(EventAction::Wind { wind_ned: [1.0, 2.0, 0.0] }), 3);
        assert_eq!((m.command(), m.wind_ned), (Some(SimCommand::SetWind), [1.0, 2.0, 0.0]));
    }

    #[test]
    fn messages_and_control_types_round_trip() {
        for h in [EffectorHealth::Healthy, EffectorHealth::Failed, EffectorHealth::Stuck] {
            assert_eq!(health_message(effector_health(h)), h);
        }
        let mut status = EffectorStatus::default();
        status.effector_count = 2;
        status.health[1] = EffectorHealth::Stuck.code();
        status.value[1] = 0.25;
        status.health[2] = EffectorHealth::Failed.code(); // beyond the count: healthy
        let mut out = [EffectorState { health: vtol_control::EffectorHealth::Failed, value: 9.0 }; 3];
        effector_states(&status, &mut out);
        assert_eq!(out[0], EffectorState::HEALTHY);
        assert_eq!(out[1], EffectorState { health: vtol_control::EffectorHealth::Stuck, value: 0.25 });
        assert_eq!(out[2], EffectorState::HEALTHY);
        let mut p = PilotInput::default();
        write_pilot_input(&PilotValues { roll: 2.0, pitch: -0.5, throttle: -1.0, buttons: 5, ..Default::default() }, &mut p);
        assert_eq!((p.roll, p.pitch, p.throttle, p.buttons), (1.0, -0.5, 0.0, 5));
        assert_eq!(pilot_values(&p), PilotValues { roll: 1.0, pitch: -0.5, throttle: 0.0, buttons: 5, ..Default::default() });
        let mut tp = TrimPoint::default();
        tp.effector_count = 3;
        tp.effector_value[..3].copy_from_slice(&[1.0, 2.0, 3.0]);
        tp.quaternion = [1.0, 0.0, 0.0, 0.0];
        let tr = trim_reference(&tp);
        assert_eq!(tr.effectors, vec![1.0, 2.0, 3.0]);
        assert_eq!(tr.rigid_state()[6], 1.0);
        let s = MeasuredState { euler: [0.1, 0.2, 0.3], altitude: 4.0, ..Default::default() };
        assert_eq!(measured_state(&aircraft_state(&s)), s);
    }
}
