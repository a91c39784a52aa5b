//! The linear plant's state and step: the full state integrated by RK4, its derivative the
//! scheduled linear model's (the module doc of [`crate::linear`] says how the state is
//! reduced and mapped back, and where that is valid).

use glam::{DQuat, DVec3, EulerRot};
use vtol_dynamics::integrate::normalize_quaternion;
use vtol_dynamics::linearize::RIGID_STATES_12;
use vtol_dynamics::state::{RigidBody, OMEGA, POS, QUAT, RIGID_STATES, VEL};

use super::schedule::{OperatingPoint, Schedule};

/// Rotation vector of a unit quaternion (the short way), accurate near the identity where
/// 2·acos(w) is not.
fn log(q: DQuat) -> DVec3 {
    let q = if q.w < 0.0 { -q } else { q };
    let v = DVec3::new(q.x, q.y, q.z);
    let s = v.length();
    if s < 1e-9 {
        // 2·atan(s/w)/s = (2/w)(1 − s²/(3w²) + …): the second term is below 1e-18 here.
        v * (2.0 / q.w)
    } else {
        v * (2.0 * s.atan2(q.w) / s)
    }
}

/// J_r(e)·ė: the body rate that turns q₀ ⊗ Exp(e) at the rate ė of its rotation vector
/// (J_r the right Jacobian of SO(3): I − (1 − cos θ)/θ²·\[e\]× + (θ − sin θ)/θ³·\[e\]×²).
fn right_jacobian_times(e: DVec3, e_dot: DVec3) -> DVec3 {
    let t2 = e.length_squared();
    let (a, b) = if t2 < 1e-8 {
        // Series: ½ − θ²/24 + …, 1/6 − θ²/120 + …
        (0.5 - t2 / 24.0, 1.0 / 6.0 - t2 / 120.0)
    } else {
        let t = t2.sqrt();
        ((1.0 - t.cos()) / t2, (t - t.sin()) / (t2 * t))
    };
    let ex = e.cross(e_dot);
    e_dot - a * ex + b * e.cross(ex)
}

fn yaw(q: DQuat) -> f64 {
    q.to_euler(EulerRot::ZYX).0
}

/// One evaluation of the scheduled model: its operating point and the deviations it saw
/// (what the outputs are computed from).
#[derive(Clone, Debug)]
struct Evaluator {
    op: OperatingPoint,
    /// Where `op`'s dynamics and outputs were interpolated ([`Schedule::bracket`]): the same
    /// place is not interpolated again (a hover below the grid's first speed, a point).
    dynamics_at: Option<(usize, f64)>,
    outputs_at: Option<(usize, f64)>,
    /// δx, reduced.
    dx: Vec<f64>,
    /// δu.
    du: Vec<f64>,
    /// The wind in the operating point's heading frame.
    wind: [f64; 3],
    /// The reduced derivative.
    f: Vec<f64>,
}

