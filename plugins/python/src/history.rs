//! `vtol.simulate`: the open-loop response from a trim point (or rest) with effector steps
//! and ramps, as `vtol simulate` computes it, returned as arrays of the history. Its
//! `table` holds the columns of the command's CSV, computed the same way, so the two are
//! equal bit for bit.

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use vtol_dynamics::prelude::{Aircraft, Environment, History, InputProfile, InputSchedule, Sample, Simulation};
use vtol_dynamics::simulation::csv_header;

use crate::aircraft::{PyAircraft, TrimPoint};
use crate::arrays::{array1, array2, vector};
use crate::condition::Condition;
use crate::errors::IntoPy;

/// Most rows of history one call records (each holds the state, commands, effector
/// states and rotor outputs: a few hundred bytes, so at most a few GB).
const MAX_ROWS: usize = 10_000_000;

fn profile(ac: &Aircraft, name: &str, delta_file_units: f64) -> PyResult<(usize, f64)> {
    let i = ac.effector_index(name).ok_or_else(|| {
        let names: Vec<&str> = ac.effectors.iter().map(|e| e.name.as_str()).collect();
        pyo3::exceptions::PyKeyError::new_err(format!("no effector `{name}` (the aircraft has: {})", names.join(", ")))
    })?;
    if !delta_file_units.is_finite() {
        return Err(PyValueError::new_err(format!("the change of `{name}` must be finite, got {delta_file_units}")));
    }
    Ok((i, ac.effectors[i].to_si(delta_file_units)))
}

/// Simulates `aircraft` for `duration` s (or exactly `n_steps` steps) of `dt`, from the trim
/// at `speed` (or at rest, effectors at their references, when `speed` is None), with
/// effector `steps` `[(effector, delta, time_s)]` and `ramps` `[(effector, delta, t0, t1)]`
/// (deltas in the effector's file unit), in a steady `wind_ned`, recording every `every`-th
/// step (and the last). Returns a dict of arrays: `time_s`, `state`, `inputs`, `effectors`,
/// `rotor_thrust_n`, `rotor_power_w`, `columns` and `table` (the CSV of `vtol simulate`),
/// and `trim` (the `TrimPoint` started from, or None).
#[pyfunction]
#[pyo3(signature = (aircraft, duration = 10.0, dt = 0.004, *, speed = None, steps = None, ramps = None, wind_ned = None, every = 1, n_steps = None, climb_rate = None, climb_angle_deg = None, sideslip_deg = 0.0, turn_rate_deg_s = 0.0, altitude = None, controls = "all", isa_offset_k = 0.0))]
#[allow(clippy::too_many_arguments)]
pub fn simulate<'py>(
    py: Python<'py>,
    aircraft: &PyAircraft,
    duration: f64,
    dt: f64,
    speed: Option<f64>,
    steps: Option<Vec<(String, f64, f64)>>,
    ramps: Option<Vec<(String, f64, f64, f64)>>,
    wind_ned: Option<&Bound<'py, PyAny>>,
    every: usize,
    n_steps: Option<usize>,
    climb_rate: Option<f64>,
    climb_angle_deg: Option<f64>,
    sideslip_deg: f64,
    turn_rate_deg_s: f64,
    altitude: Option<f64>,
    controls: &str,
    isa_offset_k: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let c = Condition { climb_rate, climb_angle_deg, sideslip_deg, turn_rate_deg_s, altitude, controls: controls.into(), isa_offset_k };
    let ac = &aircraft.internal;
    let still_air = c.environment()?;
    let wind = match wind_ned {
        Some(w) => {
            let w = vector(w, "wind_ned", 3)?;
            glam_vec([w[0], w[1], w[2]])
        }
        None => glam_vec([0.0; 3]),
    };
    let env = Environment { wind_ned: wind, ..still_air };
    if every == 0 {
        return Err(PyValueError::new_err("every must be at least 1"));
    }
    // The engine's front door runs it, as `vtol simulate` does: the start, the schedule, the
    // recorded history (vtol_dynamics::simulation::history).
    let mut sim = Simulation::new(ac.clone(), dt).py()?;
    sim.set_environment(env).py()?;
    let trim = match speed {
        Some(speed) => {
            let t = c.trim_one(&aircraft.external, speed, &still_air)?;
            sim.start_from_still_air_trim(&t).py()?;
            Some(TrimPoint::new(&aircraft.external, t))
        }
        None => {
            sim.start_at_rest(altitude.unwrap_or(ac.description.envelope.altitude_m)).py()?;
            None
        }
    };
    let steps_total = match n_steps {
        Some(n) => n,
        None if duration.is_finite() && duration >= 0.0 => Simulation::steps_in(duration, dt),
        None => return Err(PyValueError::new_err(format!("duration {duration}: must be a finite time ≥ 0"))),
    };
    if steps_total / every > MAX_ROWS {
        return Err(PyValueError::new_err(format!(
            "{steps_total} steps recorded every {every} would make more than {MAX_ROWS} rows of history: record less often (every=) or simulate less"
        )));
    }
    let mut schedule = InputSchedule::hold(sim.commands().to_vec());
    for (name, delta, time_s) in steps.unwrap_or_default() {
        let (effector, delta_si) = profile(ac, &name, delta)?;
        if !time_s.is_finite() {
            return Err(PyValueError::new_err("a step's time must be finite"));
        }
        schedule.profiles.push(InputProfile::Step { effector, time_s, delta_si });
    }
    for (name, delta, start_s, end_s) in ramps.unwrap_or_default() {
        let (effector, delta_si) = profile(ac, &name, delta)?;
        if !(start_s.is_finite() && end_s.is_finite() && end_s >= start_s) {
            return Err(PyValueError::new_err(format!("the ramp of `{name}` must have finite times with t1 ≥ t0, got {start_s}..{end_s}")));
        }
        schedule.profiles.push(InputProfile::Ramp { effector, start_s, end_s, delta_si });
    }
    let History { samples: rows, .. } = sim.run_history(steps_total, &schedule, Some(every)).py()?;

    let ac = sim.aircraft();
    let k = rows.len();
    let d = PyDict::new(py);
    let grid = |f: &dyn Fn(&Sample) -> &[f64]| {
        let cols = f(&rows[0]).len();
        array2(py, k, cols, |i, j| f(&rows[i])[j])
    };
    d.set_item("time_s", array1(py, &rows.iter().map(|r| r.time_s).collect::<Vec<_>>()))?;
    d.set_item("state", grid(&|r| &r.state))?;
    d.set_item("inputs", grid(&|r| &r.inputs))?;
    d.set_item("effectors", grid(&|r| &r.effectors))?;
    d.set_item("rotor_thrust_n", grid(&|r| &r.rotor_thrust_n))?;
    d.set_item("rotor_power_w", grid(&|r| &r.rotor_power_w))?;
    let names = csv_header(ac);
    let table: Vec<Vec<f64>> = rows.iter().map(|r| r.csv_row(ac)).collect();
    d.set_item("table", array2(py, k, names.len(), |i, j| table[i][j]))?;
    d.set_item("columns", names)?;
    d.set_item("trim", trim.map(|t| Py::new(py, t)).transpose()?)?;
    Ok(d)
}

fn glam_vec(v: [f64; 3]) -> glam::DVec3 {
    glam::DVec3::from_array(v)
}
