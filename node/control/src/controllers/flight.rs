//! A controlled waypoint flight (paper section 8, Figure 20): the engine with its actuators
//! inside (first-order lags, ranges, rate limits), one of the controllers in the loop at its
//! period, the guidance law giving the reference, and optionally an effector failure at a
//! time. The controller is designed about the hover trim at the start and, by default,
//! re-designed along the trajectory about a schedule of level trims over airspeed
//! ([`super::schedule`]; the paper re-linearises along the trajectory): a trajectory no
//! faster than the schedule's spacing keeps the single hover design.

use glam::DVec3;
use vtol_dynamics::dynamics::Environment;
use vtol_dynamics::model::{ActuatorMode, Aircraft};
use vtol_dynamics::simulation::{EffectorHealth, Simulation, SimulationError};
use vtol_dynamics::state::{RigidBody, ACTUATORS, RIGID_STATES};
use vtol_dynamics::trim::FlightCondition;

use super::guidance::{Guidance, GuidanceOptions};
use super::lmi::Certificate;
use super::lqr::Weights;
use super::mpc::QpStats;
use super::schedule::{DesignSwitch, ScheduleOptions, Scheduled};
use super::waypoints::WaypointPlan;
use super::{Controller, ControllerKind, Plant, Reference};
use crate::error::ControlError;

/// An effector failure during the flight.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct FailureEvent {
    /// Effector name.
    pub effector: String,
    /// Time, s.
    pub at_s: f64,
    /// Failed (a rotor stops) or stuck.
    #[serde(skip)]
    pub health: EffectorHealth,
}

/// The flight's settings.
#[derive(Clone, Debug, PartialEq)]
pub struct FlightOptions {
    /// The controller.
    pub controller: ControllerKind,
    /// Engine step, s.
    pub dt_s: f64,
    /// Controller period, s (a whole number of engine steps).
    pub period_s: f64,
    /// Longest flight, s (None: twice the legs at their speeds, plus 30 s).
    pub max_time_s: Option<f64>,
    /// LQR, MPC and LMI weights (a waypoint file's `[weights]` replaces them).
    pub weights: Weights,
    /// The guidance law.
    pub guidance: GuidanceOptions,
    /// An effector failure.
    pub failure: Option<FailureEvent>,
    /// The schedule of designs over airspeed (None: one design, about the starting hover).
    pub schedule: Option<ScheduleOptions>,
}

impl FlightOptions {
    /// The defaults for `controller`: 4 ms engine step, 20 ms controller period, the
    /// default schedule.
    pub fn new(controller: ControllerKind) -> FlightOptions {
        FlightOptions {
            controller,
            dt_s: 0.004,
            period_s: 0.02,
            max_time_s: None,
            weights: Weights::default(),
            guidance: GuidanceOptions::default(),
            failure: None,
            schedule: Some(ScheduleOptions::default()),
        }
    }
}

impl FlightOptions {
    /// With the default schedule (`true`) or the single design about the starting hover.
    pub fn scheduled(self, schedule: bool) -> FlightOptions {
        FlightOptions { schedule: schedule.then(ScheduleOptions::default), ..self }
    }
}

/// One controller step of the flight.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct FlightSample {
    /// Time, s.
    pub t_s: f64,
    /// Position, NED, m.
    pub position_ned: [f64; 3],
    /// Velocity, NED, m/s.
    pub velocity_ned: [f64; 3],
    /// Roll, pitch, yaw, rad.
    pub euler_rad: [f64; 3],
    /// The guidance reference.
    pub reference: Reference,
    /// The controller's commands, SI.
    pub commands: Vec<f64>,
    /// The achieved effector values, SI.
    pub effectors: Vec<f64>,
}

/// One waypoint's outcome.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct WaypointOutcome {
    /// Time reached, s (None: never).
    pub reached_at_s: Option<f64>,
    /// Closest approach, m.
    pub closest_m: f64,
    /// Its tolerance, m.
    pub tolerance_m: f64,
}

/// What a flight did.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct FlightReport {
    /// Controller name.
    pub controller: &'static str,
    /// Trajectory name.
    pub trajectory: String,
    /// Whether every waypoint was reached within its tolerance, in order.
    pub completed: bool,
    /// Flight time, s.
    pub end_time_s: f64,
    /// Per waypoint.
    pub waypoints: Vec<WaypointOutcome>,
    /// Controller steps whose commands lay outside an effector's range (must be 0).
    pub steps_outside_limits: u64,
    /// Controller steps.
    pub controller_steps: u64,
    /// The MPC's QP statistics.
    pub qp: Option<QpStats>,
    /// The LMI certificate.
    pub lmi_certificate: Option<Certificate>,
    /// The failure applied.
    pub failure: Option<FailureEvent>,
    /// The design airspeeds of the schedule, m/s (one, 0, without a schedule).
    pub design_airspeeds_m_s: Vec<f64>,
    /// The switches between designs.
    pub switches: Vec<DesignSwitch>,
    /// Effector names.
    pub effector_names: Vec<String>,
    /// Every controller step (the CSV history).
    #[serde(skip)]
    pub samples: Vec<FlightSample>,
}

fn engine(what: &'static str) -> impl Fn(SimulationError) -> ControlError {
    move |source| ControlError::Engine { what, source: Box::new(source) }
}

