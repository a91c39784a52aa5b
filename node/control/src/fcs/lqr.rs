//! Discrete LQR: zero-order-hold discretisation and the discrete algebraic Riccati equation
//! solved by the structure-preserving doubling algorithm (SDA).
//!
//! DARE: X = AᵀXA − AᵀXB(R + BᵀXB)⁻¹BᵀXA + Q, gain K = (R + BᵀXB)⁻¹BᵀXA, u = −K·x.
//! SDA (E. K.-W. Chu, H.-Y. Fan, W.-W. Lin, C.-S. Wang, "Structure-preserving algorithms
//! for periodic discrete-time algebraic Riccati equations", Int. J. Control 77(8), 2004,
//! 767–788; convergence: W.-W. Lin, S.-F. Xu, SIAM J. Matrix Anal. Appl. 28(1), 2006,
//! 26–39): with A₀ = A, G₀ = BR⁻¹Bᵀ, H₀ = Q and Wₖ = I + GₖHₖ,
//!   Aₖ₊₁ = Aₖ Wₖ⁻¹ Aₖ,  Gₖ₊₁ = Gₖ + Aₖ Wₖ⁻¹ Gₖ Aₖᵀ,  Hₖ₊₁ = Hₖ + Aₖᵀ Hₖ Wₖ⁻¹ Aₖ,
//! Hₖ → X quadratically (each iteration doubles the horizon: 2ᵏ steps) when (A, B) is
//! stabilisable and (Q^½, A) detectable. At dt = 1 ms a loop with a 10 s time constant
//! needs about log₂(10⁴) ≈ 14 doublings.

use nalgebra::DMatrix;

/// Most SDA doublings (2⁶⁰ steps: far beyond any horizon that matters).
const MAX_DOUBLINGS: usize = 60;

/// Zero-order-hold discretisation of ẋ = A x + B u over `dt`: the exponential of the
/// block matrix [[A, B], [0, 0]]·dt is [[Φ, Γ], [0, I]] (e.g. Franklin, Powell & Workman,
/// *Digital Control of Dynamic Systems*, 3rd ed., §4.3.3).
pub fn zoh(a: &DMatrix<f64>, b: &DMatrix<f64>, dt: f64) -> (DMatrix<f64>, DMatrix<f64>) {
    let n = a.nrows();
    let m = b.ncols();
    let mut big = DMatrix::zeros(n + m, n + m);
    big.view_mut((0, 0), (n, n)).copy_from(&(a * dt));
    big.view_mut((0, n), (n, m)).copy_from(&(b * dt));
    let e = big.exp();
    (e.view((0, 0), (n, n)).into_owned(), e.view((0, n), (n, m)).into_owned())
}

/// The stabilising solution of the DARE by SDA (see the module doc).
pub fn dare(a: &DMatrix<f64>, b: &DMatrix<f64>, q: &DMatrix<f64>, r: &DMatrix<f64>) -> Result<DMatrix<f64>, String> {
    let n = a.nrows();
    let r_inv = r.clone().try_inverse().ok_or("the control weight R is singular")?;
    let mut ak = a.clone();
    let mut gk = b * r_inv * b.transpose();
    let mut hk = q.clone();
    let id = DMatrix::<f64>::identity(n, n);
    for _ in 0..MAX_DOUBLINGS {
        let w = &id + &gk * &hk;
        let w_lu = w.lu();
        let w_inv_a = w_lu.solve(&ak).ok_or("SDA: I + G·H is singular")?;
        let w_inv_g = w_lu.solve(&gk).ok_or("SDA: I + G·H is singular")?;
        let h_next = &hk + ak.transpose() * &hk * &w_inv_a;
        let g_next = &gk + &ak * w_inv_g * ak.transpose();
        let a_next = &ak * w_inv_a;
        let change = (&h_next - &hk).norm();
        let scale = h_next.norm().max(f64::MIN_POSITIVE);
        if !change.is_finite() {
            return Err("SDA diverged (non-finite iterate)".into());
        }
        hk = h_next;
        gk = g_next;
        ak = a_next;
        if change <= 1e-13 * scale {
            // Symmetrise the round-off.
            return Ok((&hk + hk.transpose()) * 0.5);
        }
    }
    Err(format!("SDA did not converge in {MAX_DOUBLINGS} doublings (unstabilisable or undetectable axis?)"))
}

