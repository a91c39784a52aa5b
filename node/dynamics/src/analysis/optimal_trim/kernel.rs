//! The paper's kernel search (module doc of `optimal_trim`, steps 1 to 5): steepest
//! descent in the kernel of [J; active limits], line searches brought back into the tube,
//! the exploratory directions and the funnel stages.
#![allow(clippy::needless_range_loop)] // index loops over matrix columns read best here

use nalgebra::{DMatrix, DVector};

use super::local::{Local, LocalResult, FEAS_TOL};
use crate::analysis::linear::{correction, lstsq, norm, null_space, ratio_test, stacked, Limit, Split};

struct Stage {
    p: f64,
    k: f64,
    h0: f64,
    h_min: f64,
}

/// A start is abandoned (multi-start pruning) when, at a check every `PRUNE_EVERY`
/// iterations, its exact criterion is more than `PRUNE_MARGIN` (relative) above the best
/// optimum of the earlier starts and the decrease since the last check, kept up, would
/// need more than `PRUNE_HORIZON` checks to close the gap. Descent slows down near an
/// optimum, so the linear extrapolation is optimistic: a start is dropped only when it
/// could not plausibly catch up. The result stays a trim within p (no worse than its start).
const PRUNE_EVERY: usize = 10;
const PRUNE_MARGIN: f64 = 0.1;
const PRUNE_HORIZON: f64 = 10.0;

/// The gradient line search's first trial is this many times the previous accepted step
/// (at most the stage's step size h).
const LS_GROWTH: f64 = 2.0;

/// `bound`: the best (exact, normalised) optimum of the earlier starts, for pruning.
pub(super) fn kernel_search(local: &mut Local, z0: &[f64], p_final: f64, max_iterations: usize, bound: Option<f64>) -> Option<LocalResult> {
    let smooth = local.terms.smooth();
    let stages: Vec<Stage> = if smooth {
        vec![
            Stage { p: (1e2 * p_final).min(1e-4), k: f64::INFINITY, h0: 0.05, h_min: 1e-4 },
            Stage { p: p_final, k: f64::INFINITY, h0: 0.01, h_min: 1e-7 },
        ]
    } else {
        // Two smoothing stages; the exact minimax SQP (in `optimal_trim`) is the last one.
        [8.0, 32.0]
            .iter()
            .enumerate()
            .map(|(i, &k)| Stage {
                p: if i < 1 { (1e2 * p_final).min(1e-4) } else { p_final },
                k,
                h0: 0.05 / (1 << (2 * i)) as f64,
                h_min: 1e-4 / (1 << (2 * i)) as f64,
            })
            .collect()
    };
    let mut z = z0.to_vec();
    let mut iterations = 0;
    let mut last_check = local.eval(z0, f64::INFINITY)?;
    'search: for stage in &stages {
        let mut h = stage.h0;
        let mut stalls = 0;
        let mut t_prev: Option<f64> = None;
        for _ in 0..max_iterations {
            iterations += 1;
            if let Some(b) = bound.filter(|_| iterations % PRUNE_EVERY == 0) {
                let v = local.eval(&z, f64::INFINITY)?;
                let gap = v - b;
                if gap > PRUNE_MARGIN * b.abs() && (last_check - v) * PRUNE_HORIZON < gap {
                    break 'search;
                }
                last_check = v;
            }
            local.restore(&mut z, stage.p, 8)?;
            let phi0 = local.eval(&z, stage.k)?;
            let (jac, g) = local.derivatives(&z, stage.k, true)?;
            let active = local.active(&z);
            let (dir, active, corr) = descent(&jac, &g, &local.space.limits, active, z.len());
            let mut best: Option<(Vec<f64>, f64)> = None;
            let dmax = dir.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            if dmax > 1e-12 {
                let d: Vec<f64> = dir.iter().map(|v| v / dmax).collect();
                // First trial a few times the last accepted step (Nocedal & Wright §3.5's
                // initial step): in the narrow valleys the accepted steps stay well below h,
                // and starting at h cost a dozen divisions by three per iteration.
                let t0 = t_prev.map_or(h, |t| h.min(LS_GROWTH * t));
                best = line_search(local, &corr, &z, phi0, &d, t0, stage).map(|(zs, v, t)| {
                    t_prev = Some(t);
                    (zs, v)
                });
            }
            if best.is_none() {
                // Exploratory directions: ± each kernel basis vector.
                let basis = null_space(&stacked(&jac, &local.space.limits, &active, z.len()), z.len());
                let mut cand: Option<(Vec<f64>, f64, Vec<f64>)> = None;
                for c in 0..basis.ncols() {
                    for sign in [1.0, -1.0] {
                        let d: Vec<f64> = basis.column(c).iter().map(|v| sign * v).collect();
                        let dm = d.iter().fold(0.0f64, |a, v| a.max(v.abs())).max(1e-300);
                        let d: Vec<f64> = d.iter().map(|v| v / dm).collect();
                        let tmax = ratio_test(&local.space.limits, &z, &d).min(h);
                        if tmax <= 1e-14 {
                            continue;
                        }
                        let zt: Vec<f64> = z.iter().zip(&d).map(|(a, b)| a + tmax * b).collect();
                        if let Some((zs, v)) = settle(local, &corr, zt, stage) {
                            if v < phi0 - 1e-13 * phi0.abs() && cand.as_ref().is_none_or(|c| v < c.1) {
                                cand = Some((zs, v, d));
                            }
                        }
                    }
                }
                if let Some((zs, v, d)) = cand {
                    best =
                        line_search(local, &corr, &z, phi0, &d, h, stage).map(|(zs, v, _)| (zs, v)).filter(|b| b.1 < v).or(Some((zs, v)));
                }
            }
            match best {
                Some((zn, v)) => {
                    if phi0 - v <= 1e-10 * phi0.abs().max(1e-12) {
                        stalls += 1;
                    } else {
                        stalls = 0;
                    }
                    z = zn;
                    if stalls >= 3 {
                        break;
                    }
                }
                None => {
                    h /= 4.0;
                    if h < stage.h_min {
                        break;
                    }
                }
            }
        }
    }
    local.restore(&mut z, p_final.min(1e-9), 6)?;
    // The wider tubes of the first stages may have ended slightly off the manifold and,
    // once restored, above the start: never return worse than the start.
    let v_end = local.eval(&z, f64::INFINITY).filter(|_| norm(&local.f) <= p_final);
    let v_start = local.eval(z0, f64::INFINITY).filter(|_| norm(&local.f) <= p_final);
    if let (Some(a), Some(b)) = (v_end, v_start) {
        if b < a {
            z = z0.to_vec();
        }
    }
    Some(LocalResult { z, iterations })
}

