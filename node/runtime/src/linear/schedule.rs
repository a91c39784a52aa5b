//! The grid of linear models: one [`OperatingPoint`] per airspeed (trim, linearization,
//! wind columns and output map), and their linear interpolation on the current airspeed.
//!
//! Reduced coordinates are those of [`vtol_dynamics::linearize`]: `[x_N, y_E, z_D, u, v, w,
//! e_x, e_y, e_z, p, q, r, actuators..., element states...]`, the attitude as the body-axis
//! rotation vector e of q = q₀ ⊗ Exp(e). A and B come from `linearize` itself; the wind
//! columns and the output map are central differences with the same relative step
//! ([`RELATIVE_STEP`]) and the same error budget (its module doc): about 1e-10 relative.
//!
//! One change of coordinates follows (`earth_velocity_coordinates`): the velocity state
//! becomes the deviation of the earth-axis velocity, δv′ = R₀ᵀ·R(q)·v − v₀ (expressed in the
//! trim's body axes), instead of the body-axis δv. To first order δv′ = δv + e × v₀, an exact
//! linear change of coordinates T (A′ = T·A·T⁻¹, B′ = T·B, C′ = C·T⁻¹); what it changes is
//! which terms the linear model leaves out. In body axes a hovering aircraft banked by φ and
//! drifting sideways at v reads a climb rate off by φ·v (1.4 m/s at 10° and 8 m/s) that its
//! body-axis linear model does not have; in earth axes the position kinematics are exact
//! (ṗ = R₀·(v₀ + δv′)) and the banked drift is level, as on the nonlinear plant.

use std::time::Instant;

use glam::{DQuat, DVec3};
use vtol_dynamics::dynamics::{evaluate, Diagnostics, Environment};
use vtol_dynamics::linearize::{linearize, RELATIVE_STEP, RIGID_STATES_12};
use vtol_dynamics::model::Aircraft;
use vtol_dynamics::state::{ACTUATORS, OMEGA, POS, QUAT, RIGID_STATES, VEL};
use vtol_dynamics::trim::{self, FlightCondition, TrimOptions};

use super::options::{check_grid, LinearPlantError};

/// A dense row-major matrix (the plant's matrix-vector products run every RK4 stage).
#[derive(Clone, Debug, PartialEq)]
pub struct Matrix {
    /// Rows.
    pub rows: usize,
    /// Columns.
    pub cols: usize,
    /// Entries, row after row.
    pub data: Vec<f64>,
}

impl Matrix {
    fn zeros(rows: usize, cols: usize) -> Self {
        Self { rows, cols, data: vec![0.0; rows * cols] }
    }

    /// Entry (i, j).
    pub fn get(&self, i: usize, j: usize) -> f64 {
        self.data[i * self.cols + j]
    }

    fn set(&mut self, i: usize, j: usize, v: f64) {
        self.data[i * self.cols + j] = v;
    }

    /// `out += self · x`.
    pub fn mul_add(&self, x: &[f64], out: &mut [f64]) {
        if self.cols == 0 {
            return;
        }
        for (o, row) in out.iter_mut().zip(self.data.chunks_exact(self.cols)) {
            *o += row.iter().zip(x).map(|(a, b)| a * b).sum::<f64>();
        }
    }

    fn is_finite(&self) -> bool {
        self.data.iter().all(|v| v.is_finite())
    }
}

/// `out = a + t·(b − a)`, element by element (exactly `a` at t = 0).
fn lerp_into(out: &mut [f64], a: &[f64], b: &[f64], t: f64) {
    for ((o, &x), &y) in out.iter_mut().zip(a).zip(b) {
        *o = x + t * (y - x);
    }
}

