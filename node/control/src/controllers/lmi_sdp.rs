//! The decay-rate LMI of [`super::lmi`] solved on clarabel's PSD cone (the `sdp` feature).
//!
//! Boyd, El Ghaoui, Feron & Balakrishnan, *Linear Matrix Inequalities in System and Control
//! Theory*, SIAM 1994: the decay-rate condition (§7.2.1) AQ + QAᵀ + BY + YᵀBᵀ + 2αQ ≺ 0,
//! Q ≻ 0, K = YQ⁻¹, here with the quadratic cost bound of the same weights as the LQR
//! (§7.2.1 with the cost of §10.2; Q_w = LLᵀ, R = L_rL_rᵀ), written by Schur complements:
//!
//!   ⎡ A_αQ + QA_αᵀ + BY + YᵀBᵀ   QL   YᵀL_r ⎤
//!   ⎢ LᵀQ                       −I     0   ⎥ ⪯ 0,    ⎡ Z  I ⎤ ⪰ 0,    min tr Z,
//!   ⎣ L_rᵀY                      0    −I   ⎦         ⎣ I  Q ⎦
//!
//! A_α = A + αI. The first block is (A_α + BK)Q + Q(A_α + BK)ᵀ + QQ_wQ + YᵀRY ⪯ 0, so every
//! feasible point meets the decay-rate LMI with the margin QQ_wQ + YᵀRY ≻ 0; Z ⪰ Q⁻¹ = P
//! and minimising tr P gives the least P of the Riccati inequality, the stabilising
//! solution of the shifted Riccati equation: the optimum is the Riccati point [`super::lmi`]
//! uses without the feature, which is the cross-check. The states and inputs are scaled by
//! the weights' square roots (Bryson's maxima), so Q_w and R are near identities.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use nalgebra::DMatrix;

use crate::error::ControlError;

/// svec of clarabel's PSD triangle cone: the upper triangle column by column, off-diagonal
/// entries times √2.
fn svec(m: &DMatrix<f64>) -> Vec<f64> {
    let d = m.nrows();
    let mut v = Vec::with_capacity(d * (d + 1) / 2);
    for c in 0..d {
        for r in 0..=c {
            v.push(if r == c { m[(r, c)] } else { (m[(r, c)] + m[(c, r)]) * std::f64::consts::FRAC_1_SQRT_2 });
        }
    }
    v
}

/// The SDP's solution: K (u = K·x) and the Lyapunov matrix P = Q⁻¹, in the plant's units.
pub(crate) struct SdpPoint {
    pub(crate) k: DMatrix<f64>,
    pub(crate) p: DMatrix<f64>,
}

