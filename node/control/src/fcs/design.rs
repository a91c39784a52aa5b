//! The gains of every loop, from the engine's linear model at the trim point (method: the
//! module doc of [`crate::fcs`]).

use glam::{DMat3, DVec3};
use nalgebra::DMatrix;
use vtol_dynamics::dynamics::{evaluate, Diagnostics, Environment};
use vtol_dynamics::linearize::linearize;
use vtol_dynamics::model::Aircraft;

use super::loops::{AngleLoop, RateLoop, VelocityLoop};
use super::lqr::{bryson, dlqr, zoh};
use crate::error::ControlError;

/// Wrench channels, in [`Design::effectiveness`] row order.
pub const CHANNELS: [&str; 6] = ["Fx", "Fy", "Fz", "L", "M", "N"];
/// Row of the vertical force.
pub const FZ: usize = 2;
/// Row of the rolling moment.
pub const L: usize = 3;
/// Row of the pitching moment.
pub const M: usize = 4;
/// Row of the yawing moment.
pub const N: usize = 5;

/// An effector counts for a channel when its share of the channel's authority
/// (|∂wᵢ/∂uⱼ|·headroom) is at least this fraction of the largest one.
pub const USED_FRACTION: f64 = 0.05;

/// Bryson maxima of an angle-type loop (states ∫e, e, ė, lag; one control).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AngleWeights {
    /// ∫e, (rad or m)·s.
    pub integral: f64,
    /// e, rad or m.
    pub error: f64,
    /// ė, rad/s or m/s.
    pub rate: f64,
    /// Fraction of the channel's authority taken as the largest acceptable control.
    pub control_fraction: f64,
}

/// Pitch and roll (ACAH, ATT): the band is ±1° (the monitor's bands), reached within 3 s.
pub const ATTITUDE_WEIGHTS: AngleWeights = AngleWeights { integral: 1.0 * DEG, error: 1.0 * DEG, rate: 10.0 * DEG, control_fraction: 0.5 };
/// Yaw (RCHH heading): the band is ±2°/s of yaw rate: 2° of heading error is 1 s of it.
pub const HEADING_WEIGHTS: AngleWeights = AngleWeights { integral: 2.0 * DEG, error: 2.0 * DEG, rate: 2.0 * DEG, control_fraction: 0.5 };
/// Heave (VRC height): the band is ±0.2 m/s of vertical speed: 0.2 m is 1 s of it.
pub const HEIGHT_WEIGHTS: AngleWeights = AngleWeights { integral: 0.2, error: 0.2, rate: 0.2, control_fraction: 0.5 };

/// The authority the speed loop assumes at least, m/s² (the attitude path: about 10° of tilt).
pub const SPEED_TILT_ACCEL_M_S2: f64 = 1.7;
/// The shortest lag the speed loop is designed for, s (the attitude path's response).
pub const SPEED_MIN_TAU_S: f64 = 0.6;
/// Bryson maxima of the speed loop (states ∫e_V, e_V, lag): the speed band of the
/// transition session (±1 m/s) on the error, 2 m on its integral.
pub const SPEED_WEIGHTS: RateWeights = RateWeights { integral: 2.0, rate: 1.0, control_fraction: 0.5 };

/// Bryson maxima of a rate loop (SAS; states ∫ė, ė, lag).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RateWeights {
    /// ∫ė, rad.
    pub integral: f64,
    /// ė, rad/s.
    pub rate: f64,
    /// Fraction of the channel's authority taken as the largest acceptable control.
    pub control_fraction: f64,
}

/// SAS: the rate band of RCHH (±2°/s) on every axis.
pub const RATE_WEIGHTS: RateWeights = RateWeights { integral: 2.0 * DEG, rate: 2.0 * DEG, control_fraction: 0.5 };

/// Bryson maxima of a TRC velocity loop (states ∫e_v, ∫e_θ, e_v, θ, q, lag; control θ_ref).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VelocityWeights {
    /// ∫e_v (position error), m: the issue's TRC position band.
    pub position: f64,
    /// e_v, m/s.
    pub velocity: f64,
}

