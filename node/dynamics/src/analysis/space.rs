//! The trim manifold's coordinates for the optimisers of [`super::optimal_trim`]: the same
//! formulation as [`crate::trim`] (its module doc: scaled controls, free roll/pitch, α in
//! forward flight, the climb-angle equation), rebuilt here with what an optimiser needs
//! besides the residual: every rotor's thrust, torque and power at each evaluation, the
//! limits as linear rows `l ≤ G·z ≤ u` (effector limits, and attitude limits, which the
//! trim does not have), and the conversion to and from a [`TrimResult`].
#![allow(clippy::needless_range_loop)] // index loops over matrix columns read best here

use glam::{DMat3, DVec3};
use nalgebra::DMatrix;

use super::linear::Limit;
use crate::dynamics::{rigid_derivative, Diagnostics, Environment};
use crate::loads::Wrench;
use crate::model::{ActuatorMode, Aircraft, ElementModel, Link};
use crate::rotor::RotorOutput;
use crate::state::{RigidBody, ACTUATORS, OMEGA, RIGID_STATES, VEL};
use crate::trim::{
    control_map, validate_condition, ControlMap, FlightCondition, TrimError, TrimOptions, TrimResult, ATTITUDE_SCALE_RAD, HOVER_SPEED_M_S,
};

/// The climb-angle equation scaled by 1/g: sin(γ − γ_actual) = (h·sin γ + v_down·cos γ)/V,
/// h the horizontal component of the air-relative velocity, as the standard trim writes it
/// (`trim::problem`, its residual's doc): a simple root for every non-vertical γ, where
/// v_down/V + sin γ has a root that turns double as γ → ±90° and stalls Newton and the SQP
/// on steep paths. Written v_down/V·cos γ + h/V·sin γ so that in level flight (γ = 0) it is
/// v_down/V bit for bit, as before. On an exactly vertical path (|cos γ| < 1e-9) the
/// horizontal component has no derivative at its root, and the vertical-component form is
/// kept (the optimal trim has no free sideslip for the standard trim's two-equation form).
fn path_angle_residual(c: &FlightCondition, v_air_ned: DVec3) -> f64 {
    let (sg, cg) = c.climb_angle_rad.sin_cos();
    let v = c.airspeed_m_s;
    if cg.abs() < 1e-9 {
        return v_air_ned.z / v + sg;
    }
    v_air_ned.z / v * cg + v_air_ned.x.hypot(v_air_ned.y) / v * sg
}

/// Effector values within this fraction of their range from a limit count as at it.
const AT_LIMIT: f64 = 1e-9;

/// The coordinates z and the evaluation of F(z) with the rotor outputs.
pub(crate) struct TrimSpace<'a> {
    pub ac: &'a Aircraft,
    pub env: &'a Environment,
    pub condition: FlightCondition,
    pub has_alpha: bool,
    pub n_controls: usize,
    pub n: usize,
    /// 6, or 7 with the climb-angle equation.
    pub n_eq: usize,
    pub base: Vec<f64>,
    /// SI effector change per unit control (n_effectors × n_controls).
    pub map: DMatrix<f64>,
    pub range: Vec<f64>,
    /// The nonzero entries (effector, SI per unit) of each control column of `map`.
    columns: Vec<Vec<(usize, f64)>>,
    pub limits: Vec<Limit>,
    i_roll: Option<usize>,
    i_pitch: Option<usize>,
    i_alpha: Option<usize>,
    att_ref: [f64; 3],
    x: Vec<f64>,
    dx: Vec<f64>,
    u: Vec<f64>,
    diag: Diagnostics,
    /// The attitude and air velocity (NED) that `x` was last filled for: the difference
    /// columns of the controls leave the attitude bit for bit unchanged, so their state
    /// (a quaternion and rotations) is reused.
    filled: Option<([f64; 3], DVec3)>,
    /// Evaluations of f so far.
    pub evaluations: usize,
    /// Partial evaluations so far ([`Self::partial`]: a few elements' wrenches).
    pub partial_evaluations: usize,
    pub(crate) local: Option<LocalColumns>,
}

