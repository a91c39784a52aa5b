//! What every controller shares: the [`Plant`] it is built about, the [`Reference`] it
//! follows, the [`Controller`] interface, the effector [`Limits`], the state feedback and
//! the position integral of LQR, MPC and LMI, and the statistics an MPC or LMI design
//! reports.

use glam::{DQuat, DVec3};
use nalgebra::DMatrix;
use vtol_dynamics::dynamics::Environment;
use vtol_dynamics::linearize::{linearize, LinearModel, RIGID_STATES_12};
use vtol_dynamics::model::{ActuatorMode, Aircraft};
use vtol_dynamics::state::{RigidBody, RIGID_STATES};
use vtol_dynamics::trim::{trim, FlightCondition, TrimOptions, TrimResult};

use crate::error::ControlError;

/// What a controller is asked to follow: a point moving along the trajectory.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Reference {
    /// Position, NED, m.
    pub position_ned: [f64; 3],
    /// Velocity, NED, m/s.
    pub velocity_ned: [f64; 3],
    /// Heading, rad (the trim attitude is turned by it).
    pub heading_rad: f64,
}

/// One step of a controller: the measured state (the external-actuator layout of
/// [`Plant::aircraft`]: rigid body, then element states) and the reference in, effector
/// commands (SI, effector order) out.
pub trait Controller {
    /// Short name (`jpi`, `lqr`, …).
    fn name(&self) -> &'static str;
    /// Writes the commands for state `x` and reference `r` into `u` (already within
    /// [`Limits`]: the previous commands are the controller's own). `dt` is the time since
    /// the previous call, s.
    fn step(&mut self, x: &[f64], r: &Reference, dt: f64, u: &mut [f64]) -> Result<(), ControlError>;
    /// The QP statistics of an MPC.
    fn qp_stats(&self) -> Option<QpStats> {
        None
    }
    /// The certificate of an LMI design.
    fn certificate(&self) -> Option<Certificate> {
        None
    }
}

/// The aircraft, the trim point every controller is designed about and its linearisation.
#[derive(Clone, Debug)]
pub struct Plant {
    /// The aircraft with external actuators (inputs = effector values).
    pub aircraft: Aircraft,
    /// The environment of the trim.
    pub env: Environment,
    /// The trim point.
    pub trim: TrimResult,
    /// ẋ ≈ A·δx + B·δu about the trim (12 rigid-body states, then element states).
    pub linear: LinearModel,
    /// The effectors' ranges and rate limits.
    pub limits: Limits,
}

impl Plant {
    /// Trims `aircraft` (any actuator mode; the plant uses external actuators) at
    /// `condition` in `env` and linearises there.
    pub fn trimmed(aircraft: &Aircraft, condition: &FlightCondition, env: &Environment) -> Result<Plant, ControlError> {
        let ac = aircraft.with_actuator_mode(ActuatorMode::External);
        let t =
            trim(&ac, condition, env, &TrimOptions::default()).map_err(|source| ControlError::Trim { what: "controller trim", source })?;
        Self::at(&ac, t, env)
    }

    /// The plant about a given trim of the external-actuator `aircraft`.
    pub fn at(aircraft: &Aircraft, trim: TrimResult, env: &Environment) -> Result<Plant, ControlError> {
        let ac = aircraft.with_actuator_mode(ActuatorMode::External);
        let linear = linearize(&ac, &trim.state, &trim.effectors, env);
        if linear.a.iter().chain(linear.b.iter()).any(|v| !v.is_finite()) {
            return Err(ControlError::Design { what: "controller plant".into(), why: "the linearisation has non-finite entries".into() });
        }
        let limits = Limits::of(&ac);
        Ok(Plant { aircraft: ac, env: *env, trim, linear, limits })
    }

    /// Reduced states n (12 rigid-body, then element states).
    pub fn n(&self) -> usize {
        self.linear.a.nrows()
    }

    /// Inputs m (effectors).
    pub fn m(&self) -> usize {
        self.linear.b.ncols()
    }