/// TRC: position error 1 m, ground speed 0.5 m/s. The issue's TRC band (0.5 m) with the
/// vertical-speed band (0.2 m/s) asks, by Bryson's rule, for more than the attitude loop
/// can follow: a 2 m/s perturbation then commands the full 20° at once, the roll moment
/// saturates and the lateral loop diverges in the closed-loop test; twice the position
/// band and 2.5× the speed band keep the tilt under 15° and every loop linear.
pub const VELOCITY_WEIGHTS: VelocityWeights = VelocityWeights { position: 1.0, velocity: 0.5 };

const DEG: f64 = std::f64::consts::PI / 180.0;

/// Every loop of the FCS at one trim point and step.
#[derive(Clone, Debug)]
pub struct Design {
    /// Step the discrete gains are for, s.
    pub dt: f64,
    /// Aero + propulsive wrench at the trim point (body axes, about the CG): the demand
    /// with no control increment.
    pub trim_force: DVec3,
    /// Trim moment, N·m.
    pub trim_moment: DVec3,
    /// Mass, kg.
    pub mass: f64,
    /// Inertia about the CG, body axes.
    pub inertia: DMat3,
    /// Roll, pitch, yaw of the trim attitude, rad.
    pub euler0: [f64; 3],
    /// Control effectiveness ∂(F, M)/∂u at the trim point (6 × effectors).
    pub effectiveness: DMatrix<f64>,
    /// Lag of each wrench channel, s.
    pub channel_tau_s: [f64; 6],
    /// Authority of each channel (N or N·m): Σⱼ |∂wᵢ/∂uⱼ|·(headroom of uⱼ).
    pub channel_authority: [f64; 6],
    /// Attitude loops: roll, pitch, heading.
    pub attitude: [AngleLoop; 3],
    /// Height loop (VRC).
    pub height: AngleLoop,
    /// SAS rate loops: p, q, r.
    pub rate: [RateLoop; 3],
    /// TRC/ACVH forward-speed loop (pitch).
    pub forward: VelocityLoop,
    /// TRC/ACVH lateral-speed loop (roll).
    pub lateral: VelocityLoop,
    /// Airspeed loop on the body-x force (`ash`, [`super::wingborne`]); None where the
    /// aircraft has no Fx authority (or the loop does not design).
    pub speed: Option<RateLoop>,
    /// The speed axis's share flown by the body-x force (the rest by the pitch attitude) at
    /// this design point, when a schedule gives it (`[schedule] speed_force_share`, a
    /// tilt-rotor whose tilted rotors push from low speed); None: the Lift+Cruise's pusher
    /// share of the airspeed, [`super::wingborne::pusher_share`].
    pub force_share: Option<f64>,
}

/// Index of the 12-state linear model (linearize module doc).
const U: usize = 3;
const V: usize = 4;
const W: usize = 5;
const EX: usize = 6;
const EY: usize = 7;
const EZ: usize = 8;
const P: usize = 9;
const Q: usize = 10;
const R: usize = 11;
const ZD: usize = 2;

fn design_err(what: &str, why: impl Into<String>) -> ControlError {
    ControlError::Design { what: format!("fcs {what}"), why: why.into() }
}

/// The first-order lag and the authority of a channel: the slowest effector that counts for
/// it (see [`USED_FRACTION`]); the authority assumes every effector works on this channel
/// alone from the trim point, an upper bound of what the allocation can give.
fn channel_lag_and_authority(ac: &Aircraft, e: &DMatrix<f64>, u0: &[f64], row: usize) -> (f64, f64) {
    let shares: Vec<f64> = ac
        .effectors
        .iter()
        .enumerate()
        .map(|(j, eff)| {
            let headroom = (eff.max - u0[j]).min(u0[j] - eff.min).max(0.0);
            // An effector at a limit still acts one way: take the larger side then.
            let headroom = if headroom > 0.0 { headroom } else { (eff.max - u0[j]).max(u0[j] - eff.min).max(0.0) };
            e[(row, j)].abs() * headroom
        })
        .collect();
    let biggest = shares.iter().cloned().fold(0.0, f64::max);
    let authority: f64 = shares.iter().sum();
    let tau = ac
        .effectors
        .iter()
        .zip(&shares)
        .filter(|(_, &s)| biggest > 0.0 && s >= USED_FRACTION * biggest)
        .map(|(eff, _)| eff.actuator.time_constant_s)
        .fold(0.0, f64::max);
    (tau, authority)
}