/// Flies `plan` with `aircraft` (any actuator mode) in `env` (see the module doc).
pub fn fly(aircraft: &Aircraft, env: &Environment, plan: &WaypointPlan, options: &FlightOptions) -> Result<FlightReport, ControlError> {
    let ratio = options.period_s / options.dt_s;
    let every = ratio.round() as u64;
    if every == 0 || (ratio - every as f64).abs() > 1e-9 {
        return Err(ControlError::Design {
            what: "flight".into(),
            why: format!("controller period {} s is not a whole number of steps of {} s", options.period_s, options.dt_s),
        });
    }
    let start = DVec3::from(plan.waypoints[0].position_ned_m);
    let fc = FlightCondition { altitude_m: -start.z, ..FlightCondition::level(0.0) };
    let plant = Plant::trimmed(aircraft, &fc, env)?;
    let weights = plan.weights.as_ref().unwrap_or(&options.weights);
    let max_speed = plan.waypoints[1..].iter().map(|w| w.speed_m_s.unwrap_or(plan.speed_m_s)).fold(0.0, f64::max);
    let mut controller =
        Scheduled::new(options.controller, &plant, options.schedule.as_ref(), max_speed, fc.altitude_m, env, weights, options.period_s)?;
    let internal = aircraft.with_actuator_mode(ActuatorMode::Internal);
    let (m, n_el) = (internal.n_effectors(), internal.n_element_states);
    let mut sim = Simulation::new(internal, options.dt_s).map_err(engine("flight engine"))?;
    sim.set_environment(*env).map_err(engine("flight environment"))?;
    // The trim at the first waypoint, actuators at the trimmed values.
    let mut x = vec![0.0; sim.aircraft().n_states()];
    let mut rb = RigidBody::read(&plant.trim.state);
    rb.position_ned = start;
    rb.write(&mut x);
    x[ACTUATORS..ACTUATORS + m].copy_from_slice(&plant.trim.effectors);
    x[ACTUATORS + m..].copy_from_slice(&plant.trim.state[RIGID_STATES..RIGID_STATES + n_el]);
    sim.set_state(&x, &plant.trim.effectors).map_err(engine("flight start"))?;
    let heading = rb.euler()[2];
    let mut guidance = Guidance::new(plan, &options.guidance, heading);
    let legs: f64 = plan
        .waypoints
        .windows(2)
        .map(|w| (DVec3::from(w[1].position_ned_m) - DVec3::from(w[0].position_ned_m)).length() / w[1].speed_m_s.unwrap_or(plan.speed_m_s))
        .sum();
    let max_time = options.max_time_s.unwrap_or(2.0 * legs + 30.0);
    let mut measured = vec![0.0; plant.aircraft.n_states()];
    let mut u = plant.trim.effectors.clone();
    let (mut samples, mut outside, mut steps) = (Vec::new(), 0u64, 0u64);
    let mut failed = false;
    while sim.time_s() < max_time && !guidance.done() {
        let t = sim.time_s();
        if let Some(f) = options.failure.as_ref().filter(|f| !failed && t >= f.at_s) {
            sim.fail_effector(f.effector.as_str(), f.health, None).map_err(engine("flight failure"))?;
            failed = true;
        }
        let state = sim.state();
        measured[..RIGID_STATES].copy_from_slice(&state[..RIGID_STATES]);
        measured[RIGID_STATES..].copy_from_slice(&state[ACTUATORS + m..ACTUATORS + m + n_el]);
        let body = RigidBody::read(state);
        let reference = guidance.update(t, body.position_ned, options.period_s);
        controller.step(&measured, &reference, options.period_s, &mut u)?;
        steps += 1;
        if !plant.limits.contains(&u, 0.0) {
            outside += 1;
        }
        samples.push(FlightSample {
            t_s: t,
            position_ned: body.position_ned.to_array(),
            velocity_ned: body.velocity_ned().to_array(),
            euler_rad: body.euler(),
            reference,
            commands: u.clone(),
            effectors: sim.effector_states().to_vec(),
        });
        sim.set_commands(&u).map_err(engine("flight commands"))?;
        sim.step_n(every).map_err(engine("flight step"))?;
    }
    let waypoints = plan
        .waypoints
        .iter()
        .enumerate()
        .map(|(i, w)| WaypointOutcome { reached_at_s: guidance.reached_s[i], closest_m: guidance.closest_m[i], tolerance_m: w.tolerance_m })
        .collect();
    Ok(FlightReport {
        controller: controller.name(),
        trajectory: plan.name.clone(),
        completed: guidance.done(),
        end_time_s: sim.time_s(),
        waypoints,
        steps_outside_limits: outside,
        controller_steps: steps,
        qp: controller.qp_stats(),
        lmi_certificate: controller.certificate(),
        failure: options.failure.clone(),
        design_airspeeds_m_s: controller.airspeeds(),
        switches: controller.switches.clone(),
        effector_names: plant.aircraft.effectors.iter().map(|e| e.name.clone()).collect(),
        samples,
    })
}

impl FlightReport {
    /// The history as CSV: time, position, velocity, attitude, reference, then each
    /// effector's command and achieved value (SI).
    pub fn to_csv(&self) -> String {
        let mut out = String::from(
            "t_s,x_n_m,y_e_m,z_d_m,v_n_m_s,v_e_m_s,v_d_m_s,roll_rad,pitch_rad,yaw_rad,ref_x_n_m,ref_y_e_m,ref_z_d_m,ref_heading_rad",
        );
        for name in &self.effector_names {
            out.push_str(&format!(",cmd_{name}"));
        }
        for name in &self.effector_names {
            out.push_str(&format!(",{name}"));
        }
        out.push('\n');
        for s in &self.samples {
            let r = &s.reference;
            let fixed = [s.t_s]
                .iter()
                .chain(&s.position_ned)
                .chain(&s.velocity_ned)
                .chain(&s.euler_rad)
                .chain(&r.position_ned)
                .chain(std::iter::once(&r.heading_rad))
                .chain(&s.commands)
                .chain(&s.effectors)
                .map(|v| format!("{v}"))
                .collect::<Vec<_>>();
            out.push_str(&fixed.join(","));
            out.push('\n');
        }
        out
    }
}
