//! Design exploration on top of the fixed point: a sweep of one design variable (gross
//! mass, battery, energy and peak power against it) and the minimisation of the converged
//! gross mass over chosen design variables.
//!
//! The minimisation uses argmin's Nelder–Mead simplex (argmin-rs, maintained; Nelder &
//! Mead 1965, with the standard coefficients of Lagarias et al. 1998): derivative-free,
//! because every evaluation is a converged presizing, smooth in the design variables only to
//! about the loop's tolerance (and, for an over-actuated aircraft, through the continuation of
//! its trims from the design's starting mass, `solve.rs`), and the design spaces are small
//! (one to four variables). Each variable has bounds; the search runs in [0, 1] per variable and a point
//! outside is clamped and penalised by its distance, so the simplex walks back in; an
//! infeasible design (a refusal of the loop) costs ten times the largest gross mass allowed.

use std::cell::RefCell;
use std::path::Path;

use argmin::core::{CostFunction, Executor, State};
use argmin::solver::neldermead::NelderMead;
use serde::Serialize;

use super::design::Design;
use super::solve::{presize, Presizing};
use super::PresizeError;

/// One value of a sweep.
#[derive(Clone, Debug, Serialize)]
pub struct SweepPoint {
    /// The swept variable's value.
    pub value: f64,
    /// Converged gross mass, kg.
    pub gross_mass_kg: Option<f64>,
    /// Battery mass, kg.
    pub battery_kg: Option<f64>,
    /// Battery energy (nominal), kWh.
    pub battery_energy_kwh: Option<f64>,
    /// Peak electrical power, kW.
    pub peak_power_kw: Option<f64>,
    /// Loop evaluations.
    pub iterations: Option<usize>,
    /// Why this value has no design.
    pub error: Option<String>,
}

impl SweepPoint {
    fn of(value: f64, r: Result<Presizing, PresizeError>) -> Self {
        match r {
            Ok(p) => {
                let e = p.last();
                SweepPoint {
                    value,
                    gross_mass_kg: Some(p.gross_mass_kg),
                    battery_kg: Some(e.masses.battery_kg),
                    battery_energy_kwh: Some(e.battery.energy_wh / 1e3),
                    peak_power_kw: Some(e.battery.peak_power_w / 1e3),
                    iterations: Some(p.iterations.len()),
                    error: None,
                }
            }
            Err(e) => SweepPoint {
                value,
                gross_mass_kg: None,
                battery_kg: None,
                battery_energy_kwh: None,
                peak_power_kw: None,
                iterations: None,
                error: Some(super::chain(&e)),
            },
        }
    }
}

/// Presizes the design at `path` (with the settings `fixed`) for each value of `param`.
pub fn sweep(path: &Path, fixed: &[(String, f64)], param: &str, values: &[f64]) -> Result<Vec<SweepPoint>, PresizeError> {
    // The file and every setting are checked once before the sweep.
    Design::load(path, fixed)?;
    Ok(values
        .iter()
        .map(|&v| {
            let mut sets = fixed.to_vec();
            sets.push((param.to_string(), v));
            SweepPoint::of(v, Design::load(path, &sets).map_err(PresizeError::from).and_then(|d| presize(&d)))
        })
        .collect())
}

/// A design variable of the minimisation, with its bounds.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Variable {
    /// Path of a numeric field of the design file.
    pub path: String,
    /// Lower bound.
    pub lower: f64,
    /// Upper bound.
    pub upper: f64,
}

impl Variable {
    /// Parses `PATH=LOWER:UPPER`.
    pub fn parse(spec: &str) -> Result<Variable, PresizeError> {
        let bad = |why: &str| PresizeError::Optimiser { why: format!("{spec}: {why} (expected PATH=LOWER:UPPER)") };
        let (path, range) = spec.split_once('=').ok_or_else(|| bad("no ="))?;
        let (lo, hi) = range.split_once(':').ok_or_else(|| bad("no :"))?;
        let lower: f64 = lo.trim().parse().map_err(|_| bad("the lower bound is not a number"))?;
        let upper: f64 = hi.trim().parse().map_err(|_| bad("the upper bound is not a number"))?;
        if !(lower.is_finite() && upper.is_finite() && lower < upper) {
            return Err(bad("the bounds must be finite, lower below upper"));
        }
        Ok(Variable { path: path.trim().to_string(), lower, upper })
    }
}

