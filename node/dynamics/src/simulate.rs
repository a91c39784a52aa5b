//! Open-loop response (paper section 8, "OLR"): the aircraft's reaction to a given input
//! history, without feedback. Inputs are the trim inputs plus [`InputProfile`]s (steps,
//! ramps, time tables), held constant over each step (zero-order hold) and integrated with
//! [`Rk4`]. Pure: no I/O; the CSV table parser works on text.
//!
//! Guards: the step must resolve the fastest actuator (RK4 on x' = −x/τ is stable for
//! dt/τ < 2.785; we require dt ≤ 2.5·τ), and a non-finite state stops the run with the step
//! and state that went bad, so no NaN ever reaches an output.

use crate::dynamics::{evaluate, Diagnostics, Environment};
use crate::integrate::Rk4;
use crate::model::{ActuatorMode, Aircraft, Effector};
use crate::state::{RigidBody, ACTUATORS, RIGID_STATES};

/// Largest dt/τ accepted for a first-order actuator (RK4's real-axis stability limit is
/// 2.785; the margin keeps the response free of numerical ringing).
pub const MAX_DT_OVER_TAU: f64 = 2.5;

/// One input change. Profiles combine: a [`InputProfile::Table`] replaces the trim inputs
/// while it is given (the last one listed wins), steps and ramps add their deltas on top.
#[derive(Clone, Debug, PartialEq)]
pub enum InputProfile {
    /// Keep the trim inputs (the default when no profile is given).
    Hold,
    /// `effector` changes by `delta_si` at `time_s` and stays there.
    Step { effector: usize, time_s: f64, delta_si: f64 },
    /// `effector` changes linearly by `delta_si` from `start_s` to `end_s`, then holds.
    Ramp { effector: usize, start_s: f64, end_s: f64, delta_si: f64 },
    /// Absolute values of every effector (SI, effector order) at increasing times,
    /// interpolated linearly, held before the first and after the last time.
    Table { times_s: Vec<f64>, values_si: Vec<Vec<f64>> },
}

/// What to simulate.
#[derive(Clone, Debug, PartialEq)]
pub struct SimulationSpec {
    /// Fixed step, s.
    pub dt_s: f64,
    /// Number of steps; the run ends at `steps · dt_s`.
    pub steps: usize,
    /// Initial state ([`Aircraft::n_states`] long).
    pub initial_state: Vec<f64>,
    /// Inputs before any profile (SI, effector order), usually a trim solution.
    pub trim_inputs: Vec<f64>,
    pub profiles: Vec<InputProfile>,
}

impl SimulationSpec {
    /// A spec running `duration_s` (rounded to whole steps) with the trim inputs held.
    pub fn for_duration(dt_s: f64, duration_s: f64, initial_state: Vec<f64>, trim_inputs: Vec<f64>) -> Self {
        let steps = if dt_s > 0.0 && duration_s.is_finite() && duration_s > 0.0 { (duration_s / dt_s).round() as usize } else { 0 };
        Self { dt_s, steps, initial_state, trim_inputs, profiles: Vec::new() }
    }

    /// The commanded inputs at time `t` (SI), written into `out`.
    pub fn inputs_at(&self, t: f64, out: &mut [f64]) {
        out.copy_from_slice(&self.trim_inputs);
        // A little slack so a change at t = k·dt is seen at step k despite round-off.
        let reached = |at: f64| t + 1e-9 * self.dt_s.abs() >= at;
        for p in &self.profiles {
            if let InputProfile::Table { times_s, values_si } = p {
                table_at(times_s, values_si, t, out);
            }
        }
        for p in &self.profiles {
            match *p {
                InputProfile::Step { effector, time_s, delta_si } if reached(time_s) => {
                    out[effector] += delta_si;
                }
                InputProfile::Ramp { effector, start_s, end_s, delta_si } if reached(start_s) => {
                    let f = if end_s > start_s && !reached(end_s) { ((t - start_s) / (end_s - start_s)).clamp(0.0, 1.0) } else { 1.0 };
                    out[effector] += f * delta_si;
                }
                _ => {}
            }
        }
    }
}

