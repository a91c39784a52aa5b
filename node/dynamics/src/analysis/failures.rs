//! Thruster failures (paper sections 6 and 10, Figure 16): for every combination of exactly
//! N failed lifting rotors (forced to 0 rpm), the optimal redistribution of the remaining
//! rotors' thrusts, by default minimising the largest rotor thrust, and the sizing ratios
//! T_max/T₀, Q_max/Q₀, P_max/P₀ against all engines operative (AEO, optimised the same way).
//! Cases are sorted by severity, worst first: the untrimmable ones (with the reason and the
//! effectors at their limits), then by decreasing T_max/T₀.
//!
//! The redistribution needs no converged standard trim of the failed case: it also starts
//! from the failed configuration itself (the all-engines optimum with the failed rotors
//! stopped, [`optimal_trim_from`]). A case that still does not trim is called untrimmable
//! only with a proof (`certificate.rs`: the zero acceleration outside the convex hull of
//! what the remaining effectors and the attitude can produce, by a margin above the trim
//! tolerance); without one it is undecided, and says why.
//!
//! The redistribution is among the lifting rotors (the paper's Figure 16: "the 10 operating
//! propellers"), and the ratios are their maxima. The other rotors (a pusher) keep their
//! speed of the standard trim at the condition (0 in hover): a rotor's reaction torque has
//! one sign, so a pusher left free served as a roll effector for one side's failures and not
//! for the mirror image's, and its torque became Q_max (on the Lift+Cruise, T_max/T₀ 1.354
//! for rotor 2 out against 1.375 for rotor 1).

use serde::Serialize;

pub use super::lifting::{lifting_rotors, LIFTING_COSINE};

use super::certificate::{hover_certificate, Certificate, NoCertificate};
use super::optimal_trim::{optimal_trim, optimal_trim_from, OptimalTrim, OptimalTrimError, OptimalTrimOptions};
use crate::dynamics::Environment;
use crate::model::{Aircraft, ElementModel};
use crate::trim::{trim, FlightCondition, TrimReport};

/// Why the analysis could not run at all (a single untrimmable case is a result, not an error).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum FailureError {
    /// More failed rotors asked than rotors that can fail.
    #[error("failure analysis: {n} engines out of {available} lifting rotors with a speed effector")]
    TooMany {
        /// Failed rotors asked.
        n: usize,
        /// Lifting rotors with a speed effector.
        available: usize,
    },
    /// The number of failed rotors asked (zero; at least one needed).
    #[error("failure analysis: {0} failed rotors asked; at least 1")]
    Zero(usize),
    /// The all-engines-operative optimal trim failed.
    #[error("failure analysis: the all-engines-operative trim failed: {0}")]
    Nominal(OptimalTrimError),
}

/// One failure case.
#[derive(Clone, Debug, PartialEq)]
pub struct FailureCase {
    /// Failed rotors, as indices into [`Aircraft::rotors`], and their names.
    pub failed: Vec<usize>,
    /// Names of the failed rotors.
    pub failed_names: Vec<String>,
    /// The optimal redistribution, or why there is none.
    pub outcome: Result<CaseResult, String>,
    /// For a case without redistribution: the proof that it is untrimmable, or why there is
    /// none (the case is then undecided). `None` for a trimmed case.
    pub certificate: Option<Result<Certificate, NoCertificate>>,
}

impl FailureCase {
    /// Trimmed, or proven untrimmable.
    pub fn decided(&self) -> bool {
        self.outcome.is_ok() || matches!(self.certificate, Some(Ok(_)))
    }

    /// The proof of untrimmability, when there is one.
    pub fn proof(&self) -> Option<&Certificate> {
        self.certificate.as_ref().and_then(|c| c.as_ref().ok())
    }
}

/// Sizing of one case (nominal or with failures): its optimal trim and rotor maxima.
#[derive(Clone, Debug, PartialEq)]
pub struct CaseResult {
    /// The optimal trim of the case.
    pub optimum: OptimalTrim,
    /// Largest thrust of the lifting rotors, N.
    pub max_thrust_n: f64,
    /// Largest shaft torque of the lifting rotors, N·m.
    pub max_torque_nm: f64,
    /// Largest shaft power of the lifting rotors, W.
    pub max_power_w: f64,
    /// `max_thrust_n` over the nominal case’s.
    pub thrust_ratio: f64,
    /// `max_torque_nm` over the nominal case’s.
    pub torque_ratio: f64,
    /// `max_power_w` over the nominal case’s.
    pub power_ratio: f64,
}