/// The minimum found.
#[derive(Clone, Debug, Serialize)]
pub struct Optimum {
    /// The variables at the minimum.
    pub values: Vec<(String, f64)>,
    /// The converged gross mass there, kg.
    pub gross_mass_kg: f64,
    /// Simplex iterations.
    pub iterations: u64,
    /// Presizings evaluated: (variables, gross mass or none when infeasible).
    pub history: Vec<(Vec<f64>, Option<f64>)>,
    /// The presizing at the minimum.
    pub presizing: Presizing,
}

struct Problem<'a> {
    path: &'a Path,
    fixed: &'a [(String, f64)],
    variables: &'a [Variable],
    penalty: f64,
    history: RefCell<Vec<(Vec<f64>, Option<f64>)>>,
}

impl Problem<'_> {
    fn values(&self, x: &[f64]) -> (Vec<f64>, f64) {
        let mut outside = 0.0;
        let v = x
            .iter()
            .zip(self.variables)
            .map(|(&u, var)| {
                outside += (u - u.clamp(0.0, 1.0)).abs();
                var.lower + u.clamp(0.0, 1.0) * (var.upper - var.lower)
            })
            .collect();
        (v, outside)
    }

    fn design(&self, values: &[f64]) -> Result<Design, PresizeError> {
        let mut sets = self.fixed.to_vec();
        sets.extend(self.variables.iter().zip(values).map(|(v, &x)| (v.path.clone(), x)));
        Ok(Design::load(self.path, &sets)?)
    }
}

impl CostFunction for Problem<'_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, x: &Vec<f64>) -> Result<f64, argmin::core::Error> {
        let (values, outside) = self.values(x);
        let gross = self.design(&values).and_then(|d| presize(&d)).ok().map(|p| p.gross_mass_kg);
        self.history.borrow_mut().push((values, gross));
        Ok(gross.unwrap_or(self.penalty) * (1.0 + outside))
    }
}

/// Minimises the converged gross mass of the design at `path` over `variables`, from the
/// middle of their bounds, to a simplex whose costs agree within `relative_tolerance` of the
/// design's starting gross mass (standard deviation) or `max_iterations` iterations.
pub fn minimise(
    path: &Path,
    fixed: &[(String, f64)],
    variables: &[Variable],
    relative_tolerance: f64,
    max_iterations: u64,
) -> Result<Optimum, PresizeError> {
    let base = Design::load(path, fixed)?;
    if variables.is_empty() {
        return Err(PresizeError::Optimiser { why: "no design variable to minimise over".into() });
    }
    let penalty = 10.0 * base.file.convergence.max_gross_mass_kg;
    let problem = Problem { path, fixed, variables, penalty, history: RefCell::new(Vec::new()) };
    let n = variables.len();
    let mut simplex = vec![vec![0.5; n]];
    for i in 0..n {
        let mut p = vec![0.5; n];
        p[i] = 0.75;
        simplex.push(p);
    }
    let fail = |e: argmin::core::Error| PresizeError::Optimiser { why: e.to_string() };
    let tolerance = relative_tolerance * base.file.design.initial_gross_mass_kg;
    let solver = NelderMead::new(simplex).with_sd_tolerance(tolerance).map_err(fail)?;
    let result = Executor::new(problem, solver).configure(|s| s.max_iters(max_iterations)).run().map_err(fail)?;
    let state = result.state();
    let best = state.get_best_param().cloned().ok_or_else(|| PresizeError::Optimiser { why: "no point evaluated".into() })?;
    let iterations = state.get_iter();
    let problem = result.problem.problem.as_ref().ok_or_else(|| PresizeError::Optimiser { why: "the problem was consumed".into() })?;
    let (values, _) = problem.values(&best);
    let presizing = presize(&problem.design(&values)?)?;
    Ok(Optimum {
        values: variables.iter().map(|v| v.path.clone()).zip(values).collect(),
        gross_mass_kg: presizing.gross_mass_kg,
        iterations,
        history: problem.history.take(),
        presizing,
    })
}
