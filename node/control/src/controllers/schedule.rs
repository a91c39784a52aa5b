//! Controllers scheduled along the trajectory (paper section 8: "at each point of the
//! trajectory, the linearized system is considered"): instead of one design about the
//! starting hover, a schedule of trims over airspeed is computed when the flight starts,
//! one controller designed about each, and the design in the loop follows the airspeed.
//!
//! - **The schedule.** Level trims at airspeeds 0, Δ, 2Δ, … up to the fastest speed the
//!   trajectory asks for ([`ScheduleOptions::spacing_m_s`], Δ = 5 m/s by default), at the
//!   altitude of the start (the design points above that speed are never needed). Each trim
//!   is the minimum-norm trim about the previous speed's effectors ([`TrimOptions::reference`]),
//!   a continuation of the trim family from the hover the flight starts in, the way a
//!   power-versus-speed sweep follows one branch. Without it the minimum-norm trim about the
//!   effectors' own references jumps, between 10 and 15 m/s on the Lift+Cruise, to a branch
//!   pitched up by 11–17° whose wing at 30 m/s sits at about 13° of incidence, near its stall:
//!   measured, the LQR designed there pitches up to brake, stalls and loses 40 m of height
//!   before it recovers. The dynamics do not depend on the heading (see the module doc of
//!   [`super`]: the deviation is taken in the trim frame turned to the reference heading), so
//!   airspeed is the only scheduling variable. A trajectory no faster than Δ keeps the single
//!   hover design, exactly as without a schedule.
//! - **The switch.** A new design takes over when the measured airspeed (relative to the air
//!   mass) lies more than 0.75·Δ from the active design's airspeed: the design nearest to the
//!   airspeed then. The band beyond the midpoint (Δ/4 on each side) is a hysteresis, so an
//!   airspeed hovering between two design points does not switch back and forth.
//! - **Bumpless transfer by blending the commands.** During [`ScheduleOptions::blend_s`]
//!   after a switch both designs run, and the command is u = (1 − s)·u_old + s·u_new with
//!   s = 3τ² − 2τ³, τ = t/T (a smoothstep: no jump in s nor in its rate at either end),
//!   held (whenever the schedule has more than one design) within the effector ranges and
//!   within one step of each effector's rate of the previous command (for an effector with
//!   no rate limit, the initial rate of its first-order actuator after a full-range step,
//!   (max − min)/τ, as in the MPC's rate bound). Blending the commands, rather than
//!   interpolating gains and trim effectors, is what works for every controller here: an
//!   LQR or LMI gain could be interpolated, but the MPC's QP and the JPI's pseudo-inverse
//!   are not linear in any gain, and a trim family may change branch between two design
//!   points, where interpolated trim effectors are no trim. Blending over a fixed time is the
//!   classic bumpless transfer between two controllers (Åström & Hägglund, *Advanced PID
//!   Control*, ISA 2006; on frozen-point designs and their scheduling, Rugh & Shamma,
//!   "Research on gain scheduling", Automatica 36, 2000).
//!
//! The incoming controller starts afresh (its own previous command at its trim, its integral
//! action at zero): its command is weighted in gradually, so its start-up transient is too.

use vtol_dynamics::dynamics::Environment;
use vtol_dynamics::state::RigidBody;
use vtol_dynamics::trim::{trim, FlightCondition, TrimOptions};

use super::lqr::Weights;
use super::plant::{Certificate, Controller, Limits, Plant, QpStats, Reference};
use super::ControllerKind;
use crate::error::ControlError;

/// The schedule's settings.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ScheduleOptions {
    /// Spacing Δ of the design airspeeds, m/s.
    pub spacing_m_s: f64,
    /// Time over which the commands of two designs are blended after a switch, s.
    pub blend_s: f64,
}

impl Default for ScheduleOptions {
    fn default() -> Self {
        ScheduleOptions { spacing_m_s: 5.0, blend_s: 2.0 }
    }
}

impl ScheduleOptions {
    /// The fraction of Δ by which the airspeed must leave the active design point for
    /// another design to take over (0.5 plus the hysteresis band).
    pub const SWITCH_FRACTION: f64 = 0.75;

    /// The design airspeeds for a trajectory no faster than `max_speed_m_s`: 0, Δ, 2Δ, …
    /// up to the fastest speed (to 1 % of Δ).
    pub fn airspeeds(&self, max_speed_m_s: f64) -> Vec<f64> {
        let n = (max_speed_m_s / self.spacing_m_s + 0.01).floor().max(0.0) as usize;
        (0..=n).map(|k| k as f64 * self.spacing_m_s).collect()
    }
}

