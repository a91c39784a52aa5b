//! A dense, strictly convex QP with two-term constraint rows, solved by the dual active-set
//! method of Goldfarb & Idnani ("A numerically stable dual method for solving strictly
//! convex quadratic programs", Math. Programming 27, 1983, 1–33), in its range-space form:
//!
//!   min ½vᵀHv + fᵀv   s.t.   aᵢᵀv ≤ bᵢ,   aᵢ = σᵢ·(e_pᵢ − e_qᵢ) or σᵢ·e_pᵢ.
//!
//! H⁻¹ is computed once (H never changes between MPC steps, only f and b do). Every iterate
//! is the minimiser of the cost on its working set 𝒜 of constraints held as equalities,
//! v = v_u − H⁻¹A_𝒜ᵀλ_𝒜 with v_u = −H⁻¹f and λ_𝒜 ≥ 0 (dual feasible); a step picks the
//! most violated constraint p and raises its multiplier until p holds (then p joins 𝒜) or
//! a multiplier of 𝒜 reaches zero (that constraint leaves 𝒜). The dual objective grows at
//! every step, so no working set repeats: the method ends, at the optimum, in finitely many
//! steps, or proves the QP infeasible. The linear systems in the multipliers are the Schur
//! complement S = A_𝒜H⁻¹A_𝒜ᵀ, whose entries are a few entries of H⁻¹ because every row
//! has one or two terms; its Cholesky factor grows by one row when a constraint joins
//! (the new pivot is the step's Schur complement aₚᵀH⁻¹aₚ − wᵀS⁻¹w, which also detects a
//! dependent constraint) and is refactorised when one leaves.
//!
//! Warm start (Bartlett, Wächter & Biegler, "Active set vs. interior point strategies for
//! model predictive control", ACC 2000, §3): the method may start from any working set
//! whose equality-constrained minimiser has λ ≥ 0. A guess (the previous step's working set,
//! shifted by one stage) is cut to such a set by dropping its most negative multiplier until
//! none is left; the iterations then only add what the new data needs.
//!
//! At the end the multipliers are recomputed from the factor and the solution from them
//! (v = v_u − H⁻¹A_𝒜ᵀλ_𝒜, no accumulated update) and checked: every constraint within [`FEASIBILITY_TOLERANCE`],
//! every multiplier non-negative (to rounding), every constraint of 𝒜 held as an equality (which fails if
//! the factor carried from solve to solve has drifted; the solve is then repeated from
//! scratch once). Stationarity holds by construction.

use nalgebra::DMatrix;

/// Largest violation aᵢᵀv − bᵢ the solution may keep (in the units of v).
pub const FEASIBILITY_TOLERANCE: f64 = 1e-9;
/// Largest |aᵢᵀv − bᵢ| of a constraint of the final working set (held as an equality): more
/// means the factor of S has drifted from A_𝒜H⁻¹A_𝒜ᵀ.
const SLACK_TOLERANCE: f64 = 1e-7;
/// A multiplier of the final working set may be this much below zero, relative to the
/// largest (rounding: the constraint is then barely active, and dropping it moves nothing).
const MULTIPLIER_TOLERANCE: f64 = 1e-9;
/// A constraint whose Schur complement is below this fraction of aₚᵀH⁻¹aₚ depends on 𝒜.
const DEPENDENCE: f64 = 1e-11;

/// Why a QP was not solved.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum QpError {
    /// The constraints have no common point (a violated constraint that no step can meet).
    #[error("infeasible: constraint {constraint} cannot be met")]
    Infeasible {
        /// Index of the constraint.
        constraint: usize,
    },
    /// The iteration limit was reached.
    #[error("no convergence in {iterations} iterations")]
    IterationLimit {
        /// Iterations done.
        iterations: u32,
    },
    /// The final check failed (rounding in a near-degenerate working set).
    #[error(
        "final check failed: violation {violation:.3e}, smallest multiplier {min_multiplier:.3e}, slack of the working set {slack:.3e}"
    )]
    NotOptimal {
        /// Largest constraint violation.
        violation: f64,
        /// Smallest multiplier of the working set.
        min_multiplier: f64,
        /// Largest slack of a constraint of the working set (it should hold as an equality).
        slack: f64,
    },
}

