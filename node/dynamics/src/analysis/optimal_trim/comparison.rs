//! The paper's Figure 15 at one flight condition: every fixed trim strategy beside the
//! optimal trim over all effectors (section 6).

use std::time::Instant;

use serde::Serialize;

use super::criteria::Criterion;
use super::options::{OptimalTrim, OptimalTrimError, OptimalTrimOptions};
use super::solve::optimal_trim;
use super::strategies::{strategy_trims, OptimalReport, Strategy, StrategyTrim};
use crate::dynamics::Environment;
use crate::model::Aircraft;
use crate::trim::FlightCondition;

/// Every strategy's trim and the optimum at one condition.
#[derive(Clone, Debug)]
pub struct StrategyComparison {
    /// The condition's airspeed, m/s.
    pub airspeed_m_s: f64,
    /// Each fixed strategy's trim (or why it does not trim), in the order given.
    pub strategies: Vec<StrategyTrim>,
    /// The optimal trim, or why there is none.
    pub optimum: Result<OptimalTrim, OptimalTrimError>,
    /// Wall time of the optimisation, s.
    pub optimisation_s: f64,
}

/// A failed optimisation in a [`ComparisonReport`].
#[derive(Clone, Debug, Serialize)]
pub struct NoOptimum {
    /// Always false.
    pub trimmed: bool,
    /// Why.
    pub error: String,
}

/// The optimum or why there is none (serialized as the one or the other).
#[derive(Clone, Debug, Serialize)]
#[serde(untagged)]
pub enum OptimumReport {
    /// The optimal trim, named and in file units.
    Trimmed(Box<OptimalReport>),
    /// No optimum.
    Failed(NoOptimum),
}

/// A [`StrategyComparison`] named and in file units (the `points` of
/// `vtol trim --optimal --json`).
#[derive(Clone, Debug, Serialize)]
pub struct ComparisonReport {
    /// Airspeed, m/s.
    pub airspeed_m_s: f64,
    /// Each fixed strategy's trim.
    pub strategies: Vec<StrategyTrim>,
    /// Wall time of the optimisation, ms.
    pub time_ms: f64,
    /// The optimum.
    pub optimal: OptimumReport,
}

/// Trims `ac` at `c` with each of `strategies`, then finds the optimum of `options`.
pub fn compare_strategies(
    ac: &Aircraft,
    c: &FlightCondition,
    env: &Environment,
    strategies: &[Strategy],
    options: &OptimalTrimOptions,
) -> StrategyComparison {
    let strategies_trimmed = strategy_trims(ac, c, env, strategies);
    let t0 = Instant::now();
    let optimum = optimal_trim(ac, c, env, options);
    StrategyComparison { airspeed_m_s: c.airspeed_m_s, strategies: strategies_trimmed, optimum, optimisation_s: t0.elapsed().as_secs_f64() }
}

impl StrategyComparison {
    /// Named and in file units.
    pub fn report(&self, ac: &Aircraft) -> ComparisonReport {
        ComparisonReport {
            airspeed_m_s: self.airspeed_m_s,
            strategies: self.strategies.clone(),
            time_ms: self.optimisation_s * 1e3,
            optimal: match &self.optimum {
                Ok(o) => OptimumReport::Trimmed(Box::new(o.report(ac))),
                Err(e) => OptimumReport::Failed(NoOptimum { trimmed: false, error: e.to_string() }),
            },
        }
    }
}

/// The curves of the paper's Figure 15: total power (kW) against airspeed of each fixed
/// strategy where it trims, then of the optimum (named `<criterion> optimal`).
pub fn power_curves(strategies: &[Strategy], points: &[StrategyComparison], criterion: Criterion) -> Vec<(String, Vec<(f64, f64)>)> {
    let mut curves: Vec<(String, Vec<(f64, f64)>)> = strategies.iter().map(|s| (s.name.clone(), Vec::new())).collect();
    curves.push((format!("{} optimal", criterion.name()), Vec::new()));
    for p in points {
        let powers = p.strategies.iter().map(|t| t.total_power_w).chain([p.optimum.as_ref().ok().map(|o| o.trim.total_power_w)]);
        for ((_, curve), w) in curves.iter_mut().zip(powers) {
            curve.extend(w.map(|w| (p.airspeed_m_s, w / 1e3)));
        }
    }
    curves
}
