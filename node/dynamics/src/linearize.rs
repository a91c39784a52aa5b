//! Linearization of f(x, u) around any state (paper section 7): ẋ ≈ A·δx + B·δu.
//!
//! # States
//! A 12-state rigid-body representation plus the actuator states and the element states
//! (dynamic inflow, [`crate::model::Aircraft::element_state_names`]):
//! `[x_N, y_E, z_D, u, v, w, e_x, e_y, e_z, p, q, r, actuators...]`, where the attitude is a
//! 3-parameter error: q = q0 ⊗ Exp(e), with e the rotation vector of the perturbation in
//! *body* axes (so e_x, e_y, e_z are small roll, pitch, yaw rotations about the body axes;
//! at a level attitude they are the Euler-angle perturbations). Its kinematics are exact:
//! ė = J_r⁻¹(e)·ω, with J_r the right Jacobian of SO(3),
//!   J_r⁻¹(e) = I + ½\[e\]× + (1/|e|² − (1 + cos|e|)/(2|e| sin|e|))·\[e\]×²,
//! so that central differences around e = 0 see the correct ė at ±h (at e = 0 it is simply
//! ω, and ∂ė/∂e = −½\[ω\]× matters in a turn).
//!
//! # Inputs
//! The aircraft's input vector: effector commands when the actuators run inside the engine
//! (B then acts on the actuator states only), achieved effector values otherwise.
//!
//! # Step
//! Central differences with h_i = 1e-6·max(1, |x_i|) (same for inputs): the truncation
//! error of a central difference is ~h²·|f'''|/6, i.e. ~1e-12 relative when the state's
//! own scale is ≥ 1; the round-off error is ~ε·|f|/h ≈ 2e-16/1e-6 = 2e-10 relative. Both are
//! well below what any stability analysis needs; h ~ ε^(1/3) ≈ 6e-6 would balance them,
//! 1e-6 favours truncation because the models have kinks (stall, limits) nearby. At a kink
//! (an effector exactly at a limit, a rate limit active) the result is the mean of the two
//! one-sided slopes.

use glam::{DQuat, DVec3};
use nalgebra::DMatrix;

use crate::dynamics::{state_derivative, Environment};
use crate::model::{ActuatorMode, Aircraft};
use crate::state::{ACTUATORS, OMEGA, POS, QUAT, RIGID_STATES, VEL};

/// States of the 12-state rigid-body representation.
pub const RIGID_STATES_12: usize = 12;

/// Relative central-difference step (see the module doc).
pub const RELATIVE_STEP: f64 = 1e-6;

/// Names of the 12 rigid-body states.
pub const RIGID_STATE_NAMES: [&str; 12] = ["x_N", "y_E", "z_D", "u", "v", "w", "e_x", "e_y", "e_z", "p", "q", "r"];

/// ẋ ≈ A·δx + B·δu around (x0, u0).
#[derive(Clone, Debug, PartialEq)]
pub struct LinearModel {
    /// State matrix A = ∂f/∂x (reduced state: attitude as three components).
    pub a: DMatrix<f64>,
    /// Input matrix B = ∂f/∂u.
    pub b: DMatrix<f64>,
    /// The 12 rigid-body names, then one per actuator state (the effector's name), then
    /// the element states (`<element>.<state>`, e.g. `main_rotor.v0`).
    pub state_names: Vec<String>,
    /// Effector names.
    pub input_names: Vec<String>,
    /// The linearization point: full state (quaternion attitude) and inputs.
    pub x0: Vec<f64>,
    /// Input values at the linearization point (SI).
    pub u0: Vec<f64>,
    /// Characteristic size of each reduced state, used to compare eigenvector components
    /// (see [`crate::modes`]): positions V_s·1 s, velocities V_s with V_s = max(|v|, 1 m/s),
    /// angles 1 rad, rates 1 rad/s, actuators 1 % of their range (a small input: a motor's
    /// own mode then reads as that motor, not as the body rates it drives).
    pub state_scales: Vec<f64>,
}

/// J_r⁻¹(e)·ω (see the module doc).
fn inverse_right_jacobian_times(e: DVec3, w: DVec3) -> DVec3 {
    let t2 = e.length_squared();
    let ex_w = e.cross(w);
    let ex_ex_w = e.cross(ex_w);
    let c = if t2 < 1e-8 {
        // Series: 1/12 + θ²/720 + …
        1.0 / 12.0 + t2 / 720.0
    } else {
        let t = t2.sqrt();
        1.0 / t2 - (1.0 + t.cos()) / (2.0 * t * t.sin())
    };
    w + 0.5 * ex_w + c * ex_ex_w
}

/// Scratch for evaluating f on the reduced state without allocating.
struct Reduced<'a> {
    ac: &'a Aircraft,
    env: &'a Environment,
    q0: DQuat,
    full: Vec<f64>,
    dfull: Vec<f64>,
}