fn table_at(times: &[f64], values: &[Vec<f64>], t: f64, out: &mut [f64]) {
    let Some(last) = times.len().checked_sub(1) else { return };
    let row = |i: usize, f: f64, out: &mut [f64]| {
        for (k, o) in out.iter_mut().enumerate() {
            let a = values[i][k];
            *o = if f == 0.0 { a } else { a + f * (values[i + 1][k] - a) };
        }
    };
    if t <= times[0] {
        row(0, 0.0, out);
    } else if t >= times[last] {
        row(last, 0.0, out);
    } else {
        let i = times.partition_point(|&x| x <= t) - 1;
        row(i, (t - times[i]) / (times[i + 1] - times[i]), out);
    }
}

/// One recorded instant.
#[derive(Clone, Debug, PartialEq)]
pub struct Sample {
    pub time_s: f64,
    pub state: Vec<f64>,
    /// Commanded inputs (SI) at this instant.
    pub inputs: Vec<f64>,
    /// Achieved effector values (SI): the actuator states when the engine runs them, else
    /// the inputs.
    pub effectors: Vec<f64>,
    /// Thrust of each rotor ([`Aircraft::rotors`] order), N.
    pub rotor_thrust_n: Vec<f64>,
    /// Shaft power of each rotor, W.
    pub rotor_power_w: Vec<f64>,
}

impl Sample {
    /// The rigid-body part of the state.
    pub fn rigid_body(&self) -> RigidBody {
        RigidBody::read(&self.state)
    }
}

/// Why a simulation could not start or had to stop.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimulationError {
    #[error("the time step {dt_s} s must be a positive finite number")]
    BadStep { dt_s: f64 },
    #[error("the time step {dt_s} s is too large for the actuator of effector `{effector}` (time constant {tau_s} s): RK4 needs dt ≤ {max} · τ = {limit_s} s", max = MAX_DT_OVER_TAU, limit_s = MAX_DT_OVER_TAU * tau_s)]
    StepTooLarge { dt_s: f64, effector: String, tau_s: f64 },
    #[error("{what} has {got} entries, the aircraft needs {expected}")]
    Length { what: &'static str, got: usize, expected: usize },
    #[error("input profile {index}: {why}")]
    Profile { index: usize, why: String },
    #[error("record_every must be at least 1")]
    RecordEvery,
    #[error("the initial state {index} ({name}) is not finite ({value})")]
    InitialState { index: usize, name: String, value: f64 },
    #[error("the state diverged at step {step} (t = {time_s} s): state {index} ({name}) became {value}")]
    NonFinite { step: usize, time_s: f64, index: usize, name: String, value: f64 },
}

/// Name of state `i` (for messages and tables): `north_m` … `r_rad_s`, then the effector
/// names of the actuator states.
pub fn state_name(ac: &Aircraft, i: usize) -> String {
    const RIGID: [&str; RIGID_STATES] =
        ["north_m", "east_m", "down_m", "u_m_s", "v_m_s", "w_m_s", "qw", "qx", "qy", "qz", "p_rad_s", "q_rad_s", "r_rad_s"];
    let start = ac.element_state_start();
    if i >= start && i < ac.n_states() {
        return ac.element_state_names().get(i - start).cloned().unwrap_or_else(|| format!("state_{i}"));
    }
    match RIGID.get(i) {
        Some(n) => (*n).to_string(),
        None => ac.effectors.get(i - ACTUATORS).map_or_else(|| format!("state_{i}"), |e| format!("actuator `{}`", e.name)),
    }
}

/// A running simulation: the state, the clock and the integrator's buffers. [`simulate`]
/// is a loop over [`Simulator::step`]; benchmarks and step-by-step users call it directly.
#[derive(Clone, Debug)]
pub struct Simulator<'a> {
    ac: &'a Aircraft,
    env: Environment,
    spec: &'a SimulationSpec,
    rk4: Rk4,
    x: Vec<f64>,
    /// The state before the last step, restored when the step fails.
    prev: Vec<f64>,
    u: Vec<f64>,
    step: usize,
}

