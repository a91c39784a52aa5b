//! Trim: effector settings and attitude that zero the six body accelerations at a flight
//! condition (paper section 6).
//!
//! # Formulation
//! Heading is 0 and the air-relative velocity lies in the body frame as
//! v_air = V·(cos α cos β, sin β, sin α cos β); the state's (ground) body velocity adds the
//! steady wind, Rᵀ·w. The earth axes are NED, so a climb angle γ requires the vertical
//! component of the air-relative velocity in earth axes to be −V sin γ: one extra equation,
//! written `g·(v_down/V + sin γ)` (dimensionless ratio scaled by g so that it weighs like an
//! acceleration in the line search), with the angle of attack α as its extra unknown. In
//! vertical flight (γ = ±90°) that equation has a double root and sideslip loses its
//! meaning: there the path is two equations (no north, no east air-relative velocity) and
//! sideslip a second extra unknown, reported in the result's condition. When the
//! path-aligned start fails in climb or descent, [`trim`] starts again from a level attitude
//! (a VTOL in steep flight trims nearly level, up to 90° of pitch away). At
//! V < [`HOVER_SPEED_M_S`] there is no air-relative direction: α and that equation are
//! dropped (a hover, with or without turn rate). A turn rate ψ̇ (about the earth vertical,
//! positive to the right) gives body rates ω = Rᵀ·(0, 0, ψ̇); the body-axis quantities are
//! then constant, which is what a steady turn means for the 6-DoF equations (with a
//! steady wind a turn is not strictly steady; the wind is then taken at heading 0).
//!
//! Unknowns, all scaled so that one unit is "comparable":
//! * controls: with [`TrimControls::AllEffectors`] each free effector as
//!   (u − u_ref)/(max − min); with [`TrimControls::Mixers`] the pilot controls of the
//!   named mixer modes, effector = u_ref + Σ gain·c (gains in the file's unit, so c = ±1 is
//!   the mixer's full authority);
//! * roll φ and pitch θ when free, and α when V > 0, as (angle − angle_ref)/[`ATTITUDE_SCALE_RAD`].
//!
//! The reference attitude is the path-aligned, coordinated one: φ_ref = atan(Vψ̇/g),
//! θ_ref = γ, α_ref = 0. With an attitude scale of 1 rad, pitching the nose by 0.1 rad
//! "costs" as much as moving one effector by a tenth of its range: cheap enough that an
//! over-actuated aircraft uses pitch to let its wings take the lift as speed grows (the
//! paper's use of pitch as a trim parameter), dear enough to stay near level in hover.
//! Angles that are not free are held at 0 (level).
//!
//! # Solver
//! Every iteration linearizes F(z) by central differences and solves the quadratic problem
//! `min |z + dz|²` subject to `J·dz = −F` and the effector limits, by an active set (clamp
//! the violated limits, solve again, release limits whose multiplier has the wrong sign).
//! Square problems: this is Newton's step. Over-actuated: the minimum-norm correction toward
//! the reference (its fixed point is the nearest trim to the reference, a KKT point of
//! `min |z|` on the trim manifold). Under-actuated or singular: the least-squares,
//! minimum-norm (Gauss–Newton) step, and an honest [`TrimError::NotConverged`] when the
//! residual cannot be zeroed. A backtracking line search on |F| and a step cap of
//! [`MAX_STEP`] scaled units keep Newton from jumping across the envelope.

mod controls;
mod problem;
mod solver;

pub(crate) use controls::{control_map, validate_condition, ControlMap};

use crate::dynamics::Environment;
use crate::model::Aircraft;
use crate::rotor::RotorOutput;

pub use problem::{ATTITUDE_SCALE_RAD, HOVER_SPEED_M_S};
pub use solver::MAX_STEP;