/// Discrete LQR gain K (u = −K·x) and the spectral radius of the closed loop A − B·K.
pub fn dlqr(a: &DMatrix<f64>, b: &DMatrix<f64>, q: &DMatrix<f64>, r: &DMatrix<f64>) -> Result<(DMatrix<f64>, f64), String> {
    let x = dare(a, b, q, r)?;
    let s = r + b.transpose() * &x * b;
    let k = s.lu().solve(&(b.transpose() * &x * a)).ok_or("R + BᵀXB is singular")?;
    let rho = spectral_radius(&(a - b * &k));
    if rho.is_nan() || rho >= 1.0 {
        return Err(format!("closed loop not stable (spectral radius {rho:.6})"));
    }
    Ok((k, rho))
}

/// Largest eigenvalue modulus.
pub fn spectral_radius(m: &DMatrix<f64>) -> f64 {
    m.complex_eigenvalues().iter().map(|c| c.norm()).fold(0.0, f64::max)
}

/// Bryson's rule (Bryson & Ho, *Applied Optimal Control*, 1975, §5.4; Franklin, Powell &
/// Emami-Naeini, *Feedback Control of Dynamic Systems*, §7.6): Qᵢᵢ = 1/xᵢ,max²,
/// Rⱼⱼ = 1/uⱼ,max². An infinite maximum gives a zero weight.
pub fn bryson(max: &[f64]) -> DMatrix<f64> {
    DMatrix::from_diagonal(&nalgebra::DVector::from_iterator(
        max.len(),
        max.iter().map(|&m| if m.is_finite() { 1.0 / (m * m) } else { 0.0 }),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Scalar DARE in closed form: x = a²x − a²b²x²/(r + b²x) + q.
    #[test]
    fn scalar_dare_matches_closed_form() {
        let (a, b, q, r) = (1.2, 0.5, 2.0, 0.3);
        let x = dare(
            &DMatrix::from_element(1, 1, a),
            &DMatrix::from_element(1, 1, b),
            &DMatrix::from_element(1, 1, q),
            &DMatrix::from_element(1, 1, r),
        )
        .unwrap()[(0, 0)];
        let residual = a * a * x - a * a * b * b * x * x / (r + b * b * x) + q - x;
        assert!(residual.abs() < 1e-10 * x, "residual {residual}");
        assert!(x > 0.0);
    }

    /// A double integrator at 1 ms: the DARE residual of the SDA solution is at round-off
    /// level and the closed loop is stable; ZOH of the double integrator is exact.
    #[test]
    fn double_integrator_at_one_millisecond() {
        let dt = 1e-3;
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
        let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
        let (phi, gamma) = zoh(&a, &b, dt);
        assert!((phi[(0, 1)] - dt).abs() < 1e-15);
        assert!((gamma[(0, 0)] - dt * dt / 2.0).abs() < 1e-15);
        let q = bryson(&[0.01, 0.1]);
        let r = bryson(&[1.0]);
        let x = dare(&phi, &gamma, &q, &r).unwrap();
        let s = &r + gamma.transpose() * &x * &gamma;
        let res = phi.transpose() * &x * &phi - phi.transpose() * &x * &gamma * s.try_inverse().unwrap() * gamma.transpose() * &x * &phi
            + &q
            - &x;
        assert!(res.norm() < 1e-8 * x.norm(), "DARE residual {}", res.norm());
        let (k, rho) = dlqr(&phi, &gamma, &q, &r).unwrap();
        assert!(rho < 1.0);
        // Continuous-time LQR of the double integrator: K = [√(q1/r), √(2√(q1/r) + q2/r)]
        // (q1 = 10⁴, q2 = 100, r = 1): [100, √300]; the 1 ms discrete gain is within 1 %.
        assert!((k[(0, 0)] - 100.0).abs() < 1.0, "{k}");
        assert!((k[(0, 1)] - 300f64.sqrt()).abs() < 0.2, "{k}");
    }
}