/// What the effector-local finite differences need: per control column, the elements whose
/// wrench that column moves (`None`: it moves too many, or it is an attitude); and a copy
/// of the aircraft with every element model taken out (into `models`), in which a column's
/// elements are put back for its partial evaluation. Every element wrench is a function of
/// that element's pose, flow and effectors only (the element loop of `dynamics`), so a
/// control change moves f by exactly the change of those elements' wrenches through the
/// rigid-body equations: F/m and I⁻¹M, linear in the total.
pub(crate) struct LocalColumns {
    affected: Vec<Option<Vec<usize>>>,
    sub: Aircraft,
    models: Vec<ElementModel>,
    diag: Diagnostics,
}

/// A column that moves more than this fraction of the elements is evaluated whole.
const LOCAL_FRACTION: f64 = 0.25;

impl LocalColumns {
    fn new(ac: &Aircraft, map: &DMatrix<f64>, n: usize) -> Option<Self> {
        let ne = ac.elements.len();
        let n_eff = ac.effectors.len();
        // depends[i][e]: element i's wrench reads effector e (its model, or a moving link
        // of it or of an ancestor, which moves its pose).
        let mut depends = vec![vec![false; n_eff]; ne];
        for (i, el) in ac.elements.iter().enumerate() {
            if let Some(p) = el.parent {
                depends[i] = depends[p].clone();
            }
            if let Link::Rotation { effector, .. } | Link::Translation { effector, .. } = el.link {
                depends[i][effector] = true;
            }
        }
        for (i, el) in ac.elements.iter().enumerate() {
            let own: Vec<usize> = match &el.model {
                ElementModel::ControlSurface { effector, .. } => vec![*effector],
                ElementModel::Rotor(b) => [b.speed, b.pitch, b.thrust, b.cyclic_cos, b.cyclic_sin].into_iter().flatten().collect(),
                _ => Vec::new(),
            };
            for e in own {
                depends[i][e] = true;
            }
            if matches!(el.model, ElementModel::None) {
                depends[i].iter_mut().for_each(|d| *d = false);
            }
        }
        let limit = (LOCAL_FRACTION * ne as f64).max(1.0) as usize;
        let affected: Vec<Option<Vec<usize>>> = (0..n)
            .map(|k| {
                if k >= map.ncols() {
                    return None;
                }
                let effectors: Vec<usize> = (0..n_eff).filter(|&e| map[(e, k)] != 0.0).collect();
                let elements: Vec<usize> = (0..ne).filter(|&i| effectors.iter().any(|&e| depends[i][e])).collect();
                (elements.len() <= limit).then_some(elements)
            })
            .collect();
        if affected.iter().all(Option::is_none) {
            return None;
        }
        let mut sub = ac.clone();
        let models = sub.elements.iter_mut().map(|e| std::mem::replace(&mut e.model, ElementModel::None)).collect();
        Some(Self { affected, diag: Diagnostics::new(&sub), sub, models })
    }

    fn swap(&mut self, k: usize) {
        if let Some(list) = &self.affected[k] {
            for &i in list {
                std::mem::swap(&mut self.sub.elements[i].model, &mut self.models[i]);
            }
        }
    }
}

