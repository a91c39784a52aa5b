//! Gain scheduling over the flight envelope: the FCS design ([`crate::fcs::design`]) and the
//! control allocation ([`crate::allocation`]) computed at trim points of a grid of airspeeds
//! (`[schedule]` of a session file, [`ScheduleOptions`]) and interpolated at each step on
//! the measured airspeed.
//!
//! # Method
//! 1. **Grid** ([`TrimGrid`]): straight and level flight at each airspeed of the grid at
//!    the session's altitude, trimmed as the node trims its start
//!    ([`vtol_dynamics::trim::trim`], default options; from the previous point's solution
//!    when the default start fails). A point that does not trim, or lies outside the
//!    aircraft's envelope (`[envelope] min_speed_m_s` to the largest speed), is refused
//!    with its airspeed named.
//!    With a conversion corridor (`tilt_deg`, a tilting aircraft) the tilts are held at
//!    the corridor's angle at each point and the trims follow it by continuation
//!    (`corridor.rs`, module doc).
//! 2. **Designs**: at each trim point the FCS loops (LQR, [`crate::fcs::design::Design`])
//!    and the allocator (effectiveness by central differences,
//!    [`crate::allocation::Allocator`]). The allocators share their allocation variables
//!    (Ω² or Ω per rotor, chosen per point by the allocator): where the points disagree,
//!    or where a rotor is nearly stopped at some point (a lift rotor turning in hover,
//!    stopped in cruise), the rotor is allocated in Ω at every point, so that interpolated
//!    columns are columns of one variable and no √ amplifies small changes near Ω = 0.
//! 3. **Interpolation** (`interpolation = "linear"`, the only one): with V the airspeed of
//!    the aircraft state and Vᵢ ≤ V ≤ Vᵢ₊₁ the grid points around it, t = (V − Vᵢ)/(Vᵢ₊₁ − Vᵢ)
//!    and every scheduled quantity p = (1 − t)·pᵢ + t·pᵢ₊₁: the gains, lags and authorities
//!    of every loop, the trim attitude and trim wrench (FCS); the trim effectors, trim
//!    wrench and effectiveness columns (allocation). Outside the grid the end point's
//!    values are held (no extrapolation). This is the classical scheduling of linear
//!    designs on a slowly varying scheduling variable (Rugh & Shamma, "Research on gain
//!    scheduling", *Automatica* 36, 2000; Leith & Leithead, *Int. J. Control* 73, 2000):
//!    the interpolated quantities are continuous in V, so crossing a grid point gives no
//!    step, only a change of slope.
//! 4. **Loop memory**: the integrators, lag estimates and command models of the FCS are
//!    one set kept across the grid ([`ScheduledFcs`] steps one [`crate::fcs::Fcs`] whose
//!    design is replaced in place); the allocator keeps its axis priorities.
//!
//! Without a `[schedule]` nothing of this runs: the bridges design once at the node's trim
//! point as before.

mod allocation;
mod corridor;
pub mod datum;
mod fcs;
mod grid;
mod options;

pub use allocation::{ScheduledAllocator, STOPPED_FRACTION};
pub use corridor::HELD_WEIGHT;
pub use datum::AttitudeDatum;
pub use fcs::{interpolate_design, ScheduledFcs};
pub use grid::{locate, ScheduleCost, TrimGrid};
pub use options::{Interpolation, ScheduleOptions, MAX_POINTS};

#[cfg(test)]
mod tests;
