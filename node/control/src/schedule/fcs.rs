//! The FCS scheduled on airspeed: one [`Fcs`] (one loop memory) whose design is the
//! interpolation of the designs at the grid points.

use std::time::Instant;

use vtol_dynamics::dynamics::Environment;
use vtol_dynamics::model::Aircraft;

use super::grid::{locate, ScheduleCost, TrimGrid};
use crate::error::ControlError;
use crate::fcs::design::Design;
use crate::fcs::loops::{AngleLoop, RateLoop, VelocityLoop};
use crate::fcs::{Fcs, FcsOptions, WrenchDemand};
use crate::pilot::PilotValues;
use crate::state::MeasuredState;

/// The FCS laws with their design scheduled on airspeed (module doc of
/// [`crate::schedule`]).
#[derive(Clone, Debug)]
pub struct ScheduledFcs {
    airspeeds: Vec<f64>,
    designs: Vec<Design>,
    fcs: Fcs,
    /// The (interval, t) the FCS's design was last interpolated at.
    at: Option<(usize, u64)>,
    cost: ScheduleCost,
}

fn lerp(a: f64, b: f64, t: f64) -> f64 {
    a + t * (b - a)
}

fn lerp_slice(out: &mut [f64], a: &[f64], b: &[f64], t: f64) {
    for ((o, x), y) in out.iter_mut().zip(a).zip(b) {
        *o = lerp(*x, *y, t);
    }
}

fn lerp_angle(out: &mut AngleLoop, a: &AngleLoop, b: &AngleLoop, t: f64) {
    lerp_slice(&mut out.k, &a.k, &b.k, t);
    out.stiffness = lerp(a.stiffness, b.stiffness, t);
    out.damping = lerp(a.damping, b.damping, t);
    out.tau_s = lerp(a.tau_s, b.tau_s, t);
    out.alpha = lerp(a.alpha, b.alpha, t);
    out.nu_max = lerp(a.nu_max, b.nu_max, t);
    out.rho = lerp(a.rho, b.rho, t);
}

fn lerp_rate(out: &mut RateLoop, a: &RateLoop, b: &RateLoop, t: f64) {
    lerp_slice(&mut out.k, &a.k, &b.k, t);
    out.damping = lerp(a.damping, b.damping, t);
    out.tau_s = lerp(a.tau_s, b.tau_s, t);
    out.alpha = lerp(a.alpha, b.alpha, t);
    out.nu_max = lerp(a.nu_max, b.nu_max, t);
    out.rho = lerp(a.rho, b.rho, t);
}

fn lerp_velocity(out: &mut VelocityLoop, a: &VelocityLoop, b: &VelocityLoop, t: f64) {
    lerp_slice(&mut out.k, &a.k, &b.k, t);
    out.tilt_max = lerp(a.tilt_max, b.tilt_max, t);
    out.rho = lerp(a.rho, b.rho, t);
}

/// Writes `(1 − t)·a + t·b` of every number of two designs (same aircraft and step) into
/// `out`: gains, lags, authorities, trim attitude, trim wrench, effectiveness. No heap
/// allocation.
pub fn interpolate_design(out: &mut Design, a: &Design, b: &Design, t: f64) {
    out.dt = lerp(a.dt, b.dt, t);
    out.trim_force = a.trim_force.lerp(b.trim_force, t);
    out.trim_moment = a.trim_moment.lerp(b.trim_moment, t);
    out.mass = lerp(a.mass, b.mass, t);
    lerp_slice(out.inertia.as_mut().as_mut_slice(), a.inertia.as_ref(), b.inertia.as_ref(), t);
    lerp_slice(&mut out.euler0, &a.euler0, &b.euler0, t);
    if out.effectiveness.shape() == a.effectiveness.shape() && a.effectiveness.shape() == b.effectiveness.shape() {
        lerp_slice(out.effectiveness.as_mut_slice(), a.effectiveness.as_slice(), b.effectiveness.as_slice(), t);
    }
    lerp_slice(&mut out.channel_tau_s, &a.channel_tau_s, &b.channel_tau_s, t);
    lerp_slice(&mut out.channel_authority, &a.channel_authority, &b.channel_authority, t);
    for i in 0..3 {
        lerp_angle(&mut out.attitude[i], &a.attitude[i], &b.attitude[i], t);
        lerp_rate(&mut out.rate[i], &a.rate[i], &b.rate[i], t);
    }
    lerp_angle(&mut out.height, &a.height, &b.height, t);
    lerp_velocity(&mut out.forward, &a.forward, &b.forward, t);
    lerp_velocity(&mut out.lateral, &a.lateral, &b.lateral, t);
    // The speed loop where both ends have one; else the end that has one (no Fx authority
    // at the other).
    match (a.speed.as_ref(), b.speed.as_ref()) {
        (Some(x), Some(y)) => match out.speed.as_mut() {
            Some(o) => lerp_rate(o, x, y, t),
            None => {
                let mut o = x.clone();
                lerp_rate(&mut o, x, y, t);
                out.speed = Some(o);
            }
        },
        (x, y) => out.speed = x.or(y).cloned(),
    }
    out.force_share = match (a.force_share, b.force_share) {
        (Some(x), Some(y)) => Some(lerp(x, y, t)),
        _ => None,
    };
}

