//! A trust-region SQP (Nocedal & Wright, *Numerical Optimization*, 2nd ed., §18.5: Sℓ₁QP)
//! whose quadratic subproblems are solved by the Clarabel interior-point solver (a
//! maintained pure-Rust crate): the reference optimiser of the optimal trim, which supplies
//! the problem ([`Problem`]: values and derivatives, the limits, the final restoration).
//!
//! Problem: min Σ_k w_k·t_k over (z, t) s.t. c_{k,i}(z)/s_k ≤ t_k (the epigraph of each
//! maximum; the power term has one component), F(z) = 0, l ≤ G·z ≤ u.
//! Subproblem at z, in (d, δt, v⁺, v⁻):
//!   min ½dᵀHd + Σ w_k δt_k + ρ·Σ(v⁺ + v⁻)
//!   s.t. J·d − v⁺ + v⁻ = −F,  (c + ∇c·d)/s ≤ t + δt,  l ≤ G(z + d) ≤ u,  |d|∞ ≤ Δ,  v± ≥ 0,
//! always feasible thanks to the elastic v±. H: damped BFGS of the Lagrangian (Powell),
//! with the subproblem's multipliers. Steps are accepted on the ℓ₁ merit
//! M = Σ w_k max_i c_{k,i}/s_k + ρ|F|₁ when the actual reduction is at least 10 % of the
//! predicted one; Δ grows ×2 above 75 % and shrinks ×¼ below 10 %.

#![allow(clippy::needless_range_loop)]

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use nalgebra::DMatrix;

use super::linear::{correction, norm, ratio_test, Limit};

/// F, the scaled components c_{k,i}/s_k of every term and their derivatives at one point.
pub(crate) struct Linearization {
    pub f: Vec<f64>,
    /// ∂F/∂z (m × n).
    pub jac: DMatrix<f64>,
    /// Per term: values and gradient rows.
    pub comps: Vec<(Vec<f64>, Vec<Vec<f64>>)>,
}

/// What the SQP minimises: Σ_k w_k·max_i c_{k,i}(z) subject to F(z) = 0 and the linear
/// limits (module doc).
pub(crate) trait Problem {
    /// F and the components with their derivatives at z; None where they are not finite.
    fn linearize(&mut self, z: &[f64]) -> Option<Linearization>;
    /// The weight w_k of term k.
    fn weight(&self, k: usize) -> f64;
    /// The limits `lo ≤ row·z ≤ hi`.
    fn limits(&self) -> &[Limit];
    /// Largest violation of any limit at z (≤ 0 when feasible).
    fn violation(&self, z: &[f64]) -> f64;
    /// Active limits at z: (limit index, +1 lower / −1 upper).
    fn active(&self, z: &[f64]) -> Vec<(usize, f64)>;
    /// Brings z back to |F| ≤ p (at most `iterations` Newton corrections); the residual
    /// norm reached, None if F cannot be evaluated.
    fn restore(&mut self, z: &mut [f64], p: f64, iterations: usize) -> Option<f64>;
}

/// The point the SQP ends on and its iterations.
pub(crate) struct Solution {
    pub z: Vec<f64>,
    pub iterations: usize,
}

fn merit<P: Problem>(problem: &P, lin: &Linearization, rho: f64) -> f64 {
    let obj: f64 =
        lin.comps.iter().enumerate().map(|(k, (c, _))| problem.weight(k) * c.iter().copied().fold(f64::NEG_INFINITY, f64::max)).sum();
    obj + rho * lin.f.iter().map(|v| v.abs()).sum::<f64>()
}

struct QpSolution {
    d: Vec<f64>,
    /// Model objective (including ½dᵀHd and the ρ-penalty).
    model: f64,
    /// Multipliers of the equality rows and of each component row, flattened.
    lambda_eq: Vec<f64>,
    mu: Vec<f64>,
}