/// A rotor-failure analysis: the nominal case and every failure combination.
#[derive(Clone, Debug, PartialEq)]
pub struct FailureAnalysis {
    /// The all-engines-operative case.
    pub nominal: CaseResult,
    /// Rotor indices that may fail.
    pub candidates: Vec<usize>,
    /// Sorted worst first.
    pub cases: Vec<FailureCase>,
}

/// All k-combinations of 0..n in lexicographic order.
pub fn combinations(n: usize, k: usize) -> Vec<Vec<usize>> {
    let mut out = Vec::new();
    if k > n {
        return out;
    }
    let mut c: Vec<usize> = (0..k).collect();
    loop {
        out.push(c.clone());
        let Some(i) = (0..k).rev().find(|&i| c[i] != i + n - k) else { break };
        c[i] += 1;
        for j in i + 1..k {
            c[j] = c[j - 1] + 1;
        }
    }
    out
}

/// The maxima over the lifting rotors `lifting` (rotor indices).
fn case(o: OptimalTrim, nominal: Option<&CaseResult>, lifting: &[usize]) -> CaseResult {
    let r: Vec<_> = lifting.iter().map(|&i| o.trim.rotors[i]).collect();
    let max_thrust_n = r.iter().map(|x| x.thrust_n).fold(f64::NEG_INFINITY, f64::max);
    let max_torque_nm = r.iter().map(|x| x.torque_nm.abs()).fold(f64::NEG_INFINITY, f64::max);
    let max_power_w = r.iter().map(|x| x.power_w).fold(f64::NEG_INFINITY, f64::max);
    let (t0, q0, p0) = nominal.map_or((max_thrust_n, max_torque_nm, max_power_w), |n| (n.max_thrust_n, n.max_torque_nm, n.max_power_w));
    CaseResult {
        optimum: o,
        max_thrust_n,
        max_torque_nm,
        max_power_w,
        thrust_ratio: max_thrust_n / t0,
        torque_ratio: max_torque_nm / q0,
        power_ratio: max_power_w / p0,
    }
}

/// Every combination of exactly `engines_out` failed lifting rotors at `condition`.
/// `options` sets the criterion (usually [`super::optimal_trim::Criterion::MaxThrust`]) and
/// search; its fixed effectors are extended by the other rotors' speeds of the standard trim
/// (module doc) and by the failed rotors' speeds at 0.
pub fn failures(
    ac: &Aircraft,
    condition: &FlightCondition,
    env: &Environment,
    engines_out: usize,
    options: &OptimalTrimOptions,
) -> Result<FailureAnalysis, FailureError> {
    let lifting = lifting_rotors(ac);
    if engines_out == 0 {
        return Err(FailureError::Zero(engines_out));
    }
    if engines_out > lifting.len() {
        return Err(FailureError::TooMany { n: engines_out, available: lifting.len() });
    }
    let lifting_rotors: Vec<usize> = lifting.iter().map(|l| l.0).collect();
    let mut options = options.clone();
    if let Ok(t) = trim(ac, condition, env, &options.trim) {
        for (r, &e) in ac.rotors.iter().enumerate() {
            if let ElementModel::Rotor(b) = &ac.elements[e].model {
                if let Some(s) = b.speed.filter(|_| !lifting_rotors.contains(&r)) {
                    if !options.trim.fixed_effectors.iter().any(|f| f.0 == s) {
                        options.trim.fixed_effectors.push((s, t.effectors[s]));
                    }
                }
            }
        }
    }
    let options = &options;
    let nominal = case(optimal_trim(ac, condition, env, options).map_err(FailureError::Nominal)?, None, &lifting_rotors);
    let names: Vec<String> = ac.rotor_names().map(String::from).collect();
    // The cases are independent: they run on all the cores, each from the same nominal
    // optimum, so the result does not depend on the number of threads.
    let combos = combinations(lifting.len(), engines_out);
    let mut cases = parallel_map(&combos, |combo| {
        let mut o = options.clone();
        for &c in combo {
            o.trim.fixed_effectors.push((lifting[c].1, 0.0));
        }
        let failed: Vec<usize> = combo.iter().map(|&c| lifting[c].0).collect();
        // The failed configuration itself: the all-engines optimum with these rotors
        // stopped, a start that needs no converged standard trim of the case.
        let mut stopped = nominal.optimum.trim.clone();
        for &c in combo {
            stopped.effectors[lifting[c].1] = 0.0;
        }
        let outcome = optimal_trim_from(ac, condition, env, &o, &[stopped]).map(|t| case(t, Some(&nominal), &lifting_rotors));
        let (outcome, certificate) = match outcome {
            Ok(r) => (Ok(r), None),
            Err(e) => {
                // The standard trim's reason names the unbalanced axis and the effectors at
                // their limits; the certificate decides.
                let reason = trim(ac, condition, env, &o.trim).err().map_or_else(|| e.to_string(), |t| t.to_string());
                (Err(reason), Some(hover_certificate(ac, condition, env, &o.trim, o.max_attitude_rad, o.residual_tolerance)))
            }
        };
        FailureCase { failed_names: failed.iter().map(|&r| names[r].clone()).collect(), failed, outcome, certificate }
    });
    cases.sort_by(|a, b| match (&a.outcome, &b.outcome) {
        (Err(_), Ok(_)) => std::cmp::Ordering::Less,
        (Ok(_), Err(_)) => std::cmp::Ordering::Greater,
        (Err(_), Err(_)) => a.failed.cmp(&b.failed),
        (Ok(x), Ok(y)) => y.thrust_ratio.total_cmp(&x.thrust_ratio).then(a.failed.cmp(&b.failed)),
    });
    Ok(FailureAnalysis { nominal, candidates: lifting.iter().map(|l| l.0).collect(), cases })
}

