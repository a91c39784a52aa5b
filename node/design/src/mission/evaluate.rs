//! Step 3 of the paper's Figure 19: every phase trimmed (the standard trim, or the optimal
//! trim of least power for an over-actuated aircraft, paper section 6), its power integrated
//! to energy, and the one-engine-out power at the phase's worst failure case (step 1,
//! `vtol_dynamics::analysis::failures`).
//!
//! A steady phase is one trim: its power is constant, its energy P·t. A transition is
//! trimmed at the nodes of its speed schedule and integrated by the composite Simpson rule
//! (error O(h⁴) for a power smooth in time; peaks are taken at the nodes).

use std::collections::HashMap;

use vtol_dynamics::analysis::failures::{failures, FailureError};
use vtol_dynamics::analysis::optimal_trim::{optimal_trim, Criterion, OptimalTrimError, OptimalTrimOptions};
use vtol_dynamics::dynamics::Environment;
use vtol_dynamics::model::Aircraft;
use vtol_dynamics::trim::{trim, trim_from, FlightCondition, TrimError, TrimOptions, TrimResult};

use super::file::{Mission, Phase, Profile};
use super::report::{MissionReport, OeiReport, PhaseReport, PointReport, RotorPower, Totals, WorstCase};

/// Which trim every phase takes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TrimChoice {
    /// The standard (minimum-norm) trim.
    Standard,
    /// The optimal trim of least total rotor power (kernel search of the paper's section 6).
    OptimalPower,
}

impl TrimChoice {
    /// The name in reports and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            TrimChoice::Standard => "standard",
            TrimChoice::OptimalPower => "optimal power",
        }
    }
}

/// How to evaluate a mission.
#[derive(Clone, Debug)]
pub struct MissionOptions {
    /// The trim of every phase.
    pub trim: TrimChoice,
    /// Failed lifting rotors of the per-phase failure analysis (0: none).
    pub engines_out: usize,
    /// Atmosphere, wind, gravity.
    pub environment: Environment,
}

impl Default for MissionOptions {
    fn default() -> Self {
        Self { trim: TrimChoice::Standard, engines_out: 1, environment: Environment::default() }
    }
}

/// Why one point of a phase has no trim.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PointError {
    /// The standard trim failed.
    #[error(transparent)]
    Trim(#[from] TrimError),
    /// The optimal trim failed.
    #[error(transparent)]
    Optimal(#[from] OptimalTrimError),
}

/// Why a mission could not be evaluated.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum MissionError {
    /// A phase's condition has no trim (the aircraft cannot fly it).
    #[error("{file}{}: phase {} ({name}) at {airspeed_m_s} m/s, {altitude_m:.0} m", line_text(*.line), .index + 1)]
    Phase {
        /// The mission file.
        file: String,
        /// Line of the phase in it.
        line: Option<usize>,
        /// Index of the phase.
        index: usize,
        /// Its name.
        name: String,
        /// Airspeed of the point that failed, m/s.
        airspeed_m_s: f64,
        /// Its altitude, m.
        altitude_m: f64,
        /// The trim's reason.
        #[source]
        source: Box<PointError>,
    },
}

fn line_text(line: Option<usize>) -> String {
    line.map_or_else(String::new, |l| format!(":{l}"))
}

/// The trim of one point. The standard trim of an over-actuated aircraft is not unique (a
/// whole manifold of trims): it is the trim the solver's minimum-norm steps reach from its
/// start. Each point is trimmed from the default start and from the trim of the point before
/// (continuation, across phases), and the one of lower power is kept, as
/// `vtol_dynamics::trim::trim_sweep` keeps the better of the two by its criterion: the
/// default start alone jumps between branches from one condition to the next (on the
/// Lift+Cruise, transition nodes 80 kW apart), continuation alone keeps the lift rotors
/// running in cruise.
pub fn trim_point(
    ac: &Aircraft,
    condition: &FlightCondition,
    options: &MissionOptions,
    previous: Option<&TrimResult>,
) -> Result<TrimResult, PointError> {
    let env = &options.environment;
    match options.trim {
        TrimChoice::Standard => {
            let t = TrimOptions::default();
            let fresh = trim(ac, condition, env, &t);
            match (fresh, previous.map(|prev| trim_from(ac, condition, env, &t, prev))) {
                (Ok(a), Some(Ok(b))) => Ok(if b.total_power_w < a.total_power_w { b } else { a }),
                (Err(_), Some(Ok(b))) => Ok(b),
                (fresh, _) => Ok(fresh?),
            }
        }
        TrimChoice::OptimalPower => {
            let o = OptimalTrimOptions { criterion: Criterion::Power, ..Default::default() };
            Ok(optimal_trim(ac, condition, env, &o)?.trim)
        }
    }
}