impl<'a> Simulator<'a> {
    /// Checks the spec against the aircraft; the state starts at `spec.initial_state`.
    pub fn new(ac: &'a Aircraft, env: &Environment, spec: &'a SimulationSpec) -> Result<Self, SimulationError> {
        check(ac, spec)?;
        let mut u = vec![0.0; ac.n_effectors()];
        spec.inputs_at(0.0, &mut u);
        Ok(Self {
            ac,
            env: *env,
            spec,
            rk4: Rk4::for_aircraft(ac),
            x: spec.initial_state.clone(),
            prev: spec.initial_state.clone(),
            u,
            step: 0,
        })
    }

    /// Steps taken so far.
    pub fn steps_done(&self) -> usize {
        self.step
    }

    pub fn time_s(&self) -> f64 {
        self.step as f64 * self.spec.dt_s
    }

    pub fn state(&self) -> &[f64] {
        &self.x
    }

    /// Advances one step with the inputs of the current time held; fails (leaving the
    /// state before the step) when any state becomes non-finite.
    pub fn step(&mut self) -> Result<(), SimulationError> {
        self.spec.inputs_at(self.time_s(), &mut self.u);
        self.prev.copy_from_slice(&self.x);
        self.rk4.step(self.ac, &mut self.x, &self.u, &self.env, self.spec.dt_s);
        self.step += 1;
        if let Some(index) = self.x.iter().position(|v| !v.is_finite()) {
            let value = self.x[index];
            self.x.copy_from_slice(&self.prev);
            self.step -= 1;
            return Err(SimulationError::NonFinite {
                step: self.step + 1,
                time_s: (self.step + 1) as f64 * self.spec.dt_s,
                index,
                name: state_name(self.ac, index),
                value,
            });
        }
        Ok(())
    }

    /// The sample at the current time (evaluates the model once for the rotor loads).
    pub fn sample(&mut self, diag: &mut Diagnostics) -> Sample {
        let t = self.time_s();
        self.spec.inputs_at(t, &mut self.u);
        let mut dx = vec![0.0; self.x.len()];
        evaluate(self.ac, &self.x, &self.u, &self.env, &mut dx, diag);
        let n = self.ac.n_effectors();
        let effectors = match self.ac.actuator_mode {
            ActuatorMode::Internal => self.x[ACTUATORS..ACTUATORS + n].to_vec(),
            ActuatorMode::External => self.u.clone(),
        };
        Sample {
            time_s: t,
            state: self.x.clone(),
            inputs: self.u.clone(),
            effectors,
            rotor_thrust_n: diag.rotors.iter().map(|r| r.thrust_n).collect(),
            rotor_power_w: diag.rotors.iter().map(|r| r.power_w).collect(),
        }
    }
}

/// Runs `spec`, recording the initial instant, every `record_every`-th step and the last.
pub fn simulate(ac: &Aircraft, env: &Environment, spec: &SimulationSpec, record_every: usize) -> Result<Vec<Sample>, SimulationError> {
    if record_every == 0 {
        return Err(SimulationError::RecordEvery);
    }
    let mut sim = Simulator::new(ac, env, spec)?;
    let mut diag = Diagnostics::new(ac);
    let mut out = Vec::with_capacity(spec.steps / record_every + 2);
    out.push(sim.sample(&mut diag));
    for k in 1..=spec.steps {
        sim.step()?;
        if k % record_every == 0 || k == spec.steps {
            out.push(sim.sample(&mut diag));
        }
    }
    Ok(out)
}