/// One constraint row σ·(e_p − e_q) (or σ·e_p without q) ≤ b.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Row {
    /// Index of the +σ term.
    pub p: usize,
    /// Index of the −σ term.
    pub q: Option<usize>,
    /// ±1.
    pub sign: f64,
}

/// Where a solve starts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Start<'a> {
    /// From the unconstrained minimiser (the method as published).
    Cold,
    /// From the previous solve's working set, its factor reused as it is.
    Keep,
    /// From a guessed working set (constraint indices), factorised anew.
    Guess(&'a [usize]),
}

/// A solve's outcome.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Solved {
    /// Iterations (constraints added or dropped).
    pub iterations: u32,
    /// Constraints in the final working set.
    pub active: usize,
}

/// The QP's fixed part (H⁻¹ and the rows) and the method's workspace.
#[derive(Clone, Debug)]
pub struct DualActiveSet {
    n: usize,
    /// H⁻¹, column-major (symmetric).
    h_inv: Vec<f64>,
    rows: Vec<Row>,
    /// The solution.
    v: Vec<f64>,
    active: Vec<usize>,
    in_active: Vec<bool>,
    lambda: Vec<f64>,
    /// Cholesky factor of S, row-major, stride n (S has at most n independent rows).
    l: Vec<f64>,
    hp: Vec<f64>,
    w: Vec<f64>,
    y: Vec<f64>,
    r: Vec<f64>,
    dv: Vec<f64>,
    col: Vec<f64>,
    max_iterations: u32,
}

impl DualActiveSet {
    /// The QP with Hessian `h` (symmetric positive definite) and constraint rows `rows`;
    /// `None` when H is not positive definite.
    pub fn new(h: &DMatrix<f64>, rows: Vec<Row>) -> Option<DualActiveSet> {
        let n = h.nrows();
        let h_inv = h.clone().cholesky()?.inverse();
        let h_inv = ((&h_inv + h_inv.transpose()) * 0.5).as_slice().to_vec();
        let nc = rows.len();
        Some(DualActiveSet {
            n,
            h_inv,
            v: vec![0.0; n],
            active: Vec::with_capacity(n),
            in_active: vec![false; nc],
            lambda: Vec::with_capacity(n),
            l: vec![0.0; n * n],
            hp: vec![0.0; n],
            w: Vec::with_capacity(n),
            y: Vec::with_capacity(n),
            r: Vec::with_capacity(n),
            dv: vec![0.0; n],
            col: vec![0.0; n],
            max_iterations: (4 * nc + 100) as u32,
            rows,
        })
    }

    /// The constraint rows.
    pub fn rows(&self) -> &[Row] {
        &self.rows
    }

    /// The solution of the last successful solve.
    pub fn solution(&self) -> &[f64] {
        &self.v
    }

    /// The working set of the last solve (constraint indices).
    pub fn working_set(&self) -> &[usize] {
        &self.active
    }

    /// H⁻¹ (column-major).
    pub fn h_inv(&self) -> &[f64] {
        &self.h_inv
    }

    /// aᵢᵀv.
    fn row_dot(&self, i: usize, v: &[f64]) -> f64 {
        let r = self.rows[i];
        r.sign * (v[r.p] - r.q.map_or(0.0, |q| v[q]))
    }

    /// out = H⁻¹aᵢ.
    fn h_inv_row(&self, i: usize, out: &mut [f64]) {
        let r = self.rows[i];
        let n = self.n;
        let cp = &self.h_inv[r.p * n..(r.p + 1) * n];
        match r.q {
            Some(q) => {
                let cq = &self.h_inv[q * n..(q + 1) * n];
                for ((o, a), b) in out.iter_mut().zip(cp).zip(cq) {
                    *o = r.sign * (a - b);
                }
            }
            None => {
                for (o, a) in out.iter_mut().zip(cp) {
                    *o = r.sign * a;
                }
            }
        }
    }

    /// aᵢᵀH⁻¹aⱼ.
    fn s(&self, i: usize, j: usize) -> f64 {
        let (ri, rj) = (self.rows[i], self.rows[j]);
        let h = |a: usize, b: usize| self.h_inv[a * self.n + b];
        let mut s = h(ri.p, rj.p);
        if let Some(q) = rj.q {
            s -= h(ri.p, q);
        }
        if let Some(q) = ri.q {
            s -= h(q, rj.p);
            if let Some(qj) = rj.q {
                s += h(q, qj);
            }
        }
        ri.sign * rj.sign * s
    }

