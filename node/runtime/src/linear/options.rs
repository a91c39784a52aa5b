//! Which plant the node steps, the linear plant's grid, and why it could not be built: what
//! the configuration and the linear plant's parts share.

use serde::{Deserialize, Serialize};

/// Which model the node steps.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, Serialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Plant {
    /// The nonlinear engine, f(x, u).
    #[default]
    Nonlinear,
    /// The linear models δẋ = A·δx + B·δu scheduled on airspeed ([`crate::linear`]).
    Linear,
}

impl Plant {
    /// Whether this is the default (written out of configuration files when it is).
    pub fn is_nonlinear(&self) -> bool {
        *self == Plant::Nonlinear
    }
}

/// The plant the node steps and, for the linear one, its airspeed grid (m/s, strictly
/// increasing; empty: the initial airspeed alone).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PlantOptions {
    /// Which model.
    pub plant: Plant,
    /// The grid of the linear plant.
    pub airspeeds_m_s: Vec<f64>,
}

/// Why the linear plant could not be built.
#[derive(Debug, thiserror::Error)]
pub enum LinearPlantError {
    #[error("linear plant: trim at {airspeed_m_s} m/s failed: {source}")]
    Trim {
        airspeed_m_s: f64,
        #[source]
        source: vtol_dynamics::trim::TrimError,
    },
    #[error("linear plant: linear_airspeeds_m_s {0:?} must be finite, within [0, 300] m/s and strictly increasing")]
    Grid(Vec<f64>),
    #[error("linear plant: {0} (gear contact is not a linear model): use the nonlinear plant")]
    Ground(&'static str),
    #[error("linear plant: the linear model at {airspeed_m_s} m/s is not finite (entry {what})")]
    NonFinite { airspeed_m_s: f64, what: &'static str },
}

/// Checks an airspeed grid: finite, within the trim's airspeed range, strictly increasing.
pub fn check_grid(airspeeds_m_s: &[f64]) -> Result<(), LinearPlantError> {
    let in_range = airspeeds_m_s.iter().all(|v| vtol_dynamics::limits::AIRSPEED_M_S.check("", *v).is_ok());
    let increasing = airspeeds_m_s.windows(2).all(|w| w[0] < w[1]);
    if in_range && increasing {
        Ok(())
    } else {
        Err(LinearPlantError::Grid(airspeeds_m_s.to_vec()))
    }
}
