//! Trim: effector settings and attitude that zero the six body accelerations at a flight
//! condition (paper section 6).
//!
//! # Formulation
//! Heading is 0 and the air-relative velocity lies in the body frame as
//! v_air = V·(cos α cos β, sin β, sin α cos β); the state's (ground) body velocity adds the
//! steady wind, Rᵀ·w. The earth axes are NED, so a climb angle γ requires the air-relative
//! velocity in earth axes, with horizontal component h ≥ 0 and down component v_down, to
//! make the angle γ with the horizontal: one extra equation, written
//! `g·(h sin γ + v_down cos γ)/V` = g·sin(γ − γ_actual) (scaled by g so that it weighs like
//! an acceleration in the line search), with the angle of attack α as its extra unknown. Its
//! root is simple at every γ short of ±90° (the form v_down/V + sin γ has a root that turns
//! double there). In vertical flight (γ = ±90°) h has no derivative at its root and sideslip
//! loses its meaning: there the path is two equations (no north, no east air-relative
//! velocity) and sideslip a second extra unknown, reported in the result's condition. A
//! condition can be given in velocity components, horizontal airspeed and climb rate
//! ([`FlightCondition::at_velocity`]), which reaches the vertical path exactly. When the
//! path-aligned start fails in climb or descent, or gives an inverted solution, [`trim`]
//! starts again from a level attitude
//! (a VTOL in steep flight trims nearly level, up to 90° of pitch away). At
//! V < [`HOVER_SPEED_M_S`] there is no air-relative direction: α and that equation are
//! dropped (a hover, with or without turn rate). A turn rate ψ̇ (about the earth vertical,
//! positive to the right) gives body rates ω = Rᵀ·(0, 0, ψ̇); the body-axis quantities are
//! then constant, which is what a steady turn means for the 6-DoF equations (with a
//! steady wind a turn is not strictly steady; the wind is then taken at heading 0).
//!
//! Attitude bounds: a solution with |pitch| or |roll| above 90° (the inverted root of a
//! rotorcraft in steep flight) is refused with [`TrimError::NotUpright`] unless
//! [`TrimOptions::allow_inverted`] asks for it.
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
mod entry;
mod problem;
mod report;
mod solver;
mod speeds;
mod types;

pub(crate) use controls::{control_map, validate_condition, ControlMap};
pub use entry::{criterion, trim, trim_from, trim_sweep, trim_sweep_by};
pub use problem::{ATTITUDE_SCALE_RAD, HOVER_SPEED_M_S};
pub use report::{EffectorReport, RotorReport, TrimPointReport, TrimReport};
pub use solver::MAX_STEP;
pub use speeds::{parse_speeds, SpeedsError, MAX_SPEEDS};
pub use types::{FlightCondition, TrimControls, TrimError, TrimOptions, TrimResult, MAX_UPRIGHT_RAD};
