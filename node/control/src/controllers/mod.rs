//! The paper's generic controllers for time simulation (section 8, Figure 20): built from
//! the aircraft model itself, before any FCS exists, to judge a configuration's "platform
//! control potential" along a trajectory.
//!
//! Every controller starts from one [`Plant`]: the aircraft (external actuators: the inputs
//! are the effector values), a trim point and the linearisation there (paper eq. 2,
//! ẋ ≈ A·δx + B·δu, [`vtol_dynamics::linearize`]). It takes the measured state and a
//! [`Reference`] (from the guidance law, [`guidance`]) and returns effector commands within
//! the effectors' ranges and rate limits ([`Limits`]):
//! - [`jpi`]: JPI and DJPI, a PID outer loop whose demanded state derivative is inverted
//!   through the SVD pseudo-inverse of the control Jacobian;
//! - [`lqr`]: the continuous LQR on the algebraic Riccati equation ([`care`]);
//! - [`mpc`]: a receding-horizon QP per step on the discretised linear model (the condensed
//!   QP on a warm-started dual active-set method, clarabel as the reference);
//! - [`lmi`]: the decay-rate state feedback U = K·X of the paper's LMI, with its Lyapunov
//!   certificate checked independently.
//!
//! Along a trajectory that leaves hover, the controller is re-designed about a schedule of
//! trims over airspeed, switching with blended commands ([`schedule`]).
//!
//! The deviation δx is taken in the *trim frame turned to the reference heading*: the
//! dynamics do not depend on the horizontal position or the heading, so one linearisation at
//! heading 0 serves every heading once positions and the attitude are expressed in that frame.

pub mod care;
pub mod dual_active_set;
pub mod flight;
pub mod flight_report;
pub mod guidance;
pub mod jpi;
pub mod law;
pub mod lmi;
#[cfg(feature = "sdp")]
mod lmi_sdp;
pub mod lqr;
pub mod mpc;
mod mpc_clarabel;
mod mpc_condensed;
mod mpc_problem;
pub mod schedule;
pub mod waypoints;

mod plant;

pub use plant::{Certificate, Controller, Limits, Plant, QpStats, Reference};

use crate::error::ControlError;

/// The controllers by name, as the command line and the flight options give them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ControllerKind {
    /// Jacobian pseudo-inverse, continuous time.
    Jpi,
    /// Jacobian pseudo-inverse, discrete time.
    Djpi,
    /// Linear-quadratic regulator.
    Lqr,
    /// Model predictive control.
    Mpc,
    /// LMI decay-rate state feedback.
    Lmi,
}

impl std::str::FromStr for ControllerKind {
    type Err = String;

    /// `jpi`, `djpi`, `lqr`, `mpc` or `lmi`.
    fn from_str(s: &str) -> Result<Self, String> {
        ControllerKind::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| format!("unknown controller `{s}` (jpi, djpi, lqr, mpc or lmi)"))
    }
}

impl ControllerKind {
    /// Every controller.
    pub const ALL: [ControllerKind; 5] =
        [ControllerKind::Jpi, ControllerKind::Djpi, ControllerKind::Lqr, ControllerKind::Mpc, ControllerKind::Lmi];

    /// The controller's name.
    pub fn name(self) -> &'static str {
        match self {
            ControllerKind::Jpi => "jpi",
            ControllerKind::Djpi => "djpi",
            ControllerKind::Lqr => "lqr",
            ControllerKind::Mpc => "mpc",
            ControllerKind::Lmi => "lmi",
        }
    }

    /// The controller built about `plant` with the `weights` (LQR, MPC, LMI) and running
    /// every `period_s` (DJPI, MPC).
    pub fn build(self, plant: &Plant, weights: &lqr::Weights, period_s: f64) -> Result<Box<dyn Controller>, ControlError> {
        Ok(match self {
            ControllerKind::Jpi => Box::new(jpi::Jpi::new(plant, &jpi::JpiGains::default(), None)?),
            ControllerKind::Djpi => Box::new(jpi::Jpi::new(plant, &jpi::JpiGains::default(), Some(period_s))?),
            ControllerKind::Lqr => Box::new(lqr::Lqr::new(plant, weights)?),
            ControllerKind::Mpc => Box::new(mpc::Mpc::new(plant, weights, &mpc::MpcOptions { period_s, ..Default::default() })?),
            ControllerKind::Lmi => Box::new(lmi::Lmi::new(plant, weights, lmi::DEFAULT_DECAY_RATE_PER_S)?),
        })
    }
}