/// `f` over `items` on every available core, results in the order of `items`. The items are
/// handed out one at a time (an atomic counter), so a slow case does not hold up a batch.
fn parallel_map<T: Sync, R: Send>(items: &[T], f: impl Fn(&T) -> R + Sync) -> Vec<R> {
    use std::sync::atomic::{AtomicUsize, Ordering};
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get()).min(items.len());
    if threads <= 1 {
        return items.iter().map(&f).collect();
    }
    let next = AtomicUsize::new(0);
    let work = || {
        let mut done = Vec::new();
        loop {
            let i = next.fetch_add(1, Ordering::Relaxed);
            let Some(item) = items.get(i) else { return done };
            done.push((i, f(item)));
        }
    };
    let mut indexed: Vec<(usize, R)> = std::thread::scope(|scope| {
        let workers: Vec<_> = (1..threads).map(|_| scope.spawn(work)).collect();
        let mut all = work();
        for w in workers {
            match w.join() {
                Ok(d) => all.extend(d),
                Err(panic) => std::panic::resume_unwind(panic),
            }
        }
        all
    });
    indexed.sort_by_key(|(i, _)| *i);
    indexed.into_iter().map(|(_, r)| r).collect()
}

/// The nominal (all engines operative) maxima, for the report.
#[derive(Clone, Debug, Serialize)]
pub struct NominalReport {
    /// Largest rotor thrust, N.
    pub max_thrust_n: f64,
    /// Largest rotor shaft torque, N·m.
    pub max_torque_nm: f64,
    /// Largest rotor shaft power, W.
    pub max_power_w: f64,
    /// Total shaft power, W.
    pub total_power_w: f64,
}

/// One failure case, named and in file units.
#[derive(Clone, Debug, Serialize)]
pub struct CaseReport {
    /// The failed rotors, by name.
    pub failed: Vec<String>,
    /// Whether the remaining rotors trim the aircraft.
    pub trimmed: bool,
    #[serde(flatten)]
    /// The redistribution, when trimmed (its fields flattened into the case).
    pub result: Option<CaseResultReport>,
    /// Why there is no redistribution.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    /// Proven untrimmable: [`CaseReport::certificate`] holds the proof.
    pub untrimmable: bool,
    /// The proof of untrimmability (margin, separating direction).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub certificate: Option<Certificate>,
    /// Why a case that did not trim has no proof either (undecided).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub undecided: Option<String>,
}

