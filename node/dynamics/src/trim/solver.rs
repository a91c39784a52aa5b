//! The trim iteration: minimum-norm Newton steps toward the reference under effector limits
//! (an active-set solution of a small quadratic problem at each iteration), with a
//! backtracking line search on |F|.
#![allow(clippy::needless_range_loop)] // index loops over matrix columns read best here

use nalgebra::{DMatrix, DVector, SVD};

use super::problem::Problem;
use super::types::{TrimError, TrimOptions, TrimResult};

/// Largest change of any scaled unknown in one iteration (half an effector range, or
/// 0.5 rad of attitude): keeps Newton from leaping across the envelope on a bad start.
pub const MAX_STEP: f64 = 0.5;

/// Central-difference step in scaled units (1e-6 of an effector range, 1e-6 rad): the
/// residual is smooth (truncation error ~h² ≈ 1e-12 relative) and its round-off, ~1e-15
/// of g, gives Jacobian errors ~1e-9 relative: Newton then still converges quadratically
/// down to the 1e-14 level.
const FD_STEP: f64 = 1e-6;

/// The iteration stops once the residual is within tolerance and the last step moved no
/// scaled unknown by more than this (the over-actuated optimum is then found to ~1e-9).
const STEP_TOL: f64 = 1e-9;

/// Once an optimizing step moves no scaled unknown by more than this, the remaining
/// iterations only polish the residual (the optimum is then known to about this much).
const OPTIMUM_TOL: f64 = 1e-7;

/// Regularization of the step problem, relative to |J| (see [`qp_step`]).
const RANK_TOL: f64 = 1e-10;