/// ZOH model of [e, ė, a] (ė' = stiffness·e + damping·ė + a, a' = (ν − a)/τ) with the
/// integrator z ← z + dt·e in front: the 4-state augmented discrete model.
fn angle_model(stiffness: f64, damping: f64, tau: f64, dt: f64) -> (DMatrix<f64>, DMatrix<f64>) {
    let ac = DMatrix::from_row_slice(3, 3, &[0.0, 1.0, 0.0, stiffness, damping, 1.0, 0.0, 0.0, -1.0 / tau]);
    let bc = DMatrix::from_row_slice(3, 1, &[0.0, 0.0, 1.0 / tau]);
    let (phi, gamma) = zoh(&ac, &bc, dt);
    let mut a = DMatrix::zeros(4, 4);
    a[(0, 0)] = 1.0;
    a[(0, 1)] = dt;
    a.view_mut((1, 1), (3, 3)).copy_from(&phi);
    let mut b = DMatrix::zeros(4, 1);
    b.view_mut((1, 0), (3, 1)).copy_from(&gamma);
    (a, b)
}

fn angle_loop(
    what: &str,
    stiffness: f64,
    damping: f64,
    tau: f64,
    nu_authority: f64,
    w: &AngleWeights,
    dt: f64,
) -> Result<AngleLoop, ControlError> {
    if !(nu_authority > 0.0 && nu_authority.is_finite()) {
        return Err(design_err(what, "no control authority at the trim point"));
    }
    let tau = tau.max(dt);
    let (a, b) = angle_model(stiffness, damping, tau, dt);
    let nu_max = nu_authority * w.control_fraction;
    let q = bryson(&[w.integral, w.error, w.rate, f64::INFINITY]);
    let r = bryson(&[nu_max]);
    let (k, rho) = dlqr(&a, &b, &q, &r).map_err(|e| design_err(what, e))?;
    Ok(AngleLoop {
        k: [k[(0, 0)], k[(0, 1)], k[(0, 2)], k[(0, 3)]],
        stiffness,
        damping,
        tau_s: tau,
        alpha: 1.0 - (-dt / tau).exp(),
        nu_max: nu_authority,
        rho,
    })
}

pub(super) fn rate_loop(what: &str, damping: f64, tau: f64, nu_authority: f64, w: &RateWeights, dt: f64) -> Result<RateLoop, ControlError> {
    if !(nu_authority > 0.0 && nu_authority.is_finite()) {
        return Err(design_err(what, "no control authority at the trim point"));
    }
    let tau = tau.max(dt);
    let ac = DMatrix::from_row_slice(2, 2, &[damping, 1.0, 0.0, -1.0 / tau]);
    let bc = DMatrix::from_row_slice(2, 1, &[0.0, 1.0 / tau]);
    let (phi, gamma) = zoh(&ac, &bc, dt);
    let mut a = DMatrix::zeros(3, 3);
    a[(0, 0)] = 1.0;
    a[(0, 1)] = dt;
    a.view_mut((1, 1), (2, 2)).copy_from(&phi);
    let mut b = DMatrix::zeros(3, 1);
    b.view_mut((1, 0), (2, 1)).copy_from(&gamma);
    let q = bryson(&[w.integral, w.rate, f64::INFINITY]);
    let r = bryson(&[nu_authority * w.control_fraction]);
    let (k, rho) = dlqr(&a, &b, &q, &r).map_err(|e| design_err(what, e))?;
    Ok(RateLoop { k: [k[(0, 0)], k[(0, 1)], k[(0, 2)]], damping, tau_s: tau, alpha: 1.0 - (-dt / tau).exp(), nu_max: nu_authority, rho })
}