/// Solves the SDP of the module doc for A, B, the (diagonal-dominant) weights and α.
pub(crate) fn solve(a: &DMatrix<f64>, b: &DMatrix<f64>, qw: &DMatrix<f64>, r: &DMatrix<f64>, alpha: f64) -> Result<SdpPoint, ControlError> {
    let (n, m) = (a.nrows(), b.ncols());
    // Scaling x = T·x̃, u = U·ũ with T, U the inverse square roots of the weights' diagonals.
    let t: Vec<f64> = (0..n).map(|i| 1.0 / qw[(i, i)].sqrt()).collect();
    let uu: Vec<f64> = (0..m).map(|j| 1.0 / r[(j, j)].sqrt()).collect();
    let a_s = DMatrix::from_fn(n, n, |i, j| a[(i, j)] * t[j] / t[i]) + DMatrix::identity(n, n) * alpha;
    let b_s = DMatrix::from_fn(n, m, |i, j| b[(i, j)] * uu[j] / t[i]);
    let q_s = DMatrix::from_fn(n, n, |i, j| qw[(i, j)] * t[i] * t[j]);
    let r_s = DMatrix::from_fn(m, m, |i, j| r[(i, j)] * uu[i] * uu[j]);
    let design = |what: &str| ControlError::Design { what: "lmi sdp".into(), why: what.into() };
    let l = q_s.cholesky().ok_or_else(|| design("the state weight is not positive definite"))?.l();
    let lr = r_s.cholesky().ok_or_else(|| design("the input weight is not positive definite"))?.l();
    // Variables: Q (upper triangle), Y (column-major), Z (upper triangle).
    let tri: Vec<(usize, usize)> = (0..n).flat_map(|c| (0..=c).map(move |r| (r, c))).collect();
    let nq = tri.len();
    let nvar = 2 * nq + m * n;
    let sym = |r: usize, c: usize| {
        let mut e = DMatrix::<f64>::zeros(n, n);
        e[(r, c)] = 1.0;
        e[(c, r)] = 1.0;
        e
    };
    let d1 = 2 * n + m;
    let d2 = 2 * n;
    // The blocks' dependence on each variable: M₁ (⪯ 0) and M₂ (⪰ 0).
    let (mut ai, mut aj, mut av) = (Vec::new(), Vec::new(), Vec::new());
    let mut column = |j: usize, m1: &DMatrix<f64>, m2: &DMatrix<f64>| {
        // M₁(x) ⪯ 0: s = −M₁(x) ∈ PSD, A·x + s = b with A = svec(M₁ᵢ); M₂ ⪰ 0: A = −svec(M₂ᵢ).
        for (i, v) in svec(m1).into_iter().enumerate() {
            if v != 0.0 {
                ai.push(i);
                aj.push(j);
                av.push(v);
            }
        }
        let off = d1 * (d1 + 1) / 2;
        for (i, v) in svec(m2).into_iter().enumerate() {
            if v != 0.0 {
                ai.push(off + i);
                aj.push(j);
                av.push(-v);
            }
        }
    };
    for (k, &(r0, c0)) in tri.iter().enumerate() {
        let e = sym(r0, c0);
        let mut m1 = DMatrix::<f64>::zeros(d1, d1);
        m1.view_mut((0, 0), (n, n)).copy_from(&(&a_s * &e + &e * a_s.transpose()));
        let el = &e * &l;
        m1.view_mut((0, n), (n, n)).copy_from(&el);
        m1.view_mut((n, 0), (n, n)).copy_from(&el.transpose());
        let mut m2 = DMatrix::<f64>::zeros(d2, d2);
        m2.view_mut((n, n), (n, n)).copy_from(&e);
        column(k, &m1, &m2);
    }
    for jc in 0..n {
        for ir in 0..m {
            let mut ey = DMatrix::<f64>::zeros(m, n);
            ey[(ir, jc)] = 1.0;
            let mut m1 = DMatrix::<f64>::zeros(d1, d1);
            let by = &b_s * &ey;
            m1.view_mut((0, 0), (n, n)).copy_from(&(&by + by.transpose()));
            let yl = ey.transpose() * &lr;
            m1.view_mut((0, 2 * n), (n, m)).copy_from(&yl);
            m1.view_mut((2 * n, 0), (m, n)).copy_from(&yl.transpose());
            column(nq + jc * m + ir, &m1, &DMatrix::zeros(d2, d2));
        }
    }
    for (k, &(r0, c0)) in tri.iter().enumerate() {
        let mut m2 = DMatrix::<f64>::zeros(d2, d2);
        m2.view_mut((0, 0), (n, n)).copy_from(&sym(r0, c0));
        column(nq + m * n + k, &DMatrix::zeros(d1, d1), &m2);
    }
    // Constants: M₁'s −I blocks (b = −svec(M₁₀)), M₂'s off-diagonal identities (b = svec(M₂₀)).
    let mut m10 = DMatrix::<f64>::zeros(d1, d1);
    for i in n..d1 {
        m10[(i, i)] = -1.0;
    }
    let mut m20 = DMatrix::<f64>::zeros(d2, d2);
    for i in 0..n {
        m20[(i, n + i)] = 1.0;
        m20[(n + i, i)] = 1.0;
    }
    let mut bv: Vec<f64> = svec(&m10).into_iter().map(|v| -v).collect();
    bv.extend(svec(&m20));
    let rows = bv.len();
    let amat = CscMatrix::new_from_triplets(rows, nvar, ai, aj, av);
    let mut c = vec![0.0; nvar];
    for (k, &(r0, c0)) in tri.iter().enumerate() {
        if r0 == c0 {
            c[nq + m * n + k] = 1.0;
        }
    }
    let p0 = CscMatrix::new_from_triplets(nvar, nvar, vec![], vec![], vec![]);
    let cones = [SupportedConeT::PSDTriangleConeT(d1), SupportedConeT::PSDTriangleConeT(d2)];
    let settings = DefaultSettingsBuilder::default().verbose(false).max_iter(200).build().expect("valid clarabel settings");
    let mut solver = DefaultSolver::new(&p0, &c, &amat, &bv, &cones, settings).map_err(|source| ControlError::SdpSetup { source })?;
    solver.solve();
    let status = solver.solution.status;
    if !matches!(status, SolverStatus::Solved | SolverStatus::AlmostSolved) {
        return Err(ControlError::SdpNotSolved { status });
    }
    let x = &solver.solution.x;
    let mut q = DMatrix::<f64>::zeros(n, n);
    for (k, &(r0, c0)) in tri.iter().enumerate() {
        q[(r0, c0)] = x[k];
        q[(c0, r0)] = x[k];
    }
    let y = DMatrix::from_column_slice(m, n, &x[nq..nq + m * n]);
    let q_inv = q.clone().cholesky().ok_or_else(|| design("the solution's Q is not positive definite"))?.inverse();
    let k_s = &y * &q_inv;
    // Back to the plant's units: ũ = K̃x̃ ⇒ u = U·K̃·T⁻¹·x; x̃ᵀP̃x̃ = xᵀT⁻¹P̃T⁻¹x.
    let k = DMatrix::from_fn(m, n, |i, j| uu[i] * k_s[(i, j)] / t[j]);
    let p = DMatrix::from_fn(n, n, |i, j| q_inv[(i, j)] / (t[i] * t[j]));
    Ok(SdpPoint { k, p })
}