/// A steady flight condition. Angles in rad, positive climb up, positive turn to the right.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlightCondition {
    /// Speed relative to the air, m/s (the total, including any climb component).
    pub airspeed_m_s: f64,
    /// Flight-path angle relative to the air mass, rad (positive climbing).
    pub climb_angle_rad: f64,
    pub sideslip_rad: f64,
    /// Rate of change of heading, rad/s (positive turning right).
    pub turn_rate_rad_s: f64,
    /// Geopotential altitude, m (sets the air density; the state's z is −altitude).
    pub altitude_m: f64,
}

impl FlightCondition {
    /// Straight and level flight at `speed` m/s, sea level.
    pub fn level(speed: f64) -> Self {
        Self { airspeed_m_s: speed, climb_angle_rad: 0.0, sideslip_rad: 0.0, turn_rate_rad_s: 0.0, altitude_m: 0.0 }
    }

    /// Straight flight at airspeed `speed` m/s climbing at `climb_rate_m_s` (negative:
    /// descent): γ = asin(rate/speed). A vertical climb is `with_climb_rate(5.0, 5.0)`.
    /// At zero airspeed the climb angle is 0 (a hover); rates above the speed are clamped
    /// to a vertical path.
    pub fn with_climb_rate(speed: f64, climb_rate_m_s: f64) -> Self {
        let gamma = if speed > 0.0 { (climb_rate_m_s / speed).clamp(-1.0, 1.0).asin() } else { 0.0 };
        Self { climb_angle_rad: gamma, ..Self::level(speed) }
    }

    /// The same condition at another airspeed (climb angle, sideslip, turn rate kept).
    pub fn at_speed(&self, speed: f64) -> Self {
        Self { airspeed_m_s: speed, ..*self }
    }

    /// The same condition at airspeed `speed` climbing at `climb_rate_m_s` (γ = asin(rate /
    /// speed)), as a sweep at a constant climb rate needs it: unlike
    /// [`FlightCondition::with_climb_rate`] a rate above the airspeed is refused, since no
    /// flight path of that airspeed has that rate (a hover, speed and rate 0, is level).
    pub fn at_speed_climbing(&self, speed: f64, climb_rate_m_s: f64) -> Result<Self, TrimError> {
        if !(speed.is_finite() && climb_rate_m_s.is_finite()) {
            return Err(TrimError::NonFinite { what: format!("airspeed {speed} m/s or climb rate {climb_rate_m_s} m/s") });
        }
        if climb_rate_m_s.abs() > speed {
            let what = format!("a climb rate of {climb_rate_m_s} m/s needs an airspeed of at least {} m/s", climb_rate_m_s.abs());
            return Err(TrimError::NoSteadyFlight { what });
        }
        let climb_angle_rad = if speed > 0.0 { (climb_rate_m_s / speed).asin() } else { 0.0 };
        Ok(Self { airspeed_m_s: speed, climb_angle_rad, ..*self })
    }

    /// Climb rate, m/s.
    pub fn climb_rate_m_s(&self) -> f64 {
        self.airspeed_m_s * self.climb_angle_rad.sin()
    }
}

/// Which controls the trim may move.
#[derive(Clone, Debug, Default, PartialEq)]
pub enum TrimControls {
    /// Every effector, each normalized by its range.
    #[default]
    AllEffectors,
    /// The pilot controls of these mixer modes of the file (e.g. `["hover"]`,
    /// `["airplane"]`, or both); effectors outside them stay at their reference.
    Mixers(Vec<String>),
}

/// How to trim.
#[derive(Clone, Debug, PartialEq)]
pub struct TrimOptions {
    pub controls: TrimControls,
    /// Pitch is a trim unknown (else held at 0).
    pub free_pitch: bool,
    /// Roll is a trim unknown (else held at 0).
    pub free_roll: bool,
    /// Effectors held at a value: (index, SI value).
    pub fixed_effectors: Vec<(usize, f64)>,
    /// Reference effector values (SI, every effector), e.g. the previous speed's trim;
    /// default: each [`crate::model::Effector::reference`].
    pub reference: Option<Vec<f64>>,
    /// Convergence: norm of the six accelerations (m/s², rad/s²), and of the climb-angle
    /// equation (in the same units).
    pub tolerance: f64,
    pub max_iterations: usize,
}

