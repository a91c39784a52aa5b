//! The allocation scheduled on airspeed: allocators at the grid points, sharing their
//! allocation variables, and one working allocator interpolated between them.

use std::time::Instant;

use vtol_dynamics::dynamics::Environment;
use vtol_dynamics::model::Aircraft;

use super::corridor::HELD_WEIGHT;
use super::grid::{locate, ScheduleCost, TrimGrid};
use crate::allocation::{AllocationInfo, AllocationOptions, Allocator, EffectorState};
use crate::error::ControlError;

/// A rotor trimmed below this fraction of its speed range above its minimum at some grid
/// point is allocated in Ω at every point: near Ω = 0 the Ω² variable's inverse Ω = √v
/// amplifies every small change of v (a lift rotor trimmed at 0.1 rad/s at 40 m/s on the
/// Lift+Cruise jumped between 0 and 11 rad/s from one step to the next in Ω²).
pub const STOPPED_FRACTION: f64 = 0.1;

/// Control allocation scheduled on airspeed (module doc of [`crate::schedule`]).
#[derive(Clone, Debug)]
pub struct ScheduledAllocator {
    airspeeds: Vec<f64>,
    allocators: Vec<Allocator>,
    current: Allocator,
    at: Option<(usize, u64)>,
    cost: ScheduleCost,
}

impl ScheduledAllocator {
    /// Allocators at every trim point of `grid`. Each point first chooses its allocation
    /// variables as [`Allocator::new`] does; a rotor on which the points disagree, or that
    /// is nearly stopped at one of them ([`STOPPED_FRACTION`]), is then allocated in Ω at
    /// all of them (the variable valid at both ends: Ω² fails where the rotor stops in
    /// edgewise flow, allocator module doc).
    pub fn new(ac: &Aircraft, grid: &TrimGrid, options: &AllocationOptions) -> Result<ScheduledAllocator, ControlError> {
        let t0 = Instant::now();
        let env = Environment::default();
        let at = |v: f64| move |source| ControlError::ScheduleDesign { airspeed_m_s: v, source: Box::new(source) };
        // The options of each point: the scheduled weight factors on `[allocation]`'s, and
        // the corridor's held tilts left at their trim values (`HELD_WEIGHT`).
        let point_options: Vec<AllocationOptions> = (0..grid.points.len())
            .map(|k| {
                let mut o = options.clone();
                for (name, w) in &grid.effector_weights {
                    *o.effector_weight.entry(name.clone()).or_insert(1.0) *= w[k];
                }
                for &j in &grid.held_effectors {
                    *o.effector_weight.entry(ac.effectors[j].name.clone()).or_insert(1.0) *= HELD_WEIGHT;
                }
                o
            })
            .collect();
        let mut allocators = Vec::with_capacity(grid.points.len());
        for ((v, p), o) in grid.airspeeds_m_s.iter().zip(&grid.points).zip(&point_options) {
            allocators.push(Allocator::with_environment(ac, &p.state, &p.effectors, o, &env).map_err(at(*v))?);
        }
        let m = ac.n_effectors();
        let stopped = |j: usize| {
            let e = &ac.effectors[j];
            grid.points.iter().any(|p| p.effectors[j] - e.min < STOPPED_FRACTION * (e.max - e.min))
        };
        let common: Vec<bool> = (0..m).map(|j| allocators.iter().all(|a| a.variables()[j]) && !stopped(j)).collect();
        for (k, (v, p)) in grid.airspeeds_m_s.iter().zip(&grid.points).enumerate() {
            if allocators[k].variables() != common.as_slice() {
                allocators[k] = Allocator::with_variables(ac, &p.state, &p.effectors, &point_options[k], &env, &common).map_err(at(*v))?;
            }
        }
        let Some(current) = allocators.first().cloned() else {
            return Err(ControlError::Design { what: "schedule".into(), why: "no grid point".into() });
        };
        let cost = ScheduleCost { points: allocators.len(), trim_s: grid.trim_s, design_s: t0.elapsed().as_secs_f64() };
        Ok(ScheduledAllocator { airspeeds: grid.airspeeds_m_s.clone(), allocators, current, at: None, cost })
    }

    /// What building it cost.
    pub fn cost(&self) -> ScheduleCost {
        self.cost
    }

    /// The allocator at grid point `i`.
    pub fn allocator_at(&self, i: usize) -> Option<&Allocator> {
        self.allocators.get(i)
    }

    /// The working allocator (the last interpolation).
    pub fn current(&self) -> &Allocator {
        &self.current
    }

    /// Interpolates the allocator at `airspeed_m_s` (m/s; the end points held outside the grid).
    pub fn schedule_at(&mut self, airspeed_m_s: f64) {
        let (i, t) = locate(&self.airspeeds, airspeed_m_s);
        if self.at == Some((i, t.to_bits())) {
            return;
        }
        self.at = Some((i, t.to_bits()));
        self.current.interpolate(&self.allocators[i], &self.allocators[i + 1], t);
    }

    /// Axis priorities, as [`Allocator::set_axis_priority`].
    pub fn set_axis_priority(&mut self, priority: [f64; 6]) {
        self.current.set_axis_priority(priority);
    }

    /// Effector demands for a total body wrench demand at the measured `airspeed_m_s`
    /// (as [`Allocator::allocate`], the allocator interpolated there first).
    pub fn allocate(&mut self, airspeed_m_s: f64, force_body: [f64; 3], moment_body: [f64; 3], health: &[EffectorState]) -> &[f64] {
        self.schedule_at(airspeed_m_s);
        self.current.allocate(force_body, moment_body, health)
    }

    /// What the last allocation did.
    pub fn info(&self) -> &AllocationInfo {
        self.current.info()
    }
}
