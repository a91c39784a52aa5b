//! The loop of the paper's Figure 19 at one gross mass m (`evaluate_at`): the aircraft
//! description at m (`scaling.rs`), step 1 the failure case (the failure analysis at the
//! design's sizing condition), step 3 the mission, step 4 the component masses, whose sum is
//! the new gross mass f(m); and its fixed point m = f(m) (`presize`).
//!
//! The paper iterates "using a fixed point method". The plain iteration m ← f(m) converges
//! linearly at the rate f′(m*) (0.45 for the quadrotor, 0.61 for the Lift+Cruise: each kg of
//! battery and structure carries a share of further mass), 25–40 evaluations to 1e-9; the secant method on the
//! residual r(m) = f(m) − m (Ugwueze et al. 2023 compare it with bisection and Newton) takes
//! 5–7. The first step takes every sized part proportional to m (the classical sizing
//! equation m = m_fixed/(1 − Σ fractions) through f(m₀)); a first step that leaves
//! [m/4, 4m], a secant step that leaves [m/2, 2m], or one without a positive root falls back
//! to the plain step; from the third evaluation on, inverse quadratic interpolation refines
//! the secant step. Converged when |r|/m is below the
//! tolerance. A mass above `max_gross_mass_kg`, or a plain step that keeps growing with
//! f′ ≥ 1 (each kg added needs more than a kg: the weight spiral) is refused as divergent.
//!
//! The secant iteration needs f smooth. The standard trim of an over-actuated aircraft (the
//! Lift+Cruise's 17 effectors) is not unique: the solver stops somewhere on a manifold of
//! trims, and where depends on discrete decisions of its iteration (line-search cuts, the
//! switch to polishing, which of two starts has the lower power), so that f(m) trimmed afresh
//! at each mass carries a noise of about 1e-4 relative (measured on a 0.5 kg grid: the
//! transitions' and the descent's energies jump by 1-7 %, the pusher's peak torque by 2 %)
//! and the fixed point stalls there. So the loop continues the mission's trims in the mass:
//! [`Continuation`] trims the mission once at the design's starting mass and carries the
//! trims along a grid of masses 1 % apart, each node's trims the nearest trims
//! (minimum-norm corrections, `TrimOptions::nearest_to_start`) to the node's before; an
//! evaluation at m continues from the last node between the start and m. f is then one
//! deterministic function of m, continuous at the nodes and smooth between them (second
//! differences of f on a 0.5 kg grid: 2e-6 kg), and the fixed point converges to 1e-9 from
//! any starting mass. The trims are those continued from the starting mass's standard trims,
//! one choice among the non-unique trims: another starting mass in the design file or
//! another spacing of the nodes is another continuation and gives a slightly different
//! design (the Lift+Cruise's: 2,296.7 kg with nodes 1 % apart, 2,291.5 kg with 0.5 %).

use std::collections::BTreeMap;

use serde::Serialize;
use vtol_dynamics::analysis::failures::lifting_rotors;
use vtol_dynamics::model::{ActuatorMode, Aircraft};
use vtol_dynamics::simulation::load_aircraft;
use vtol_dynamics::trim::{FlightCondition, TrimResult};

use super::design::Design;
use super::masses::{masses, BatterySizing, MassBreakdown, SizingLoads};
use super::scaling::ScalingPlan;
use super::PresizeError;
use crate::mission::{evaluate_continued, one_engine_out, MissionOptions, MissionReport, OeiReport, TrimChoice};

/// One evaluation of the loop at a gross mass.
#[derive(Clone, Debug, Serialize)]
pub struct Evaluation {
    /// The gross mass evaluated, kg.
    pub gross_in_kg: f64,
    /// The gross mass of the sized components, f(m), kg.
    pub gross_out_kg: f64,
    /// (f(m) − m)/m.
    pub residual: f64,
    /// Radius of the lifting rotors, m.
    pub rotor_radius_m: f64,
    /// The sized components.
    pub masses: MassBreakdown,
    /// The battery's energy and power and what sized it.
    pub battery: BatterySizing,
    /// The loads of steps 1 and 3.
    pub loads: SizingLoads,
    /// Step 1 at this mass.
    pub failure: Option<OeiReport>,
    /// Step 3 at this mass.
    #[serde(skip)]
    pub mission: MissionReport,
}

/// A converged presizing.
#[derive(Clone, Debug, Serialize)]
pub struct Presizing {
    /// The design's name.
    pub design: String,
    /// The converged gross mass, kg.
    pub gross_mass_kg: f64,
    /// Every evaluation, in order (the last is the converged one).
    pub iterations: Vec<Evaluation>,
    /// The mission at the converged mass.
    pub mission: MissionReport,
    /// The continuation of the trims the loop built (none for optimal trims), for further
    /// evaluations of the same f ([`growth_factor`]).
    #[serde(skip)]
    pub continuation: Option<Continuation>,
}