/// One trim point and its linear model, at heading 0.
#[derive(Clone, Debug, PartialEq)]
pub struct OperatingPoint {
    /// The airspeed trimmed at, m/s.
    pub airspeed_m_s: f64,
    /// The trim state (full, quaternion attitude).
    pub x0: Vec<f64>,
    /// The trim inputs (SI, effector order).
    pub u0: Vec<f64>,
    /// Reduced derivative at the trim: the trim's own motion (ṗ₀ = R₀·v₀, ė₀ = ω₀) and its
    /// residual (u̇, v̇, ẇ, ṗ, q̇, ṙ of the trim, ~1e-10).
    pub dx0: Vec<f64>,
    /// ∂f/∂x, reduced (from [`vtol_dynamics::linearize`]).
    pub a: Matrix,
    /// ∂f/∂u.
    pub b: Matrix,
    /// ∂f/∂wind (NED components of the air mass's velocity; three columns).
    pub w: Matrix,
    /// The outputs at the trim ([`write_outputs`] says which).
    pub y0: Vec<f64>,
    /// ∂y/∂x.
    pub c: Matrix,
    /// ∂y/∂u.
    pub d: Matrix,
    /// ∂y/∂wind.
    pub cw: Matrix,
    /// Norm of the trim residual.
    pub residual_norm: f64,
}

/// The operating points over the airspeed grid, at one altitude.
#[derive(Clone, Debug, PartialEq)]
pub struct Schedule {
    /// The altitude every point is trimmed at, m.
    pub altitude_m: f64,
    /// The points, by increasing airspeed (at least one).
    pub points: Vec<OperatingPoint>,
    /// Wall-clock cost of the trims and linearizations, s.
    pub build_s: f64,
}

impl Schedule {
    /// Trims `ac` in level flight at `altitude_m` at each of `airspeeds_m_s` (strictly
    /// increasing, at least one) in still air of `env`, and linearises there.
    pub fn build(ac: &Aircraft, env: &Environment, altitude_m: f64, airspeeds_m_s: &[f64]) -> Result<Schedule, LinearPlantError> {
        check_grid(airspeeds_m_s)?;
        if airspeeds_m_s.is_empty() {
            return Err(LinearPlantError::Grid(Vec::new()));
        }
        if env.ground.is_some() {
            return Err(LinearPlantError::Ground("a ground plane is set"));
        }
        let t0 = Instant::now();
        let still = Environment { wind_ned: DVec3::ZERO, ..*env };
        let points = airspeeds_m_s.iter().map(|&v| operating_point(ac, &still, altitude_m, v)).collect::<Result<Vec<_>, _>>()?;
        Ok(Schedule { altitude_m, points, build_s: t0.elapsed().as_secs_f64() })
    }

    /// The model at airspeed `v` m/s into `out`: linear interpolation between the two
    /// neighbouring points (the attitude of x₀ by slerp), the end point beyond the grid.
    pub fn interpolate(&self, v: f64, out: &mut OperatingPoint) {
        let at = self.bracket(v);
        self.interpolate_dynamics(at, out);
        self.interpolate_outputs(at, out);
    }

    /// Where airspeed `v` m/s falls: the lower neighbour i and the fraction t towards i + 1
    /// (t = 0 on a point and beyond the grid's ends).
    pub fn bracket(&self, v: f64) -> (usize, f64) {
        let p = &self.points;
        let last = p.len() - 1;
        if !(v > p[0].airspeed_m_s) {
            (0, 0.0)
        } else if v >= p[last].airspeed_m_s {
            (last, 0.0)
        } else {
            let i = p.partition_point(|q| q.airspeed_m_s <= v) - 1;
            (i, (v - p[i].airspeed_m_s) / (p[i + 1].airspeed_m_s - p[i].airspeed_m_s))
        }
    }