/// Slack (scaled units) before a limit counts as violated.
const BOUND_TOL: f64 = 1e-12;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Side {
    Lower,
    Upper,
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

struct Workspace {
    f: Vec<f64>,
    f_trial: Vec<f64>,
    z_trial: Vec<f64>,
    fp: Vec<f64>,
    fm: Vec<f64>,
    jac: DMatrix<f64>,
    row: Vec<f64>,
}

pub(crate) fn solve(p: &mut Problem, mut z: Vec<f64>, opt: &TrimOptions) -> Result<TrimResult, TrimError> {
    let n = p.n_unknowns;
    let m = p.n_eq;
    let tol = opt.tolerance;
    let mut w = Workspace {
        f: vec![0.0; m],
        f_trial: vec![0.0; m],
        z_trial: vec![0.0; n],
        fp: vec![0.0; m],
        fm: vec![0.0; m],
        jac: DMatrix::zeros(m, n),
        row: vec![0.0; n],
    };
    let converged = |f: &[f64]| norm(&f[..6]) <= tol && f[6..].iter().all(|v| v.abs() <= tol);
    let mut active: Vec<(usize, Side)> = Vec::new();
    p.residual(&z, &mut w.f)?;
    let mut last_step = f64::INFINITY;
    let mut iterations = 0;
    // Phase 1 (optimize) steps toward the reference (anchor 0); phase 2 (polish) takes
    // minimum-norm corrections from the current point (anchor z), which converge the
    // residual quadratically once phase 1 has found the optimum to OPTIMUM_TOL (or stalls).
    // Asked for the trim nearest the start: polishing from the first iteration.
    let mut polish = opt.nearest_to_start;
    // After a failed optimizing line search, one correction step before optimizing again.
    let mut polish_once = false;
    let mut failures = 0;
    let mut stalls = 0;
    let zero = vec![0.0; n];
    while iterations < opt.max_iterations {
        if converged(&w.f) && (polish || last_step <= STEP_TOL) {
            return Ok(p.result(&z, iterations));
        }
        if !polish && (last_step <= OPTIMUM_TOL || iterations >= opt.max_iterations / 2) {
            polish = true;
            if converged(&w.f) {
                return Ok(p.result(&z, iterations));
            }
        }
        iterations += 1;
        jacobian(p, &z, &mut w)?;
        let polishing = polish || polish_once;
        polish_once = false;
        let anchor = if polishing { z.clone() } else { zero.clone() };
        let s = qp_step(p, &w.jac, &z, &w.f, &anchor, &mut active, &mut w.row);
        let mut dz: Vec<f64> = s.iter().zip(&z).map(|(s, z)| s - z).collect();
        let big = dz.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        if !big.is_finite() {
            break;
        }
        if big > MAX_STEP {
            dz.iter_mut().for_each(|v| *v *= MAX_STEP / big);
        }
        // Backtracking on |F|: accept a sufficient decrease, or any point within tolerance.
        let f0 = norm(&w.f);
        let mut t = 1.0;
        let mut accepted = false;
        for _ in 0..40 {
            for j in 0..n {
                w.z_trial[j] = z[j] + t * dz[j];
            }
            if p.residual(&w.z_trial, &mut w.f_trial).is_ok() {
                let ft = norm(&w.f_trial);
                if ft <= (1.0 - 1e-4 * t) * f0 || converged(&w.f_trial) {
                    accepted = true;
                    break;
                }
            }
            t *= 0.5;
        }
        if !accepted {
            if polishing {
                // No descent even for the pure correction: a stationary point of |F|
                // (under-actuated, saturated, or a local minimum), or the noise floor.
                break;
            }
            failures += 1;
            if failures >= 5 {
                polish = true;
            } else {
                polish_once = true;
            }
            continue;
        }
        z.copy_from_slice(&w.z_trial);
        w.f.copy_from_slice(&w.f_trial);
        // Optimizing steps that the line search keeps cutting short: the residual is not
        // smooth there (e.g. a rotor model's kink at zero speed); polish instead.
        if !polishing {
            stalls = if t < 0.3 { stalls + 1 } else { 0 };
            if stalls >= 3 {
                polish = true;
            }
        }
        last_step = t * dz.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    }
    if converged(&w.f) {
        return Ok(p.result(&z, iterations));
    }
    let u = p.effectors(&z);
    Err(TrimError::NotConverged {
        residual_norm: norm(&w.f),
        iterations,
        unbalanced: unbalanced(&w.f),
        at_limits: p.at_limits(&u).into_iter().map(|i| p.ac.effectors[i].name.clone()).collect(),
    })
}

/// The trim equation with the largest residual, named (the residual is F = (u̇, v̇, ẇ, ṗ, q̇,
/// ṙ) in body axes, then the flight-path equations), with its value.
fn unbalanced(f: &[f64]) -> String {
    const NAMES: [(&str, &str, &str); 6] = [
        ("surge", "u̇", "m/s²"),
        ("sway", "v̇", "m/s²"),
        ("heave", "ẇ", "m/s²"),
        ("roll", "ṗ", "rad/s²"),
        ("pitch", "q̇", "rad/s²"),
        ("yaw", "ṙ", "rad/s²"),
    ];
    let Some((k, v)) = f.iter().copied().enumerate().max_by(|a, b| a.1.abs().total_cmp(&b.1.abs())) else {
        return "no equation".into();
    };
    match NAMES.get(k) {
        Some((axis, symbol, unit)) => format!("{axis} ({symbol} = {v:.3e} {unit})"),
        None => format!("the flight path (equation {}: {v:.3e} m/s²)", k + 1),
    }
}

/// A rotor whose speed reaches 0 has no thrust derivative, so Newton could never bring it
/// back: a step may close at most this fraction of the distance to a zero-speed limit
/// (an interior-point "fraction to the boundary" rule, imposed as a moving bound of the
/// step's quadratic problem). A rotor the optimum switches off thus decays geometrically
/// toward 0 and stays usable, until within [`FLOOR_SNAP`] of it (~6 iterations from mid-range).
const FLOOR_FRACTION: f64 = 0.9;

/// Scaled distance below which a zero-speed limit is used as is (1e-6 of the range).
const FLOOR_SNAP: f64 = 1e-6;

/// ∂F/∂z by central differences, one-sided at an effector limit (all-effectors mode): the
/// models are never evaluated outside the limits, where some are not smooth (a rotor's
/// torque in edgewise flow jumps when its speed changes sign).
fn jacobian(p: &mut Problem, z: &[f64], w: &mut Workspace) -> Result<(), TrimError> {
    let n = z.len();
    w.z_trial.copy_from_slice(z);
    for j in 0..n {
        let (lo, hi) = match &p.simple {
            Some(simple) if j < simple.len() => p.scaled_bounds(simple[j]),
            _ => (f64::NEG_INFINITY, f64::INFINITY),
        };
        let (up, down) = if z[j] - FD_STEP < lo {
            (FD_STEP, 0.0)
        } else if z[j] + FD_STEP > hi {
            (0.0, FD_STEP)
        } else {
            (FD_STEP, FD_STEP)
        };
        w.z_trial[j] = z[j] + up;
        let rp = if up > 0.0 {
            p.residual(&w.z_trial, &mut w.fp)
        } else {
            w.fp.copy_from_slice(&w.f);
            Ok(())
        };
        w.z_trial[j] = z[j] - down;
        let rm = if down > 0.0 {
            p.residual(&w.z_trial, &mut w.fm)
        } else {
            w.fm.copy_from_slice(&w.f);
            Ok(())
        };
        w.z_trial[j] = z[j];
        if let Err(TrimError::NonFinite { what }) = rp.and(rm) {
            return Err(TrimError::NonFinite { what: format!("{what} (perturbing {})", p.unknown_names[j]) });
        }
        for i in 0..w.f.len() {
            w.jac[(i, j)] = (w.fp[i] - w.fm[i]) / (up + down);
        }
    }
    Ok(())
}

fn svd(a: DMatrix<f64>) -> Option<SVD<f64, nalgebra::Dyn, nalgebra::Dyn>> {
    SVD::try_new(a, true, true, 1e-15, 10_000)
}

/// Limits of effector i for this step (scaled), with the zero-speed floor of rotors moved to
/// a fraction of the remaining distance; `row` must hold the effector's scaled row.
fn step_bounds(p: &Problem, i: usize, z: &[f64], row: &[f64]) -> (f64, f64) {
    let (lo, hi) = p.scaled_bounds(i);
    if p.floor_effectors.contains(&i) {
        let now: f64 = row.iter().zip(z).map(|(a, b)| a * b).sum();
        let gap = (now - lo).max(0.0);
        // Within FLOOR_SNAP of the limit the rotor is off for all purposes: let it land
        // there, rather than creep through the models' near-zero-speed regime forever.
        let floor = if gap > FLOOR_SNAP { lo + (1.0 - FLOOR_FRACTION) * gap } else { lo };
        (floor, hi)
    } else {
        (lo, hi)
    }
}

/// Null-space basis (n × (n − rank)) of the k×n matrix `a` (k may be 0).
fn null_space(a: &DMatrix<f64>, n: usize) -> Option<DMatrix<f64>> {
    let k = a.nrows().min(n);
    if k == 0 {
        return Some(DMatrix::identity(n, n));
    }
    // Pad to n×n so the SVD returns a complete right basis.
    let mut padded = DMatrix::zeros(n, n);
    padded.rows_mut(0, k).copy_from(&a.rows(0, k));
    let sa = svd(padded)?;
    let eps = 1e-12 * sa.singular_values.max().max(f64::MIN_POSITIVE);
    let rank = sa.singular_values.iter().filter(|v| **v > eps).count();
    let v_t = sa.v_t.as_ref()?;
    Some(v_t.rows(rank, n - rank).transpose())
}

/// The step's quadratic problem, in t = s − anchor (s the new point):
///   min |J t − d|² + ε²|t|²  with  d = J(z − anchor) − F,  lo ≤ r_i·(t + anchor) ≤ hi,
/// solved by a primal active-set method (Nocedal & Wright, *Numerical Optimization*, 2nd
/// ed., algorithm 16.3) from the feasible point t = z − anchor. The tiny ε² = RANK_TOL²·|J|²
/// makes the problem strictly convex, so it has one solution: the least-squares one when
/// the linearized equations cannot be met within the limits, and otherwise (to a relative
/// ε²/σ², far below the trim tolerance, and removed by the polishing steps) the
/// minimum-norm one. Each subproblem is solved in the null space of the working set by an
/// SVD of the stacked matrix [J; εI] (no normal equations, so no squared condition number).
fn qp_step(
    p: &Problem,
    jac: &DMatrix<f64>,
    z: &[f64],
    f: &[f64],
    anchor: &[f64],
    active: &mut Vec<(usize, Side)>,
    row: &mut [f64],
) -> Vec<f64> {
    if let Some(simple) = &p.simple {
        let exact = anchor == z;
        if let Some(s) = qp_simple_bounds(p, simple, jac, z, f, anchor, active, row, exact) {
            return s;
        }
    }
    let n = z.len();
    let m = jac.nrows();
    let av = DVector::from_column_slice(anchor);
    let mut t = DVector::from_column_slice(z) - &av;
    let d = jac * &t - DVector::from_column_slice(f);
    let jn = jac.norm().max(f64::MIN_POSITIVE);
    let eps = RANK_TOL * jn;
    let mut a = DMatrix::zeros(m + n, n);
    a.rows_mut(0, m).copy_from(jac);
    for j in 0..n {
        a[(m + j, j)] = eps;
    }
    let mut b = DVector::zeros(m + n);
    b.rows_mut(0, m).copy_from(&d);

    // Constraints a_c·t ≥ b_c: lower limits (r t ≥ lo − r·anchor), upper (−r t ≥ −(hi − r·anchor)).
    let nb = p.bounded.len();
    let mut normals: Vec<DVector<f64>> = Vec::with_capacity(2 * nb);
    let mut rhs: Vec<f64> = Vec::with_capacity(2 * nb);
    let mut which: Vec<(usize, Side)> = Vec::with_capacity(2 * nb);
    // Effectors that the controls move alike (lift rotors on the same mixers, with equal
    // ranges and limits) give the same constraint: one copy of each, since copies in the
    // working set make it rank-deficient and split the multipliers between them.
    let mut seen: Vec<(DVector<f64>, f64, f64)> = Vec::with_capacity(nb);
    for &i in &p.bounded {
        p.scaled_row(i, row);
        let r = DVector::from_column_slice(row);
        let (lo, hi) = step_bounds(p, i, z, row);
        if seen.iter().any(|(sr, sl, sh)| *sl == lo && *sh == hi && *sr == r) {
            continue;
        }
        seen.push((r.clone(), lo, hi));
        let shift = r.dot(&av);
        normals.push(r.clone());
        rhs.push(lo - shift);
        which.push((i, Side::Lower));
        normals.push(-r);
        rhs.push(-(hi - shift));
        which.push((i, Side::Upper));
    }
    // Make the start feasible (it is, up to rounding) and take the active limits as the
    // initial working set, warm-started by the previous step's.
    let mut working: Vec<usize> = Vec::new();
    for c in 0..normals.len() {
        let slack = normals[c].dot(&t) - rhs[c];
        if slack < 0.0 {
            t += &normals[c] * (-slack / normals[c].norm_squared().max(f64::MIN_POSITIVE));
        }
    }
    for c in 0..normals.len() {
        let slack = normals[c].dot(&t) - rhs[c];
        if slack.abs() <= BOUND_TOL && (active.contains(&which[c]) || slack <= 0.0) {
            working.push(c);
        }
    }
    let max_iter = 4 * (n + normals.len()) + 10;
    // Anti-cycling (a false drop): at a degenerate optimum a multiplier of the order of the
    // ε² curvature is below the round-off of the gradient, so its sign is noise. Dropping a
    // constraint whose multiplier is truly negative gives a step that moves into its feasible
    // side (N&W theorem 16.5); a step that would cross it instead shows the drop was false.
    // The constraint then goes back and is kept at this point (`kept`, cleared on a move),
    // instead of being re-added by a zero-length step and dropped again until max_iter.
    let mut dropped: Option<(usize, usize)> = None;
    let mut kept: Vec<usize> = Vec::new();
    for _ in 0..max_iter {
        let k = working.len();
        let mut aw = DMatrix::zeros(k, n);
        for (r, &c) in working.iter().enumerate() {
            aw.row_mut(r).copy_from(&normals[c].transpose());
        }
        let Some(null) = null_space(&aw, n) else { break };
        let residual = &b - &a * &t;
        let step = if null.ncols() == 0 {
            DVector::zeros(n)
        } else {
            let an = &a * &null;
            let Some(sa) = svd(an) else { break };
            let tol = 1e-14 * sa.singular_values.max().max(f64::MIN_POSITIVE);
            let Ok(y) = sa.solve(&residual, tol) else { break };
            &null * y
        };
        let scale = t.norm().max(1.0);
        let still = step.amax() <= 1e-14 * scale;
        if let Some((pos, c)) = dropped.take() {
            if !still && normals[c].dot(&step) < 0.0 {
                working.insert(pos, c);
                kept.push(c);
                continue;
            }
        }
        if still {
            if k == 0 {
                break;
            }
            // Multipliers: Aᵀ(A t − b) = Σ λ_c a_c, λ ≥ 0 at the optimum.
            let grad = a.transpose() * (&a * &t - &b);
            let Some(sw) = svd(aw.transpose()) else { break };
            let tol = 1e-12 * sw.singular_values.max().max(f64::MIN_POSITIVE);
            let Ok(lambda) = sw.solve(&grad, tol) else { break };
            let (worst, value) = lambda
                .iter()
                .enumerate()
                .filter(|(r, _)| !kept.contains(&working[*r]))
                .fold((0, 0.0f64), |acc, (r, &l)| if l < acc.1 { (r, l) } else { acc });
            if value < -1e-12 * grad.norm().max(eps * eps) {
                dropped = Some((worst, working.remove(worst)));
                continue;
            }
            break;
        }
        // Longest feasible fraction of the step; the blocking limit joins the working set.
        let mut alpha = 1.0;
        let mut blocking = None;
        for c in 0..normals.len() {
            if working.contains(&c) {
                continue;
            }
            let rate = normals[c].dot(&step);
            if rate < 0.0 {
                let slack = normals[c].dot(&t) - rhs[c];
                let limit = (slack.max(0.0)) / -rate;
                if limit < alpha {
                    alpha = limit;
                    blocking = Some(c);
                }
            }
        }
        t += &step * alpha;
        if alpha > 0.0 {
            kept.clear();
        }
        if let Some(c) = blocking {
            working.push(c);
        }
    }
    active.clear();
    active.extend(working.iter().map(|&c| which[c]));
    (t + av).as_slice().to_vec()
}

/// argmin |J t − r|² + ε²|t|² = Jᵀ(JJᵀ + ε²I)⁻¹r. The m×m Cholesky (m ≤ 7) is used when
/// JJᵀ is well conditioned (its pivots within 1e-8 of each other, so the squared condition
/// number costs at most ~1e-8 of relative accuracy, which only slows the last Newton step
/// marginally); otherwise, and when `exact` (polishing), the SVD form V·diag(σ/(σ² + ε²))·Uᵀ·r.
fn ridge(j: DMatrix<f64>, r: &DVector<f64>, eps2: f64, exact: bool) -> Option<DVector<f64>> {
    let m = j.nrows();
    let mut g = &j * j.transpose();
    for i in 0..m {
        g[(i, i)] += eps2;
    }
    if let Some(ch) = g.clone().cholesky().filter(|_| !exact) {
        let l = ch.l_dirty();
        let (lo, hi) = (0..m).fold((f64::INFINITY, 0.0f64), |(a, b), i| (a.min(l[(i, i)].abs()), b.max(l[(i, i)].abs())));
        if lo * lo > 1e-8 * hi * hi {
            let w = ch.solve(r);
            let t = j.transpose() * w;
            if t.iter().all(|v| v.is_finite()) {
                return Some(t);
            }
        }
    }
    let sv = svd(j)?;
    let u = sv.u.as_ref()?;
    let v_t = sv.v_t.as_ref()?;
    let utr = u.transpose() * r;
    let mut y = DVector::zeros(sv.singular_values.len());
    for (q, &sigma) in sv.singular_values.iter().enumerate() {
        y[q] = sigma / (sigma * sigma + eps2) * utr[q];
    }
    Some(v_t.transpose() * y)
}

/// [`qp_step`] when every limit bounds one unknown (all-effectors mode): the same primal
/// active-set method, where the working set fixes unknowns at their limits and each
/// subproblem is a ridge regression on the free columns of J, solved by the SVD of that
/// 6–7-row block: t_F = V·diag(σ/(σ² + ε²))·Uᵀ·r.
#[allow(clippy::too_many_arguments)]
fn qp_simple_bounds(
    p: &Problem,
    simple: &[usize],
    jac: &DMatrix<f64>,
    z: &[f64],
    f: &[f64],
    anchor: &[f64],
    active: &mut Vec<(usize, Side)>,
    row: &mut [f64],
    exact: bool,
) -> Option<Vec<f64>> {
    let n = z.len();
    let m = jac.nrows();
    let nc = simple.len();
    // Bounds of t = s − anchor per unknown (attitude unknowns unbounded).
    let mut lo = vec![f64::NEG_INFINITY; n];
    let mut hi = vec![f64::INFINITY; n];
    for k in 0..nc {
        let i = simple[k];
        p.scaled_row(i, row);
        let (l, h) = step_bounds(p, i, z, row);
        lo[k] = l - anchor[k];
        hi[k] = h - anchor[k];
    }
    let mut t: Vec<f64> = z.iter().zip(anchor).map(|(a, b)| a - b).collect();
    for k in 0..n {
        t[k] = t[k].clamp(lo[k], hi[k].max(lo[k]));
    }
    let tv = DVector::from_column_slice(&z.iter().zip(anchor).map(|(a, b)| a - b).collect::<Vec<_>>());
    let d = jac * &tv - DVector::from_column_slice(f);
    let eps = RANK_TOL * jac.norm().max(f64::MIN_POSITIVE);
    let eps2 = eps * eps;
    // Working set: 0 free, −1 at lower, +1 at upper.
    let mut fixed = vec![0i8; n];
    for k in 0..nc {
        let i = simple[k];
        let warm_lo = active.contains(&(i, Side::Lower));
        let warm_hi = active.contains(&(i, Side::Upper));
        if (t[k] - lo[k]).abs() <= BOUND_TOL && (warm_lo || t[k] <= lo[k]) {
            fixed[k] = -1;
        } else if (hi[k] - t[k]).abs() <= BOUND_TOL && (warm_hi || t[k] >= hi[k]) {
            fixed[k] = 1;
        }
    }
    let max_iter = 4 * n + 10;
    let mut free_cols: Vec<usize> = Vec::with_capacity(n);
    for _ in 0..max_iter {
        free_cols.clear();
        free_cols.extend((0..n).filter(|&k| fixed[k] == 0));
        // r = d − J_W t_W.
        let mut r = d.clone();
        for k in 0..n {
            if fixed[k] != 0 {
                for i in 0..m {
                    r[i] -= jac[(i, k)] * t[k];
                }
            }
        }
        let mut target = vec![0.0; n];
        if !free_cols.is_empty() {
            let jf = DMatrix::from_fn(m, free_cols.len(), |i, c| jac[(i, free_cols[c])]);
            let tf = ridge(jf, &r, eps2, exact)?;
            for (c, &k) in free_cols.iter().enumerate() {
                target[k] = tf[c];
            }
        }
        for k in 0..n {
            if fixed[k] != 0 {
                target[k] = t[k];
            }
        }
        let step: Vec<f64> = target.iter().zip(&t).map(|(a, b)| a - b).collect();
        let scale = t.iter().fold(1.0f64, |a, v| a.max(v.abs()));
        if step.iter().all(|v| v.abs() <= 1e-14 * scale) {
            // Multipliers: the gradient of |J t − d|² + ε²|t|² at a fixed unknown must
            // point into the feasible side (≥ 0 at a lower limit, ≤ 0 at an upper one).
            let tv = DVector::from_column_slice(&t);
            let res = jac * &tv - &d;
            let mut worst: Option<(usize, f64)> = None;
            let gnorm = (jac.transpose() * &res).norm().max(eps2);
            for k in 0..n {
                if fixed[k] == 0 {
                    continue;
                }
                let g = jac.column(k).dot(&res) + eps2 * t[k];
                let wrong = if fixed[k] < 0 { -g } else { g };
                if wrong > 1e-12 * gnorm && worst.is_none_or(|(_, w)| wrong > w) {
                    worst = Some((k, wrong));
                }
            }
            match worst {
                Some((k, _)) => {
                    fixed[k] = 0;
                    continue;
                }
                None => break,
            }
        }
        // Ratio test on the free bounded unknowns.
        let mut alpha = 1.0;
        let mut blocking: Option<(usize, i8)> = None;
        for &k in &free_cols {
            if step[k] < 0.0 && lo[k].is_finite() {
                let a = ((t[k] - lo[k]).max(0.0)) / -step[k];
                if a < alpha {
                    alpha = a;
                    blocking = Some((k, -1));
                }
            } else if step[k] > 0.0 && hi[k].is_finite() {
                let a = ((hi[k] - t[k]).max(0.0)) / step[k];
                if a < alpha {
                    alpha = a;
                    blocking = Some((k, 1));
                }
            }
        }
        for k in 0..n {
            t[k] += alpha * step[k];
        }
        if let Some((k, side)) = blocking {
            t[k] = if side < 0 { lo[k] } else { hi[k] };
            fixed[k] = side;
        }
    }
    active.clear();
    for k in 0..nc {
        match fixed[k] {
            -1 => active.push((simple[k], Side::Lower)),
            1 => active.push((simple[k], Side::Upper)),
            _ => {}
        }
    }
    Some(t.iter().zip(anchor).map(|(a, b)| a + b).collect())
}