/// The velocity loop of one horizontal axis around the closed attitude loop `inner` and
/// its command model. Continuous plant [v, θ, q, a]: v' = X_v v + X_θ θ,
/// q' = M_v v + M_θ θ + M_q q + a, a' = (ν − a)/τ (ZOH at dt). The attitude command model
/// (state x_m, v_m; input c, the velocity loop's control) is stepped as the FCS core
/// steps it: a_m = ω²(c − x_m) − 2ω v_m, v_m ← v_m + dt·a_m, x_m ← x_m + dt·v_m
/// (its acceleration limit is left out: linear design). The attitude loop
/// ν = −k·[z_θ, θ − x_m, q − v_m, a] + a_m − M_q v_m with z_θ ← z_θ + dt(θ − x_m) is
/// closed, z_v ← z_v + dt·v added; LQR on c. State X = [z_v, z_θ, v, θ, q, a, x_m, v_m].
#[allow(clippy::too_many_arguments)]
fn velocity_loop(
    what: &str,
    x_v: f64,
    x_theta: f64,
    m_v: f64,
    inner: &AngleLoop,
    model_omega: f64,
    tilt_max: f64,
    w: &VelocityWeights,
    dt: f64,
) -> Result<VelocityLoop, ControlError> {
    if x_theta.abs() < 1e-6 {
        return Err(design_err(what, "attitude does not move the ground speed (∂v'/∂θ = 0)"));
    }
    let tau = inner.tau_s;
    #[rustfmt::skip]
    let ac = DMatrix::from_row_slice(4, 4, &[
        x_v, x_theta, 0.0, 0.0,
        0.0, 0.0, 1.0, 0.0,
        m_v, inner.stiffness, inner.damping, 1.0,
        0.0, 0.0, 0.0, -1.0 / tau,
    ]);
    let bc = DMatrix::from_row_slice(4, 1, &[0.0, 0.0, 0.0, 1.0 / tau]);
    let (phi, gamma) = zoh(&ac, &bc, dt);
    // Linear forms over [X; c] (9 entries).
    const NX: usize = 8;
    let unit = |i: usize| {
        let mut r = [0.0; NX + 1];
        r[i] = 1.0;
        r
    };
    let lin = |terms: &[(f64, [f64; NX + 1])]| {
        let mut r = [0.0; NX + 1];
        for (c, t) in terms {
            for i in 0..=NX {
                r[i] += c * t[i];
            }
        }
        r
    };
    let om = model_omega;
    let mut a_m = [0.0; NX + 1];
    a_m[6] = -om * om;
    a_m[7] = -2.0 * om;
    a_m[8] = om * om;
    let v_next = lin(&[(1.0, unit(7)), (dt, a_m)]);
    let x_next = lin(&[(1.0, unit(6)), (dt, v_next)]);
    let k = inner.k;
    let nu = lin(&[
        (-k[0], unit(1)),
        (-k[1], unit(3)),
        (k[1], x_next),
        (-k[2], unit(4)),
        (k[2], v_next),
        (-k[3], unit(5)),
        (1.0, a_m),
        (-inner.damping, v_next),
    ]);
    let mut rows = vec![[0.0; NX + 1]; NX];
    rows[0] = lin(&[(1.0, unit(0)), (dt, unit(2))]);
    rows[1] = lin(&[(1.0, unit(1)), (dt, unit(3)), (-dt, x_next)]);
    for r in 0..4 {
        let mut terms: Vec<(f64, [f64; NX + 1])> = (0..4).map(|c| (phi[(r, c)], unit(2 + c))).collect();
        terms.push((gamma[(r, 0)], nu));
        rows[2 + r] = lin(&terms);
    }
    rows[6] = x_next;
    rows[7] = v_next;
    let f = DMatrix::from_fn(NX, NX, |i, j| rows[i][j]);
    let g = DMatrix::from_fn(NX, 1, |i, _| rows[i][NX]);
    let inf = f64::INFINITY;
    let q = bryson(&[w.position, inf, w.velocity, inf, inf, inf, inf, inf]);
    let r = bryson(&[tilt_max]);
    let (k, rho) = dlqr(&f, &g, &q, &r).map_err(|e| design_err(what, e))?;
    Ok(VelocityLoop { k: std::array::from_fn(|i| k[(0, i)]), tilt_max, rho })
}

