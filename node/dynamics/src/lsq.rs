//! Bounded nonlinear least squares (Levenberg–Marquardt), for the model fits of paper 5.3
//! ("grey model": airfoil parameters, performance-model coefficients, BEMT airfoils).
//!
//! Minimises ½‖r(p)‖² for p inside a box [lower, upper]. Marquardt's scaled damping
//! (JᵀJ + μ·diag(JᵀJ))·δ = −Jᵀr (Marquardt 1963; Nocedal & Wright, *Numerical
//! Optimization*, §10.3), steps projected onto the box, μ divided by 3 after an accepted step
//! and multiplied by 4 after a rejected one. The Jacobian is by forward differences (a
//! backward difference at an upper bound), step 1e-6·(|p| + scale).

use nalgebra::{DMatrix, DVector};

/// Why a fit could not run.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum LsqError {
    #[error("parameter vectors differ in length: start {start}, lower {lower}, upper {upper}, scale {scale}")]
    Dimensions { start: usize, lower: usize, upper: usize, scale: usize },
    #[error("parameter {index}: bounds [{lower}, {upper}] are empty or not finite")]
    Bounds { index: usize, lower: f64, upper: f64 },
    #[error("no residuals to fit")]
    NoResiduals,
    #[error("residual {index} is not finite at the starting point")]
    NonFiniteStart { index: usize },
}

/// Stopping rules.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LsqOptions {
    pub max_iterations: usize,
    /// Stop when an accepted step lowers the cost by less than this fraction.
    pub relative_cost_tolerance: f64,
}

impl Default for LsqOptions {
    fn default() -> Self {
        Self { max_iterations: 200, relative_cost_tolerance: 1e-10 }
    }
}

/// The result of a fit.
#[derive(Clone, Debug, PartialEq)]
pub struct LsqReport {
    pub params: Vec<f64>,
    /// ½‖r‖² at `params`.
    pub cost: f64,
    /// Residuals at `params`.
    pub residuals: Vec<f64>,
    pub iterations: usize,
}

impl LsqReport {
    /// Root mean square of the residuals.
    pub fn rms(&self) -> f64 {
        (2.0 * self.cost / self.residuals.len() as f64).sqrt()
    }
}