/// Steepest descent −P·g in the kernel of [J; active limits], releasing active limits
/// with a negative multiplier; also returns the final active set and the correction
/// C = N_A (J N_A)⁺ for it ([`correction`]). The kernel basis (for the exploratory
/// directions) is left to [`null_space`] of [`stacked`]: most iterations do not need it.
fn descent(
    jac: &DMatrix<f64>,
    g: &[f64],
    limits: &[Limit],
    mut active: Vec<(usize, f64)>,
    n: usize,
) -> (Vec<f64>, Vec<(usize, f64)>, DMatrix<f64>) {
    let m = jac.nrows();
    let gv = DVector::from_column_slice(g);
    let gn = gv.norm().max(1e-300);
    loop {
        // The multipliers of the active limits decide which one to release.
        let (d, w, c) = if let Some(f) = Split::new(jac, limits, &active, n) {
            let d: Vec<f64> = f.project(g).iter().map(|v| -v).collect();
            (d, f.multipliers(jac, g), Some(f))
        } else {
            let mm = stacked(jac, limits, &active, n);
            let basis = null_space(&mm, n);
            let d = -(&basis * (basis.transpose() * &gv));
            // g = Mᵀ w + P g: multipliers of the active limits are w[m..].
            let w = if active.is_empty() { None } else { lstsq(&mm.transpose(), &gv) };
            (d.as_slice().to_vec(), w.map_or_else(Vec::new, |w| w.iter().skip(m).copied().collect()), None)
        };
        let corr_for = |active: &[(usize, f64)]| c.as_ref().map_or_else(|| correction(jac, limits, active, n), Split::correction);
        if w.len() < active.len() {
            return (d, active.clone(), corr_for(&active));
        }
        let (worst, value) = (0..active.len()).fold((0, 0.0f64), |acc, r| if w[r] < acc.1 { (r, w[r]) } else { acc });
        if value < -1e-9 * gn {
            active.remove(worst);
            continue;
        }
        let c = corr_for(&active);
        return (d, active, c);
    }
}

