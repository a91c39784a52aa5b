//! The reference solver of the MPC's QP ([`super::mpc`]): clarabel's interior-point method
//! on the sparse form, in (δu₀…δu_{N−1}, δx₁…δx_N), with the dynamics as equalities.
//!
//! The KKT systems are banded, so a step costs about N·(n + m)³ rather than (N·m)³. An
//! interior-point method's iterates cannot start from the previous solution; what is carried
//! from step to step is the solver itself (problem structure, symbolic factorisation,
//! equilibration, memory): only b (the measured state and the previous command) is updated
//! (`update_b`).

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use nalgebra::DVector;

use super::mpc_problem::{MpcProblem, StepError};
use crate::error::ControlError;

/// The sparse QP on clarabel, set up once.
pub(crate) struct SparseQp {
    solver: DefaultSolver<f64>,
    b: Vec<f64>,
    phi: nalgebra::DMatrix<f64>,
    rate_step: Vec<f64>,
    /// Row of the first rate constraint of δu₀ in b.
    rate_row: usize,
}

impl SparseQp {
    /// Sets up the QP with clarabel's default tolerances.
    pub(crate) fn new(problem: &MpcProblem) -> Result<SparseQp, ControlError> {
        Self::with_tolerance(problem, None)
    }

    /// Sets up the QP, with gap and feasibility tolerances `tolerance` instead of clarabel's
    /// defaults (1e-8) if given.
    pub(crate) fn with_tolerance(problem: &MpcProblem, tolerance: Option<f64>) -> Result<SparseQp, ControlError> {
        let (n, m, nh) = (problem.n(), problem.m(), problem.horizon);
        let (phi, gamma, q, r, pf) = (&problem.phi, &problem.gamma, &problem.q, &problem.r, &problem.pf);
        let nu = nh * m;
        let nz = nu + nh * n;
        let ui = |k: usize, j: usize| k * m + j;
        let xi = |k: usize, i: usize| nu + (k - 1) * n + i; // k = 1..=N
                                                            // P: upper triangle, 2× the cost (clarabel minimises ½zᵀPz).
        let (mut pi, mut pj, mut pv) = (Vec::new(), Vec::new(), Vec::new());
        let mut put = |i: usize, j: usize, v: f64| {
            if v != 0.0 && i <= j {
                pi.push(i);
                pj.push(j);
                pv.push(2.0 * v);
            }
        };
        for k in 0..nh {
            for a in 0..m {
                for c in a..m {
                    put(ui(k, a), ui(k, c), r[(a, c)]);
                }
            }
        }
        for k in 1..=nh {
            let w = if k == nh { pf } else { q };
            for a in 0..n {
                for c in a..n {
                    put(xi(k, a), xi(k, c), w[(a, c)]);
                }
            }
        }
        let p = CscMatrix::new_from_triplets(nz, nz, pi, pj, pv);
        // Constraints A z + s = b.
        let (mut ai, mut aj, mut av) = (Vec::new(), Vec::new(), Vec::new());
        let mut b = Vec::new();
        let mut row = 0;
        let mut entry = |i: usize, j: usize, v: f64| {
            if v != 0.0 {
                ai.push(i);
                aj.push(j);
                av.push(v);
            }
        };
        // Dynamics: δxₖ₊₁ − Φδxₖ − Γδuₖ = 0 (k = 0: = Φδx₀, in b).
        for k in 0..nh {
            for i in 0..n {
                entry(row, xi(k + 1, i), 1.0);
                if k > 0 {
                    for c in 0..n {
                        entry(row, xi(k, c), -phi[(i, c)]);
                    }
                }
                for j in 0..m {
                    entry(row, ui(k, j), -gamma[(i, j)]);
                }
                b.push(0.0);
                row += 1;
            }
        }
        let n_eq = row;
        // Ranges: ±δuₖ ≤ …
        for k in 0..nh {
            for j in 0..m {
                entry(row, ui(k, j), 1.0);
                b.push(problem.du_max[j]);
                entry(row + 1, ui(k, j), -1.0);
                b.push(-problem.du_min[j]);
                row += 2;
            }
        }
        // Rates: ±(δuₖ − δuₖ₋₁) ≤ ρh (k = 0: δu₋₁ in b).
        let rate_step = problem.rate_step.clone();
        let rate_row = row;
        for k in 0..nh {
            for (j, &step) in rate_step.iter().enumerate() {
                entry(row, ui(k, j), 1.0);
                entry(row + 1, ui(k, j), -1.0);
                if k > 0 {
                    entry(row, ui(k - 1, j), -1.0);
                    entry(row + 1, ui(k - 1, j), 1.0);
                }
                b.push(step);
                b.push(step);
                row += 2;
            }
        }
        let a = CscMatrix::new_from_triplets(row, nz, ai, aj, av);
        let cones = [SupportedConeT::ZeroConeT(n_eq), SupportedConeT::NonnegativeConeT(row - n_eq)];
        let mut settings = DefaultSettingsBuilder::default()
            .verbose(false)
            .max_iter(50)
            .presolve_enable(false)
            .input_sparse_dropzeros(false)
            .build()
            .expect("valid clarabel settings");
        if let Some(tol) = tolerance {
            (settings.tol_gap_abs, settings.tol_gap_rel, settings.tol_feas, settings.tol_ktratio) = (tol, tol, tol, tol);
            settings.max_iter = 200;
        }
        let solver = DefaultSolver::new(&p, &vec![0.0; nz], &a, &b, &cones, settings).map_err(|source| ControlError::QpSetup { source })?;
        Ok(SparseQp { solver, b, phi: phi.clone(), rate_step, rate_row })
    }

    /// Solves for the deviation `dx0` and the previous command's deviation `previous`
    /// (δu₋₁): δu₀ into `first`, the iterations out.
    pub(crate) fn first_move(&mut self, dx0: &DVector<f64>, previous: &[f64], first: &mut [f64]) -> Result<u32, StepError> {
        let n = dx0.len();
        let predicted = &self.phi * dx0;
        self.b[..n].copy_from_slice(predicted.as_slice());
        for (j, (&prev, &step)) in previous.iter().zip(&self.rate_step).enumerate() {
            self.b[self.rate_row + 2 * j] = step + prev;
            self.b[self.rate_row + 2 * j + 1] = step - prev;
        }
        self.solver.update_b(&self.b).map_err(StepError::Update)?;
        self.solver.solve();
        let status = self.solver.solution.status;
        if status != SolverStatus::Solved {
            return Err(StepError::Clarabel(status));
        }
        first.copy_from_slice(&self.solver.solution.x[..first.len()]);
        Ok(self.solver.solution.iterations)
    }
}