impl Design {
    /// Designs every loop at the trim point (x0: full state of `ac`, u0: effector values)
    /// for the step `dt`; `tilt_max` bounds TRC's attitude commands.
    pub fn new(ac: &Aircraft, x0: &[f64], u0: &[f64], env: &Environment, dt: f64, tilt_max: f64) -> Result<Design, ControlError> {
        if x0.len() != ac.n_states() || u0.len() != ac.n_effectors() {
            return Err(design_err(
                "trim point",
                format!(
                    "{} states and {} effectors given, the aircraft has {} and {}",
                    x0.len(),
                    u0.len(),
                    ac.n_states(),
                    ac.n_effectors()
                ),
            ));
        }
        if x0.iter().chain(u0).any(|v| !v.is_finite()) {
            return Err(design_err("trim point", "not finite"));
        }
        if !(dt > 0.0 && dt.is_finite()) {
            return Err(design_err("step", format!("dt = {dt} s")));
        }
        let lin = linearize(ac, x0, u0, env);
        let a = &lin.a;
        if a.iter().chain(lin.b.iter()).any(|v| !v.is_finite()) {
            return Err(design_err("linear model", "non-finite derivatives at the trim point"));
        }
        // Effectiveness: G⁻¹·B on the rigid rows (force = m·∂v'/∂u, moment = I·∂ω'/∂u).
        let m = ac.effectors.len();
        let inertia = ac.inertia;
        let mut e = DMatrix::zeros(6, m);
        for j in 0..m {
            let dv = DVec3::new(lin.b[(U, j)], lin.b[(V, j)], lin.b[(W, j)]) * ac.mass_kg;
            let dw = inertia * DVec3::new(lin.b[(P, j)], lin.b[(Q, j)], lin.b[(R, j)]);
            for i in 0..3 {
                e[(i, j)] = dv[i];
                e[(3 + i, j)] = dw[i];
            }
        }
        let mut tau = [0.0; 6];
        let mut authority = [0.0; 6];
        for row in 0..6 {
            (tau[row], authority[row]) = channel_lag_and_authority(ac, &e, u0, row);
        }
        // The trim wrench (aero + propulsive, gravity excluded).
        let mut dx = vec![0.0; ac.n_states()];
        let mut diag = Diagnostics::new(ac);
        let effectors: Vec<f64> = u0.to_vec();
        let mut x_eval = x0.to_vec();
        vtol_dynamics::integrate::normalize_quaternion(&mut x_eval);
        evaluate(ac, &x_eval, &effectors, env, &mut dx, &mut diag);
        let rb = vtol_dynamics::state::RigidBody::read(&x_eval);
        let euler0 = rb.euler();

        let ixx = inertia.x_axis.x;
        let iyy = inertia.y_axis.y;
        let izz = inertia.z_axis.z;
        let roll = angle_loop("roll axis", a[(P, EX)], a[(P, P)], tau[L], authority[L] / ixx, &ATTITUDE_WEIGHTS, dt)?;
        let pitch = angle_loop("pitch axis", a[(Q, EY)], a[(Q, Q)], tau[M], authority[M] / iyy, &ATTITUDE_WEIGHTS, dt)?;
        let yaw = angle_loop("yaw axis", a[(R, EZ)], a[(R, R)], tau[N], authority[N] / izz, &HEADING_WEIGHTS, dt)?;
        let height = angle_loop("heave axis", a[(W, ZD)], a[(W, W)], tau[FZ], authority[FZ] / ac.mass_kg, &HEIGHT_WEIGHTS, dt)?;
        let rate = [
            rate_loop("roll-rate axis", a[(P, P)], tau[L], authority[L] / ixx, &RATE_WEIGHTS, dt)?,
            rate_loop("pitch-rate axis", a[(Q, Q)], tau[M], authority[M] / iyy, &RATE_WEIGHTS, dt)?,
            rate_loop("yaw-rate axis", a[(R, R)], tau[N], authority[N] / izz, &RATE_WEIGHTS, dt)?,
        ];
        let forward = velocity_loop(
            "forward-speed axis",
            a[(U, U)],
            a[(U, EY)],
            a[(Q, U)],
            &pitch,
            super::loops::ATTITUDE_MODEL_RAD_S,
            tilt_max,
            &VELOCITY_WEIGHTS,
            dt,
        )?;
        let lateral = velocity_loop(
            "lateral-speed axis",
            a[(V, V)],
            a[(V, EX)],
            a[(P, V)],
            &roll,
            super::loops::ATTITUDE_MODEL_RAD_S,
            tilt_max,
            &VELOCITY_WEIGHTS,
            dt,
        )?;
        // The speed axis: no damping (the scheduled trim force cancels the drag's variation,
        // wingborne module doc), the lag of the Fx channel.
        // Optional: only `ash` flies it, and the FCS refuses `ash` without it.
        // The loop is designed for the slower of the pusher and the attitude path (the rotors
        // tilted, at low speed), with at least the authority of that path.
        let speed = rate_loop(
            "speed axis",
            0.0,
            tau[0].max(SPEED_MIN_TAU_S),
            (authority[0] / ac.mass_kg).max(SPEED_TILT_ACCEL_M_S2),
            &SPEED_WEIGHTS,
            dt,
        )
        .ok();
        Ok(Design {
            dt,
            trim_force: diag.total.force,
            trim_moment: diag.total.moment,
            mass: ac.mass_kg,
            inertia,
            euler0,
            effectiveness: e,
            channel_tau_s: tau,
            channel_authority: authority,
            attitude: [roll, pitch, yaw],
            height,
            rate,
            forward,
            lateral,
            speed,
            force_share: None,
        })
    }
}