impl<'a> TrimSpace<'a> {
    /// `max_attitude_rad`: limit on |roll| and |pitch| when they are free.
    pub fn new(
        ac: &'a Aircraft,
        condition: &FlightCondition,
        env: &'a Environment,
        options: &TrimOptions,
        max_attitude_rad: f64,
    ) -> Result<Self, TrimError> {
        let c = condition;
        validate_condition(c)?;
        if !(max_attitude_rad > 0.0) {
            return Err(TrimError::Invalid { what: format!("attitude limit must be positive (got {max_attitude_rad} rad)") });
        }
        let ControlMap { base, range, map, .. } = control_map(ac, options)?;
        let n_eff = ac.effectors.len();
        let n_controls = map.ncols();
        let has_alpha = c.airspeed_m_s >= HOVER_SPEED_M_S;
        let mut n = n_controls;
        let mut take = |on: bool| {
            on.then(|| {
                n += 1;
                n - 1
            })
        };
        let i_roll = take(options.free_roll);
        let i_pitch = take(options.free_pitch);
        let i_alpha = take(has_alpha);
        let g = env.gravity;
        let roll_ref = if has_alpha && g > 0.0 { (c.airspeed_m_s * c.turn_rate_rad_s / g).atan() } else { 0.0 };
        let pitch_ref = if has_alpha { c.climb_angle_rad } else { 0.0 };
        let att_ref = [roll_ref, pitch_ref, 0.0];
        let mut limits = Vec::new();
        for i in 0..n_eff {
            if (0..n_controls).any(|k| map[(i, k)] != 0.0) {
                let r = range[i].max(f64::MIN_POSITIVE);
                let mut row = vec![0.0; n];
                for k in 0..n_controls {
                    row[k] = map[(i, k)] / r;
                }
                let e = &ac.effectors[i];
                limits.push(Limit { row, lo: (e.min - base[i]) / r, hi: (e.max - base[i]) / r });
            }
        }
        for (idx, r) in [(i_roll, att_ref[0]), (i_pitch, att_ref[1])] {
            if let Some(k) = idx {
                let mut row = vec![0.0; n];
                row[k] = 1.0;
                limits.push(Limit {
                    row,
                    lo: (-max_attitude_rad - r) / ATTITUDE_SCALE_RAD,
                    hi: (max_attitude_rad - r) / ATTITUDE_SCALE_RAD,
                });
            }
        }
        let local = LocalColumns::new(ac, &map, n);
        let columns = (0..n_controls).map(|k| (0..n_eff).filter(|&i| map[(i, k)] != 0.0).map(|i| (i, map[(i, k)])).collect()).collect();
        Ok(Self {
            ac,
            env,
            condition: *c,
            has_alpha,
            n_controls,
            n,
            n_eq: if has_alpha { 7 } else { 6 },
            base,
            map,
            range,
            columns,
            limits,
            i_roll,
            i_pitch,
            i_alpha,
            att_ref,
            x: vec![0.0; RIGID_STATES],
            dx: vec![0.0; RIGID_STATES],
            u: vec![0.0; n_eff],
            diag: Diagnostics::new(ac),
            filled: None,
            evaluations: 0,
            partial_evaluations: 0,
            local,
        })
    }

    pub fn effectors(&self, z: &[f64]) -> Vec<f64> {
        let mut u = self.base.clone();
        self.effectors_into(z, &mut u);
        u
    }

    /// The effector values (SI) at z into `u`.
    fn effectors_into(&self, z: &[f64], u: &mut [f64]) {
        u.copy_from_slice(&self.base);
        for (k, column) in self.columns.iter().enumerate() {
            if z[k] != 0.0 {
                for &(i, a) in column {
                    u[i] += a * z[k];
                }
            }
        }
    }

    pub fn attitude(&self, z: &[f64]) -> [f64; 3] {
        let angle = |i: Option<usize>, r: f64| i.map_or(0.0, |i| r + ATTITUDE_SCALE_RAD * z[i]);
        [
            angle(self.i_roll, self.att_ref[0]),
            angle(self.i_pitch, self.att_ref[1]),
            if self.has_alpha { angle(self.i_alpha, self.att_ref[2]) } else { 0.0 },
        ]
    }

    /// Largest violation of any limit at z (scaled units; ≤ 0 when feasible).
    pub fn violation(&self, z: &[f64]) -> f64 {
        self.limits
            .iter()
            .map(|l| {
                let v: f64 = l.row.iter().zip(z).map(|(a, b)| a * b).sum();
                (l.lo - v).max(v - l.hi)
            })
            .fold(f64::NEG_INFINITY, f64::max)
    }