    /// [`Schedule::interpolate`] of what the derivative needs (x₀, u₀, ẋ₀, A, B, W) at
    /// [`Schedule::bracket`] `(i, t)`.
    pub fn interpolate_dynamics(&self, (i, t): (usize, f64), out: &mut OperatingPoint) {
        let p = &self.points;
        if t == 0.0 {
            let a = &p[i];
            out.airspeed_m_s = a.airspeed_m_s;
            out.x0.clone_from(&a.x0);
            out.u0.clone_from(&a.u0);
            out.dx0.clone_from(&a.dx0);
            out.a.clone_from(&a.a);
            out.b.clone_from(&a.b);
            out.w.clone_from(&a.w);
            out.residual_norm = a.residual_norm;
            return;
        }
        let (a, b) = (&p[i], &p[i + 1]);
        out.airspeed_m_s = a.airspeed_m_s + t * (b.airspeed_m_s - a.airspeed_m_s);
        lerp_into(&mut out.x0, &a.x0, &b.x0, t);
        let qa = DQuat::from_xyzw(a.x0[QUAT + 1], a.x0[QUAT + 2], a.x0[QUAT + 3], a.x0[QUAT]);
        let qb = DQuat::from_xyzw(b.x0[QUAT + 1], b.x0[QUAT + 2], b.x0[QUAT + 3], b.x0[QUAT]);
        let q = qa.slerp(qb, t);
        out.x0[QUAT..QUAT + 4].copy_from_slice(&[q.w, q.x, q.y, q.z]);
        lerp_into(&mut out.u0, &a.u0, &b.u0, t);
        lerp_into(&mut out.dx0, &a.dx0, &b.dx0, t);
        for (o, x, y) in [(&mut out.a, &a.a, &b.a), (&mut out.b, &a.b, &b.b), (&mut out.w, &a.w, &b.w)] {
            lerp_into(&mut o.data, &x.data, &y.data, t);
        }
        out.residual_norm = a.residual_norm + t * (b.residual_norm - a.residual_norm);
    }

    /// [`Schedule::interpolate`] of the output map (y₀, C, D, C_w) at `(i, t)`.
    pub fn interpolate_outputs(&self, (i, t): (usize, f64), out: &mut OperatingPoint) {
        let p = &self.points;
        if t == 0.0 {
            let a = &p[i];
            out.y0.clone_from(&a.y0);
            out.c.clone_from(&a.c);
            out.d.clone_from(&a.d);
            out.cw.clone_from(&a.cw);
            return;
        }
        let (a, b) = (&p[i], &p[i + 1]);
        lerp_into(&mut out.y0, &a.y0, &b.y0, t);
        for (o, x, y) in [(&mut out.c, &a.c, &b.c), (&mut out.d, &a.d, &b.d), (&mut out.cw, &a.cw, &b.cw)] {
            lerp_into(&mut o.data, &x.data, &y.data, t);
        }
    }
}

/// Outputs of the linear model: the loads the node publishes, per element (force, moment:
/// 6), per rotor (thrust, torque, power, speed, induced velocity: 5), and the total wrench (6).
pub fn output_count(ac: &Aircraft) -> usize {
    6 * ac.elements.len() + 5 * ac.rotors.len() + 6
}

/// The outputs of `diag` in the order of [`output_count`].
pub fn read_outputs(diag: &Diagnostics, y: &mut [f64]) {
    let mut slots = y.iter_mut();
    let mut put = |values: &[f64]| {
        for (slot, v) in slots.by_ref().zip(values) {
            *slot = *v;
        }
    };
    for w in &diag.elements {
        put(&w.force.to_array());
        put(&w.moment.to_array());
    }
    for r in &diag.rotors {
        put(&[r.thrust_n, r.torque_nm, r.power_w, r.speed_rad_s, r.induced_velocity_m_s]);
    }
    put(&diag.total.force.to_array());
    put(&diag.total.moment.to_array());
}

/// Writes outputs `y` ([`output_count`] order) into the fields of `diag` they stand for.
pub fn write_outputs(y: &[f64], diag: &mut Diagnostics) {
    let mut k = 0;
    let mut take = |n: usize| {
        let s = &y[k..k + n];
        k += n;
        s
    };
    for w in diag.elements.iter_mut() {
        let s = take(6);
        w.force = DVec3::new(s[0], s[1], s[2]);
        w.moment = DVec3::new(s[3], s[4], s[5]);
    }
    for r in diag.rotors.iter_mut() {
        let s = take(5);
        (r.thrust_n, r.torque_nm, r.power_w, r.speed_rad_s, r.induced_velocity_m_s) = (s[0], s[1], s[2], s[3], s[4]);
    }
    let s = take(6);
    diag.total.force = DVec3::new(s[0], s[1], s[2]);
    diag.total.moment = DVec3::new(s[3], s[4], s[5]);
}