    /// The trim attitude turned to heading `psi` (a rotation about the NED down axis).
    pub fn reference_attitude(&self, psi: f64) -> DQuat {
        DQuat::from_rotation_z(psi) * RigidBody::read(&self.trim.state).attitude
    }

    /// δx of the state `x` (external layout) from the reference `r`, in the trim frame
    /// turned to the reference heading (see the module doc): position and NED velocity
    /// errors rotated into that frame, body velocity about the trim's plus the reference
    /// velocity, the attitude error as a body rotation vector, rates and element states
    /// about the trim's.
    pub fn deviation(&self, x: &[f64], r: &Reference, dx: &mut [f64]) {
        let rb = RigidBody::read(x);
        let t = RigidBody::read(&self.trim.state);
        let yaw = DQuat::from_rotation_z(r.heading_rad);
        let q_ref = yaw * t.attitude;
        let dp = yaw.inverse() * (rb.position_ned - DVec3::from(r.position_ned));
        // The body velocity the reference asks for: the trim's plus the reference velocity
        // beyond the trim's own ground velocity, seen in the reference attitude.
        let v_trim_ned = t.attitude * t.velocity_body;
        let v_ref_body = t.velocity_body + q_ref.inverse() * (DVec3::from(r.velocity_ned) - yaw * v_trim_ned);
        let dv = rb.velocity_body - v_ref_body;
        let e = (q_ref.inverse() * rb.attitude).to_scaled_axis();
        let dw = rb.rates_body - t.rates_body;
        dx[0..3].copy_from_slice(&dp.to_array());
        dx[3..6].copy_from_slice(&dv.to_array());
        dx[6..9].copy_from_slice(&e.to_array());
        dx[9..12].copy_from_slice(&dw.to_array());
        let n_el = self.n() - RIGID_STATES_12;
        dx[RIGID_STATES_12..].copy_from_slice(&x[RIGID_STATES..RIGID_STATES + n_el]);
        for (d, t0) in dx[RIGID_STATES_12..].iter_mut().zip(&self.trim.state[RIGID_STATES..]) {
            *d -= t0;
        }
    }
}

/// The effectors' ranges (SI) and rate limits (SI per second; infinite without a limit):
/// every controller's commands are held within them.
#[derive(Clone, Debug, PartialEq)]
pub struct Limits {
    /// Lower limits.
    pub min: Vec<f64>,
    /// Upper limits.
    pub max: Vec<f64>,
    /// Rate limits.
    pub rate: Vec<f64>,
    /// First-order actuator time constants, s.
    pub time_constant_s: Vec<f64>,
}

impl Limits {
    /// The limits of the aircraft's effectors.
    pub fn of(ac: &Aircraft) -> Limits {
        let e = &ac.effectors;
        Limits {
            min: e.iter().map(|e| e.min).collect(),
            max: e.iter().map(|e| e.max).collect(),
            rate: e.iter().map(|e| e.actuator.rate_limit).collect(),
            time_constant_s: e.iter().map(|e| e.actuator.time_constant_s).collect(),
        }
    }

    /// Half of each range (the scale of an effector's authority); 1 for an empty or
    /// unbounded range.
    pub fn half_range(&self) -> Vec<f64> {
        self.min
            .iter()
            .zip(&self.max)
            .map(|(lo, hi)| {
                let h = 0.5 * (hi - lo);
                if h > 0.0 && h.is_finite() {
                    h
                } else {
                    1.0
                }
            })
            .collect()
    }

    /// Holds `u` within the ranges and within `rate·dt` of `previous`.
    pub fn apply(&self, u: &mut [f64], previous: &[f64], dt: f64) {
        for (j, v) in u.iter_mut().enumerate() {
            let step = self.rate[j] * dt;
            if step.is_finite() {
                *v = v.clamp(previous[j] - step, previous[j] + step);
            }
            *v = v.clamp(self.min[j], self.max[j]);
        }
    }

    /// Whether `u` lies within the ranges, to `tol` of each half range.
    pub fn contains(&self, u: &[f64], tol: f64) -> bool {
        let h = self.half_range();
        u.iter().enumerate().all(|(j, &v)| v >= self.min[j] - tol * h[j] && v <= self.max[j] + tol * h[j])
    }
}