    /// Solves L·y = x in place (the first `k` rows of L).
    fn forward(&self, k: usize, x: &mut [f64]) {
        let n = self.n;
        for i in 0..k {
            let row = &self.l[i * n..i * n + i];
            let s: f64 = row.iter().zip(&x[..i]).map(|(a, b)| a * b).sum();
            x[i] = (x[i] - s) / self.l[i * n + i];
        }
    }

    /// Solves Lᵀ·y = x in place (the first `k` rows of L).
    fn backward(&self, k: usize, x: &mut [f64]) {
        let n = self.n;
        for i in (0..k).rev() {
            x[i] /= self.l[i * n + i];
            let xi = x[i];
            for (j, xj) in x[..i].iter_mut().enumerate() {
                *xj -= self.l[i * n + j] * xi;
            }
        }
    }

    /// The Schur complement of `c` against the working set, aᵀH⁻¹a − wᵀS⁻¹w, with
    /// w = A_𝒜H⁻¹a left in `self.w` and y = L⁻¹w in `self.y`.
    fn schur(&mut self, c: usize) -> f64 {
        let mut w = std::mem::take(&mut self.w);
        let mut y = std::mem::take(&mut self.y);
        w.clear();
        w.extend(self.active.iter().map(|&a| self.s(a, c)));
        y.clear();
        y.extend_from_slice(&w);
        self.forward(self.active.len(), &mut y);
        let d = self.s(c, c) - y.iter().map(|v| v * v).sum::<f64>();
        self.w = w;
        self.y = y;
        d
    }

    /// Appends constraint `c` with multiplier `lam` to the working set and the factor, given
    /// y and the Schur complement `d` of [`Self::schur`] for `c`.
    fn append(&mut self, c: usize, lam: f64, d: f64) {
        let k = self.active.len();
        let n = self.n;
        self.l[k * n..k * n + k].copy_from_slice(&self.y);
        self.l[k * n + k] = d.max(f64::MIN_POSITIVE).sqrt();
        self.active.push(c);
        self.in_active[c] = true;
        self.lambda.push(lam);
    }

    /// Removes the working set's `k`-th constraint; the factor follows by Givens rotations
    /// (the rows below k lose their row and gain a superdiagonal, rotated back out).
    fn drop_at(&mut self, k: usize) {
        let c = self.active.remove(k);
        self.in_active[c] = false;
        self.lambda.remove(k);
        let (n, na) = (self.n, self.active.len());
        for r in k..na {
            self.l.copy_within((r + 1) * n..(r + 1) * n + r + 2, r * n);
        }
        for c in k..na {
            let (a, b) = (self.l[c * n + c], self.l[c * n + c + 1]);
            let rho = a.hypot(b);
            let (cs, sn) = (a / rho, b / rho);
            for r in c..na {
                let (x, y) = (self.l[r * n + c], self.l[r * n + c + 1]);
                self.l[r * n + c] = cs * x + sn * y;
                self.l[r * n + c + 1] = -sn * x + cs * y;
            }
            self.l[c * n + c + 1] = 0.0;
        }
    }

    /// v = v_u − H⁻¹A_𝒜ᵀλ_𝒜.
    /// λ = S⁻¹(A_𝒜v_u − b_𝒜) of the working set from its factor, into `lambda` (`r` is
    /// the scratch).
    fn multipliers(&mut self, vu: &[f64], b: &[f64]) {
        let k = self.active.len();
        let mut lam = std::mem::take(&mut self.r);
        lam.clear();
        lam.extend(self.active.iter().map(|&c| self.row_dot(c, vu) - b[c]));
        self.forward(k, &mut lam);
        self.backward(k, &mut lam);
        self.lambda.copy_from_slice(&lam);
        self.r = lam;
    }

    fn primal(&mut self, vu: &[f64]) {
        let mut v = std::mem::take(&mut self.v);
        let mut hp = std::mem::take(&mut self.hp);
        v.copy_from_slice(vu);
        for k in 0..self.active.len() {
            self.h_inv_row(self.active[k], &mut hp);
            let l = self.lambda[k];
            for (x, h) in v.iter_mut().zip(&hp) {
                *x -= l * h;
            }
        }
        self.v = v;
        self.hp = hp;
    }

