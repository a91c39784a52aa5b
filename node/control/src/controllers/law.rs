//! The paper's controllers as the law of the FCS bridge in a session (`[fcs] controller` with
//! `[fcs] waypoints`): instead of the pilot laws, the FCS flies a waypoint file with one of
//! the controllers, scheduled over airspeed as in a bus-free flight ([`super::flight`],
//! [`super::schedule`]), the guidance law giving its reference ([`super::guidance`]).
//!
//! **What the FCS publishes: the wrench of the controller's command, re-allocated.** The
//! controllers command effectors; the FCS bridge publishes a `ControlDemand`, the total aero
//! and propulsive body wrench (gravity excluded, FRD, about the CG). Here it is the wrench
//! the aircraft model gives for the controller's effector command at the measured state
//! (`vtol_dynamics::dynamics::evaluate`, the same sum of element loads as the engine's),
//! and the allocation bridge re-allocates it. The alternative, publishing the command as
//! the effector demand and bypassing the allocation, was not taken: the session's data flow
//! (DESIGN.md, "Data flow") keeps one publisher of each topic whatever the law, and the
//! allocation's handling of failed and saturated effectors (it re-allocates around an
//! effector the actuators report failed) stays in the loop. What it costs: the effectors the
//! aircraft flies on are the allocation's distribution of that wrench, not the controller's
//! own, and the first-order agreement of the two wrenches is the allocation's accuracy. The
//! controllers act on the trajectory through the wrench alone (their state has no effector
//! positions), so they fly as designed as long as the allocation meets the wrench.
//!
//! The element states (rotor inflow) are not in the measured state of a session: the
//! controller is given those of its trim (δ = 0 on them).

use glam::DVec3;
use vtol_dynamics::dynamics::{evaluate, Diagnostics, Environment};
use vtol_dynamics::model::{ActuatorMode, Aircraft};
use vtol_dynamics::state::{RigidBody, RIGID_STATES};
use vtol_dynamics::trim::FlightCondition;

use super::guidance::{Guidance, GuidanceOptions};
use super::schedule::{ScheduleOptions, Scheduled};
use super::waypoints::WaypointPlan;
use super::{Controller, ControllerKind, Plant};
use crate::error::ControlError;
use crate::state::{MeasuredState, TrimReference};

/// A waypoint flight as an FCS law (see the module doc).
pub struct WaypointLaw {
    aircraft: Aircraft,
    env: Environment,
    controller: Scheduled,
    guidance: Guidance,
    x: Vec<f64>,
    xdot: Vec<f64>,
    u: Vec<f64>,
    diag: Diagnostics,
    time_s: f64,
}

/// The wrench a law demands: force and moment, body axes, about the CG.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LawWrench {
    /// Force, N.
    pub force_body: [f64; 3],
    /// Moment, N·m.
    pub moment_body: [f64; 3],
}

impl WaypointLaw {
    /// The `kind` controller for `plan`, designed about the level trim at the airspeed and
    /// altitude of the session's trim point `trim` (its start) and scheduled over airspeed;
    /// `dt_s` is the period it runs at (the session step).
    pub fn new(
        aircraft: &Aircraft,
        trim: &TrimReference,
        env: &Environment,
        plan: &WaypointPlan,
        kind: ControllerKind,
        dt_s: f64,
    ) -> Result<WaypointLaw, ControlError> {
        let ac = aircraft.with_actuator_mode(ActuatorMode::External);
        let altitude_m = -trim.position_ned[2];
        let fc = FlightCondition { altitude_m, ..FlightCondition::level(DVec3::from(trim.velocity_body).length()) };
        let plant = Plant::trimmed(&ac, &fc, env)?;
        let weights = plan.weights.clone().unwrap_or_default();
        let max_speed = plan.waypoints[1..].iter().map(|w| w.speed_m_s.unwrap_or(plan.speed_m_s)).fold(0.0, f64::max);
        let schedule = ScheduleOptions::default();
        let controller = Scheduled::new(kind, &plant, Some(&schedule), max_speed, altitude_m, env, &weights, dt_s)?;
        let heading = RigidBody::read(&trim.rigid_state()).euler()[2];
        let guidance = Guidance::new(plan, &GuidanceOptions::default(), heading);
        let mut x = plant.trim.state.clone();
        x[..RIGID_STATES].copy_from_slice(&trim.rigid_state());
        Ok(WaypointLaw {
            xdot: vec![0.0; x.len()],
            x,
            u: plant.trim.effectors.clone(),
            diag: Diagnostics::new(&ac),
            aircraft: ac,
            env: *env,
            controller,
            guidance,
            time_s: 0.0,
        })
    }