/// A switch between two designs.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct DesignSwitch {
    /// Time of the switch, s (the blend runs from here for [`ScheduleOptions::blend_s`]).
    pub at_s: f64,
    /// Measured airspeed, m/s.
    pub airspeed_m_s: f64,
    /// The outgoing design's airspeed, m/s.
    pub from_m_s: f64,
    /// The incoming design's airspeed, m/s.
    pub to_m_s: f64,
}

struct Design {
    airspeed_m_s: f64,
    controller: Box<dyn Controller>,
}

struct Blend {
    from: usize,
    elapsed_s: f64,
    u_from: Vec<f64>,
}

/// The controllers of a schedule, switched by airspeed with blended commands (see the
/// module doc). With one design it is that design's controller, unchanged.
pub struct Scheduled {
    designs: Vec<Design>,
    active: usize,
    blend: Option<Blend>,
    options: ScheduleOptions,
    limits: Limits,
    /// Largest command change per second for each effector (its rate limit, or (max − min)/τ).
    command_rate: Vec<f64>,
    wind_ned: glam::DVec3,
    previous: Vec<f64>,
    time_s: f64,
    /// Every switch so far.
    pub switches: Vec<DesignSwitch>,
}

/// Largest command change per second of each effector: its rate limit, or for a first-order
/// actuator without one its initial rate after a full-range step, (max − min)/τ.
pub fn command_rates(limits: &Limits) -> Vec<f64> {
    (0..limits.min.len())
        .map(|j| {
            if limits.rate[j].is_finite() {
                limits.rate[j]
            } else {
                (limits.max[j] - limits.min[j]) / limits.time_constant_s[j].max(1e-6)
            }
        })
        .collect()
}

impl Scheduled {
    /// One `kind` controller about `start` (the trim the flight starts from) and, with a
    /// schedule, one about each further level trim of [`ScheduleOptions::airspeeds`] of
    /// `aircraft` in `env` at `altitude_m`, up to `max_speed_m_s`.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        kind: ControllerKind,
        start: &Plant,
        schedule: Option<&ScheduleOptions>,
        max_speed_m_s: f64,
        altitude_m: f64,
        env: &Environment,
        weights: &Weights,
        period_s: f64,
    ) -> Result<Scheduled, ControlError> {
        let options = schedule.cloned().unwrap_or_default();
        if !(options.spacing_m_s > 0.0 && options.spacing_m_s.is_finite() && options.blend_s >= 0.0 && options.blend_s.is_finite()) {
            return Err(ControlError::Design {
                what: "controller schedule".into(),
                why: format!("spacing {} m/s must be positive and blend {} s at least 0", options.spacing_m_s, options.blend_s),
            });
        }
        let mut designs = vec![Design { airspeed_m_s: 0.0, controller: kind.build(start, weights, period_s)? }];
        if schedule.is_some() {
            let mut reference = start.trim.effectors.clone();
            for v in options.airspeeds(max_speed_m_s).into_iter().skip(1) {
                let fail = |source| ControlError::Schedule { airspeed_m_s: v, source: Box::new(source) };
                let fc = FlightCondition { altitude_m, ..FlightCondition::level(v) };
                // Continuation along the trim family: the min-norm trim about the previous one.
                let trim_options = TrimOptions { reference: Some(reference.clone()), ..TrimOptions::default() };
                let t = trim(&start.aircraft, &fc, env, &trim_options)
                    .map_err(|source| fail(ControlError::Trim { what: "schedule trim", source }))?;
                reference.clone_from(&t.effectors);
                let plant = Plant::at(&start.aircraft, t, env).map_err(fail)?;
                let controller = kind
                    .build(&plant, weights, period_s)
                    .map_err(|source| ControlError::Schedule { airspeed_m_s: v, source: Box::new(source) })?;
                designs.push(Design { airspeed_m_s: v, controller });
            }
        }
        let limits = start.limits.clone();
        Ok(Scheduled {
            designs,
            active: 0,
            blend: None,
            options,
            command_rate: command_rates(&limits),
            limits,
            wind_ned: env.wind_ned,
            previous: start.trim.effectors.clone(),
            time_s: 0.0,
            switches: Vec::new(),
        })
    }

    /// The design airspeeds, m/s.
    pub fn airspeeds(&self) -> Vec<f64> {
        self.designs.iter().map(|d| d.airspeed_m_s).collect()
    }

    /// The airspeed of the design in the loop (the incoming one during a blend), m/s.
    pub fn active_airspeed_m_s(&self) -> f64 {
        self.designs[self.active].airspeed_m_s
    }

    /// Whether a blend between two designs is under way.
    pub fn blending(&self) -> bool {
        self.blend.is_some()
    }

    /// The design nearest to `airspeed` if it lies beyond the switching distance of the
    /// active one.
    fn wanted(&self, airspeed: f64) -> Option<usize> {
        let here = self.designs[self.active].airspeed_m_s;
        if (airspeed - here).abs() <= ScheduleOptions::SWITCH_FRACTION * self.options.spacing_m_s {
            return None;
        }
        let nearest = (0..self.designs.len())
            .min_by(|&a, &b| (self.designs[a].airspeed_m_s - airspeed).abs().total_cmp(&(self.designs[b].airspeed_m_s - airspeed).abs()))?;
        (nearest != self.active).then_some(nearest)
    }
}