impl Reduced<'_> {
    /// f in reduced coordinates: `out = f12(xr, u)`.
    fn eval(&mut self, xr: &[f64], u: &[f64], out: &mut [f64]) {
        let n_act = self.full.len() - RIGID_STATES;
        self.full[POS..POS + 3].copy_from_slice(&xr[0..3]);
        self.full[VEL..VEL + 3].copy_from_slice(&xr[3..6]);
        let e = DVec3::new(xr[6], xr[7], xr[8]);
        let q = self.q0 * DQuat::from_scaled_axis(e);
        self.full[QUAT..QUAT + 4].copy_from_slice(&[q.w, q.x, q.y, q.z]);
        self.full[OMEGA..OMEGA + 3].copy_from_slice(&xr[9..12]);
        self.full[ACTUATORS..ACTUATORS + n_act].copy_from_slice(&xr[RIGID_STATES_12..RIGID_STATES_12 + n_act]);
        state_derivative(self.ac, &self.full, u, self.env, &mut self.dfull);
        out[0..6].copy_from_slice(&self.dfull[POS..VEL + 3]);
        let w = DVec3::new(xr[9], xr[10], xr[11]);
        out[6..9].copy_from_slice(&inverse_right_jacobian_times(e, w).to_array());
        out[9..12].copy_from_slice(&self.dfull[OMEGA..OMEGA + 3]);
        out[RIGID_STATES_12..].copy_from_slice(&self.dfull[ACTUATORS..ACTUATORS + n_act]);
    }
}

/// Linearizes f around the full state `x0` (quaternion attitude, normalized here) and
/// inputs `u0`. Non-finite derivatives appear as non-finite entries.
pub fn linearize(ac: &Aircraft, x0: &[f64], u0: &[f64], env: &Environment) -> LinearModel {
    // Actuator states, then element states (dynamic inflow): everything after the rigid body.
    let n_act = ac.n_states() - RIGID_STATES;
    let n = RIGID_STATES_12 + n_act;
    let m = ac.n_effectors();
    let mut x0 = x0.to_vec();
    crate::integrate::normalize_quaternion(&mut x0);
    let q0 = DQuat::from_xyzw(x0[QUAT + 1], x0[QUAT + 2], x0[QUAT + 3], x0[QUAT]);
    let mut xr = vec![0.0; n];
    xr[0..6].copy_from_slice(&x0[POS..VEL + 3]);
    xr[9..12].copy_from_slice(&x0[OMEGA..OMEGA + 3]);
    xr[RIGID_STATES_12..].copy_from_slice(&x0[ACTUATORS..ACTUATORS + n_act]);
    let mut u = u0.to_vec();
    let mut r = Reduced { ac, env, q0, full: x0.clone(), dfull: vec![0.0; x0.len()] };
    let mut fp = vec![0.0; n];
    let mut fm = vec![0.0; n];
    let mut a = DMatrix::zeros(n, n);
    let mut b = DMatrix::zeros(n, m);
    for j in 0..n {
        let x = xr[j];
        let h = RELATIVE_STEP * x.abs().max(1.0);
        xr[j] = x + h;
        r.eval(&xr, &u, &mut fp);
        xr[j] = x - h;
        r.eval(&xr, &u, &mut fm);
        xr[j] = x;
        for i in 0..n {
            a[(i, j)] = (fp[i] - fm[i]) / (2.0 * h);
        }
    }
    for j in 0..m {
        let v = u[j];
        let h = RELATIVE_STEP * v.abs().max(1.0);
        u[j] = v + h;
        r.eval(&xr, &u, &mut fp);
        u[j] = v - h;
        r.eval(&xr, &u, &mut fm);
        u[j] = v;
        for i in 0..n {
            b[(i, j)] = (fp[i] - fm[i]) / (2.0 * h);
        }
    }

    let mut state_names: Vec<String> = RIGID_STATE_NAMES.iter().map(|s| s.to_string()).collect();
    if ac.actuator_mode == ActuatorMode::Internal {
        state_names.extend(ac.effectors.iter().map(|e| e.name.clone()));
    }
    let v_body = DVec3::new(x0[VEL], x0[VEL + 1], x0[VEL + 2]);
    let speed_scale = v_body.length().max(1.0);
    let mut state_scales = vec![speed_scale; 6];
    state_scales.extend([1.0; 6]);
    if ac.actuator_mode == ActuatorMode::Internal {
        state_scales.extend(ac.effectors.iter().map(|e| {
            let range = e.max - e.min;
            if range > 0.0 && range.is_finite() {
                0.01 * range
            } else {
                1.0
            }
        }));
    }
    state_names.extend(ac.element_state_names());
    // Element states (induced velocities, m/s): 1 m/s.
    state_scales.extend(std::iter::repeat_n(1.0, ac.n_element_states));
    LinearModel { a, b, state_names, input_names: ac.effectors.iter().map(|e| e.name.clone()).collect(), x0, u0: u0.to_vec(), state_scales }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ė = J_r⁻¹(e)ω is the rate of the rotation vector of q0⊗Exp(e) under body rate ω:
    /// check against a finite difference of the logarithm of Exp(e)⊗Exp(ω dt).
    #[test]
    fn inverse_right_jacobian_matches_finite_difference() {
        for e in [DVec3::new(0.3, -0.2, 0.5), DVec3::new(1e-5, 2e-5, -1e-5), DVec3::new(0.0, 2.0, 0.1)] {
            let w = DVec3::new(0.7, -1.1, 0.4);
            let dt = 1e-6;
            let rot = |dt: f64| (DQuat::from_scaled_axis(e) * DQuat::from_scaled_axis(w * dt)).to_scaled_axis();
            let fd = (rot(dt) - rot(-dt)) / (2.0 * dt);
            let an = inverse_right_jacobian_times(e, w);
            assert!((fd - an).length() < 1e-7, "e={e:?}: fd {fd:?} vs {an:?}");
        }
    }
}