impl Evaluator {
    /// `out` = the full-state derivative the linear model gives at `x` with inputs `u` and
    /// wind `wind_ned` (NED, m/s).
    fn derivative(&mut self, schedule: &Schedule, x: &[f64], u: &[f64], wind_ned: DVec3, out: &mut [f64]) {
        let rb = RigidBody::read(x);
        // Scheduled on the airspeed along the heading: the grid's trims are level flight
        // along theirs (a hover drifting sideways stays on the hover model).
        let v_earth = rb.attitude * rb.velocity_body;
        let forward = (DQuat::from_rotation_z(-yaw(rb.attitude)) * (v_earth - wind_ned)).x;
        let at = schedule.bracket(forward);
        if self.dynamics_at != Some(at) {
            schedule.interpolate_dynamics(at, &mut self.op);
            self.dynamics_at = Some(at);
        }
        let op = &self.op;
        let rb0 = RigidBody::read(&op.x0);
        // The operating point at the aircraft's heading (heading is ignorable).
        let heading = DQuat::from_rotation_z(yaw(rb.attitude) - yaw(rb0.attitude));
        let q0 = heading * rb0.attitude;
        let e = log(q0.conjugate() * rb.attitude);
        let dx = &mut self.dx;
        // Horizontal position is ignorable too (its columns of A are zero).
        dx[0..3].copy_from_slice(&[0.0, 0.0, rb.position_ned.z - rb0.position_ned.z]);
        // The earth-axis velocity's deviation, in the trim's body axes (schedule's doc).
        dx[3..6].copy_from_slice(&(q0.conjugate() * v_earth - rb0.velocity_body).to_array());
        dx[6..9].copy_from_slice(&e.to_array());
        dx[9..12].copy_from_slice(&(rb.rates_body - rb0.rates_body).to_array());
        for ((d, &xi), &x0i) in dx[RIGID_STATES_12..].iter_mut().zip(&x[RIGID_STATES..]).zip(&op.x0[RIGID_STATES..]) {
            *d = xi - x0i;
        }
        for ((d, &ui), &u0i) in self.du.iter_mut().zip(u).zip(&op.u0) {
            *d = ui - u0i;
        }
        self.wind = (heading.conjugate() * wind_ned).to_array();
        let f = &mut self.f;
        f.copy_from_slice(&op.dx0);
        op.a.mul_add(dx, f);
        op.b.mul_add(&self.du, f);
        op.w.mul_add(&self.wind, f);
        // Back to the full state.
        let p_dot = heading * DVec3::new(f[0], f[1], f[2]);
        out[POS..POS + 3].copy_from_slice(&p_dot.to_array());
        // d/dt(R·v) = R·(v̇ + ω × v), with d/dt(R·v) = R₀·δv̇′.
        let v_dot = rb.attitude.conjugate() * (q0 * DVec3::new(f[3], f[4], f[5])) - rb.rates_body.cross(rb.velocity_body);
        out[VEL..VEL + 3].copy_from_slice(&v_dot.to_array());
        let w = right_jacobian_times(e, DVec3::new(f[6], f[7], f[8]));
        let q_dot = rb.attitude * DQuat::from_xyzw(w.x, w.y, w.z, 0.0) * 0.5;
        out[QUAT..QUAT + 4].copy_from_slice(&[q_dot.w, q_dot.x, q_dot.y, q_dot.z]);
        out[OMEGA..OMEGA + 3].copy_from_slice(&f[9..12]);
        out[RIGID_STATES..].copy_from_slice(&f[RIGID_STATES_12..]);
    }

    /// `y` = the outputs of the last evaluation: y₀ + C·δx + D·δu + C_w·wind.
    fn outputs(&mut self, schedule: &Schedule, y: &mut [f64]) {
        if self.outputs_at != self.dynamics_at {
            if let Some(at) = self.dynamics_at {
                schedule.interpolate_outputs(at, &mut self.op);
            }
            self.outputs_at = self.dynamics_at;
        }
        let op = &self.op;
        y.copy_from_slice(&op.y0);
        op.c.mul_add(&self.dx, y);
        op.d.mul_add(&self.du, y);
        op.cw.mul_add(&self.wind, y);
    }
}

/// The scheduled linear model and its state.
#[derive(Clone, Debug)]
pub struct LinearPlant {
    schedule: Schedule,
    eval: Evaluator,
    x: Vec<f64>,
    prev: Vec<f64>,
    k: [Vec<f64>; 4],
    tmp: Vec<f64>,
    /// The derivative at the current state (after [`LinearPlant::refresh`]).
    dx: Vec<f64>,
    /// The outputs at the current state.
    y: Vec<f64>,
}

impl LinearPlant {
    /// The plant of `schedule`, at the full state `x` (the aircraft's length).
    pub fn new(schedule: Schedule, x: &[f64]) -> LinearPlant {
        let p = &schedule.points[0];
        let (n, nr, m, ny) = (x.len(), p.dx0.len(), p.u0.len(), p.y0.len());
        let eval = Evaluator {
            op: p.clone(),
            dynamics_at: None,
            outputs_at: None,
            dx: vec![0.0; nr],
            du: vec![0.0; m],
            wind: [0.0; 3],
            f: vec![0.0; nr],
        };
        LinearPlant {
            schedule,
            eval,
            x: x.to_vec(),
            prev: x.to_vec(),
            k: std::array::from_fn(|_| vec![0.0; n]),
            tmp: vec![0.0; n],
            dx: vec![0.0; n],
            y: vec![0.0; ny],
        }
    }

    /// The grid of models.
    pub fn schedule(&self) -> &Schedule {
        &self.schedule
    }

    /// Replaces the grid (a reset at another altitude), keeping the state.
    pub fn set_schedule(&mut self, schedule: Schedule) {
        self.schedule = schedule;
        (self.eval.dynamics_at, self.eval.outputs_at) = (None, None);
    }

    /// The full state (quaternion attitude).
    pub fn state(&self) -> &[f64] {
        &self.x
    }

    /// Makes `x` the state (same length).
    pub fn set_state(&mut self, x: &[f64]) {
        self.x.copy_from_slice(x);
    }