    /// One step at the measured state `m`, `dt` after the previous one: the guidance
    /// reference, the controller's command and the wrench it produces.
    pub fn step(&mut self, m: &MeasuredState, dt: f64) -> Result<LawWrench, ControlError> {
        let rigid = TrimReference {
            position_ned: m.position_ned,
            velocity_body: m.velocity_body,
            quaternion: m.quaternion,
            body_rates: m.body_rates,
            effectors: Vec::new(),
        }
        .rigid_state();
        self.x[..RIGID_STATES].copy_from_slice(&rigid);
        let reference = self.guidance.update(self.time_s, DVec3::from(m.position_ned), dt);
        self.controller.step(&self.x, &reference, dt, &mut self.u)?;
        self.time_s += dt;
        evaluate(&self.aircraft, &self.x, &self.u, &self.env, &mut self.xdot, &mut self.diag);
        Ok(LawWrench { force_body: self.diag.total.force.to_array(), moment_body: self.diag.total.moment.to_array() })
    }

    /// The controller's last effector command, SI.
    pub fn commands(&self) -> &[f64] {
        &self.u
    }

    /// Waypoints reached so far, of how many.
    pub fn reached(&self) -> (usize, usize) {
        (self.guidance.reached_s.iter().filter(|r| r.is_some()).count(), self.guidance.reached_s.len())
    }

    /// Switches between the schedule's designs so far.
    pub fn switches(&self) -> usize {
        self.controller.switches.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// At the start, on the trim state, the law demands the trim wrench: the lift that
    /// carries the weight, no moment to speak of; the waypoints start with the first reached.
    #[test]
    fn on_the_trim_the_law_demands_the_trim_wrench() {
        let plant = super::super::plant::example_plant("lift_cruise.toml", 0.0);
        let text = "name = \"hop\"\nspeed_m_s = 2.0\n[[waypoint]]\nposition_ned_m = [0.0, 0.0, -50.0]\ntolerance_m = 1.0\n\
                    [[waypoint]]\nposition_ned_m = [10.0, 0.0, -50.0]\ntolerance_m = 1.0\n";
        let plan = WaypointPlan::parse(text, "hop.toml").unwrap();
        let mut x = plant.trim.state.clone();
        x[2] = -50.0;
        let m = MeasuredState::from_state(&x);
        let trim = TrimReference {
            position_ned: m.position_ned,
            velocity_body: m.velocity_body,
            quaternion: m.quaternion,
            body_rates: m.body_rates,
            effectors: plant.trim.effectors.clone(),
        };
        let env = Environment::default();
        let mut law = WaypointLaw::new(&plant.aircraft, &trim, &env, &plan, ControllerKind::Lqr, 0.002).unwrap();
        let w = law.step(&m, 0.002).unwrap();
        let weight = plant.aircraft.mass_kg * env.gravity;
        assert!((w.force_body[2] + weight).abs() < 1e-3 * weight, "{w:?} against the weight {weight} N");
        assert!(w.force_body[0].abs() < 1e-2 * weight && w.moment_body.iter().all(|v| v.abs() < 1e-2 * weight), "{w:?}");
        assert_eq!(law.reached(), (1, 2));
        assert_eq!(law.commands().len(), plant.m());
    }
}