/// Integral action on the position for the state feedbacks (LQR, LMI, MPC), which have none
/// of their own: a steady force the design does not know of (a failed rotor, a wind) would
/// otherwise leave a steady position error. The feedback sees δp + kᵢ·∫δp dt, the shift
/// bounded by [`PositionIntegral::MAX_SHIFT_M`] (anti-windup).
#[derive(Clone, Debug, Default)]
pub(crate) struct PositionIntegral {
    integral: [f64; 3],
}

impl PositionIntegral {
    /// kᵢ, 1/s: ten times slower than the position loops.
    pub(crate) const GAIN_PER_S: f64 = 0.05;
    /// Largest position shift, m.
    pub(crate) const MAX_SHIFT_M: f64 = 5.0;

    /// Integrates δp over `dt` and shifts it in `dx`.
    pub(crate) fn apply(&mut self, dx: &mut [f64], dt: f64) {
        let bound = Self::MAX_SHIFT_M / Self::GAIN_PER_S;
        for (i, v) in self.integral.iter_mut().enumerate() {
            *v = (*v + dx[i] * dt).clamp(-bound, bound);
            dx[i] += Self::GAIN_PER_S * *v;
        }
    }
}

/// u = u₀ + K·δx (the paper's U = K·X about the trim), held within the limits, with the
/// position integral: the state feedback LQR and LMI share.
#[derive(Clone, Debug)]
pub(crate) struct StateFeedback {
    pub(crate) plant: Plant,
    pub(crate) k: DMatrix<f64>,
    dx: nalgebra::DVector<f64>,
    previous: Vec<f64>,
    integral: PositionIntegral,
}

impl StateFeedback {
    pub(crate) fn new(plant: &Plant, k: DMatrix<f64>) -> StateFeedback {
        let n = plant.n();
        StateFeedback {
            previous: plant.trim.effectors.clone(),
            plant: plant.clone(),
            k,
            dx: nalgebra::DVector::zeros(n),
            integral: PositionIntegral::default(),
        }
    }

    pub(crate) fn step(&mut self, x: &[f64], r: &Reference, dt: f64, u: &mut [f64]) {
        self.plant.deviation(x, r, self.dx.as_mut_slice());
        self.integral.apply(self.dx.as_mut_slice(), dt);
        for (j, v) in u.iter_mut().enumerate() {
            *v = self.plant.trim.effectors[j] + self.k.row(j).dot(&self.dx.transpose());
        }
        self.plant.limits.apply(u, &self.previous, dt);
        self.previous.copy_from_slice(u);
    }
}

/// The example aircraft's plants for unit tests: hover, and cruise at `speed`.
#[cfg(test)]
pub(crate) fn example_plant(file: &str, speed: f64) -> Plant {
    let ac = crate::aircraft::example(file, ActuatorMode::External).aircraft;
    let fc = FlightCondition { altitude_m: ac.description.envelope.altitude_m, ..FlightCondition::level(speed) };
    Plant::trimmed(&ac, &fc, &Environment::default()).unwrap()
}

/// Statistics of the QP solves so far.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct QpStats {
    /// Solves.
    pub solves: u64,
    /// Solver iterations, total (clarabel: interior-point iterations; the dual active-set
    /// method: constraints added or dropped).
    pub iterations: u64,
    /// Most iterations of one solve.
    pub max_iterations: u32,
    /// Largest violation of an effector range by a QP solution (before it is held within
    /// the limits), as a fraction of the half range.
    pub max_bound_violation: f64,
}

/// The eigenvalue check of an LMI certificate.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Certificate {
    /// Smallest eigenvalue of P.
    pub p_min_eigenvalue: f64,
    /// Largest eigenvalue of P.
    pub p_max_eigenvalue: f64,
    /// Largest eigenvalue of (A + BK)ᵀP + P(A + BK) + 2αP.
    pub lyapunov_max_eigenvalue: f64,
    /// Largest real part of the eigenvalues of A + BK.
    pub closed_loop_max_real: f64,
}