#[allow(clippy::too_many_arguments)]
fn subproblem<P: Problem>(problem: &P, lin: &Linearization, z: &[f64], h: &DMatrix<f64>, delta: f64, rho: f64) -> Option<QpSolution> {
    let n = z.len();
    let m = lin.f.len();
    let nt = lin.comps.len();
    let nx = n + nt + 2 * m;
    // P: upper triangle of H in the d block.
    let (mut pi, mut pj, mut pv) = (Vec::new(), Vec::new(), Vec::new());
    for j in 0..n {
        for i in 0..=j {
            let v = 0.5 * (h[(i, j)] + h[(j, i)]);
            if v != 0.0 {
                pi.push(i);
                pj.push(j);
                pv.push(v);
            }
        }
    }
    let p = CscMatrix::new_from_triplets(nx, nx, pi, pj, pv);
    let mut q = vec![0.0; nx];
    for k in 0..nt {
        q[n + k] = problem.weight(k);
    }
    for r in 0..2 * m {
        q[n + nt + r] = rho;
    }
    let (mut ai, mut aj, mut av, mut b) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let mut row = 0;
    let push = |ai: &mut Vec<usize>, aj: &mut Vec<usize>, av: &mut Vec<f64>, r: usize, c: usize, v: f64| {
        if v != 0.0 {
            ai.push(r);
            aj.push(c);
            av.push(v);
        }
    };
    // Equalities.
    for i in 0..m {
        for j in 0..n {
            push(&mut ai, &mut aj, &mut av, row, j, lin.jac[(i, j)]);
        }
        push(&mut ai, &mut aj, &mut av, row, n + nt + i, -1.0);
        push(&mut ai, &mut aj, &mut av, row, n + nt + m + i, 1.0);
        b.push(-lin.f[i]);
        row += 1;
    }
    let n_eq = row;
    // Epigraph rows: ∇c·d − δt ≤ t − c, with t = max c.
    for (k, (c, g)) in lin.comps.iter().enumerate() {
        let t = c.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        for i in 0..c.len() {
            for j in 0..n {
                push(&mut ai, &mut aj, &mut av, row, j, g[i][j]);
            }
            push(&mut ai, &mut aj, &mut av, row, n + k, -1.0);
            b.push(t - c[i]);
            row += 1;
        }
    }
    let n_comp = row - n_eq;
    // Limits.
    for l in problem.limits() {
        let v: f64 = l.row.iter().zip(z).map(|(a, b)| a * b).sum();
        for j in 0..n {
            push(&mut ai, &mut aj, &mut av, row, j, l.row[j]);
        }
        b.push((l.hi - v).max(0.0));
        row += 1;
        for j in 0..n {
            push(&mut ai, &mut aj, &mut av, row, j, -l.row[j]);
        }
        b.push((v - l.lo).max(0.0));
        row += 1;
    }
    // Trust region and v± ≥ 0.
    for j in 0..n {
        push(&mut ai, &mut aj, &mut av, row, j, 1.0);
        b.push(delta);
        row += 1;
        push(&mut ai, &mut aj, &mut av, row, j, -1.0);
        b.push(delta);
        row += 1;
    }
    for r in 0..2 * m {
        push(&mut ai, &mut aj, &mut av, row, n + nt + r, -1.0);
        b.push(0.0);
        row += 1;
    }
    let a = CscMatrix::new_from_triplets(row, nx, ai, aj, av);
    let cones = [SupportedConeT::ZeroConeT(n_eq), SupportedConeT::NonnegativeConeT(row - n_eq)];
    let settings = DefaultSettingsBuilder::default().verbose(false).max_iter(100).build().ok()?;
    let mut solver = DefaultSolver::new(&p, &q, &a, &b, &cones, settings).ok()?;
    solver.solve();
    let sol = &solver.solution;
    if !matches!(sol.status, SolverStatus::Solved | SolverStatus::AlmostSolved) {
        if std::env::var_os("VTOL_DEBUG_OPTIMAL").is_some() {
            eprintln!("qp status {:?}", sol.status);
        }
        return None;
    }
    let x = &sol.x;
    let d = x[..n].to_vec();
    let mut model = 0.0;
    for i in 0..n {
        for j in 0..n {
            model += 0.5 * d[i] * h[(i, j)] * d[j];
        }
    }
    for (k, (c, _)) in lin.comps.iter().enumerate() {
        let t = c.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        model += problem.weight(k) * (t + x[n + k]);
    }
    model += rho * x[n + nt..].iter().map(|v| v.abs()).sum::<f64>();
    Some(QpSolution { d, model, lambda_eq: sol.z[..n_eq].to_vec(), mu: sol.z[n_eq..n_eq + n_comp].to_vec() })
}

/// ∇_z of Σ λ·F + Σ μ·c with fixed multipliers (the Lagrangian's nonlinear part).
fn lagrangian_gradient(lin: &Linearization, lambda: &[f64], mu: &[f64], n: usize) -> Vec<f64> {
    let mut g = vec![0.0; n];
    for i in 0..lambda.len() {
        for j in 0..n {
            g[j] += lambda[i] * lin.jac[(i, j)];
        }
    }
    let mut r = 0;
    for (_, grads) in &lin.comps {
        for gi in grads {
            for j in 0..n {
                g[j] += mu[r] * gi[j];
            }
            r += 1;
        }
    }
    g
}