/// The change of coordinates δv′ = δv + e × v₀ = δv − \[v₀\]×·e (the module doc): T = I + N
/// with N's one block −\[v₀\]× in the velocity rows and attitude columns, T⁻¹ = I − N (N² = 0).
fn earth_velocity_coordinates(p: &mut OperatingPoint, v0: DVec3) {
    // −[v₀]×, row by row.
    let nb = [[0.0, v0.z, -v0.y], [-v0.z, 0.0, v0.x], [v0.y, -v0.x, 0.0]];
    // T·M: velocity rows gain N's block times the attitude rows.
    let left = |m: &mut Matrix| {
        for (i, row) in nb.iter().enumerate() {
            for j in 0..m.cols {
                let add: f64 = row.iter().enumerate().map(|(k, n)| n * m.get(6 + k, j)).sum();
                m.set(3 + i, j, m.get(3 + i, j) + add);
            }
        }
    };
    // M·T⁻¹: attitude columns lose the velocity columns times N's block.
    let right = |m: &mut Matrix| {
        for r in 0..m.rows {
            let sub: [f64; 3] = std::array::from_fn(|k| (0..3).map(|i| m.get(r, 3 + i) * nb[i][k]).sum());
            for (k, s) in sub.iter().enumerate() {
                m.set(r, 6 + k, m.get(r, 6 + k) - s);
            }
        }
    };
    left(&mut p.a);
    right(&mut p.a);
    left(&mut p.b);
    left(&mut p.w);
    right(&mut p.c);
    let f = p.dx0.clone();
    for (i, row) in nb.iter().enumerate() {
        p.dx0[3 + i] += row.iter().zip(&f[6..9]).map(|(n, e)| n * e).sum::<f64>();
    }
}

/// The full state of the reduced state `xr` about the full `x0`: attitude q₀ ⊗ Exp(e).
pub(super) fn full_of(x0: &[f64], xr: &[f64], full: &mut [f64]) {
    let q0 = DQuat::from_xyzw(x0[QUAT + 1], x0[QUAT + 2], x0[QUAT + 3], x0[QUAT]);
    full[POS..VEL + 3].copy_from_slice(&xr[0..6]);
    let q = q0 * DQuat::from_scaled_axis(DVec3::new(xr[6], xr[7], xr[8]));
    full[QUAT..QUAT + 4].copy_from_slice(&[q.w, q.x, q.y, q.z]);
    full[OMEGA..OMEGA + 3].copy_from_slice(&xr[9..12]);
    full[RIGID_STATES..].copy_from_slice(&xr[RIGID_STATES_12..]);
}

/// The reduced derivative of the full derivative `dfull` at e = 0 with rates `omega`
/// (there ė = ω: the attitude rows do not depend on the wind or the inputs).
fn reduced_derivative(dfull: &[f64], omega: &[f64], out: &mut [f64]) {
    out[0..6].copy_from_slice(&dfull[POS..VEL + 3]);
    out[6..9].copy_from_slice(omega);
    out[9..12].copy_from_slice(&dfull[OMEGA..OMEGA + 3]);
    out[RIGID_STATES_12..].copy_from_slice(&dfull[ACTUATORS..]);
}