    /// The most violated constraint outside the working set and its violation.
    fn most_violated(&self, b: &[f64]) -> (usize, f64) {
        let mut best = (usize::MAX, FEASIBILITY_TOLERANCE);
        for (i, &bi) in b.iter().enumerate() {
            if !self.in_active[i] {
                let s = self.row_dot(i, &self.v) - bi;
                if s > best.1 {
                    best = (i, s);
                }
            }
        }
        best
    }

    /// Solves with the linear term given as the unconstrained minimiser `vu` = −H⁻¹f and the
    /// bounds `b`, from `start`. On an error the working set is emptied.
    pub fn solve(&mut self, vu: &[f64], b: &[f64], start: Start) -> Result<Solved, QpError> {
        let mut solved = self.run(vu, b, start);
        if matches!(solved, Err(QpError::NotOptimal { .. })) && start != Start::Cold {
            // A factor carried over many updates may have drifted: once more, from scratch.
            solved = self.run(vu, b, Start::Cold);
        }
        if solved.is_err() {
            for &c in &self.active {
                self.in_active[c] = false;
            }
            self.active.clear();
            self.lambda.clear();
        }
        solved
    }

    fn run(&mut self, vu: &[f64], b: &[f64], start: Start) -> Result<Solved, QpError> {
        if !matches!(start, Start::Keep) {
            for &c in &self.active {
                self.in_active[c] = false;
            }
            self.active.clear();
            self.lambda.clear();
        }
        if let Start::Guess(guess) = start {
            for &c in guess {
                if !self.in_active[c] && b[c].is_finite() && self.active.len() < self.n {
                    let d = self.schur(c);
                    if d > DEPENDENCE * self.s(c, c) {
                        self.append(c, 0.0, d);
                    }
                }
            }
        }
        // λ = S⁻¹(A_𝒜v_u − b_𝒜) on the starting set, its most negative multiplier dropped
        // until none is left.
        let mut iterations = 0u32;
        while !self.active.is_empty() {
            self.multipliers(vu, b);
            let (worst, min) = self.lambda.iter().enumerate().fold((0, 0.0), |m, (i, &l)| if l < m.1 { (i, l) } else { m });
            if min >= 0.0 {
                break;
            }
            iterations += 1;
            self.drop_at(worst);
        }
        self.primal(vu);
        // Goldfarb–Idnani steps.
        loop {
            let (p, _) = self.most_violated(b);
            if p == usize::MAX {
                break;
            }
            let mut lam_p = 0.0;
            let mut hp = std::mem::take(&mut self.hp);
            self.h_inv_row(p, &mut hp);
            loop {
                iterations += 1;
                if iterations > self.max_iterations {
                    self.hp = hp;
                    return Err(QpError::IterationLimit { iterations });
                }
                let k = self.active.len();
                let schur = self.schur(p);
                let mut r = std::mem::take(&mut self.r);
                r.clear();
                r.extend_from_slice(&self.y);
                self.backward(k, &mut r);
                // Partial step: the first multiplier of 𝒜 to reach zero.
                let (mut t1, mut leave) = (f64::INFINITY, usize::MAX);
                for (j, (&rj, &lj)) in r.iter().zip(&self.lambda).enumerate() {
                    if rj > 1e-14 {
                        let t = lj / rj;
                        if t < t1 {
                            (t1, leave) = (t, j);
                        }
                    }
                }
                // Full step: p holds.
                let dependent = schur <= DEPENDENCE * self.s(p, p);
                let violation = self.row_dot(p, &self.v) - b[p];
                let t2 = if dependent { f64::INFINITY } else { violation / schur };
                if t1.is_infinite() && t2.is_infinite() {
                    self.r = r;
                    self.hp = hp;
                    return Err(QpError::Infeasible { constraint: p });
                }
                let t = t1.min(t2);
                if !dependent {
                    // dv = −(H⁻¹aₚ − H⁻¹A_𝒜ᵀr).
                    let mut dv = std::mem::take(&mut self.dv);
                    dv.copy_from_slice(&hp);
                    let mut col = std::mem::take(&mut self.col);
                    for (j, &rj) in r.iter().enumerate() {
                        self.h_inv_row(self.active[j], &mut col);
                        for (d, c) in dv.iter_mut().zip(&col) {
                            *d -= rj * c;
                        }
                    }
                    self.col = col;
                    for (x, d) in self.v.iter_mut().zip(&dv) {
                        *x -= t * d;
                    }
                    self.dv = dv;
                }
                for (l, rj) in self.lambda.iter_mut().zip(&r) {
                    *l = (*l - t * rj).max(0.0);
                }
                lam_p += t;
                self.r = r;
                if t2 <= t1 {
                    // y still holds L⁻¹A_𝒜H⁻¹aₚ for the current 𝒜.
                    self.append(p, lam_p, schur);
                    break;
                }
                self.lambda[leave] = 0.0;
                self.drop_at(leave);
            }
            self.hp = hp;
        }
        // The final check, on λ recomputed from the factor, λ = S⁻¹(A_𝒜v_u − b_𝒜), and v from λ.
        self.multipliers(vu, b);
        self.primal(vu);
        let violation = (0..b.len()).map(|i| self.row_dot(i, &self.v) - b[i]).fold(0.0, f64::max);
        let min_multiplier = self.lambda.iter().copied().fold(0.0, f64::min);
        let max_multiplier = self.lambda.iter().copied().fold(0.0, f64::max);
        let slack = self.active.iter().map(|&c| (b[c] - self.row_dot(c, &self.v)).abs()).fold(0.0, f64::max);
        if violation > 10.0 * FEASIBILITY_TOLERANCE
            || min_multiplier < -MULTIPLIER_TOLERANCE * max_multiplier.max(1.0)
            || slack > SLACK_TOLERANCE
        {
            return Err(QpError::NotOptimal { violation, min_multiplier, slack });
        }
        Ok(Solved { iterations, active: self.active.len() })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// min ½‖v − c‖² over a box and a difference bound: the optimum by hand.
    #[test]
    fn projects_onto_a_box_and_a_difference_bound() {
        let h = DMatrix::<f64>::identity(2, 2);
        let rows = vec![
            Row { p: 0, q: None, sign: 1.0 },    // v₀ ≤ 1
            Row { p: 1, q: None, sign: -1.0 },   // −v₁ ≤ 1
            Row { p: 0, q: Some(1), sign: 1.0 }, // v₀ − v₁ ≤ 0.5
        ];
        let mut qp = DualActiveSet::new(&h, rows).unwrap();
        let b = [1.0, 1.0, 0.5];
        // c = (3, 0): v₀ = 1 by the box, then v₀ − v₁ ≤ 0.5 splits the rest: v = (1, 0.5).
        let s = qp.solve(&[3.0, 0.0], &b, Start::Cold).unwrap();
        assert!((qp.solution()[0] - 1.0).abs() < 1e-12 && (qp.solution()[1] - 0.5).abs() < 1e-12, "{:?}", qp.solution());
        assert_eq!(s.active, 2);
        // The same from a wrong warm start (−v₁ ≤ 1 has a negative multiplier: dropped).
        qp.solve(&[3.0, 0.0], &b, Start::Guess(&[1, 2])).unwrap();
        assert!((qp.solution()[0] - 1.0).abs() < 1e-12 && (qp.solution()[1] - 0.5).abs() < 1e-12);
        // c = (0.2, 2): v₀ − v₁ = −1.8 ≤ 0.5, nothing active.
        let s = qp.solve(&[0.2, 2.0], &b, Start::Keep).unwrap();
        assert_eq!(s.active, 0);
        assert_eq!(qp.solution(), &[0.2, 2.0]);
    }

    #[test]
    fn infeasible_bounds_are_reported() {
        let h = DMatrix::<f64>::identity(1, 1);
        let rows = vec![Row { p: 0, q: None, sign: 1.0 }, Row { p: 0, q: None, sign: -1.0 }];
        let mut qp = DualActiveSet::new(&h, rows).unwrap();
        // v ≤ −1 and −v ≤ −1 (v ≥ 1).
        assert!(matches!(qp.solve(&[0.0], &[-1.0, -1.0], Start::Cold), Err(QpError::Infeasible { .. })));
    }
}