impl Default for TrimOptions {
    fn default() -> Self {
        Self {
            controls: TrimControls::AllEffectors,
            free_pitch: true,
            free_roll: true,
            fixed_effectors: Vec::new(),
            reference: None,
            tolerance: 1e-10,
            max_iterations: 100,
        }
    }
}

/// A trimmed flight condition.
#[derive(Clone, Debug, PartialEq)]
pub struct TrimResult {
    pub condition: FlightCondition,
    /// Full state vector for the aircraft's actuator mode (actuators at the trimmed values).
    pub state: Vec<f64>,
    /// Effector values, SI.
    pub effectors: Vec<f64>,
    pub roll_rad: f64,
    pub pitch_rad: f64,
    /// Angle of attack (0 in hover).
    pub alpha_rad: f64,
    /// [u̇, v̇, ẇ, ṗ, q̇, ṙ] at the solution (m/s², rad/s²).
    pub residual: [f64; 6],
    pub residual_norm: f64,
    pub iterations: usize,
    /// Indices of effectors at a limit.
    pub at_limits: Vec<usize>,
    /// Per rotor ([`Aircraft::rotors`] order).
    pub rotors: Vec<RotorOutput>,
    /// Sum of the rotor shaft powers, W.
    pub total_power_w: f64,
}

/// Why a trim failed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TrimError {
    #[error("trim did not converge: residual {residual_norm:.3e} after {iterations} iterations, largest in {unbalanced}{}", limits_text(.at_limits))]
    NotConverged {
        residual_norm: f64,
        iterations: usize,
        /// The equation left with the largest residual and its value, e.g. "yaw (ṙ = 6.7 rad/s²)":
        /// what the effectors cannot balance.
        unbalanced: String,
        at_limits: Vec<String>,
    },
    #[error("no controls to trim with (every effector fixed or no mixer control)")]
    NoControls,
    #[error("non-finite {what}")]
    NonFinite { what: String },
    #[error("mixer mode `{mode}` is not in the aircraft file (it has: {known})")]
    UnknownMixer { mode: String, known: String },
    #[error("invalid trim input: {what}")]
    Invalid { what: String },
    /// The condition itself has no steady flight (e.g. a climb rate above the airspeed).
    #[error("{what}")]
    NoSteadyFlight { what: String },
}

fn limits_text(names: &[String]) -> String {
    if names.is_empty() {
        String::new()
    } else {
        format!("; effectors at limits: {}", names.join(", "))
    }
}

/// Trims the aircraft at `condition`.
pub fn trim(ac: &Aircraft, condition: &FlightCondition, env: &Environment, options: &TrimOptions) -> Result<TrimResult, TrimError> {
    let mut p = problem::Problem::new(ac, condition, env, options)?;
    let z0 = p.initial_guess(None);
    match solver::solve(&mut p, z0, options) {
        // The path-aligned start (nose along the flight path) suits an airplane; a VTOL in
        // steep or vertical flight trims nearly level, far from it (90° of pitch away in a
        // vertical climb). Before giving up, start level; the first error is the one reported.
        Err(e) if p.has_alpha && options.free_pitch && condition.climb_angle_rad != 0.0 => {
            let z1 = p.level_guess();
            solver::solve(&mut p, z1, options).map_err(|_| e)
        }
        r => r,
    }
}

/// [`trim`] starting from a previous solution (e.g. a neighbouring speed). The reference
/// (what the over-actuated solution is nearest to) is still `options.reference` or the
/// file's: only the starting point changes.
pub fn trim_from(
    ac: &Aircraft,
    condition: &FlightCondition,
    env: &Environment,
    options: &TrimOptions,
    start: &TrimResult,
) -> Result<TrimResult, TrimError> {
    let mut p = problem::Problem::new(ac, condition, env, options)?;
    let z0 = p.initial_guess(Some(start));
    solver::solve(&mut p, z0, options)
}