/// Minimises `problem` from z0, then restores |F| ≤ p. `second_order`: try a second-order
/// correction of rejected steps (the optimal trim's kernel method uses it for its minimax
/// polish; its reference optimiser runs without).
pub(crate) fn sqp<P: Problem>(problem: &mut P, z0: &[f64], p: f64, max_iterations: usize, second_order: bool) -> Option<Solution> {
    let n = z0.len();
    let mut z = z0.to_vec();
    let mut h = DMatrix::<f64>::identity(n, n);
    let mut delta = 0.1;
    let mut rho = 10.0;
    let mut lin = problem.linearize(&z)?;
    let mut iterations = 0;
    for _ in 0..max_iterations {
        iterations += 1;
        let Some(qp) = subproblem(&*problem, &lin, &z, &h, delta, rho) else {
            delta *= 0.25;
            if delta < 1e-10 {
                break;
            }
            continue;
        };
        let lam_max = qp.lambda_eq.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        if lam_max > 0.9 * rho {
            rho = 2.0 * lam_max.max(rho);
            continue;
        }
        let m0 = merit(&*problem, &lin, rho);
        let pred = m0 - qp.model;
        let dmax = qp.d.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        if dmax <= 1e-10 || pred <= 1e-13 * m0.abs().max(1e-12) {
            break;
        }
        // The interior-point solution meets the limits to its tolerance only: scale the
        // step back onto them exactly (a fraction 1 − 1e-8 of the way at most).
        // Limits on one unknown are clamped; general rows (mixers) scale the step back.
        let mut zn: Vec<f64> = z.iter().zip(&qp.d).map(|(a, b)| a + b).collect();
        for l in problem.limits() {
            let nz: Vec<usize> = (0..n).filter(|&j| l.row[j] != 0.0).collect();
            if nz.len() == 1 {
                let j = nz[0];
                let (a, b) = (l.lo / l.row[j], l.hi / l.row[j]);
                zn[j] = zn[j].clamp(a.min(b), a.max(b));
            }
        }
        let d1: Vec<f64> = zn.iter().zip(&z).map(|(a, b)| a - b).collect();
        let slack = |v: f64| if v.abs() < 1e-9 { 0.0 } else { v };
        let tau = if problem.violation(&zn) <= 1e-12 {
            1.0
        } else {
            ratio_test(problem.limits(), &z, &d1.iter().map(|v| slack(*v)).collect::<Vec<_>>()).min(1.0)
        };
        let step: Vec<f64> = d1.iter().map(|v| v * tau).collect();
        let pred = pred * tau;
        let zn: Vec<f64> = z.iter().zip(&step).map(|(a, b)| a + b).collect();
        let Some(lin_n) = (problem.violation(&zn) <= 1e-9).then(|| problem.linearize(&zn)).flatten() else {
            delta = 0.25 * dmax;
            continue;
        };
        let ared = m0 - merit(&*problem, &lin_n, rho);
        let mut ratio = ared / pred;
        let (mut zn, mut lin_n, mut step) = (zn, lin_n, step);
        if ratio < 0.1 && second_order {
            // Second-order correction (Nocedal & Wright §18.3, the Maratos effect): the
            // step's own residual, removed by a minimum-norm correction with the current
            // J and active limits, then the same acceptance test.
            let c = correction(&lin.jac, problem.limits(), &problem.active(&z), n);
            let dz = &c * nalgebra::DVector::from_column_slice(&lin_n.f);
            let zs: Vec<f64> = zn.iter().zip(dz.iter()).map(|(a, b)| a - b).collect();
            if problem.violation(&zs) <= 1e-9 {
                if let Some(lin_s) = problem.linearize(&zs) {
                    let r = (m0 - merit(&*problem, &lin_s, rho)) / pred;
                    if r >= 0.1 {
                        step = zs.iter().zip(&z).map(|(a, b)| a - b).collect();
                        (zn, lin_n, ratio) = (zs, lin_s, r);
                    }
                }
            }
        }
        if ratio >= 0.1 {
            // Damped BFGS on the Lagrangian with this subproblem's multipliers.
            let g_old = lagrangian_gradient(&lin, &qp.lambda_eq, &qp.mu, n);
            let g_new = lagrangian_gradient(&lin_n, &qp.lambda_eq, &qp.mu, n);
            let s = nalgebra::DVector::from_column_slice(&step);
            let mut y = nalgebra::DVector::from_iterator(n, g_new.iter().zip(&g_old).map(|(a, b)| a - b));
            let hs = &h * &s;
            let shs = s.dot(&hs);
            let sy = s.dot(&y);
            if shs > 1e-300 {
                if sy < 0.2 * shs {
                    let theta = 0.8 * shs / (shs - sy);
                    y = &y * theta + &hs * (1.0 - theta);
                }
                let sy = s.dot(&y);
                if sy > 1e-300 {
                    h = &h - (&hs * hs.transpose()) / shs + (&y * y.transpose()) / sy;
                }
            }
            z = zn;
            lin = lin_n;
            if ratio > 0.75 && dmax >= 0.99 * delta {
                delta = (2.0 * delta).min(1.0);
            }
        } else {
            delta = 0.25 * dmax;
        }
        if delta < 1e-10 {
            break;
        }
    }
    problem.restore(&mut z, p.min(1e-9), 6)?;
    if std::env::var_os("VTOL_DEBUG_OPTIMAL").is_some() {
        eprintln!("sqp: {iterations} it, delta {delta:.1e}, rho {rho:.1e}, |F| {:.1e}", norm(&lin.f));
    }
    Some(Solution { z, iterations })
}