/// Nodes and weights of a phase's quadrature: one node of weight T for a steady phase, the
/// composite Simpson rule (h/3 · [1, 4, 2, …, 4, 1]) over a schedule.
pub fn nodes(phase: &Phase) -> Vec<(f64, f64)> {
    let duration = phase.duration_s();
    match &phase.profile {
        Profile::Steady { .. } => vec![(duration / 2.0, duration)],
        Profile::Schedule { steps, .. } => {
            let h = duration / *steps as f64;
            (0..=*steps)
                .map(|k| {
                    let w = if k == 0 || k == *steps {
                        1.0
                    } else if k % 2 == 1 {
                        4.0
                    } else {
                        2.0
                    };
                    (k as f64 * h, w * h / 3.0)
                })
                .collect()
        }
    }
}

/// Total rotor shaft power at time `t` into `phase`, W (what the quadrature integrates).
pub fn power_at(ac: &Aircraft, mission: &Mission, index: usize, t: f64, options: &MissionOptions) -> Result<f64, MissionError> {
    let phase = &mission.phases[index];
    let c = phase.condition_at(t);
    trim_point(ac, &c, options, None).map(|r| drawn_power(&r)).map_err(|e| phase_error(mission, index, &c, e))
}

/// The power the rotors draw: the sum of their shaft powers, a windmilling rotor's negative
/// power counted as zero (no regenerative braking is assumed).
pub fn drawn_power(r: &TrimResult) -> f64 {
    r.rotors.iter().map(|o| o.power_w.max(0.0)).sum()
}

fn phase_error(mission: &Mission, index: usize, c: &FlightCondition, source: PointError) -> MissionError {
    let phase = &mission.phases[index];
    MissionError::Phase {
        file: mission.file.clone(),
        line: phase.line,
        index,
        name: phase.name.clone(),
        airspeed_m_s: c.airspeed_m_s,
        altitude_m: c.altitude_m,
        source: Box::new(source),
    }
}

/// Evaluates every phase of `mission` for aircraft `ac` (at its mass).
pub fn evaluate(ac: &Aircraft, mission: &Mission, options: &MissionOptions) -> Result<MissionReport, MissionError> {
    evaluate_continued(ac, mission, options, None).map(|(report, _)| report)
}

/// The trim of a point continued from `start`, the same point's trim of another aircraft
/// (the same description at another gross mass): the trim nearest to it
/// ([`TrimOptions::nearest_to_start`], minimum-norm corrections only). Unlike the trim
/// nearest the reference, whose solver ends wherever its discrete decisions (line search,
/// the switch to polishing) leave it on the manifold of an over-actuated aircraft's trims,
/// this is a smooth function of the aircraft near `start`.
pub fn trim_continued(
    ac: &Aircraft,
    condition: &FlightCondition,
    options: &MissionOptions,
    start: &TrimResult,
) -> Result<TrimResult, TrimError> {
    let t = TrimOptions { nearest_to_start: true, ..TrimOptions::default() };
    trim_from(ac, condition, &options.environment, &t, start)
}