impl Presizing {
    /// The converged evaluation.
    pub fn last(&self) -> &Evaluation {
        self.iterations.last().expect("a presizing has at least one evaluation")
    }
}

/// Spacing of the continuation's nodes in ln(m): 1 %. Trims continued over a step of this
/// size are smooth in m to about 1e-7 of the mission energy (measured on the Lift+Cruise:
/// continued over 2 % they are noisy at 4e-6, over 12 % at up to 1e-3, the transition's
/// trims with a nearly idle pusher being the most sensitive).
pub const CONTINUATION_STEP: f64 = 0.01;

/// The trims every evaluation of the loop continues from (module doc): the mission trimmed
/// at the design's starting mass m₀ (the standard trims), continued node by node to the
/// masses m₀·e^(k·step), each node's trims the trims nearest the previous node's. A mass m
/// continues from the last node between m₀ and m, so that f(m) is one function of m
/// whatever mass the iteration starts from, continuous (at a node the two sides agree: the
/// node is the continuation from the node before) and smooth between nodes.
#[derive(Clone, Debug)]
pub struct Continuation {
    /// The origin m₀, kg.
    pub origin_kg: f64,
    nodes: BTreeMap<i64, Vec<TrimResult>>,
}

impl Continuation {
    /// The continuation of `design`; none for optimal trims, which are unique by their
    /// criterion, and for an aircraft that is not over-actuated (at most four effectors:
    /// with roll and pitch at most as many unknowns as the six equations, so its trims are
    /// unique, as the quadrotor's).
    pub fn new(design: &Design, plan: &ScalingPlan) -> Result<Option<Continuation>, PresizeError> {
        let m = design.file.design.initial_gross_mass_kg;
        let ac = aircraft_at(design, plan, m)?;
        if design.trim != TrimChoice::Standard || ac.effectors.len() + 2 <= 6 {
            return Ok(None);
        }
        // The nodes, the origin's included, are trimmed when first needed (in the loop, while
        // the failure analysis runs).
        Ok(Some(Continuation { origin_kg: m, nodes: BTreeMap::new() }))
    }

    /// Mass of node k, kg.
    pub fn node_mass_kg(&self, k: i64) -> f64 {
        self.origin_kg * (k as f64 * CONTINUATION_STEP).exp()
    }

    /// The trims a mission at mass `m` continues from: the last node between m₀ and m,
    /// the nodes up to it computed first.
    pub fn start_for(&mut self, design: &Design, plan: &ScalingPlan, m: f64) -> Result<&[TrimResult], PresizeError> {
        let target = ((m / self.origin_kg).ln() / CONTINUATION_STEP).trunc() as i64;
        if !self.nodes.contains_key(&0) {
            let trims = mission_trims(design, &aircraft_at(design, plan, self.origin_kg)?, self.origin_kg, None)?;
            self.nodes.insert(0, trims);
        }
        let dir = target.signum();
        let mut k = 0;
        while k != target {
            let next = k + dir;
            if !self.nodes.contains_key(&next) {
                let mass = self.node_mass_kg(next);
                let trims = mission_trims(design, &aircraft_at(design, plan, mass)?, mass, Some(&self.nodes[&k]))?;
                self.nodes.insert(next, trims);
            }
            k = next;
        }
        Ok(&self.nodes[&target])
    }
}

fn mission_trims(design: &Design, ac: &Aircraft, m: f64, start: Option<&[TrimResult]>) -> Result<Vec<TrimResult>, PresizeError> {
    let options = MissionOptions { trim: design.trim, engines_out: 0, ..Default::default() };
    let (_, trims) = evaluate_continued(ac, &design.mission, &options, start)
        .map_err(|source| PresizeError::Mission { gross_kg: m, source: Box::new(source) })?;
    Ok(trims)
}

fn aircraft_at(design: &Design, plan: &ScalingPlan, m: f64) -> Result<Aircraft, PresizeError> {
    let overrides = plan.overrides(m, plan.radius_m(&design.file.scaling, m));
    let (_, ac) = load_aircraft(&design.aircraft_text, &design.aircraft_path.display().to_string(), &overrides, ActuatorMode::External)
        .map_err(|source| PresizeError::Aircraft { gross_kg: m, source: Box::new(source) })?;
    Ok(ac)
}

