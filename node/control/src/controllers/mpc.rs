//! The paper's MPC option (section 8): "a prediction of the system's future behavior over a
//! given time horizon and the model equations as well as the possible control actions ...
//! recalculated at each time step with the new state (receding horizon)". Here on the linear
//! model of the trim (eq. 2) held over the control period h (zero-order hold, Φ, Γ), one QP
//! per step:
//!
//!   min Σₖ₌₀ᴺ⁻¹ (δxₖᵀQδxₖ + δuₖᵀRδuₖ) + δx_NᵀP_f δx_N
//!   s.t. δxₖ₊₁ = Φδxₖ + Γδuₖ,  u_min ≤ u₀ + δuₖ ≤ u_max,  |δuₖ − δuₖ₋₁| ≤ ρ·h,
//!
//! δx₀ the measured deviation (its position shifted by the integral action the state
//! feedbacks share, kᵢ·∫δp dt), δu₋₁ the previous command. Q, R are the LQR's
//! ([`super::lqr::Weights`]); P_f is the discrete Riccati solution (SDA,
//! [`crate::fcs::lqr::dare`]), so that without active constraints the MPC is the discrete LQR
//! (the terminal cost of Mayne, Rawlings, Rao & Scokaert, "Constrained model predictive
//! control: stability and optimality", Automatica 36, 2000). ρ is the effector's rate limit,
//! or for a first-order actuator without one its initial rate after a full-range step,
//! (u_max − u_min)/τ. The QP stays feasible: holding the previous command meets every bound.
//!
//! Two solvers of the same QP ([`QpSolver`]):
//! - the default, the condensed QP (module `mpc_condensed`): the states eliminated (the condensed QP of
//!   Maciejowski, *Predictive Control with Constraints*, 2002, §3.1–3.2: N·m variables,
//!   Hessian and state-to-gradient map fixed at design), solved by a warm-started dual
//!   active-set method ([`super::dual_active_set`], Goldfarb & Idnani 1983) that finds the
//!   exact optimum of the QP, not an approximation to a tolerance;
//! - the reference (module `mpc_clarabel`): clarabel's interior-point method on the sparse
//!   form (states kept as variables), kept to check the first against.
//!
//! The active-set solver starts, by default, from the previous step's working set with its
//! factorisation as it is ([`WarmStart::Previous`]): between two steps only δx₀ and the
//! previous command change, and the optimum's working set changes little, so a step costs
//! the few working-set changes it needs (BENCHMARKS.md: about 10 µs with nothing active,
//! 0.1–0.2 ms while some 150 constraints release). The shifted set, the receding-horizon
//! guess, has to be factorised anew and measured slower.
//!
//! Either way a step whose QP is not solved ends the flight with a typed error, and the
//! first move, held within the limits ([`super::Limits::apply`]), is the command.

use nalgebra::DVector;

use super::lqr::Weights;
use super::mpc_clarabel::SparseQp;
use super::mpc_condensed::CondensedQp;
use super::mpc_problem::MpcProblem;
pub use super::mpc_problem::{MpcOptions, QpSolver, WarmStart};
pub use super::plant::QpStats;
use super::plant::{Controller, Plant, PositionIntegral, Reference};
use crate::error::ControlError;

enum Backend {
    Condensed(Box<CondensedQp>),
    Sparse(Box<SparseQp>),
}

/// The MPC controller (see the module doc).
pub struct Mpc {
    plant: Plant,
    options: MpcOptions,
    backend: Backend,
    dx: DVector<f64>,
    previous: Vec<f64>,
    previous_dev: Vec<f64>,
    first_move: Vec<f64>,
    time_s: f64,
    integral: PositionIntegral,
    /// The QP statistics.
    pub stats: QpStats,
}

impl Mpc {
    /// Sets up the QP about `plant`.
    pub fn new(plant: &Plant, weights: &Weights, options: &MpcOptions) -> Result<Mpc, ControlError> {
        let problem = MpcProblem::new(plant, weights, options)?;
        let backend = match options.solver {
            QpSolver::DualActiveSet => Backend::Condensed(Box::new(CondensedQp::new(&problem)?)),
            QpSolver::Clarabel => Backend::Sparse(Box::new(SparseQp::new(&problem)?)),
        };
        let m = plant.m();
        Ok(Mpc {
            options: options.clone(),
            backend,
            dx: DVector::zeros(plant.n()),
            previous: plant.trim.effectors.clone(),
            previous_dev: vec![0.0; m],
            first_move: vec![0.0; m],
            time_s: 0.0,
            integral: PositionIntegral::default(),
            stats: QpStats::default(),
            plant: plant.clone(),
        })
    }

    /// The horizon, period and solver.
    pub fn options(&self) -> &MpcOptions {
        &self.options
    }

    /// Constraints active at the last solve's optimum (the active-set solver's working set;
    /// `None` for clarabel).
    pub fn active_constraints(&self) -> Option<usize> {
        match &self.backend {
            Backend::Condensed(c) => Some(c.active()),
            Backend::Sparse(_) => None,
        }
    }
}

