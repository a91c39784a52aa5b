//! The paper's LMI option (section 8): a state feedback U = K·X such that Ẋ = (A + BK)·X is
//! stable, "(A + BK)ᵀP + P(A + BK) < 0 and should be solved with P > 0". Here with a decay
//! rate α (every closed-loop mode decays at least as e^(−αt)):
//!   P ≻ 0,   (A + BK)ᵀP + P(A + BK) + 2αP ≺ 0.
//!
//! With Q = P⁻¹ and Y = K·Q the inequality is the LMI AQ + QAᵀ + BY + YᵀBᵀ + 2αQ ≺ 0 in
//! (Q, Y) (Boyd, El Ghaoui, Feron & Balakrishnan, *Linear Matrix Inequalities in System and
//! Control Theory*, SIAM 1994, §7.2.1). A point of it is given by the Riccati equation of
//! the shifted system (A + αI, B) with positive definite weights: its solution X and
//! K = −R⁻¹BᵀX satisfy (A + αI + BK)ᵀX + X(A + αI + BK) = −(Q_w + KᵀRK) ≺ 0, so P = X is a
//! certificate (the same reference, §7.2.1: the LMI is feasible exactly when the shifted
//! pair is stabilisable). The weights are the LQR's ([`super::lqr::Weights`]) with every
//! state weighted (an unweighted element state gets a small weight), so the inequality is
//! strict.
//!
//! Whatever produced K and P, [`certify`] checks them afterwards, independently: the
//! eigenvalues of P (symmetric, nalgebra) are positive and those of the Lyapunov expression
//! L = (A + BK)ᵀP + P(A + BK) + 2αP are below −[`CERTIFICATE_MARGIN`]·λ_max(P).
//!
//! With the `sdp` feature the design is the solution of the LMI itself on clarabel's PSD
//! cone (module `lmi_sdp`: the decay-rate LMI with the LQR cost bound, whose optimum is
//! the Riccati point), and the Riccati point is its cross-check
//! ([`LmiDesign::riccati_difference`]). That cone needs a BLAS/LAPACK library (the system
//! OpenBLAS, linked by the build script), so the feature is off by default. Either way the
//! certificate, not the solver, is what the design rests on.

use nalgebra::DMatrix;

use super::care;
use super::lqr::Weights;
pub use super::plant::Certificate;
use super::plant::{Controller, Plant, Reference, StateFeedback};
use crate::error::ControlError;

/// The decay rate α of the design, 1/s.
pub const DEFAULT_DECAY_RATE_PER_S: f64 = 0.2;
/// The relative margin of the Lyapunov inequality the certificate demands.
pub const CERTIFICATE_MARGIN: f64 = 1e-9;

/// An LMI state feedback and its certificate.
#[derive(Clone, Debug)]
pub struct LmiDesign {
    /// K (m × n), U = U₀ + K·δX.
    pub k: DMatrix<f64>,
    /// The Lyapunov matrix P.
    pub p: DMatrix<f64>,
    /// The decay rate α, 1/s.
    pub decay_rate_per_s: f64,
    /// The independent check of (K, P).
    pub certificate: Certificate,
    /// With the `sdp` feature, the larger of ‖K_sdp − K_riccati‖/‖K_riccati‖ and
    /// ‖P_sdp − X‖/‖X‖ (Frobenius): the SDP's point against the Riccati point.
    pub riccati_difference: Option<f64>,
}

impl Certificate {
    /// Whether P ≻ 0 and the Lyapunov inequality holds with the margin.
    pub fn holds(&self) -> bool {
        self.p_min_eigenvalue > 0.0 && self.lyapunov_max_eigenvalue < -CERTIFICATE_MARGIN * self.p_max_eigenvalue
    }
}

/// The eigenvalue check of (K, P) for A, B at decay rate `alpha` (see the module doc).
pub fn certify(a: &DMatrix<f64>, b: &DMatrix<f64>, k: &DMatrix<f64>, p: &DMatrix<f64>, alpha: f64) -> Certificate {
    let acl = a + b * k;
    let ps = (p + p.transpose()) * 0.5;
    let l = acl.transpose() * &ps + &ps * &acl + &ps * (2.0 * alpha);
    let l = (&l + l.transpose()) * 0.5;
    let pe = ps.symmetric_eigenvalues();
    let le = l.symmetric_eigenvalues();
    Certificate {
        p_min_eigenvalue: pe.min(),
        p_max_eigenvalue: pe.max(),
        lyapunov_max_eigenvalue: le.max(),
        closed_loop_max_real: acl.complex_eigenvalues().iter().map(|c| c.re).fold(f64::NEG_INFINITY, f64::max),
    }
}

/// The decay-rate design about `plant` (see the module doc), refused unless certified.
pub fn design(plant: &Plant, weights: &Weights, alpha: f64) -> Result<LmiDesign, ControlError> {
    let (a, b) = (&plant.linear.a, &plant.linear.b);
    let n = a.nrows();
    let mut q = weights.q(plant);
    let floor = 1e-6 * q.diagonal().max();
    for i in 0..n {
        q[(i, i)] = q[(i, i)].max(floor);
    }
    let r = weights.r(plant);
    let shifted = a + DMatrix::<f64>::identity(n, n) * alpha;
    let (gain, x, _) = care::lqr(&shifted, b, &q, &r)?;
    let k = -gain;
    #[cfg(feature = "sdp")]
    let (k, x, riccati_difference) = {
        let sdp = super::lmi_sdp::solve(a, b, &q, &r, alpha)?;
        let difference = ((&sdp.k - &k).norm() / k.norm()).max((&sdp.p - &x).norm() / x.norm());
        (sdp.k, sdp.p, Some(difference))
    };
    #[cfg(not(feature = "sdp"))]
    let riccati_difference = None;
    let certificate = certify(a, b, &k, &x, alpha);
    if !certificate.holds() {
        return Err(ControlError::Design { what: "lmi state feedback".into(), why: format!("certificate fails: {certificate:?}") });
    }
    Ok(LmiDesign { k, p: x, decay_rate_per_s: alpha, certificate, riccati_difference })
}

/// The LMI feedback as a controller.
pub struct Lmi {
    /// The design and its certificate.
    pub design: LmiDesign,
    feedback: StateFeedback,
}

impl Lmi {
    /// Designs and certifies the feedback about `plant` at decay rate `alpha`.
    pub fn new(plant: &Plant, weights: &Weights, alpha: f64) -> Result<Lmi, ControlError> {
        let design = design(plant, weights, alpha)?;
        let feedback = StateFeedback::new(plant, design.k.clone());
        Ok(Lmi { design, feedback })
    }
}

impl Controller for Lmi {
    fn name(&self) -> &'static str {
        "lmi"
    }

    fn certificate(&self) -> Option<Certificate> {
        Some(self.design.certificate.clone())
    }

    fn step(&mut self, x: &[f64], r: &Reference, dt: f64, u: &mut [f64]) -> Result<(), ControlError> {
        self.feedback.step(x, r, dt, u);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A destabilising gain fails the certificate.
    #[test]
    fn a_bad_gain_is_refused() {
        let a = DMatrix::from_row_slice(1, 1, &[1.0]);
        let b = DMatrix::from_row_slice(1, 1, &[1.0]);
        let p = DMatrix::from_row_slice(1, 1, &[1.0]);
        assert!(!certify(&a, &b, &DMatrix::from_element(1, 1, -0.5), &p, 0.1).holds());
        assert!(certify(&a, &b, &DMatrix::from_element(1, 1, -2.0), &p, 0.1).holds());
    }
}