/// Step 1, 3 and 4 at gross mass `m`, the mission's trims continued along `continuation`
/// if given ([`Continuation::start_for`]).
pub fn evaluate_at(
    design: &Design,
    plan: &ScalingPlan,
    continuation: Option<&mut Continuation>,
    m: f64,
) -> Result<Evaluation, PresizeError> {
    let f = &design.file;
    let radius = plan.radius_m(&f.scaling, m);
    let ac = aircraft_at(design, plan, m)?;
    let options = MissionOptions { trim: design.trim, engines_out: 0, ..Default::default() };
    let lifting: Vec<usize> = lifting_rotors(&ac).iter().map(|l| l.0).collect();
    // Steps 1 and 3 are independent at a given mass: the failure analysis runs on a second
    // thread while this one continues the trims to m and flies the mission.
    let (failure, mission) = std::thread::scope(|scope| {
        let failure = scope.spawn(|| match f.failure.engines_out {
            0 => None,
            n => {
                let altitude = design.mission.phases.first().map_or(0.0, |p| p.altitudes_m.0);
                let c = FlightCondition { altitude_m: altitude, ..FlightCondition::level(f.failure.speed_m_s) };
                Some(one_engine_out(&ac, &c, &options, n))
            }
        });
        let fly = |start| evaluate_continued(&ac, &design.mission, &options, start).map(|(r, _)| r);
        let mission = match continuation {
            Some(c) => c.start_for(design, plan, m).map(|start| fly(Some(start))),
            None => Ok(fly(None)),
        };
        (failure.join(), mission)
    });
    let failure = match failure {
        Ok(f) => f.transpose().map_err(|source| PresizeError::Failure { gross_kg: m, source })?,
        Err(panic) => std::panic::resume_unwind(panic),
    };
    if let Some(o) = &failure {
        if o.worst.is_none() {
            let n = f.failure.engines_out;
            return Err(PresizeError::NoFailureTolerance { gross_kg: m, engines_out: n, untrimmable: o.untrimmable.clone() });
        }
    }
    let mission = mission?.map_err(|source| PresizeError::Mission { gross_kg: m, source: Box::new(source) })?;
    let rotors = &mission.total.rotors;
    let (mut ql, mut pl, mut qc, mut pc) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for (i, r) in rotors.iter().enumerate() {
        if lifting.contains(&i) {
            (ql, pl) = (ql.max(r.peak_torque_nm), pl.max(r.peak_w));
        } else {
            (qc, pc) = (qc.max(r.peak_torque_nm), pc.max(r.peak_w));
        }
    }
    if let Some(o) = &failure {
        (ql, pl) = (ql.max(o.max_rotor_torque_nm), pl.max(o.max_rotor_power_w));
    }
    let failure_power_w = failure.as_ref().and_then(|o| o.worst.as_ref()).map(|w| w.total_power_w);
    let loads = SizingLoads {
        mission_energy_j: mission.total.energy_j,
        mission_time_s: mission.total.time_s,
        peak_shaft_power_w: mission.total.peak_power_w.max(failure_power_w.unwrap_or(0.0)),
        failure_power_w,
        lifting: (lifting.len(), ql, pl),
        cruise: (rotors.len() - lifting.len(), qc, pc),
        diameters_m: (2.0 * radius, 2.0 * plan.cruise_radius_m),
    };
    let (breakdown, battery) =
        masses(f, m, &loads).map_err(|(available_w, needed_w)| PresizeError::BatteryPower { gross_kg: m, available_w, needed_w })?;
    let out = breakdown.total_kg();
    Ok(Evaluation {
        gross_in_kg: m,
        gross_out_kg: out,
        residual: (out - m) / m,
        rotor_radius_m: radius,
        masses: breakdown,
        battery,
        loads,
        failure,
        mission,
    })
}

/// The fixed point of the gross mass from the design's starting mass.
pub fn presize(design: &Design) -> Result<Presizing, PresizeError> {
    presize_from(design, design.file.design.initial_gross_mass_kg)
}

/// The fixed point of the gross mass from `start_kg`.
pub fn presize_from(design: &Design, start_kg: f64) -> Result<Presizing, PresizeError> {
    let plan = ScalingPlan::new(&design.aircraft_text, &design.file.scaling)?;
    let mut continuation = Continuation::new(design, &plan)?;
    let c = &design.file.convergence;
    let mut m = start_kg;
    let mut iterations: Vec<Evaluation> = Vec::new();
    let mut history: Vec<(f64, f64)> = Vec::new();
    for _ in 0..c.max_iterations {
        if !(m > 0.0 && m <= c.max_gross_mass_kg) {
            return Err(PresizeError::Diverged {
                gross_kg: m,
                iterations: iterations.len(),
                why: divergence(&iterations, c.max_gross_mass_kg),
            });
        }
        let e = evaluate_at(design, &plan, continuation.as_mut(), m)?;
        let (r, out) = (e.gross_out_kg - m, e.gross_out_kg);
        let converged = e.residual.abs() < c.relative_tolerance;
        let mission = e.mission.clone();
        iterations.push(e);
        if converged {
            let design = design.file.design.name.clone();
            return Ok(Presizing { design, gross_mass_kg: out, iterations, mission, continuation });
        }
        history.push((m, r));
        m = next_mass(design, &history, out);
    }
    let residual = iterations.last().map_or(f64::NAN, |e| e.residual);
    Err(PresizeError::NotConverged { iterations: iterations.len(), residual, tolerance: c.relative_tolerance })
}

