//! The MPC's QP ([`super::mpc`]) condensed: the predicted states eliminated, so the only
//! variables are the N·m input moves (Maciejowski, *Predictive Control with Constraints*,
//! Prentice Hall 2002, §3.1–3.2). With X = (δx₁ … δx_N) = Ω·δx₀ + Γ̄·U,
//! Ω = (Φ, Φ², …, Φᴺ) and Γ̄ the block lower-triangular matrix of Φᵏ⁻¹⁻ⁱΓ,
//!
//!   J = UᵀR̄U + XᵀW̄X = UᵀHU + 2·(Fδx₀)ᵀU + const,   H = R̄ + Γ̄ᵀW̄Γ̄,   F = Γ̄ᵀW̄Ω,
//!
//! R̄ = diag(R … R), W̄ = diag(Q … Q, P_f). H and F depend only on the design, so the
//! unconstrained minimiser is one product, −H⁻¹F·δx₀, and the solver's H⁻¹ is computed
//! once. Each input is scaled by its effector's half range (v = δu/half) so that the
//! constraints and the solver's tolerance are in the same units for every effector.
//!
//! The constraints (4·N·m rows of one or two terms, [`super::dual_active_set::Row`]), for
//! stage k and effector j, in order: δuₖⱼ ≤ u_max − u₀, −δuₖⱼ ≤ u₀ − u_min,
//! δuₖⱼ − δuₖ₋₁,ⱼ ≤ ρh and its negative; for k = 0, δu₋₁ (the previous command) moves to
//! the bound. Only that bound and δx₀ change from step to step.
//!
//! Warm start: the previous optimum's working set shifted by one stage (a constraint of
//! stage k + 1 becomes the same constraint of stage k), as the receding horizon shifts the
//! input sequence.

use nalgebra::{DMatrix, DVector};

use super::dual_active_set::{DualActiveSet, Row, Start};
use super::mpc_problem::{MpcProblem, StepError, WarmStart};
use crate::error::ControlError;

/// Constraint rows per input (box up, box down, rate up, rate down).
const ROWS_PER_INPUT: usize = 4;

/// The condensed QP and its solver.
pub(crate) struct CondensedQp {
    m: usize,
    /// −H⁻¹F, scaled: v_u = gain·δx₀.
    gain: DMatrix<f64>,
    solver: DualActiveSet,
    b: Vec<f64>,
    rate_step: Vec<f64>,
    half: Vec<f64>,
    vu: DVector<f64>,
    warm: Vec<usize>,
}