    fn fill_state(&self, att: [f64; 3], x: &mut [f64]) -> DVec3 {
        let c = &self.condition;
        let [roll, pitch, alpha] = att;
        let q = RigidBody::attitude_from_euler(roll, pitch, 0.0);
        let r_nb = DMat3::from_quat(q);
        let r_bn = r_nb.transpose();
        let v_air = if self.has_alpha {
            let (sa, ca) = alpha.sin_cos();
            let (sb, cb) = c.sideslip_rad.sin_cos();
            DVec3::new(ca * cb, sb, sa * cb) * c.airspeed_m_s
        } else {
            DVec3::ZERO
        };
        RigidBody {
            position_ned: DVec3::new(0.0, 0.0, -c.altitude_m),
            velocity_body: v_air + r_bn * self.env.wind_ned,
            attitude: q,
            rates_body: r_bn * DVec3::new(0.0, 0.0, c.turn_rate_rad_s),
        }
        .write(x);
        r_nb * v_air
    }

    /// The scratch buffers (effectors, state, derivative) taken and filled for z, and the
    /// air velocity in NED axes; the caller puts them back.
    fn take_inputs(&mut self, z: &[f64]) -> (Vec<f64>, Vec<f64>, Vec<f64>, DVec3) {
        let att = self.attitude(z);
        let mut u = std::mem::take(&mut self.u);
        self.effectors_into(z, &mut u);
        let mut x = std::mem::take(&mut self.x);
        let v_air_ned = match self.filled {
            Some((a, v)) if a == att => v,
            _ => {
                let v = self.fill_state(att, &mut x);
                self.filled = Some((att, v));
                v
            }
        };
        (u, x, std::mem::take(&mut self.dx), v_air_ned)
    }

    /// F(z) into `f` (length `n_eq`) and the rotor outputs into `rotors`; false when any
    /// value is not finite.
    pub fn eval(&mut self, z: &[f64], f: &mut [f64], rotors: &mut [RotorOutput]) -> bool {
        self.evaluations += 1;
        let (u, x, mut dx, v_air_ned) = self.take_inputs(z);
        rigid_derivative(self.ac, &x, &u, None, self.env, &mut dx, Some(&mut self.diag));
        f[..3].copy_from_slice(&dx[VEL..VEL + 3]);
        f[3..6].copy_from_slice(&dx[OMEGA..OMEGA + 3]);
        if self.has_alpha {
            f[6] = self.env.gravity * path_angle_residual(&self.condition, v_air_ned);
        }
        rotors.copy_from_slice(&self.diag.rotors);
        self.x = x;
        self.dx = dx;
        self.u = u;
        f[..self.n_eq].iter().all(|v| v.is_finite()) && rotors.iter().all(|r| r.thrust_n.is_finite() && r.power_w.is_finite())
    }

    /// True when column k of z moves only a few elements' wrenches ([`Self::partial`]).
    pub fn is_local(&self, k: usize) -> bool {
        self.local.as_ref().is_some_and(|l| l.affected[k].is_some())
    }

    /// For a local column k: the summed wrench at z of the elements column k moves, and
    /// their rotors' outputs written into `rotors` (the other entries untouched). Between
    /// two points that differ in z[k] only, F changes by [`Self::wrench_to_f`] of the
    /// change of this wrench (each element wrench bit for bit that of a whole evaluation).
    pub fn partial(&mut self, z: &[f64], k: usize, rotors: &mut [RotorOutput]) -> Option<Wrench> {
        let mut local = self.local.take()?;
        if local.affected[k].is_none() {
            self.local = Some(local);
            return None;
        }
        self.partial_evaluations += 1;
        let (u, x, mut dx, _) = self.take_inputs(z);
        local.swap(k);
        rigid_derivative(&local.sub, &x, &u, None, self.env, &mut dx, Some(&mut local.diag));
        local.swap(k);
        let ac = self.ac;
        for &i in local.affected[k].iter().flatten() {
            if let ElementModel::Rotor(b) = &ac.elements[i].model {
                rotors[b.rotor_index] = local.diag.rotors[b.rotor_index];
            }
        }
        let w = local.diag.total;
        (self.x, self.dx, self.u, self.local) = (x, dx, u, Some(local));
        Some(w)
    }