/// s = 3τ² − 2τ³ on [0, 1].
fn smoothstep(tau: f64) -> f64 {
    let t = tau.clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

impl Controller for Scheduled {
    fn name(&self) -> &'static str {
        self.designs[0].controller.name()
    }

    fn step(&mut self, x: &[f64], r: &Reference, dt: f64, u: &mut [f64]) -> Result<(), ControlError> {
        self.time_s += dt;
        if self.blend.is_none() && self.designs.len() > 1 {
            let rb = RigidBody::read(x);
            let airspeed = (rb.velocity_body - rb.attitude.inverse() * self.wind_ned).length();
            if let Some(next) = self.wanted(airspeed) {
                self.switches.push(DesignSwitch {
                    at_s: self.time_s - dt,
                    airspeed_m_s: airspeed,
                    from_m_s: self.designs[self.active].airspeed_m_s,
                    to_m_s: self.designs[next].airspeed_m_s,
                });
                self.blend = Some(Blend { from: self.active, elapsed_s: 0.0, u_from: vec![0.0; u.len()] });
                self.active = next;
            }
        }
        self.designs[self.active].controller.step(x, r, dt, u)?;
        if self.designs.len() == 1 {
            return Ok(());
        }
        if let Some(blend) = self.blend.as_mut() {
            self.designs[blend.from].controller.step(x, r, dt, &mut blend.u_from)?;
            blend.elapsed_s += dt;
            let s = if self.options.blend_s > 0.0 { smoothstep(blend.elapsed_s / self.options.blend_s) } else { 1.0 };
            for (v, from) in u.iter_mut().zip(&blend.u_from) {
                *v = (1.0 - s) * from + s * *v;
            }
            if blend.elapsed_s >= self.options.blend_s - 1e-9 {
                self.blend = None;
            }
        }
        // Within the ranges and one step of each effector's rate of the previous command,
        // during the blend and after it (a blend held back by a rate catches up at that rate).
        for (j, v) in u.iter_mut().enumerate() {
            let step = self.command_rate[j] * dt;
            *v = v.clamp(self.previous[j] - step, self.previous[j] + step).clamp(self.limits.min[j], self.limits.max[j]);
        }
        self.previous.copy_from_slice(u);
        Ok(())
    }

    fn qp_stats(&self) -> Option<QpStats> {
        let all: Vec<QpStats> = self.designs.iter().filter_map(|d| d.controller.qp_stats()).collect();
        all.into_iter().reduce(|a, b| QpStats {
            solves: a.solves + b.solves,
            iterations: a.iterations + b.iterations,
            max_iterations: a.max_iterations.max(b.max_iterations),
            max_bound_violation: a.max_bound_violation.max(b.max_bound_violation),
        })
    }

    fn certificate(&self) -> Option<Certificate> {
        self.designs[self.active].controller.certificate()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn design_airspeeds_cover_the_trajectory() {
        let o = ScheduleOptions::default();
        assert_eq!(o.airspeeds(3.0), vec![0.0]);
        assert_eq!(o.airspeeds(4.99), vec![0.0, 5.0]);
        assert_eq!(o.airspeeds(7.0), vec![0.0, 5.0]);
        assert_eq!(o.airspeeds(30.0), vec![0.0, 5.0, 10.0, 15.0, 20.0, 25.0, 30.0]);
        assert_eq!(o.airspeeds(0.0), vec![0.0]);
        assert!((smoothstep(0.5) - 0.5).abs() < 1e-15 && smoothstep(-1.0) == 0.0 && smoothstep(2.0) == 1.0);
    }
}