impl std::fmt::Display for Design {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(f, "fcs design at dt = {} s", self.dt)?;
        for (i, c) in CHANNELS.iter().enumerate() {
            writeln!(f, "  {c}: lag {:.3} s, authority {:.1}", self.channel_tau_s[i], self.channel_authority[i])?;
        }
        for (name, l) in
            ["roll", "pitch", "heading"].iter().zip(&self.attitude).chain([("height", &self.height)].iter().map(|(n, l)| (n, *l)))
        {
            writeln!(
                f,
                "  {name}: k = [{:.4}, {:.4}, {:.4}, {:.4}], stiffness {:.4}, damping {:.4}, tau {:.3}, nu_max {:.4}, rho {:.6}",
                l.k[0], l.k[1], l.k[2], l.k[3], l.stiffness, l.damping, l.tau_s, l.nu_max, l.rho
            )?;
        }
        for (name, l) in ["p", "q", "r"].iter().zip(&self.rate) {
            writeln!(f, "  sas {name}: k = [{:.4}, {:.4}, {:.4}], damping {:.4}, rho {:.6}", l.k[0], l.k[1], l.k[2], l.damping, l.rho)?;
        }
        for (name, l) in [("forward", &self.forward), ("lateral", &self.lateral)] {
            writeln!(f, "  trc {name}: k = {:?}, rho {:.6}", l.k.map(|v| (v * 1e4).round() / 1e4), l.rho)?;
        }
        if let Some(l) = &self.speed {
            writeln!(
                f,
                "  speed: k = [{:.4}, {:.4}, {:.4}], tau {:.3}, nu_max {:.4}, rho {:.6}",
                l.k[0], l.k[1], l.k[2], l.tau_s, l.nu_max, l.rho
            )?;
        }
        Ok(())
    }
}