    /// The full-state derivative at the current state (the last [`LinearPlant::refresh`]).
    pub fn derivative(&self) -> &[f64] {
        &self.dx
    }

    /// The outputs at the current state ([`super::schedule::output_count`] order).
    pub fn outputs(&self) -> &[f64] {
        &self.y
    }

    /// The operating point of the last evaluation (interpolated at its airspeed).
    pub fn operating_point(&self) -> &OperatingPoint {
        &self.eval.op
    }

    /// One classical RK4 step of `dt` s with inputs `u` and wind held (the scheme of
    /// [`vtol_dynamics::integrate`]), the quaternion renormalised. A non-finite new state is
    /// not kept: the state before the step stays and the first bad index is returned.
    pub fn step(&mut self, u: &[f64], wind_ned: DVec3, dt: f64) -> Result<(), usize> {
        let [k1, k2, k3, k4] = &mut self.k;
        let (x, tmp, ev, s) = (&self.x, &mut self.tmp, &mut self.eval, &self.schedule);
        let stage = |tmp: &mut [f64], k: &[f64], h: f64| {
            for ((t, &xi), &ki) in tmp.iter_mut().zip(x).zip(k) {
                *t = xi + h * ki;
            }
        };
        ev.derivative(s, x, u, wind_ned, k1);
        stage(tmp, k1, 0.5 * dt);
        ev.derivative(s, tmp, u, wind_ned, k2);
        stage(tmp, k2, 0.5 * dt);
        ev.derivative(s, tmp, u, wind_ned, k3);
        stage(tmp, k3, dt);
        ev.derivative(s, tmp, u, wind_ned, k4);
        self.prev.copy_from_slice(&self.x);
        let sixth = dt / 6.0;
        for ((((xi, &a), &b), &c), &d) in self.x.iter_mut().zip(&*k1).zip(&*k2).zip(&*k3).zip(&*k4) {
            *xi += sixth * (a + 2.0 * b + 2.0 * c + d);
        }
        normalize_quaternion(&mut self.x);
        if let Some(index) = self.x.iter().position(|v| !v.is_finite()) {
            self.x.copy_from_slice(&self.prev);
            return Err(index);
        }
        Ok(())
    }

    /// Evaluates the model at the current state with inputs `u` and the wind: the
    /// derivative and the outputs.
    pub fn refresh(&mut self, u: &[f64], wind_ned: DVec3) {
        self.eval.derivative(&self.schedule, &self.x, u, wind_ned, &mut self.dx);
        self.eval.outputs(&self.schedule, &mut self.y);
    }

    /// Turns the state by `heading_rad` about the earth vertical (position and attitude),
    /// as the nonlinear plant turns its own.
    pub fn rotate_heading(&mut self, heading_rad: f64) {
        let yaw = DQuat::from_rotation_z(heading_rad);
        let mut rb = RigidBody::read(&self.x);
        rb.attitude = (yaw * rb.attitude).normalize();
        rb.position_ned = yaw * rb.position_ned;
        rb.write(&mut self.x);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_inverts_exp_near_and_far_from_the_identity() {
        for e in [DVec3::new(1e-12, -3e-13, 2e-12), DVec3::new(1e-5, 2e-5, -1e-5), DVec3::new(0.3, -0.2, 0.5), DVec3::new(0.0, 2.5, 0.1)] {
            let back = log(DQuat::from_scaled_axis(e));
            assert!((back - e).length() <= 1e-15 + 1e-12 * e.length(), "{e:?} -> {back:?}");
        }
    }

    /// J_r(e) inverts the J_r⁻¹(e) of the linearization's attitude kinematics: the body rate
    /// of q₀ ⊗ Exp(e(t)) is J_r(e)·ė (finite difference of the quaternion).
    #[test]
    fn right_jacobian_gives_the_body_rate() {
        for e in [DVec3::new(0.3, -0.2, 0.5), DVec3::new(1e-5, 2e-5, -1e-5), DVec3::new(0.0, 0.0, 0.0)] {
            let e_dot = DVec3::new(0.7, -1.1, 0.4);
            let h = 1e-6;
            let q = |t: f64| DQuat::from_scaled_axis(e + e_dot * t);
            let dq = (q(h) - q(-h)) * (0.5 / h);
            let body = q(0.0).conjugate() * dq * 2.0;
            let w = right_jacobian_times(e, e_dot);
            assert!((DVec3::new(body.x, body.y, body.z) - w).length() < 1e-8, "e={e:?}: {body:?} vs {w:?}");
        }
    }
}
