//! What a trim takes (the flight condition, the controls it may move, its options), what
//! it gives and why it fails.

use crate::rotor::RotorOutput;

/// A steady flight condition. Angles in rad, positive climb up, positive turn to the right.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlightCondition {
    /// Speed relative to the air, m/s (the total, including any climb component).
    pub airspeed_m_s: f64,
    /// Flight-path angle relative to the air mass, rad (positive climbing).
    pub climb_angle_rad: f64,
    /// Sideslip angle, rad.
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

    /// The condition in velocity components: horizontal airspeed `horizontal_m_s` ≥ 0 and
    /// climb rate `climb_rate_m_s` (negative: descent), other parameters kept. The airspeed
    /// is their hypotenuse and γ = atan2(rate, horizontal), so every path from a hover
    /// through a pure vertical climb or descent (horizontal 0) to level flight is one
    /// formula without a singular point: `vtol trim --speed 0 --climb-rate -20` is a
    /// vertical descent at 20 m/s.
    pub fn at_velocity(&self, horizontal_m_s: f64, climb_rate_m_s: f64) -> Result<Self, TrimError> {
        if !(horizontal_m_s.is_finite() && climb_rate_m_s.is_finite()) || horizontal_m_s < 0.0 {
            let what = format!("horizontal airspeed {horizontal_m_s} m/s (finite, ≥ 0) or climb rate {climb_rate_m_s} m/s");
            return Err(TrimError::Invalid { what });
        }
        let airspeed_m_s = horizontal_m_s.hypot(climb_rate_m_s);
        let climb_angle_rad = if airspeed_m_s > 0.0 { climb_rate_m_s.atan2(horizontal_m_s) } else { 0.0 };
        Ok(Self { airspeed_m_s, climb_angle_rad, ..*self })
    }

    /// Horizontal component of the airspeed, m/s.
    pub fn horizontal_speed_m_s(&self) -> f64 {
        self.airspeed_m_s * self.climb_angle_rad.cos()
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
    /// Which controls are trim unknowns.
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
    /// Iteration limit of the trim solver.
    pub max_iterations: usize,
    /// Return solutions with |pitch| or |roll| above [`MAX_UPRIGHT_RAD`] (inverted or on
    /// edge). By default such a solution is refused with [`TrimError::NotUpright`]: trim
    /// equations of a rotorcraft in steep flight have an inverted root (rotors thrusting
    /// downward, windmilling), which is never what a performance study means.
    pub allow_inverted: bool,
    /// Converge to the trim nearest the start ([`trim_from`](crate::trim::trim_from)'s
    /// `start`) instead of the one nearest the reference: only minimum-norm corrections
    /// from the current point (Gauss–Newton projection onto the trim manifold), no steps
    /// toward the reference. An over-actuated aircraft's trim is then a smooth function of
    /// the condition and the aircraft near a trimmed start, where the reference-seeking
    /// iteration (whose line search and switch to polishing are discrete decisions) lands
    /// on points of the manifold that move by up to 1e-4 from one aircraft to the next.
    /// Off by default.
    pub nearest_to_start: bool,
}

/// Largest |pitch| and |roll| of an upright trim, rad (90°).
pub const MAX_UPRIGHT_RAD: f64 = std::f64::consts::FRAC_PI_2;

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
            allow_inverted: false,
            nearest_to_start: false,
        }
    }
}

/// A trimmed flight condition.
#[derive(Clone, Debug, PartialEq)]
pub struct TrimResult {
    /// The condition that was trimmed.
    pub condition: FlightCondition,
    /// Full state vector for the aircraft's actuator mode (actuators at the trimmed values).
    pub state: Vec<f64>,
    /// Effector values, SI.
    pub effectors: Vec<f64>,
    /// Roll angle, rad.
    pub roll_rad: f64,
    /// Pitch angle, rad.
    pub pitch_rad: f64,
    /// Angle of attack (0 in hover).
    pub alpha_rad: f64,
    /// [u̇, v̇, ẇ, ṗ, q̇, ṙ] at the solution (m/s², rad/s²).
    pub residual: [f64; 6],
    /// Norm of `residual`.
    pub residual_norm: f64,
    /// Solver iterations taken.
    pub iterations: usize,
    /// Indices of effectors at a limit.
    pub at_limits: Vec<usize>,
    /// Per rotor ([`Aircraft::rotors`](crate::model::Aircraft::rotors) order).
    pub rotors: Vec<RotorOutput>,
    /// Sum of the rotor shaft powers, W.
    pub total_power_w: f64,
}

/// Why a trim failed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TrimError {
    /// The solver stopped above the tolerance.
    #[error("trim did not converge: residual {residual_norm:.3e} after {iterations} iterations, largest in {unbalanced}{}", limits_text(.at_limits))]
    NotConverged {
        /// Norm of the residual at the end.
        residual_norm: f64,
        /// Iterations taken.
        iterations: usize,
        /// The equation left with the largest residual and its value, e.g. "yaw (ṙ = 6.7 rad/s²)":
        /// what the effectors cannot balance.
        unbalanced: String,
        /// Names of the effectors at a limit.
        at_limits: Vec<String>,
    },
    /// No controls to trim with.
    #[error("no controls to trim with (every effector fixed or no mixer control)")]
    NoControls,
    /// A NaN or infinity in the computation.
    #[error("non-finite {what}")]
    NonFinite {
        /// Where.
        what: String,
    },
    /// The mixer mode is not in the aircraft file.
    #[error("mixer mode `{mode}` is not in the aircraft file (it has: {known})")]
    UnknownMixer {
        /// The mode asked.
        mode: String,
        /// The modes the file has.
        known: String,
    },
    /// A trim input is out of range.
    #[error("invalid trim input: {what}")]
    Invalid {
        /// Which and why.
        what: String,
    },
    /// The only solution found is inverted or on edge (|pitch| or |roll| > 90°), which
    /// [`TrimOptions::allow_inverted`] did not ask for.
    #[error("the only trim found is not upright (pitch {pitch_deg:.1}°, roll {roll_deg:.1}°; |pitch| and |roll| must stay within 90° unless inverted solutions are asked for); the other start: {other_start}")]
    NotUpright {
        /// Pitch of the refused solution, deg.
        pitch_deg: f64,
        /// Roll of the refused solution, deg.
        roll_deg: f64,
        /// What the other start gave (the level start after the path-aligned one, or a
        /// continuation's previous point).
        other_start: String,
    },
    /// The condition itself has no steady flight (e.g. a climb rate above the airspeed).
    #[error("{what}")]
    NoSteadyFlight {
        /// Why, in words.
        what: String,
    },
}

fn limits_text(names: &[String]) -> String {
    if names.is_empty() {
        String::new()
    } else {
        format!("; effectors at limits: {}", names.join(", "))
    }
}