/// [`evaluate`], each point's trim continued from the same point of `anchor` when given
/// ([`trim_continued`]; [`trim_point`] where that fails or `anchor` has no such point), with
/// the trims of every point in order (the nodes of every phase), an anchor for the next
/// evaluation.
pub fn evaluate_continued(
    ac: &Aircraft,
    mission: &Mission,
    options: &MissionOptions,
    anchor: Option<&[TrimResult]>,
) -> Result<(MissionReport, Vec<TrimResult>), MissionError> {
    let mut trims: Vec<TrimResult> = Vec::new();
    let names: Vec<String> = ac.rotor_names().map(String::from).collect();
    let mut oei_cache: HashMap<[u64; 4], OeiReport> = HashMap::new();
    let mut phases = Vec::with_capacity(mission.phases.len());
    let mut previous: Option<TrimResult> = None;
    for (index, phase) in mission.phases.iter().enumerate() {
        let mut rotors: Vec<RotorPower> = names.iter().map(|n| RotorPower::new(n)).collect();
        let (mut energy, mut distance, mut peak, mut peak_condition) = (0.0, 0.0, f64::NEG_INFINITY, None);
        let mut points = Vec::new();
        for (t, w) in nodes(phase) {
            let c = phase.condition_at(t);
            let continued = anchor.and_then(|a| a.get(trims.len())).and_then(|start| trim_continued(ac, &c, options, start).ok());
            let r = match continued {
                Some(r) => r,
                None => trim_point(ac, &c, options, previous.as_ref()).map_err(|e| phase_error(mission, index, &c, e))?,
            };
            let power = drawn_power(&r);
            energy += w * power;
            // cos(π/2) is 6e-17, not 0: a vertical phase covers no distance.
            let cos = c.climb_angle_rad.cos();
            distance += w * c.airspeed_m_s * if cos.abs() < 1e-12 { 0.0 } else { cos };
            for (acc, out) in rotors.iter_mut().zip(&r.rotors) {
                acc.add(w, out);
            }
            if power > peak {
                peak = power;
                peak_condition = Some(c);
            }
            points.push(PointReport {
                time_s: t,
                airspeed_m_s: c.airspeed_m_s,
                climb_angle_deg: c.climb_angle_rad.to_degrees(),
                altitude_m: c.altitude_m,
                pitch_deg: r.pitch_rad.to_degrees(),
                power_w: power,
            });
            trims.push(r.clone());
            previous = Some(r);
        }
        let time = phase.duration_s();
        for r in &mut rotors {
            r.mean_w = r.energy_j / time;
        }
        let oei = match (options.engines_out, peak_condition) {
            (0, _) | (_, None) => None,
            (n, Some(c)) => {
                let key = [c.airspeed_m_s.to_bits(), c.climb_angle_rad.to_bits(), c.altitude_m.to_bits(), c.turn_rate_rad_s.to_bits()];
                Some(
                    oei_cache
                        .entry(key)
                        .or_insert_with(|| one_engine_out(ac, &c, options, n).unwrap_or_else(|e| OeiReport::failed(n, &e)))
                        .clone(),
                )
            }
        };
        phases.push(PhaseReport {
            name: phase.name.clone(),
            kind: phase.kind,
            time_s: time,
            distance_m: distance,
            altitude_start_m: phase.altitudes_m.0,
            altitude_end_m: phase.altitudes_m.1,
            energy_j: energy,
            mean_power_w: energy / time,
            peak_power_w: peak,
            rotors,
            oei,
            points,
        });
    }
    let total = Totals::of(&phases, &names);
    Ok((MissionReport { mission: mission.name.clone(), trim: options.trim.name(), mass_kg: ac.mass_kg, phases, total }, trims))
}

/// The failure analysis at `c`: the trimmable case of the largest total power (the one the
/// battery must supply), the largest rotor power and torque over all trimmable cases (what
/// the motors must deliver), and the cases with no trim at all.
pub fn one_engine_out(ac: &Aircraft, c: &FlightCondition, options: &MissionOptions, engines_out: usize) -> Result<OeiReport, FailureError> {
    let o = OptimalTrimOptions { criterion: Criterion::MaxThrust, strategy_starts: false, ..Default::default() };
    let a = failures(ac, c, &options.environment, engines_out, &o)?;
    let mut worst: Option<WorstCase> = None;
    let mut untrimmable = Vec::new();
    let (mut max_p, mut max_q, mut max_t) = (0.0f64, 0.0f64, 0.0f64);
    for case in &a.cases {
        match &case.outcome {
            Ok(r) => {
                max_p = max_p.max(r.max_power_w);
                max_q = max_q.max(r.max_torque_nm);
                max_t = max_t.max(r.max_thrust_n);
                let total = r.optimum.trim.total_power_w;
                if worst.as_ref().is_none_or(|w| total > w.total_power_w) {
                    worst = Some(WorstCase {
                        failed: case.failed_names.clone(),
                        total_power_w: total,
                        thrust_ratio: r.thrust_ratio,
                        power_ratio: r.power_ratio,
                    });
                }
            }
            Err(_) => untrimmable.push(case.failed_names.join("+")),
        }
    }
    Ok(OeiReport {
        engines_out,
        worst,
        max_rotor_power_w: max_p,
        max_rotor_torque_nm: max_q,
        max_rotor_thrust_n: max_t,
        untrimmable,
        error: None,
    })
}

impl OeiReport {
    /// The report of an analysis that could not run (its reason as text, for the JSON).
    pub fn failed(engines_out: usize, e: &FailureError) -> Self {
        OeiReport {
            engines_out,
            worst: None,
            max_rotor_power_w: 0.0,
            max_rotor_torque_nm: 0.0,
            max_rotor_thrust_n: 0.0,
            untrimmable: Vec::new(),
            error: Some(e.to_string()),
        }
    }
}
