//! The comparison of the paper's Figure 15 (section 6): the power of each fixed trim
//! strategy that the aircraft's mixers allow (each mixer mode alone, all of them with free
//! or level pitch, every effector by minimum norm) against the optimal trim.

use serde::Serialize;

use super::options::OptimalTrim;
use crate::dynamics::Environment;
use crate::model::Aircraft;
use crate::trim::{trim, FlightCondition, TrimControls, TrimOptions, TrimReport};

/// One fixed strategy: its name and its trim options.
#[derive(Clone, Debug)]
pub struct Strategy {
    /// Its name in tables and plots (paper Figure 15's legend).
    pub name: String,
    /// The trim options that make it (controls used, effectors fixed).
    pub options: TrimOptions,
}

/// The fixed strategies of Figure 15 that `ac`'s mixers allow, in the order they are shown.
pub fn fixed_strategies(ac: &Aircraft) -> Vec<Strategy> {
    let modes: Vec<String> = ac.description.mixers.keys().cloned().collect();
    let mixers = |v: &[String]| TrimControls::Mixers(v.to_vec());
    let mut out: Vec<Strategy> = modes
        .iter()
        .map(|mode| Strategy {
            name: format!("{mode} mixers"),
            options: TrimOptions { controls: mixers(std::slice::from_ref(mode)), ..TrimOptions::default() },
        })
        .collect();
    if modes.len() > 1 {
        let all = modes.join("+");
        out.push(Strategy { name: format!("{all} mixers"), options: TrimOptions { controls: mixers(&modes), ..TrimOptions::default() } });
        out.push(Strategy {
            name: format!("{all} mixers, pitch level"),
            options: TrimOptions { controls: mixers(&modes), free_pitch: false, ..TrimOptions::default() },
        });
    }
    out.push(Strategy { name: "all effectors (min-norm)".into(), options: TrimOptions::default() });
    out
}

/// One strategy's trim at one condition; serializes as the `strategies` entries of
/// `vtol trim --optimal --json`.
#[derive(Clone, Debug, Serialize)]
pub struct StrategyTrim {
    /// The strategy's name.
    pub strategy: String,
    /// Whether it trims at this condition.
    pub trimmed: bool,
    #[serde(skip_serializing_if = "Option::is_none")]
    /// Total shaft power of its trim, W.
    pub total_power_w: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    /// Pitch attitude of its trim, deg.
    pub pitch_deg: Option<f64>,
    /// Why it did not trim.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
}

/// Every strategy's trim at `c`.
pub fn strategy_trims(ac: &Aircraft, c: &FlightCondition, env: &Environment, strategies: &[Strategy]) -> Vec<StrategyTrim> {
    strategies
        .iter()
        .map(|s| match trim(ac, c, env, &s.options) {
            Ok(t) => StrategyTrim {
                strategy: s.name.clone(),
                trimmed: true,
                total_power_w: Some(t.total_power_w),
                pitch_deg: Some(t.pitch_rad.to_degrees()),
                error: None,
            },
            Err(e) => {
                StrategyTrim { strategy: s.name.clone(), trimmed: false, total_power_w: None, pitch_deg: None, error: Some(e.to_string()) }
            }
        })
        .collect()
}

/// An optimal trim, named and in file units, with what the optimiser found.
#[derive(Clone, Debug, Serialize)]
pub struct OptimalReport {
    #[serde(flatten)]
    /// The optimal trim point (its fields flattened into the report).
    pub trim: TrimReport,
    /// The criterion at the optimum (its unit is the criterion's, e.g. W for power).
    pub criterion_value: f64,
    /// The criterion at the minimum-norm trim, for comparison.
    pub minimum_norm_value: f64,
    /// Starting points the optimiser tried.
    pub starts: usize,
    /// Model evaluations over all starts.
    pub evaluations: usize,
}

impl OptimalTrim {
    /// This optimum of `ac`, named and in file units.
    pub fn report(&self, ac: &Aircraft) -> OptimalReport {
        OptimalReport {
            trim: self.trim.report(ac),
            criterion_value: self.value,
            minimum_norm_value: self.minimum_norm_value,
            starts: self.starts,
            evaluations: self.evaluations,
        }
    }
}