/// The redistribution of a case: maxima, their ratios to the nominal ones, and the trim.
#[derive(Clone, Debug, Serialize)]
pub struct CaseResultReport {
    /// Largest remaining rotor thrust, N.
    pub max_thrust_n: f64,
    /// Largest remaining rotor torque, N·m.
    pub max_torque_nm: f64,
    /// Largest remaining rotor power, W.
    pub max_power_w: f64,
    /// `max_thrust_n` over the nominal case's.
    pub thrust_ratio: f64,
    /// `max_torque_nm` over the nominal case's.
    pub torque_ratio: f64,
    /// `max_power_w` over the nominal case's.
    pub power_ratio: f64,
    /// Total shaft power, W.
    pub total_power_w: f64,
    /// Pitch attitude of the trim, deg.
    pub pitch_deg: f64,
    /// Roll attitude of the trim, deg.
    pub roll_deg: f64,
    /// The trim point itself.
    pub trim: TrimReport,
}

impl FailureAnalysis {
    /// The nominal maxima, for the report.
    pub fn nominal_report(&self) -> NominalReport {
        let n = &self.nominal;
        NominalReport {
            max_thrust_n: n.max_thrust_n,
            max_torque_nm: n.max_torque_nm,
            max_power_w: n.max_power_w,
            total_power_w: n.optimum.trim.total_power_w,
        }
    }

    /// Figure 16's curves: T_max/T₀, Q_max/Q₀ and P_max/P₀ of each trimmed case against
    /// its rank (1 the worst), with the names of the series.
    pub fn ratio_curves(&self) -> [(&'static str, Vec<(f64, f64)>); 3] {
        let trimmed: Vec<&CaseResult> = self.cases.iter().filter_map(|k| k.outcome.as_ref().ok()).collect();
        let curve = |f: fn(&CaseResult) -> f64| trimmed.iter().enumerate().map(|(i, r)| ((i + 1) as f64, f(r))).collect();
        [("Tmax/T0", curve(|r| r.thrust_ratio)), ("Qmax/Q0", curve(|r| r.torque_ratio)), ("Pmax/P0", curve(|r| r.power_ratio))]
    }

    /// Every case of `ac`, worst first, named and in file units.
    pub fn case_reports(&self, ac: &Aircraft) -> Vec<CaseReport> {
        self.cases
            .iter()
            .map(|k| {
                let result = k.outcome.as_ref().ok().map(|r| CaseResultReport {
                    max_thrust_n: r.max_thrust_n,
                    max_torque_nm: r.max_torque_nm,
                    max_power_w: r.max_power_w,
                    thrust_ratio: r.thrust_ratio,
                    torque_ratio: r.torque_ratio,
                    power_ratio: r.power_ratio,
                    total_power_w: r.optimum.trim.total_power_w,
                    pitch_deg: r.optimum.trim.pitch_rad.to_degrees(),
                    roll_deg: r.optimum.trim.roll_rad.to_degrees(),
                    trim: r.optimum.trim.report(ac),
                });
                CaseReport {
                    failed: k.failed_names.clone(),
                    trimmed: result.is_some(),
                    result,
                    error: k.outcome.as_ref().err().cloned(),
                    untrimmable: k.proof().is_some(),
                    certificate: k.proof().cloned(),
                    undecided: k.certificate.as_ref().and_then(|c| c.as_ref().err()).map(|e| e.to_string()),
                }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::{combinations, parallel_map};

    #[test]
    fn parallel_map_keeps_the_order_of_its_items() {
        // Uneven work (the later items finish first) must not reorder the results.
        let items: Vec<u64> = (0..40).collect();
        let out = parallel_map(&items, |&i| {
            std::thread::sleep(std::time::Duration::from_micros(40 - i));
            i * i
        });
        assert_eq!(out, items.iter().map(|i| i * i).collect::<Vec<_>>());
        assert!(parallel_map(&[] as &[u64], |&i| i).is_empty());
    }

    #[test]
    fn combination_counts_are_binomial() {
        assert_eq!(combinations(12, 1).len(), 12);
        assert_eq!(combinations(12, 2).len(), 66);
        assert_eq!(combinations(4, 4), vec![vec![0, 1, 2, 3]]);
        assert!(combinations(3, 4).is_empty());
        let c = combinations(5, 2);
        assert_eq!(c.first(), Some(&vec![0, 1]));
        assert_eq!(c.last(), Some(&vec![3, 4]));
    }
}
