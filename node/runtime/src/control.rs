//! Simulation control, pure: `SimControl` requests are queued by the step they are to take
//! effect at and released at that step boundary (before the step is integrated), so a
//! lockstep run is deterministic whatever the arrival time of the request. A request for a
//! step already passed takes effect at the next boundary; either way the node acknowledges
//! it with the step at which it took effect.

use vtol_dynamics::limits::{self, OutOfRange};
use vtol_dynamics::model::Effector;
use vtol_dynamics::trim::FlightCondition;
use vtol_messages::{RejectReason, SimCommand, SimControl};

use crate::engine::{EffectorHealth, Engine, Initial};
use crate::pacing::Pacing;

/// The physical and practical limits of a `SimControl`'s values, the same as those of the
/// files and flags that set them at start-up ([`vtol_dynamics::limits`]): a request the node
/// would refuse in its configuration is refused on the bus, before it is queued.
pub fn check_limits(c: &SimControl) -> Result<(), OutOfRange> {
    match c.command() {
        Some(SimCommand::Reset) => {
            limits::AIRSPEED_M_S.check("airspeed", c.airspeed)?;
            limits::FLIGHT_PATH_ANGLE_RAD.check("flight_path_angle", c.flight_path_angle)?;
            limits::CLIMB_RATE_M_S.check("airspeed·sin(flight_path_angle)", c.airspeed * c.flight_path_angle.sin())?;
            limits::ALTITUDE_M.check("altitude", c.altitude)?;
            limits::HEADING_RAD.check("heading", c.heading)?;
        }
        Some(SimCommand::SetPacing) if c.pacing == Pacing::Realtime as u32 => {
            limits::REALTIME_FACTOR.check("realtime_factor", c.realtime_factor)?;
        }
        Some(SimCommand::SetWind) => {
            // hypot: a component of 1e300 gives 1e300 in the message, not the inf of its square.
            let speed = c.wind_ned[0].hypot(c.wind_ned[1]).hypot(c.wind_ned[2]);
            limits::WIND_M_S.check("|wind_ned|", speed)?;
        }
        _ => {}
    }
    Ok(())
}

/// One control action, in the node's terms.
#[derive(Clone, Debug, PartialEq)]
pub enum Action {
    /// Re-trim at a flight condition and heading (rad), and restart from it.
    Reset {
        condition: vtol_dynamics::trim::FlightCondition,
        heading_rad: f64,
    },
    Pause,
    Resume,
    /// While paused: run this many steps, then stay paused.
    SingleStep(u32),
    SetPacing(Pacing),
    /// Effector index, its new health and the value it is held at (SI) when not healthy.
    Failure(usize, EffectorHealth, Option<f64>),
    /// Steady wind, NED, m/s.
    Wind([f64; 3]),
}

/// The action a valid `SimControl` asks for, or why the node refuses it: its limits
/// ([`check_limits`]), its codes, and a failure's effector index and value against the
/// aircraft's `effectors`. The node and the re-simulation ([`crate::resim`]) both read
/// requests through it, so they cannot disagree on what a request means.
pub fn action_of(c: &SimControl, effectors: &[Effector]) -> Result<Action, RejectReason> {
    check_limits(c).map_err(|_| RejectReason::OutOfLimits)?;
    Ok(match c.command().ok_or(RejectReason::InvalidCode)? {
        SimCommand::Reset => {
            let mut fc = FlightCondition::level(c.airspeed);
            fc.climb_angle_rad = c.flight_path_angle;
            fc.altitude_m = c.altitude;
            Action::Reset { condition: fc, heading_rad: c.heading }
        }
        SimCommand::Pause => Action::Pause,
        SimCommand::Resume => Action::Resume,
        SimCommand::SingleStep => Action::SingleStep(c.step_count.min(u32::MAX as u64) as u32),
        SimCommand::SetPacing => Action::SetPacing(Pacing::from_code(c.pacing).ok_or(RejectReason::InvalidCode)?),
        SimCommand::InjectFailure | SimCommand::ClearFailure => {
            let i = c.effector_index as usize;
            let Some(e) = effectors.get(i) else {
                return Err(RejectReason::CountAboveCapacity);
            };
            if c.command() == Some(SimCommand::ClearFailure) {
                Action::Failure(i, EffectorHealth::Healthy, None)
            } else {
                let h = match u8::try_from(c.failure).ok().and_then(vtol_messages::EffectorHealth::from_code) {
                    Some(vtol_messages::EffectorHealth::Failed) => EffectorHealth::Failed,
                    Some(vtol_messages::EffectorHealth::Stuck) => EffectorHealth::Stuck,
                    _ => return Err(RejectReason::InvalidCode),
                };
                if c.failure_value < e.min || c.failure_value > e.max {
                    return Err(RejectReason::OutOfLimits);
                }
                Action::Failure(i, h, Some(c.failure_value))
            }
        }
        SimCommand::SetWind => Action::Wind(c.wind_ned),
        // Law engagement is the FCS bridge's (the node leaves it to it): nothing for the engine.
        SimCommand::Acknowledge | SimCommand::EngageLaw => return Err(RejectReason::InvalidCode),
    })
}