/// Fits `p` so that `residuals(p, r)` (which fills `r`, of length `m`) is least in the
/// 2-norm. `scale` gives each parameter's typical size (finite-difference steps). Residuals
/// that turn non-finite during the search reject the step.
pub fn levenberg_marquardt<F>(
    mut residuals: F,
    start: &[f64],
    lower: &[f64],
    upper: &[f64],
    scale: &[f64],
    m: usize,
    options: &LsqOptions,
) -> Result<LsqReport, LsqError>
where
    F: FnMut(&[f64], &mut [f64]),
{
    let n = start.len();
    if lower.len() != n || upper.len() != n || scale.len() != n {
        return Err(LsqError::Dimensions { start: n, lower: lower.len(), upper: upper.len(), scale: scale.len() });
    }
    for i in 0..n {
        if !(lower[i].is_finite() && upper[i].is_finite() && lower[i] <= upper[i]) {
            return Err(LsqError::Bounds { index: i, lower: lower[i], upper: upper[i] });
        }
    }
    if m == 0 {
        return Err(LsqError::NoResiduals);
    }
    let clamp = |p: &mut [f64]| {
        for i in 0..n {
            p[i] = p[i].clamp(lower[i], upper[i]);
        }
    };
    let cost_of = |r: &[f64]| -> f64 {
        let c = 0.5 * r.iter().map(|x| x * x).sum::<f64>();
        if c.is_finite() {
            c
        } else {
            f64::INFINITY
        }
    };
    let mut p = start.to_vec();
    clamp(&mut p);
    let mut r = vec![0.0; m];
    residuals(&p, &mut r);
    if let Some(index) = r.iter().position(|x| !x.is_finite()) {
        return Err(LsqError::NonFiniteStart { index });
    }
    let mut cost = cost_of(&r);
    let mut mu = 1e-3;
    let mut jac = DMatrix::<f64>::zeros(m, n);
    let mut r_try = vec![0.0; m];
    let mut p_try = vec![0.0; n];
    let mut iterations = 0;
    'outer: while iterations < options.max_iterations {
        iterations += 1;
        // Jacobian by finite differences.
        for j in 0..n {
            let mut h = 1e-6 * (p[j].abs() + scale[j].abs().max(1e-12));
            if p[j] + h > upper[j] {
                h = -h;
            }
            p_try.copy_from_slice(&p);
            p_try[j] += h;
            residuals(&p_try, &mut r_try);
            for i in 0..m {
                jac[(i, j)] = (r_try[i] - r[i]) / h;
            }
        }
        let jt = jac.transpose();
        let jtj = &jt * &jac;
        let g = &jt * DVector::from_column_slice(&r);
        if g.amax() == 0.0 {
            break;
        }
        // Inner loop: raise the damping until a step lowers the cost.
        for _ in 0..40 {
            let mut a = jtj.clone();
            for k in 0..n {
                a[(k, k)] += mu * jtj[(k, k)].max(1e-12);
            }
            let Some(chol) = a.cholesky() else {
                mu *= 4.0;
                continue;
            };
            let delta = chol.solve(&(-&g));
            for k in 0..n {
                p_try[k] = p[k] + delta[k];
            }
            clamp(&mut p_try);
            residuals(&p_try, &mut r_try);
            let c_try = cost_of(&r_try);
            if c_try < cost {
                let gain = (cost - c_try) / cost.max(f64::MIN_POSITIVE);
                p.copy_from_slice(&p_try);
                r.copy_from_slice(&r_try);
                cost = c_try;
                mu = (mu / 3.0).max(1e-12);
                if gain < options.relative_cost_tolerance {
                    break 'outer;
                }
                continue 'outer;
            }
            mu *= 4.0;
            if mu > 1e16 {
                break 'outer;
            }
        }
        break;
    }
    Ok(LsqReport { params: p, cost, residuals: r, iterations })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fits_an_exponential_decay_exactly() {
        // y = 2.5 e^{-1.3 t} + 0.4, noiseless: the fit must recover the parameters to 1e-6.
        let t: Vec<f64> = (0..30).map(|i| 0.1 * i as f64).collect();
        let y: Vec<f64> = t.iter().map(|t| 2.5 * (-1.3 * t).exp() + 0.4).collect();
        let rep = levenberg_marquardt(
            |p, r| {
                for i in 0..t.len() {
                    r[i] = p[0] * (-p[1] * t[i]).exp() + p[2] - y[i];
                }
            },
            &[1.0, 0.5, 0.0],
            &[0.0, 0.0, -1.0],
            &[10.0, 10.0, 1.0],
            &[1.0, 1.0, 1.0],
            t.len(),
            &LsqOptions::default(),
        )
        .unwrap();
        for (got, want) in rep.params.iter().zip([2.5, 1.3, 0.4]) {
            assert!((got - want).abs() < 1e-6, "{:?}", rep.params);
        }
        assert!(rep.rms() < 1e-8);
    }

    #[test]
    fn respects_bounds() {
        // Unconstrained minimum at p = 3; the box stops it at 2.
        let rep = levenberg_marquardt(|p, r| r[0] = p[0] - 3.0, &[0.0], &[-1.0], &[2.0], &[1.0], 1, &LsqOptions::default()).unwrap();
        assert_eq!(rep.params[0], 2.0);
    }

    #[test]
    fn rejects_bad_input() {
        let f = |_: &[f64], r: &mut [f64]| r[0] = f64::NAN;
        let o = LsqOptions::default();
        assert!(matches!(levenberg_marquardt(f, &[0.0], &[1.0], &[0.0], &[1.0], 1, &o), Err(LsqError::Bounds { index: 0, .. })));
        assert!(matches!(levenberg_marquardt(f, &[0.0], &[-1.0], &[1.0], &[1.0], 1, &o), Err(LsqError::NonFiniteStart { index: 0 })));
        assert!(matches!(levenberg_marquardt(f, &[0.0, 1.0], &[-1.0], &[1.0], &[1.0], 1, &o), Err(LsqError::Dimensions { .. })));
    }
}