/// Trim, linearization, wind columns and output map at airspeed `v`.
fn operating_point(ac: &Aircraft, env: &Environment, altitude_m: f64, v: f64) -> Result<OperatingPoint, LinearPlantError> {
    let fc = FlightCondition { altitude_m, ..FlightCondition::level(v) };
    let r = trim::trim(ac, &fc, env, &TrimOptions::default()).map_err(|source| LinearPlantError::Trim { airspeed_m_s: v, source })?;
    let lm = linearize(ac, &r.state, &r.effectors, env);
    let (n, m, ny) = (lm.a.nrows(), ac.n_effectors(), output_count(ac));
    let mut a = Matrix::zeros(n, n);
    let mut b = Matrix::zeros(n, m);
    for i in 0..n {
        for j in 0..n {
            a.set(i, j, lm.a[(i, j)]);
        }
        for j in 0..m {
            b.set(i, j, lm.b[(i, j)]);
        }
    }
    let x0 = lm.x0;
    let u0 = r.effectors;
    let omega0 = x0[OMEGA..OMEGA + 3].to_vec();
    // The absolute reduced state at the trim (e = 0).
    let mut xr = vec![0.0; n];
    xr[0..6].copy_from_slice(&x0[POS..VEL + 3]);
    xr[9..12].copy_from_slice(&omega0);
    xr[RIGID_STATES_12..].copy_from_slice(&x0[RIGID_STATES..]);
    let mut full = x0.clone();
    let mut dfull = vec![0.0; x0.len()];
    let mut diag = Diagnostics::new(ac);
    let mut eval = |xr: &[f64], u: &[f64], env: &Environment, f: &mut [f64], y: &mut [f64]| {
        full_of(&x0, xr, &mut full);
        evaluate(ac, &full, u, env, &mut dfull, &mut diag);
        reduced_derivative(&dfull, &omega0, f);
        read_outputs(&diag, y);
    };
    let (mut fp, mut fm, mut dx0) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let (mut yp, mut ym, mut y0) = (vec![0.0; ny], vec![0.0; ny], vec![0.0; ny]);
    eval(&xr, &u0, env, &mut dx0, &mut y0);
    let mut c = Matrix::zeros(ny, n);
    let mut d = Matrix::zeros(ny, m);
    let mut w = Matrix::zeros(n, 3);
    let mut cw = Matrix::zeros(ny, 3);
    let column = |mat: &mut Matrix, j: usize, p: &[f64], q: &[f64], h: f64| {
        for (i, (a, b)) in p.iter().zip(q).enumerate() {
            mat.set(i, j, (a - b) / (2.0 * h));
        }
    };
    for j in 0..n {
        let x = xr[j];
        let h = RELATIVE_STEP * x.abs().max(1.0);
        xr[j] = x + h;
        eval(&xr, &u0, env, &mut fp, &mut yp);
        xr[j] = x - h;
        eval(&xr, &u0, env, &mut fm, &mut ym);
        xr[j] = x;
        column(&mut c, j, &yp, &ym, h);
    }
    let mut u = u0.clone();
    for j in 0..m {
        let x = u[j];
        let h = RELATIVE_STEP * x.abs().max(1.0);
        u[j] = x + h;
        eval(&xr, &u, env, &mut fp, &mut yp);
        u[j] = x - h;
        eval(&xr, &u, env, &mut fm, &mut ym);
        u[j] = x;
        column(&mut d, j, &yp, &ym, h);
    }
    for j in 0..3 {
        let h = RELATIVE_STEP;
        let mut windy = *env;
        windy.wind_ned[j] = h;
        eval(&xr, &u0, &windy, &mut fp, &mut yp);
        windy.wind_ned[j] = -h;
        eval(&xr, &u0, &windy, &mut fm, &mut ym);
        column(&mut w, j, &fp, &fm, h);
        column(&mut cw, j, &yp, &ym, h);
    }
    let v0 = DVec3::new(x0[VEL], x0[VEL + 1], x0[VEL + 2]);
    let mut p = OperatingPoint { airspeed_m_s: v, x0, u0, dx0, a, b, w, y0, c, d, cw, residual_norm: r.residual_norm };
    earth_velocity_coordinates(&mut p, v0);
    let bad = |what| Err(LinearPlantError::NonFinite { airspeed_m_s: v, what });
    for (what, ok) in [
        ("A", p.a.is_finite()),
        ("B", p.b.is_finite()),
        ("W", p.w.is_finite()),
        ("C", p.c.is_finite()),
        ("D", p.d.is_finite()),
        ("C_w", p.cw.is_finite()),
        ("ẋ₀", p.dx0.iter().all(|v| v.is_finite())),
        ("y₀", p.y0.iter().all(|v| v.is_finite())),
    ] {
        if !ok {
            return bad(what);
        }
    }
    Ok(p)
}