impl Controller for Mpc {
    fn name(&self) -> &'static str {
        "mpc"
    }

    fn qp_stats(&self) -> Option<QpStats> {
        Some(self.stats)
    }

    fn step(&mut self, x: &[f64], r: &Reference, dt: f64, u: &mut [f64]) -> Result<(), ControlError> {
        self.plant.deviation(x, r, self.dx.as_mut_slice());
        self.integral.apply(self.dx.as_mut_slice(), dt);
        let u0 = &self.plant.trim.effectors;
        for ((d, p), u0j) in self.previous_dev.iter_mut().zip(&self.previous).zip(u0) {
            *d = p - u0j;
        }
        let solved = match &mut self.backend {
            Backend::Condensed(qp) => qp.first_move(&self.dx, &self.previous_dev, self.options.warm_start, &mut self.first_move),
            Backend::Sparse(qp) => qp.first_move(&self.dx, &self.previous_dev, &mut self.first_move),
        };
        self.stats.solves += 1;
        let it = match solved {
            Ok(it) => it,
            Err(e) => return Err(e.at(self.time_s)),
        };
        self.stats.iterations += u64::from(it);
        self.stats.max_iterations = self.stats.max_iterations.max(it);
        let half = self.plant.limits.half_range();
        let l = &self.plant.limits;
        for (j, v) in u.iter_mut().enumerate() {
            *v = u0[j] + self.first_move[j];
            let over = (l.min[j] - *v).max(*v - l.max[j]).max(0.0) / half[j];
            self.stats.max_bound_violation = self.stats.max_bound_violation.max(over);
        }
        // Either solution meets the bounds to its tolerance: hold it exactly.
        self.plant.limits.apply(u, &self.previous, dt.max(self.options.period_s));
        self.previous.copy_from_slice(u);
        self.time_s += dt;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controllers::plant::example_plant;

    /// Without an active constraint the MPC with the Riccati terminal cost is the discrete
    /// LQR: δu₀ = −(R + ΓᵀPΓ)⁻¹ΓᵀPΦ·δx₀ (see the module doc). Both solvers, from a small
    /// deviation that activates no bound.
    #[test]
    fn unconstrained_first_move_is_the_discrete_lqr() {
        let plant = example_plant("lift_cruise.toml", 0.0);
        let options = MpcOptions::default();
        let problem = MpcProblem::new(&plant, &Weights::default(), &options).unwrap();
        let (phi, gamma, p, r) = (&problem.phi, &problem.gamma, &problem.pf, &problem.r);
        let lhs = r + gamma.transpose() * p * gamma;
        let k = lhs.lu().solve(&(gamma.transpose() * p * phi)).unwrap();
        let mut dx = DVector::zeros(plant.n());
        dx[0] = 0.05;
        dx[4] = 0.02;
        let lqr = -(&k * &dx);
        let m = plant.m();
        let previous: Vec<f64> = lqr.iter().copied().collect();
        let mut condensed = CondensedQp::new(&problem).unwrap();
        let mut sparse = SparseQp::new(&problem).unwrap();
        let (mut a, mut b) = (vec![0.0; m], vec![0.0; m]);
        assert!(condensed.first_move(&dx, &previous, WarmStart::None, &mut a).is_ok());
        assert_eq!(condensed.active(), 0);
        assert!(sparse.first_move(&dx, &previous, &mut b).is_ok());
        let scale = lqr.amax();
        let da = a.iter().zip(lqr.iter()).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max) / scale;
        let db = b.iter().zip(lqr.iter()).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max) / scale;
        println!("relative to the discrete LQR: active set {da:.2e}, clarabel {db:.2e}");
        assert!(da < 1e-8, "{da}");
    }

    /// With bounds active (36 m off the reference, about 150 constraints), clarabel's first
    /// move closes on the active-set one as its tolerances tighten: about 4e-4 of the half
    /// range at its defaults (1e-8), 3e-6 at 1e-12 (the Hessian's condition number, about
    /// 1e7, limits it), so the difference at the defaults (`tests/mpc_solvers.rs`) is
    /// clarabel's.
    #[test]
    fn constrained_first_move_is_clarabels_at_tight_tolerances() {
        let plant = example_plant("lift_cruise.toml", 0.0);
        let problem = MpcProblem::new(&plant, &Weights::default(), &MpcOptions::default()).unwrap();
        let mut dx = DVector::zeros(plant.n());
        (dx[0], dx[1], dx[2]) = (30.0, -20.0, 10.0);
        let m = plant.m();
        let mut condensed = CondensedQp::new(&problem).unwrap();
        let mut tight = SparseQp::with_tolerance(&problem, Some(1e-12)).unwrap();
        let mut default = SparseQp::new(&problem).unwrap();
        let (mut a, mut b, mut c) = (vec![0.0; m], vec![0.0; m], vec![0.0; m]);
        let previous = vec![0.0; m];
        assert!(condensed.first_move(&dx, &previous, WarmStart::None, &mut a).is_ok());
        assert!(condensed.active() > 50, "{} active", condensed.active());
        assert!(tight.first_move(&dx, &previous, &mut b).is_ok());
        assert!(default.first_move(&dx, &previous, &mut c).is_ok());
        let diff = |x: &[f64], y: &[f64]| (0..m).map(|j| (x[j] - y[j]).abs() / problem.half[j]).fold(0.0, f64::max);
        let (dt, dd) = (diff(&a, &b), diff(&a, &c));
        println!("{} active; from clarabel at 1e-12: {dt:.2e}, at its defaults: {dd:.2e} of the half range", condensed.active());
        assert!(dt < 1e-5 && dt < 0.1 * dd, "{dt} {dd}");
    }
}