impl CondensedQp {
    /// Condenses the QP and factorises its Hessian.
    pub(crate) fn new(problem: &MpcProblem) -> Result<CondensedQp, ControlError> {
        let (n, m, nh) = (problem.n(), problem.m(), problem.horizon);
        let nu = nh * m;
        // Φᵈ·Γ for d = 0 … N − 1, and Ω.
        let mut powers_gamma = vec![problem.gamma.clone()];
        for d in 1..nh {
            let next = &problem.phi * &powers_gamma[d - 1];
            powers_gamma.push(next);
        }
        let mut gamma_bar = DMatrix::<f64>::zeros(nh * n, nu);
        let mut omega = DMatrix::<f64>::zeros(nh * n, n);
        let mut phi_k = problem.phi.clone();
        for k in 0..nh {
            for i in 0..=k {
                gamma_bar.view_mut((k * n, i * m), (n, m)).copy_from(&powers_gamma[k - i]);
            }
            omega.view_mut((k * n, 0), (n, n)).copy_from(&phi_k);
            phi_k = &problem.phi * &phi_k;
        }
        // W̄Γ̄ and W̄Ω block by block.
        let mut wg = DMatrix::<f64>::zeros(nh * n, nu);
        let mut wo = DMatrix::<f64>::zeros(nh * n, n);
        for k in 0..nh {
            let w = if k + 1 == nh { &problem.pf } else { &problem.q };
            wg.view_mut((k * n, 0), (n, nu)).copy_from(&(w * gamma_bar.view((k * n, 0), (n, nu))));
            wo.view_mut((k * n, 0), (n, n)).copy_from(&(w * omega.view((k * n, 0), (n, n))));
        }
        let mut h = gamma_bar.transpose() * &wg;
        for k in 0..nh {
            let mut block = h.view_mut((k * m, k * m), (m, m));
            block += &problem.r;
        }
        let f = gamma_bar.transpose() * &wo;
        // Scaled: v = D⁻¹U, H_v = D·H·D, F_v = D·F.
        let d: Vec<f64> = (0..nu).map(|i| problem.half[i % m]).collect();
        let hv = DMatrix::from_fn(nu, nu, |i, j| 0.5 * (h[(i, j)] + h[(j, i)]) * d[i] * d[j]);
        let fv = DMatrix::from_fn(nu, n, |i, j| f[(i, j)] * d[i]);
        let mut rows = Vec::with_capacity(ROWS_PER_INPUT * nu);
        let mut b = Vec::with_capacity(ROWS_PER_INPUT * nu);
        let rate_step: Vec<f64> = (0..m).map(|j| problem.rate_step[j] / problem.half[j]).collect();
        for k in 0..nh {
            for (j, &step) in rate_step.iter().enumerate() {
                let i = k * m + j;
                let prev = (k > 0).then(|| i - m);
                rows.push(Row { p: i, q: None, sign: 1.0 });
                b.push(problem.du_max[j] / problem.half[j]);
                rows.push(Row { p: i, q: None, sign: -1.0 });
                b.push(-problem.du_min[j] / problem.half[j]);
                rows.push(Row { p: i, q: prev, sign: 1.0 });
                b.push(step);
                rows.push(Row { p: i, q: prev, sign: -1.0 });
                b.push(step);
            }
        }
        let solver = DualActiveSet::new(&hv, rows).ok_or_else(|| ControlError::Design {
            what: "mpc condensed qp".into(),
            why: "the Hessian R̄ + Γ̄ᵀW̄Γ̄ is not positive definite".into(),
        })?;
        let h_inv = DMatrix::from_column_slice(nu, nu, solver.h_inv());
        let gain = -(h_inv * fv);
        Ok(CondensedQp { m, gain, solver, b, rate_step, half: problem.half.clone(), vu: DVector::zeros(nu), warm: Vec::with_capacity(nu) })
    }

    /// Constraints in the last optimum's working set.
    pub(crate) fn active(&self) -> usize {
        self.solver.working_set().len()
    }

    /// Solves for the deviation `dx0` and the previous command's deviation `previous`
    /// (δu₋₁), started as `warm` says: δu₀ into `first`, the iterations out.
    pub(crate) fn first_move(
        &mut self,
        dx0: &DVector<f64>,
        previous: &[f64],
        warm: WarmStart,
        first: &mut [f64],
    ) -> Result<u32, StepError> {
        self.vu.gemv(1.0, &self.gain, dx0, 0.0);
        for (j, (&prev, &step)) in previous.iter().zip(&self.rate_step).enumerate() {
            let p = prev / self.half[j];
            self.b[ROWS_PER_INPUT * j + 2] = step + p;
            self.b[ROWS_PER_INPUT * j + 3] = step - p;
        }
        let start = match warm {
            WarmStart::None => Start::Cold,
            WarmStart::Previous => Start::Keep,
            WarmStart::Shifted => {
                let shift = ROWS_PER_INPUT * self.m;
                self.warm.clear();
                self.warm.extend(self.solver.working_set().iter().filter(|&&c| c >= shift).map(|&c| c - shift));
                Start::Guess(&self.warm)
            }
        };
        let solved = self.solver.solve(self.vu.as_slice(), &self.b, start).map_err(StepError::ActiveSet)?;
        for (j, f) in first.iter_mut().enumerate() {
            *f = self.solver.solution()[j] * self.half[j];
        }
        Ok(solved.iterations)
    }
}