fn check(ac: &Aircraft, spec: &SimulationSpec) -> Result<(), SimulationError> {
    let dt = spec.dt_s;
    if !(dt.is_finite() && dt > 0.0) {
        return Err(SimulationError::BadStep { dt_s: dt });
    }
    if ac.actuator_mode == ActuatorMode::Internal {
        if let Some(e) = fastest_actuator(&ac.effectors) {
            let tau = e.actuator.time_constant_s;
            if dt > MAX_DT_OVER_TAU * tau {
                return Err(SimulationError::StepTooLarge { dt_s: dt, effector: e.name.clone(), tau_s: tau });
            }
        }
    }
    let length = |what, got, expected| {
        if got == expected {
            Ok(())
        } else {
            Err(SimulationError::Length { what, got, expected })
        }
    };
    length("the initial state", spec.initial_state.len(), ac.n_states())?;
    length("the trim inputs", spec.trim_inputs.len(), ac.n_effectors())?;
    if let Some((index, &value)) = spec.initial_state.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(SimulationError::InitialState { index, name: state_name(ac, index), value });
    }
    if let Some(i) = spec.trim_inputs.iter().position(|v| !v.is_finite()) {
        return Err(SimulationError::Profile { index: 0, why: format!("trim input of `{}` is not finite", ac.effectors[i].name) });
    }
    let n = ac.n_effectors();
    for (index, p) in spec.profiles.iter().enumerate() {
        let bad = |why: String| Err(SimulationError::Profile { index, why });
        let effector_ok = |e: usize| e < n;
        match p {
            InputProfile::Hold => {}
            InputProfile::Step { effector, time_s, delta_si } => {
                if !effector_ok(*effector) {
                    return bad(format!("effector index {effector} out of range (the aircraft has {n})"));
                }
                if !time_s.is_finite() || !delta_si.is_finite() {
                    return bad("step time and size must be finite".into());
                }
            }
            InputProfile::Ramp { effector, start_s, end_s, delta_si } => {
                if !effector_ok(*effector) {
                    return bad(format!("effector index {effector} out of range (the aircraft has {n})"));
                }
                if !(start_s.is_finite() && end_s.is_finite() && delta_si.is_finite()) {
                    return bad("ramp times and size must be finite".into());
                }
                if end_s < start_s {
                    return bad(format!("the ramp ends ({end_s} s) before it starts ({start_s} s)"));
                }
            }
            InputProfile::Table { times_s, values_si } => {
                if times_s.is_empty() || times_s.len() != values_si.len() {
                    return bad(format!("a table needs one row of values per time ({} times, {} rows)", times_s.len(), values_si.len()));
                }
                if let Some(i) = times_s.iter().position(|t| !t.is_finite()) {
                    return bad(format!("table time {} is not finite (row {})", times_s[i], i + 1));
                }
                if let Some(i) = times_s.windows(2).position(|w| w[1] <= w[0]) {
                    return bad(format!("table times must increase strictly (row {})", i + 2));
                }
                if let Some(i) = values_si.iter().position(|r| r.len() != n || r.iter().any(|v| !v.is_finite())) {
                    return bad(format!("table row {} needs {n} finite values", i + 1));
                }
            }
        }
    }
    Ok(())
}

/// The effector whose actuator has the smallest time constant.
pub fn fastest_actuator(effectors: &[Effector]) -> Option<&Effector> {
    effectors.iter().min_by(|a, b| a.actuator.time_constant_s.total_cmp(&b.actuator.time_constant_s))
}

/// An effector time table read from CSV: the columns it gives, in SI.
#[derive(Clone, Debug, PartialEq)]
pub struct EffectorTable {
    pub times_s: Vec<f64>,
    /// Effector index of each value column.
    pub columns: Vec<usize>,
    /// Per row, one SI value per column.
    pub values_si: Vec<Vec<f64>>,
}

impl EffectorTable {
    /// The table as a profile over every effector: the effectors it does not give keep
    /// `base` (SI, usually the trim inputs).
    pub fn to_profile(&self, base: &[f64]) -> InputProfile {
        let values_si = self
            .values_si
            .iter()
            .map(|row| {
                let mut all = base.to_vec();
                for (c, &e) in self.columns.iter().enumerate() {
                    all[e] = row[c];
                }
                all
            })
            .collect();
        InputProfile::Table { times_s: self.times_s.clone(), values_si }
    }
}

