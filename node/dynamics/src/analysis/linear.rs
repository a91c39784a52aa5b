//! Linear limits `lo ≤ row·z ≤ hi` and the linear algebra the trim optimisers share over
//! them: null spaces, minimum-norm least squares, the minimum-norm correction that keeps
//! the active limits, and the ratio test (Nocedal & Wright, *Numerical Optimization*, 2nd
//! ed., §15-16: active sets and null-space methods).
#![allow(clippy::needless_range_loop)] // index loops over matrix columns read best here

use nalgebra::{DMatrix, DVector, SVD};

/// One linear limit `lo ≤ row·z ≤ hi` (scaled units).
#[derive(Clone, Debug)]
pub(crate) struct Limit {
    pub row: Vec<f64>,
    pub lo: f64,
    pub hi: f64,
}

pub(crate) fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

fn svd(a: DMatrix<f64>) -> Option<SVD<f64, nalgebra::Dyn, nalgebra::Dyn>> {
    SVD::try_new(a, true, true, 1e-15, 10_000)
}

/// Orthonormal basis (n × (n − rank)) of the null space of the k×n matrix `a`.
pub(crate) fn null_space(a: &DMatrix<f64>, n: usize) -> DMatrix<f64> {
    let k = a.nrows();
    if k == 0 {
        return DMatrix::identity(n, n);
    }
    let rows = k.max(n);
    let mut padded = DMatrix::zeros(rows, n);
    padded.rows_mut(0, k).copy_from(a);
    // Only V is needed: skipping U saves a third of the decomposition.
    let Some(s) = SVD::try_new(padded, false, true, 1e-15, 10_000) else { return DMatrix::zeros(n, 0) };
    let eps = 1e-10 * s.singular_values.max().max(f64::MIN_POSITIVE);
    let rank = s.singular_values.iter().filter(|v| **v > eps).count();
    let Some(v_t) = s.v_t.as_ref() else { return DMatrix::zeros(n, 0) };
    // v_t is min(rows, n) × n = n × n.
    v_t.rows(rank, n - rank).transpose()
}

/// Pseudo-inverse solve min |a x − b|, minimum norm.
pub(crate) fn lstsq(a: &DMatrix<f64>, b: &DVector<f64>) -> Option<DVector<f64>> {
    if a.nrows() == 0 || a.ncols() == 0 {
        return Some(DVector::zeros(a.ncols()));
    }
    let s = svd(a.clone())?;
    let tol = 1e-10 * s.singular_values.max().max(f64::MIN_POSITIVE);
    s.solve(b, tol).ok()
}

/// C = N_A (J N_A)⁺: the minimum-norm correction −C·F that zeroes the linearised residual
/// without moving the active limits.
pub(crate) fn correction(jac: &DMatrix<f64>, limits: &[Limit], active: &[(usize, f64)], n: usize) -> DMatrix<f64> {
    if let Some(f) = Split::new(jac, limits, active, n) {
        return f.correction();
    }
    let ga = DMatrix::from_fn(active.len(), n, |r, j| limits[active[r].0].row[j]);
    let na = null_space(&ga, n);
    if na.ncols() == 0 {
        return DMatrix::zeros(n, jac.nrows());
    }
    let jn = jac * &na;
    let Some(s) = svd(jn) else { return DMatrix::zeros(n, jac.nrows()) };
    let tol = 1e-10 * s.singular_values.max().max(f64::MIN_POSITIVE);
    match s.pseudo_inverse(tol) {
        Ok(pinv) => na * pinv,
        Err(_) => DMatrix::zeros(n, jac.nrows()),
    }
}

/// [J; active limits] factorised once, when every active limit bounds a single unknown
/// (the effector limits of the all-effectors space, the attitude limits): the kernel of the
/// active rows is then the free unknowns F themselves (N_A a selection, exactly
/// orthonormal), and one thin SVD J_F = U Σ Vᵀ (m × |F|, m = 6 or 7) gives the projection
/// on the kernel of J_F, J_F's pseudo-inverse (the correction C) and the active limits'
/// multipliers. It replaces three SVDs of n × n matrices per iteration (the padded null
/// spaces of [J; active] and of the active rows, and the multipliers' least squares), a
/// quarter of all the time before; the same quantities to round-off.
pub(crate) struct Split {
    n: usize,
    m: usize,
    free: Vec<usize>,
    /// (column, coefficient·sign) of each active row.
    fixed: Vec<(usize, f64)>,
    /// Rows of Vᵀ for the nonzero singular values (r × |F|).
    vr: DMatrix<f64>,
    /// Σ⁻¹Uᵀ for the same (r × m).
    su: DMatrix<f64>,
}