    /// The change of F (first six entries; the climb-angle equation reads no effector) for
    /// a change `force`, `moment` of the total wrench at a fixed state: the rigid-body
    /// equations v̇ = F/m + …, ω̇ = I⁻¹(M − ω×Iω) are linear in it.
    pub fn wrench_to_f(&self, force: DVec3, moment: DVec3) -> [f64; 6] {
        let a = force / self.ac.mass_kg;
        let b = self.ac.inertia_inv * moment;
        [a.x, a.y, a.z, b.x, b.y, b.z]
    }

    /// Coordinates of a trim result in this space (least squares on the controls); `None`
    /// when the result's effectors are not reachable by these controls (a trim of another
    /// strategy that this one cannot represent).
    pub fn coordinates_of(&self, r: &TrimResult) -> Option<Vec<f64>> {
        let n_eff = self.base.len();
        if r.effectors.len() != n_eff {
            return None;
        }
        let mut z = vec![0.0; self.n];
        let a = DMatrix::from_fn(n_eff, self.n_controls, |i, k| self.map[(i, k)] / self.range[i].max(f64::MIN_POSITIVE));
        let b = nalgebra::DVector::from_fn(n_eff, |i, _| (r.effectors[i] - self.base[i]) / self.range[i].max(f64::MIN_POSITIVE));
        let svd = nalgebra::SVD::try_new(a.clone(), true, true, 1e-14, 1000)?;
        let c = svd.solve(&b, 1e-12).ok()?;
        let miss = (&a * &c - &b).amax();
        if miss > 1e-6 {
            return None;
        }
        z[..self.n_controls].copy_from_slice(c.as_slice());
        let mut set = |i: Option<usize>, angle: f64, reference: f64| -> bool {
            match i {
                Some(i) => {
                    z[i] = (angle - reference) / ATTITUDE_SCALE_RAD;
                    true
                }
                // Angles that are not free are held level.
                None => angle.abs() < 1e-9 && reference.is_finite(),
            }
        };
        let ok_roll = set(self.i_roll, r.roll_rad, self.att_ref[0]);
        let ok_pitch = set(self.i_pitch, r.pitch_rad, self.att_ref[1]);
        if self.has_alpha {
            let alpha = if r.condition.airspeed_m_s >= HOVER_SPEED_M_S { r.alpha_rad } else { self.att_ref[2] };
            set(self.i_alpha, alpha, self.att_ref[2]);
        }
        (ok_roll && ok_pitch).then_some(z)
    }

    /// The full trim result at z.
    pub fn result(&mut self, z: &[f64], iterations: usize) -> TrimResult {
        let att = self.attitude(z);
        let u = self.effectors(z);
        let ac = self.ac;
        let mut x = vec![0.0; ac.n_states()];
        self.fill_state(att, &mut x[..RIGID_STATES]);
        if ac.actuator_mode == ActuatorMode::Internal {
            x[ACTUATORS..ACTUATORS + u.len()].copy_from_slice(&u);
        }
        let mut dx = vec![0.0; RIGID_STATES];
        let mut diag = Diagnostics::new(ac);
        rigid_derivative(ac, &x, &u, None, self.env, &mut dx, Some(&mut diag));
        let residual = [dx[VEL], dx[VEL + 1], dx[VEL + 2], dx[OMEGA], dx[OMEGA + 1], dx[OMEGA + 2]];
        let residual_norm = residual.iter().map(|v| v * v).sum::<f64>().sqrt();
        let at_limits = ac
            .effectors
            .iter()
            .enumerate()
            .filter(|(i, e)| {
                let tol = AT_LIMIT * self.range[*i].max(1e-300);
                u[*i] <= e.min + tol || u[*i] >= e.max - tol
            })
            .map(|(i, _)| i)
            .collect();
        TrimResult {
            condition: self.condition,
            state: x,
            effectors: u,
            roll_rad: att[0],
            pitch_rad: att[1],
            alpha_rad: att[2],
            residual,
            residual_norm,
            iterations,
            at_limits,
            total_power_w: diag.total_power(),
            rotors: diag.rotors,
        }
    }
}