/// The next gross mass from the evaluations so far, (m, r = f(m) − m) in order, the last
/// one's f(m) being `out` (module doc): the first step by the sizing equation, then the
/// secant step, refined by inverse quadratic interpolation through the last three
/// evaluations when that stays within half the secant step of it (the interpolation's
/// order 1.84 against the secant's 1.62: one evaluation fewer to 1e-8 on the Lift+Cruise).
fn next_mass(design: &Design, history: &[(f64, f64)], out: f64) -> f64 {
    let plain = out;
    match history {
        [.., (mp, rp), (m, r)] if m != mp => {
            let (m, r) = (*m, *r);
            let slope = (r - rp) / (m - mp);
            let secant = m - r / slope;
            if !(slope < 0.0 && secant.is_finite() && secant > 0.5 * m && secant < 2.0 * m) {
                return plain;
            }
            if let [.., (m0, r0), (m1, r1), (m2, r2)] = history {
                let iqi = m0 * r1 * r2 / ((r0 - r1) * (r0 - r2))
                    + m1 * r0 * r2 / ((r1 - r0) * (r1 - r2))
                    + m2 * r0 * r1 / ((r2 - r0) * (r2 - r1));
                if iqi.is_finite() && (iqi - secant).abs() <= 0.5 * (secant - m).abs() {
                    return iqi;
                }
            }
            secant
        }
        [(m, _)] => {
            // Every sized part taken proportional to m, f(m) ≈ m_fixed + s·m through f(m₀)
            // (m_fixed: payload and the systems' fixed mass), whose root m_fixed/(1 − s) is
            // the classical sizing equation m = m_fixed/(1 − Σ fractions); nearer the fixed
            // point than f(m₀) (the Lift+Cruise: 1.7 % from it against 12 %).
            let fixed = design.file.design.payload_kg + design.file.systems.fixed_kg;
            let s = (out - fixed) / m;
            let root = fixed / (1.0 - s);
            if s < 1.0 && root.is_finite() && root > 0.25 * m && root < 4.0 * m {
                root
            } else {
                plain
            }
        }
        _ => plain,
    }
}

/// Why the loop left the range: the slope f′ of the last two evaluations, when known.
fn divergence(iterations: &[Evaluation], max: f64) -> String {
    match iterations {
        [.., a, b] if b.gross_in_kg != a.gross_in_kg => {
            let slope = (b.gross_out_kg - a.gross_out_kg) / (b.gross_in_kg - a.gross_in_kg);
            format!(
                "d(sized mass)/d(gross mass) = {slope:.3} between {:.1} and {:.1} kg: {}",
                a.gross_in_kg,
                b.gross_in_kg,
                if slope >= 1.0 { "each kg added needs more than a kg, no fixed point" } else { "the mass left the range" }
            )
        }
        _ => format!("the gross mass left (0, {max}] kg"),
    }
}

/// d(gross mass)/d(payload) at the fixed point m* = f(m*, payload): by the implicit function
/// theorem 1/(1 − ∂f/∂m), the payload entering f with weight 1; ∂f/∂m by a central
/// difference of f at m*(1 ± h), h = 0.02, with the loop's continuation of the trims (the
/// same f as the fixed point's): wide enough to span several nodes of the continuation,
/// narrow enough that the curvature of f does not show (the growth factor of sizing).
pub fn growth_factor(design: &Design, converged: &Presizing) -> Result<f64, PresizeError> {
    let plan = ScalingPlan::new(&design.aircraft_text, &design.file.scaling)?;
    let mut continuation = converged.continuation.clone();
    let m = converged.gross_mass_kg;
    let h = 0.02 * m;
    let mut at = |m: f64| evaluate_at(design, &plan, continuation.as_mut(), m).map(|e| e.gross_out_kg);
    let (up, down) = (at(m + h)?, at(m - h)?);
    Ok(1.0 / (1.0 - (up - down) / (2.0 * h)))
}