/// What an action did to the physics ([`apply_to_engine`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Applied {
    /// Nothing: the action only changes the run state (pause, pacing).
    RunState,
    /// The wind changed.
    Wind,
    /// An effector's health changed (the node then publishes `EffectorStatus`).
    Failure,
    /// The engine was re-trimmed and restarted (the node then re-trims its command gate and
    /// re-publishes the `TrimPoint` and the state of this step).
    Reset {
        /// The condition trimmed at.
        condition: FlightCondition,
        /// Heading turned to after the trim, rad.
        heading_rad: f64,
    },
}

/// Applies the physical part of an action to the engine, as the node does at a step
/// boundary; the node adds its I/O after it, the re-simulation nothing.
pub fn apply_to_engine(engine: &mut Engine, a: &Action) -> Result<Applied, RejectReason> {
    Ok(match a {
        Action::Wind(w) => {
            engine.set_wind_ned(*w).map_err(|_| RejectReason::OutOfLimits)?;
            Applied::Wind
        }
        Action::Failure(i, h, v) => {
            engine.set_health(*i, *h, *v).map_err(|_| RejectReason::CountAboveCapacity)?;
            Applied::Failure
        }
        Action::Reset { condition, heading_rad } => {
            if engine.reset(&Initial::Trim(*condition)).is_err() {
                return Err(RejectReason::InvalidValue);
            }
            if *heading_rad != 0.0 && engine.rotate_heading(*heading_rad).is_err() {
                return Err(RejectReason::InvalidValue);
            }
            Applied::Reset { condition: *condition, heading_rad: *heading_rad }
        }
        Action::Pause | Action::Resume | Action::SingleStep(_) | Action::SetPacing(_) => Applied::RunState,
    })
}

/// A queued request.
#[derive(Clone, Debug, PartialEq)]
pub struct Request {
    /// Identifies the request in the acknowledgement (the request's sequence number).
    pub id: u64,
    /// Requesting publisher.
    pub publisher: u64,
    pub at_step: u64,
    pub action: Action,
}

/// Requests waiting for their step, in arrival order.
#[derive(Clone, Debug, Default)]
pub struct ControlQueue {
    pending: Vec<Request>,
}

/// Most requests queued; more are rejected (a flood must not grow memory).
pub const MAX_PENDING: usize = 256;

impl ControlQueue {
    /// Queues a request; false when the queue is full.
    pub fn push(&mut self, r: Request) -> bool {
        if self.pending.len() >= MAX_PENDING {
            return false;
        }
        self.pending.push(r);
        true
    }

    pub fn len(&self) -> usize {
        self.pending.len()
    }

    pub fn is_empty(&self) -> bool {
        self.pending.is_empty()
    }

    /// Removes and returns the requests due at step `k` (at_step ≤ k), ordered by their
    /// stated step, then by arrival.
    pub fn due(&mut self, k: u64) -> Vec<Request> {
        let mut due: Vec<Request> = Vec::new();
        self.pending.retain(|r| {
            if r.at_step <= k {
                due.push(r.clone());
                false
            } else {
                true
            }
        });
        due.sort_by_key(|r| r.at_step); // stable: arrival order within a step
        due
    }

    /// The earliest step with a pending request.
    pub fn next_step(&self) -> Option<u64> {
        self.pending.iter().map(|r| r.at_step).min()
    }
}

/// Run state driven by the control actions.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RunState {
    pub pacing: Pacing,
    pub paused: bool,
    /// Steps still allowed while paused.
    pub single_steps: u32,
}

impl RunState {
    pub fn new(pacing: Pacing) -> Self {
        Self { pacing, paused: false, single_steps: 0 }
    }

    /// Whether the loop may integrate the next step.
    pub fn may_step(&self) -> bool {
        !self.paused || self.single_steps > 0
    }