impl ScheduledFcs {
    /// Designs the FCS loops at every trim point of `grid` (laws and scaling of `options`,
    /// step `dt`); a design that fails is refused with its airspeed named.
    pub fn new(ac: &Aircraft, grid: &TrimGrid, options: &FcsOptions, dt: f64) -> Result<ScheduledFcs, ControlError> {
        let t0 = Instant::now();
        let tilt_max = options.scaling.attitude_deg.to_radians();
        let mut designs = Vec::with_capacity(grid.points.len());
        let mut first: Option<Fcs> = None;
        for (v, p) in grid.airspeeds_m_s.iter().zip(&grid.points) {
            let at = |source| ControlError::ScheduleDesign { airspeed_m_s: *v, source: Box::new(source) };
            if first.is_none() {
                // The laws and scaling are checked once, by the FCS that will step.
                first = Some(Fcs::new(ac, &p.state, &p.effectors, options, dt).map_err(at)?);
            }
            let mut design = Design::new(ac, &p.state, &p.effectors, &Environment::default(), dt, tilt_max).map_err(at)?;
            design.force_share = grid.speed_force_share.get(designs.len()).copied();
            designs.push(design);
        }
        let Some(fcs) = first else {
            return Err(ControlError::Design { what: "schedule".into(), why: "no grid point".into() });
        };
        let cost = ScheduleCost { points: designs.len(), trim_s: grid.trim_s, design_s: t0.elapsed().as_secs_f64() };
        Ok(ScheduledFcs { airspeeds: grid.airspeeds_m_s.clone(), designs, fcs, at: None, cost })
    }

    /// What building it cost.
    pub fn cost(&self) -> ScheduleCost {
        self.cost
    }

    /// The FCS stepped (its design: the last interpolation).
    pub fn fcs(&self) -> &Fcs {
        &self.fcs
    }

    /// The design at grid point `i`.
    pub fn design_at(&self, i: usize) -> Option<&Design> {
        self.designs.get(i)
    }

    /// Interpolates the design at `airspeed_m_s` (m/s; the end points held outside the grid).
    pub fn schedule_at(&mut self, airspeed_m_s: f64) {
        let (i, t) = locate(&self.airspeeds, airspeed_m_s);
        if self.at == Some((i, t.to_bits())) {
            return;
        }
        self.at = Some((i, t.to_bits()));
        interpolate_design(self.fcs.design_mut(), &self.designs[i], &self.designs[i + 1], t);
    }

    /// One step at the measured `airspeed_m_s`: the design interpolated there, then
    /// [`Fcs::step`] with the loop memory of every previous step.
    pub fn step(&mut self, airspeed_m_s: f64, state: &MeasuredState, pilot: &PilotValues, dt: f64) -> WrenchDemand {
        self.schedule_at(airspeed_m_s);
        self.fcs.step(state, pilot, dt)
    }

    /// Steps in which a control increment hit its limit.
    pub fn saturated_steps(&self) -> u64 {
        self.fcs.saturated_steps
    }

    /// Engages `laws` in flight ([`Fcs::engage`]: one loop memory, so one transfer across
    /// the grid).
    pub fn engage(&mut self, laws: crate::laws::LawSelection) -> Result<Vec<crate::fcs::LawSwitch>, crate::fcs::ModeError> {
        self.fcs.engage(laws)
    }
}