/// A problem in an effector table, at a 1-based line and column (field number).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("line {line}, column {column}: {message}")]
pub struct TableError {
    pub line: usize,
    pub column: usize,
    pub message: String,
}

/// Parses an effector time table: a header `time_s,<effector>,…` naming any subset of the
/// effectors in any order, each either by its name (values in the file's unit) or as
/// `<name>_<unit>` with a unit its kind allows (`rotor_1_rpm`, `tilt_rad`); then one row
/// per time, strictly increasing. Blank lines and lines starting with `#` are skipped.
pub fn parse_effector_table(text: &str, effectors: &[Effector]) -> Result<EffectorTable, TableError> {
    let err = |line, column, message: String| TableError { line, column, message };
    let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l.trim())).filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
    let Some((hline, header)) = lines.next() else {
        return Err(err(1, 1, "the table is empty: expected a header `time_s,<effector>,...`".into()));
    };
    let names: Vec<&str> = header.split(',').map(str::trim).collect();
    if names[0] != "time_s" {
        return Err(err(hline, 1, format!("the first column must be `time_s`, got `{}`", names[0])));
    }
    let mut columns = Vec::new();
    let mut scales = Vec::new();
    for (c, name) in names.iter().enumerate().skip(1) {
        let Some((e, scale)) = resolve_column(name, effectors) else {
            let known: Vec<String> = effectors.iter().map(|e| format!("{}_{}", e.name, e.unit)).collect();
            return Err(err(
                hline,
                c + 1,
                format!("`{name}` names no effector (expected <effector> or <effector>_<unit>, e.g. {})", known.join(", ")),
            ));
        };
        if let Some(first) = columns.iter().position(|&x| x == e) {
            return Err(err(hline, c + 1, format!("effector `{}` is given twice (also column {})", effectors[e].name, first + 2)));
        }
        columns.push(e);
        scales.push(scale);
    }
    if columns.is_empty() {
        return Err(err(hline, 2, "the header names no effector column after `time_s`".into()));
    }
    let mut times_s: Vec<f64> = Vec::new();
    let mut values_si = Vec::new();
    for (line, row) in lines {
        let fields: Vec<&str> = row.split(',').map(str::trim).collect();
        if fields.len() != names.len() {
            return Err(err(
                line,
                fields.len().min(names.len()) + 1,
                format!("expected {} fields as in the header, got {}", names.len(), fields.len()),
            ));
        }
        let mut numbers = Vec::with_capacity(fields.len());
        for (c, f) in fields.iter().enumerate() {
            let v: f64 = f.parse().map_err(|_| err(line, c + 1, format!("`{f}` is not a number")))?;
            if !v.is_finite() {
                return Err(err(line, c + 1, format!("{v} is not a finite number")));
            }
            numbers.push(v);
        }
        let t = numbers[0];
        if let Some(&prev) = times_s.last() {
            if t <= prev {
                return Err(err(line, 1, format!("time {t} s does not increase (previous row {prev} s)")));
            }
        }
        times_s.push(t);
        values_si.push(numbers[1..].iter().zip(&scales).map(|(v, s)| v * s).collect());
    }
    if times_s.is_empty() {
        return Err(err(hline, 1, "the table has a header but no rows".into()));
    }
    Ok(EffectorTable { times_s, columns, values_si })
}

/// Effector index and SI scale of a header field.
fn resolve_column(name: &str, effectors: &[Effector]) -> Option<(usize, f64)> {
    if let Some(i) = effectors.iter().position(|e| e.name == name) {
        return Some((i, effectors[i].scale));
    }
    effectors.iter().enumerate().find_map(|(i, e)| {
        let unit = name.strip_prefix(e.name.as_str())?.strip_prefix('_')?;
        crate::description::unit_scale(e.kind, unit).map(|s| (i, s))
    })
}