/// Brings a trial point into the tube |F| ≤ p by chord corrections; None if it cannot or
/// leaves the limits.
fn settle(local: &mut Local, corr: &DMatrix<f64>, mut z: Vec<f64>, stage: &Stage) -> Option<(Vec<f64>, f64)> {
    for it in 0..4 {
        let v = local.eval(&z, stage.k)?;
        if norm(&local.f) <= stage.p {
            return (local.space.violation(&z) <= FEAS_TOL).then_some((z, v));
        }
        if it == 3 {
            return None;
        }
        let dz = corr * DVector::from_column_slice(&local.f);
        for j in 0..z.len() {
            z[j] -= dz[j];
        }
    }
    None
}

/// Line search along the unit (max-norm) direction d from z: doubling while it improves,
/// thirds while it does not, then one quadratic interpolation through the best point and
/// its neighbours.
fn line_search(
    local: &mut Local,
    corr: &DMatrix<f64>,
    z: &[f64],
    phi0: f64,
    d: &[f64],
    h: f64,
    stage: &Stage,
) -> Option<(Vec<f64>, f64, f64)> {
    let t_max = ratio_test(&local.space.limits, z, d);
    if t_max <= 1e-14 {
        return None;
    }
    let mut tried: Vec<(f64, f64)> = vec![(0.0, phi0)];
    let mut best: Option<(f64, Vec<f64>, f64)> = None;
    let trial = |local: &mut Local, t: f64, tried: &mut Vec<(f64, f64)>| -> Option<(Vec<f64>, f64)> {
        let zt: Vec<f64> = z.iter().zip(d).map(|(a, b)| a + t * b).collect();
        let r = settle(local, corr, zt, stage);
        if let Some((_, v)) = &r {
            tried.push((t, *v));
        }
        r
    };
    let improves = |v: f64, best: &Option<(f64, Vec<f64>, f64)>| v < best.as_ref().map_or(phi0 - 1e-14 * phi0.abs(), |b| b.2);
    let mut t = h.min(t_max);
    if let Some((zs, v)) = trial(local, t, &mut tried).filter(|(_, v)| improves(*v, &best)) {
        best = Some((t, zs, v));
        for _ in 0..10 {
            let t2 = (2.0 * t).min(t_max);
            if t2 <= t * (1.0 + 1e-12) {
                break;
            }
            match trial(local, t2, &mut tried) {
                Some((zs, v)) if improves(v, &best) => {
                    best = Some((t2, zs, v));
                    t = t2;
                }
                _ => break,
            }
        }
    } else {
        for _ in 0..14 {
            t /= 3.0;
            if let Some((zs, v)) = trial(local, t, &mut tried).filter(|(_, v)| improves(*v, &best)) {
                best = Some((t, zs, v));
                break;
            }
        }
    }
    let (tb, _, _) = best.as_ref()?;
    let tb = *tb;
    // Quadratic through the best and its nearest tried neighbours on each side.
    tried.sort_by(|a, b| a.0.total_cmp(&b.0));
    if let Some(i) = tried.iter().position(|p| p.0 == tb) {
        if i > 0 && i + 1 < tried.len() {
            let (t0, f0) = tried[i - 1];
            let (t1, f1) = tried[i];
            let (t2, f2) = tried[i + 1];
            let den = (t0 - t1) * (t0 - t2) * (t1 - t2);
            if den.abs() > 0.0 {
                let a = (t2 * (f1 - f0) + t1 * (f0 - f2) + t0 * (f2 - f1)) / den;
                let b = (t2 * t2 * (f0 - f1) + t1 * t1 * (f2 - f0) + t0 * t0 * (f1 - f2)) / den;
                if a > 0.0 {
                    let tv = -b / (2.0 * a);
                    if tv > t0 && tv < t2 && (tv - t1).abs() > 1e-6 * t1 {
                        if let Some((zs, v)) = trial(local, tv.min(t_max), &mut tried) {
                            if improves(v, &best) {
                                best = Some((tv, zs, v));
                            }
                        }
                    }
                }
            }
        }
    }
    best.map(|(t, zs, v)| (zs, v, t))
}