impl Split {
    pub(crate) fn new(jac: &DMatrix<f64>, limits: &[Limit], active: &[(usize, f64)], n: usize) -> Option<Self> {
        let mut is_fixed = vec![false; n];
        let mut fixed = Vec::with_capacity(active.len());
        for &(c, sign) in active {
            let mut nz = limits[c].row.iter().enumerate().filter(|(_, v)| **v != 0.0);
            let (j, &a) = nz.next()?;
            if nz.next().is_some() || is_fixed[j] {
                return None;
            }
            is_fixed[j] = true;
            fixed.push((j, sign * a));
        }
        let free: Vec<usize> = (0..n).filter(|&j| !is_fixed[j]).collect();
        let m = jac.nrows();
        let (vr, su) = if free.is_empty() || m == 0 {
            (DMatrix::zeros(0, free.len()), DMatrix::zeros(0, m))
        } else {
            let jf = DMatrix::from_fn(m, free.len(), |i, k| jac[(i, free[k])]);
            let s = SVD::try_new(jf, true, true, 1e-15, 10_000)?;
            let (u, v_t) = (s.u.as_ref()?, s.v_t.as_ref()?);
            let tol = 1e-10 * s.singular_values.max().max(f64::MIN_POSITIVE);
            let keep: Vec<usize> = (0..s.singular_values.len()).filter(|&i| s.singular_values[i] > tol).collect();
            let vr = DMatrix::from_fn(keep.len(), free.len(), |r, k| v_t[(keep[r], k)]);
            let su = DMatrix::from_fn(keep.len(), m, |r, i| u[(i, keep[r])] / s.singular_values[keep[r]]);
            (vr, su)
        };
        Some(Self { n, m, free, fixed, vr, su })
    }

    /// P·g: g's component in the kernel of [J; active limits].
    pub(crate) fn project(&self, g: &[f64]) -> Vec<f64> {
        let gf = DVector::from_iterator(self.free.len(), self.free.iter().map(|&j| g[j]));
        let pf = &gf - self.vr.transpose() * (&self.vr * &gf);
        let mut out = vec![0.0; self.n];
        for (k, &j) in self.free.iter().enumerate() {
            out[j] = pf[k];
        }
        out
    }

    /// The active limits' multipliers w in g = Jᵀλ + Σ w_r·(sign·row_r) + P·g, λ the
    /// minimum-norm least-squares one of the free unknowns.
    pub(crate) fn multipliers(&self, jac: &DMatrix<f64>, g: &[f64]) -> Vec<f64> {
        let gf = DVector::from_iterator(self.free.len(), self.free.iter().map(|&j| g[j]));
        let lambda = self.su.transpose() * (&self.vr * gf);
        self.fixed.iter().map(|&(j, a)| (g[j] - (0..self.m).map(|i| jac[(i, j)] * lambda[i]).sum::<f64>()) / a).collect()
    }

    /// C = N_A (J N_A)⁺ (n × m).
    pub(crate) fn correction(&self) -> DMatrix<f64> {
        let cf = self.vr.transpose() * &self.su;
        let mut c = DMatrix::zeros(self.n, self.m);
        for (k, &j) in self.free.iter().enumerate() {
            c.row_mut(j).copy_from(&cf.row(k));
        }
        c
    }
}

/// [J; active limits] as one matrix, the active rows signed.
pub(crate) fn stacked(jac: &DMatrix<f64>, limits: &[Limit], active: &[(usize, f64)], n: usize) -> DMatrix<f64> {
    let m = jac.nrows();
    let mut mm = DMatrix::zeros(m + active.len(), n);
    mm.rows_mut(0, m).copy_from(jac);
    for (r, &(c, s)) in active.iter().enumerate() {
        for j in 0..n {
            mm[(m + r, j)] = s * limits[c].row[j];
        }
    }
    mm
}

/// Largest t ≥ 0 with z + t·d within every limit.
pub(crate) fn ratio_test(limits: &[Limit], z: &[f64], d: &[f64]) -> f64 {
    let mut t = f64::INFINITY;
    for l in limits {
        let v: f64 = l.row.iter().zip(z).map(|(a, b)| a * b).sum();
        let rate: f64 = l.row.iter().zip(d).map(|(a, b)| a * b).sum();
        if rate < -1e-15 {
            t = t.min(((v - l.lo).max(0.0)) / -rate);
        } else if rate > 1e-15 {
            t = t.min(((l.hi - v).max(0.0)) / rate);
        }
    }
    t
}
