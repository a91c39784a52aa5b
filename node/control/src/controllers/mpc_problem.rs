//! The MPC's settings and the data of its QP that do not change between steps, shared by
//! the condensed active-set solver ([`super::mpc_condensed`]) and the sparse clarabel
//! reference ([`super::mpc_clarabel`]); the controller itself is [`super::mpc`].

use nalgebra::DMatrix;

use super::lqr::Weights;
use super::plant::Plant;
use crate::error::ControlError;
use crate::fcs::lqr::{dare, zoh};

/// The QP solver of the MPC.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum QpSolver {
    /// The condensed QP on the dual active-set method, warm-started (see the module doc).
    #[default]
    DualActiveSet,
    /// Clarabel's interior-point method on the sparse QP (the reference).
    Clarabel,
}

/// MPC settings.
#[derive(Clone, Debug, PartialEq)]
pub struct MpcOptions {
    /// Horizon, steps.
    pub horizon: usize,
    /// Control period h (the prediction step), s.
    pub period_s: f64,
    /// The QP solver.
    pub solver: QpSolver,
    /// Where the active-set solver starts (no effect on clarabel, whose interior-point
    /// iterates cannot start from a previous solution).
    pub warm_start: WarmStart,
}

/// The active-set solver's start at each step.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum WarmStart {
    /// From the unconstrained minimiser.
    None,
    /// From the previous step's working set, its factorisation reused.
    #[default]
    Previous,
    /// From the previous step's working set shifted by one stage (as the receding horizon
    /// shifts the moves), factorised anew.
    Shifted,
}

impl Default for MpcOptions {
    fn default() -> Self {
        MpcOptions { horizon: 20, period_s: 0.02, solver: QpSolver::default(), warm_start: WarmStart::default() }
    }
}

/// The data of the QP that do not change between steps, which both solvers are built from.
#[derive(Clone, Debug)]
pub(crate) struct MpcProblem {
    /// Horizon N.
    pub(crate) horizon: usize,
    /// Φ, Γ: the zero-order-hold model over h.
    pub(crate) phi: DMatrix<f64>,
    pub(crate) gamma: DMatrix<f64>,
    /// Stage weights and the terminal weight P_f.
    pub(crate) q: DMatrix<f64>,
    pub(crate) r: DMatrix<f64>,
    pub(crate) pf: DMatrix<f64>,
    /// δu ranges: u_min − u₀ ≤ δu ≤ u_max − u₀.
    pub(crate) du_min: Vec<f64>,
    pub(crate) du_max: Vec<f64>,
    /// ρ·h per effector.
    pub(crate) rate_step: Vec<f64>,
    /// The effectors' half ranges (the scale of each input).
    pub(crate) half: Vec<f64>,
}

impl MpcProblem {
    pub(crate) fn new(plant: &Plant, weights: &Weights, options: &MpcOptions) -> Result<MpcProblem, ControlError> {
        let (nh, h) = (options.horizon, options.period_s);
        if nh == 0 || !(h > 0.0 && h.is_finite()) {
            return Err(ControlError::Design { what: "mpc".into(), why: format!("horizon {nh} and period {h} s must be positive") });
        }
        let (phi, gamma) = zoh(&plant.linear.a, &plant.linear.b, h);
        let (q, r) = (weights.q(plant), weights.r(plant));
        let pf = dare(&phi, &gamma, &q, &r).map_err(|why| ControlError::Design { what: "mpc terminal cost".into(), why })?;
        let (u0, l) = (&plant.trim.effectors, &plant.limits);
        let rate_step = (0..plant.m())
            .map(|j| {
                let rho = if l.rate[j].is_finite() { l.rate[j] } else { (l.max[j] - l.min[j]) / l.time_constant_s[j].max(1e-6) };
                rho * h
            })
            .collect();
        Ok(MpcProblem {
            horizon: nh,
            phi,
            gamma,
            q,
            r,
            pf,
            du_min: l.min.iter().zip(u0).map(|(a, b)| a - b).collect(),
            du_max: l.max.iter().zip(u0).map(|(a, b)| a - b).collect(),
            rate_step,
            half: l.half_range(),
        })
    }

    /// States n.
    pub(crate) fn n(&self) -> usize {
        self.phi.nrows()
    }

    /// Inputs m.
    pub(crate) fn m(&self) -> usize {
        self.gamma.ncols()
    }
}

/// Why a step's QP was not solved, before the step's time is known.
pub(crate) enum StepError {
    /// Clarabel's data update refused.
    Update(clarabel::solver::DataUpdateError),
    /// Clarabel did not converge.
    Clarabel(clarabel::solver::SolverStatus),
    /// The active-set solver failed.
    ActiveSet(super::dual_active_set::QpError),
}

impl StepError {
    pub(crate) fn at(self, time_s: f64) -> ControlError {
        match self {
            StepError::Update(source) => ControlError::QpUpdate { source },
            StepError::Clarabel(status) => ControlError::QpNotSolved { time_s, status },
            StepError::ActiveSet(source) => ControlError::QpFailed { time_s, source },
        }
    }
}