/// Trims at each speed of `speeds` (other parameters from `base`). Each speed is trimmed
/// from the default start, exactly as [`trim`] would, and also from the previous speed's
/// solution (continuation); where both converge, the one the over-actuated criterion
/// prefers (smaller [`criterion`]) is kept. The reference is not moved along: every point
/// is a trim near the same reference. Taking the better of the two starts avoids both
/// failure modes of a single start: the fresh start can land on a distant local solution
/// (e.g. lift rotors used for propulsion), continuation alone is path-dependent (a rotor
/// switched off at one speed has no thrust derivative and stays off at the next).
/// To reference each speed to the previous one instead, call [`trim`] in a loop with
/// `options.reference = Some(previous.effectors)`.
pub fn trim_sweep(
    ac: &Aircraft,
    speeds: &[f64],
    base: &FlightCondition,
    env: &Environment,
    options: &TrimOptions,
) -> Vec<Result<TrimResult, TrimError>> {
    trim_sweep_by(ac, speeds, |speed| Ok(base.at_speed(speed)), env, options)
}

/// [`trim_sweep`] with the condition at each speed given by `condition_at` (e.g. a constant
/// climb rate, [`FlightCondition::at_speed_climbing`], whose climb angle changes with the
/// speed); a speed whose condition is refused gets that error and does not break the
/// continuation of the others.
pub fn trim_sweep_by(
    ac: &Aircraft,
    speeds: &[f64],
    condition_at: impl Fn(f64) -> Result<FlightCondition, TrimError>,
    env: &Environment,
    options: &TrimOptions,
) -> Vec<Result<TrimResult, TrimError>> {
    let mut out: Vec<Result<TrimResult, TrimError>> = Vec::with_capacity(speeds.len());
    let mut previous: Option<TrimResult> = None;
    for &speed in speeds {
        let condition = match condition_at(speed) {
            Ok(c) => c,
            Err(e) => {
                out.push(Err(e));
                continue;
            }
        };
        let fresh = trim(ac, &condition, env, options);
        let continued = previous.as_ref().map(|prev| trim_from(ac, &condition, env, options, prev));
        let result = match (fresh, continued) {
            (Ok(a), Some(Ok(b))) => Ok(if criterion(ac, options, &b) < criterion(ac, options, &a) { b } else { a }),
            (Err(_), Some(Ok(b))) => Ok(b),
            (fresh, _) => fresh,
        };
        if let Ok(r) = &result {
            previous = Some(r.clone());
        }
        out.push(result);
    }
    out
}

/// The over-actuated trim criterion of a solution, in effector space: the squared distance
/// of each effector from its reference in units of its range, plus the squared roll and
/// pitch deviations from the coordinated, path-aligned attitude in units of
/// [`problem::ATTITUDE_SCALE_RAD`] (the weights the solver uses; with mixer controls it is
/// the effector-space image of the mixer criterion, which ranks solutions the same way).
pub fn criterion(ac: &Aircraft, options: &TrimOptions, t: &TrimResult) -> f64 {
    let reference = |i: usize| options.reference.as_ref().map_or(ac.effectors[i].reference, |r| r[i]);
    let effectors: f64 = ac
        .effectors
        .iter()
        .enumerate()
        .map(|(i, e)| ((t.effectors[i] - reference(i)) / (e.max - e.min).max(f64::MIN_POSITIVE)).powi(2))
        .sum();
    let c = &t.condition;
    let roll_ref = (c.airspeed_m_s * c.turn_rate_rad_s / crate::atmosphere::G0).atan();
    let s = problem::ATTITUDE_SCALE_RAD;
    effectors + ((t.roll_rad - roll_ref) / s).powi(2) + ((t.pitch_rad - problem::pitch_reference(c)) / s).powi(2)
}
