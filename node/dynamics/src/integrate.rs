//! Fixed-step classical Runge–Kutta (RK4) on the flat state vector.
//!
//! Inputs are held constant over the step (zero-order hold, as a sampled controller
//! gives them). The quaternion is renormalised after each step; nothing else is altered.

use crate::dynamics::{state_derivative, Environment};
use crate::model::Aircraft;
use crate::state::QUAT;

/// RK4 with its scratch buffers, so a step allocates nothing.
#[derive(Clone, Debug)]
pub struct Rk4 {
    k: [Vec<f64>; 4],
    tmp: Vec<f64>,
}

impl Rk4 {
    /// A classical RK4 integrator for a state of `n_states` entries.
    pub fn new(n_states: usize) -> Self {
        Self { k: std::array::from_fn(|_| vec![0.0; n_states]), tmp: vec![0.0; n_states] }
    }

    /// An RK4 integrator sized for the aircraft’s state vector.
    pub fn for_aircraft(ac: &Aircraft) -> Self {
        Self::new(ac.n_states())
    }

    /// Advances `x` by `dt` seconds with inputs `u` held.
    pub fn step(&mut self, ac: &Aircraft, x: &mut [f64], u: &[f64], env: &Environment, dt: f64) {
        let n = x.len();
        debug_assert_eq!(n, self.tmp.len());
        let [k1, k2, k3, k4] = &mut self.k;
        let tmp = &mut self.tmp[..n];
        let (k1, k2, k3, k4) = (&mut k1[..n], &mut k2[..n], &mut k3[..n], &mut k4[..n]);
        let half = 0.5 * dt;
        // Element-wise loops over equal-length slices (no bounds checks, vectorised); the
        // same operations in the same order as the textbook form.
        let stage = |tmp: &mut [f64], x: &[f64], k: &[f64], h: f64| {
            for ((t, &xi), &ki) in tmp.iter_mut().zip(x).zip(k) {
                *t = xi + h * ki;
            }
        };
        state_derivative(ac, x, u, env, k1);
        stage(tmp, x, k1, half);
        state_derivative(ac, tmp, u, env, k2);
        stage(tmp, x, k2, half);
        state_derivative(ac, tmp, u, env, k3);
        stage(tmp, x, k3, dt);
        state_derivative(ac, tmp, u, env, k4);
        let sixth = dt / 6.0;
        for ((((xi, &a), &b), &c), &d) in x.iter_mut().zip(&*k1).zip(&*k2).zip(&*k3).zip(&*k4) {
            *xi += sixth * (a + 2.0 * b + 2.0 * c + d);
        }
        normalize_quaternion(x);
    }
}

/// Rescales the attitude quaternion to unit length.
pub fn normalize_quaternion(x: &mut [f64]) {
    let q = &mut x[QUAT..QUAT + 4];
    let n = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt();
    if n > 0.0 && n.is_finite() {
        q.iter_mut().for_each(|c| *c /= n);
    }
}

/// One RK4 step from `x`, returning the new state (allocates; see [`Rk4`] for loops).
pub fn step(ac: &Aircraft, x: &[f64], u: &[f64], env: &Environment, dt: f64) -> Vec<f64> {
    let mut next = x.to_vec();
    Rk4::for_aircraft(ac).step(ac, &mut next, u, env, dt);
    next
}