    /// Records that a step was integrated.
    pub fn stepped(&mut self) {
        if self.paused && self.single_steps > 0 {
            self.single_steps -= 1;
        }
    }

    /// Applies the actions that only change the run state; returns false for the others.
    pub fn apply(&mut self, a: &Action) -> bool {
        match a {
            Action::Pause => {
                self.paused = true;
                self.single_steps = 0;
            }
            Action::Resume => {
                self.paused = false;
                self.single_steps = 0;
            }
            Action::SingleStep(n) => {
                self.paused = true;
                self.single_steps = self.single_steps.saturating_add(*n);
            }
            Action::SetPacing(p) => self.pacing = *p,
            _ => return false,
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn req(id: u64, at_step: u64, action: Action) -> Request {
        Request { id, publisher: 1, at_step, action }
    }

    #[test]
    fn requests_are_released_at_their_step_in_order() {
        let mut q = ControlQueue::default();
        q.push(req(1, 10, Action::Pause));
        q.push(req(2, 5, Action::Wind([1.0, 0.0, 0.0])));
        q.push(req(3, 5, Action::Resume));
        assert!(q.due(4).is_empty());
        assert_eq!(q.next_step(), Some(5));
        let d = q.due(7);
        assert_eq!(d.iter().map(|r| r.id).collect::<Vec<_>>(), vec![2, 3]);
        assert_eq!(q.due(10).len(), 1);
        assert!(q.is_empty());
    }

    #[test]
    fn past_requests_are_due_now_and_the_queue_is_bounded() {
        let mut q = ControlQueue::default();
        q.push(req(1, 0, Action::Pause));
        assert_eq!(q.due(100).len(), 1);
        for i in 0..MAX_PENDING as u64 {
            assert!(q.push(req(i, 1000, Action::Resume)));
        }
        assert!(!q.push(req(999, 1000, Action::Resume)));
    }

    #[test]
    fn out_of_range_values_are_refused_with_their_key() {
        let mut c = SimControl::default();
        c.command = SimCommand::SetPacing.code();
        c.pacing = Pacing::Realtime as u32;
        c.realtime_factor = 1e-300;
        assert!(check_limits(&c).unwrap_err().to_string().starts_with("realtime_factor = 1e-300 is outside [0.001, 1000]"));
        c.realtime_factor = 2.0;
        check_limits(&c).unwrap();
        c.pacing = Pacing::Lockstep as u32;
        c.realtime_factor = 1e-300; // not used by lockstep
        check_limits(&c).unwrap();

        let mut c = SimControl::default();
        c.command = SimCommand::SetWind.code();
        c.wind_ned = [1e300, 0.0, 0.0];
        assert!(check_limits(&c).unwrap_err().to_string().contains("|wind_ned| = 1e300"));
        c.wind_ned = [10.0, -5.0, 1.0];
        check_limits(&c).unwrap();

        let mut c = SimControl::default();
        c.command = SimCommand::Reset.code();
        check_limits(&c).unwrap();
        for (field, v) in [("airspeed", -1.0), ("airspeed", 1e6), ("altitude", 1e9), ("heading", 1e20), ("flight_path_angle", 3.0)] {
            let mut d = c;
            match field {
                "airspeed" => d.airspeed = v,
                "altitude" => d.altitude = v,
                "heading" => d.heading = v,
                _ => d.flight_path_angle = v,
            }
            assert!(check_limits(&d).unwrap_err().to_string().starts_with(field), "{field} {v}");
        }
        // A steep climb at speed is a climb rate no trim reaches.
        let mut d = c;
        d.airspeed = 250.0;
        d.flight_path_angle = 1.0;
        assert!(check_limits(&d).unwrap_err().to_string().contains("sin(flight_path_angle)"));
    }

    #[test]
    fn pause_single_step_resume() {
        let mut s = RunState::new(Pacing::Lockstep);
        assert!(s.may_step());
        s.apply(&Action::Pause);
        assert!(!s.may_step());
        s.apply(&Action::SingleStep(2));
        assert!(s.may_step());
        s.stepped();
        assert!(s.may_step());
        s.stepped();
        assert!(!s.may_step());
        s.apply(&Action::Resume);
        assert!(s.may_step());
        s.apply(&Action::SetPacing(Pacing::Free));
        assert_eq!(s.pacing, Pacing::Free);
        assert!(!s.apply(&Action::Wind([0.0; 3])));
    }
}
