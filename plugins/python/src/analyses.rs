//! The design analyses of the paper (sections 6 to 10) as `vtol sweep`, `vtol failures`,
//! `vtol attainable`, `vtol trim --optimal` and `vtol fit-airfoil` call them, returning
//! plain data: dicts, lists, floats and numpy arrays.

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use vtol_dynamics::aero::airfoil_fit::{fit_airfoil as fit, parse_polar};
use vtol_dynamics::analysis::attainable::{attainable as attainable_set, axis_index, default_effectors, normalised, AXES};
use vtol_dynamics::analysis::failures::failures as failure_cases;
use vtol_dynamics::analysis::optimal_trim::{optimal_trim as optimise, Criterion, Method, OptimalTrimOptions};
use vtol_dynamics::analysis::sweep::sweep as sweep_parameter;
use vtol_dynamics::prelude::{parse_overrides, Environment, TrimControls, TrimOptions};
use vtol_dynamics::trim::trim;

use crate::aircraft::{PyAircraft, TrimPoint};
use crate::arrays::{array1, array2};
use crate::condition::Condition;
use crate::errors::{chain, IntoPy, TrimError, VtolError};

fn criterion(name: &str) -> PyResult<Criterion> {
    match name {
        "power" => Ok(Criterion::Power),
        "max_thrust" => Ok(Criterion::MaxThrust),
        "max_torque" => Ok(Criterion::MaxTorque),
        other => Err(PyValueError::new_err(format!("criterion must be \"power\", \"max_thrust\" or \"max_torque\", got {other:?}"))),
    }
}

fn condition(climb_rate: Option<f64>, altitude: Option<f64>, controls: &str, isa_offset_k: f64) -> Condition {
    Condition {
        climb_rate,
        climb_angle_deg: None,
        sideslip_deg: 0.0,
        turn_rate_deg_s: 0.0,
        altitude,
        controls: controls.into(),
        isa_offset_k,
    }
}

fn check_speed(speed: f64) -> PyResult<()> {
    if speed.is_finite() && speed >= 0.0 {
        Ok(())
    } else {
        Err(PyValueError::new_err(format!("speed {speed}: must be a finite speed ≥ 0 m/s")))
    }
}

/// The fixed strategies of Figure 15 that the file's mixers allow (as `vtol trim --optimal`).
fn strategies(modes: &[String]) -> Vec<(String, TrimOptions)> {
    let m = |v: &[&String]| TrimControls::Mixers(v.iter().map(|s| s.to_string()).collect());
    let mut out = Vec::new();
    for mode in modes {
        out.push((format!("{mode} mixers"), TrimOptions { controls: m(&[mode]), ..TrimOptions::default() }));
    }
    if modes.len() > 1 {
        let all: Vec<&String> = modes.iter().collect();
        out.push((format!("{} mixers", modes.join("+")), TrimOptions { controls: m(&all), ..TrimOptions::default() }));
        out.push((
            format!("{} mixers, pitch level", modes.join("+")),
            TrimOptions { controls: m(&all), free_pitch: false, ..TrimOptions::default() },
        ));
    }
    out.push(("all effectors (min-norm)".into(), TrimOptions::default()));
    out
}

/// Optimal trim over speeds (paper section 6, Figure 15): at each airspeed the total power
/// of every fixed trim strategy the file's mixers allow, and the optimum of `criterion`
/// (`power`, `max_thrust`, `max_torque`) over all effectors with free pitch, by the
/// paper's kernel search (`method="kernel"`) or the reference SQP (`"sqp"`). Returns one
/// dict per speed: `airspeed_m_s`, `strategies` (dicts with `strategy`, `trimmed`,
/// `total_power_w`, `pitch_deg` or `error`) and `optimal` (`trim` a `TrimPoint`,
/// `criterion_value`, `minimum_norm_value`, `total_power_w`, `pitch_deg`; or `error`).
#[pyfunction]
#[pyo3(signature = (aircraft, speeds, *, criterion = "power", method = "kernel", climb_rate = None, altitude = None))]
pub fn optimal_trim<'py>(
    py: Python<'py>,
    aircraft: &PyAircraft,
    speeds: Vec<f64>,
    criterion: &str,
    method: &str,
    climb_rate: Option<f64>,
    altitude: Option<f64>,
) -> PyResult<Bound<'py, PyList>> {
    let method = match method {
        "kernel" => Method::Kernel,
        "sqp" => Method::Sqp,
        other => return Err(PyValueError::new_err(format!("method must be \"kernel\" or \"sqp\", got {other:?}"))),
    };
    let opts = OptimalTrimOptions { criterion: self::criterion(criterion)?, method, ..Default::default() };
    let ac = &aircraft.external;
    let env = Environment::default();
    let c = condition(climb_rate, altitude, "all", 0.0);
    let modes: Vec<String> = ac.description.mixers.keys().cloned().collect();
    let strats = strategies(&modes);
    let out = PyList::empty(py);
    for &s in &speeds {
        check_speed(s)?;
        let fc = c.at_py(ac, s)?;
        let point = PyDict::new(py);
        point.set_item("airspeed_m_s", s)?;
        let list = PyList::empty(py);
        for (name, o) in &strats {
            let d = PyDict::new(py);
            d.set_item("strategy", name)?;
            match trim(ac, &fc, &env, o) {
                Ok(t) => {
                    d.set_item("trimmed", true)?;
                    d.set_item("total_power_w", t.total_power_w)?;
                    d.set_item("pitch_deg", t.pitch_rad.to_degrees())?;
                }
                Err(e) => {
                    d.set_item("trimmed", false)?;
                    d.set_item("error", chain(&e))?;
                }
            }
            list.append(d)?;
        }
        point.set_item("strategies", list)?;
        let o = py.detach(|| optimise(ac, &fc, &env, &opts));
        let d = PyDict::new(py);
        match o {
            Ok(o) => {
                d.set_item("trimmed", true)?;
                d.set_item("criterion_value", o.value)?;
                d.set_item("minimum_norm_value", o.minimum_norm_value)?;
                d.set_item("total_power_w", o.trim.total_power_w)?;
                d.set_item("pitch_deg", o.trim.pitch_rad.to_degrees())?;
                d.set_item("trim", Py::new(py, TrimPoint::new(ac, o.trim))?)?;
            }
            Err(e) => {
                d.set_item("trimmed", false)?;
                d.set_item("error", chain(&e))?;
            }
        }
        point.set_item("optimal", d)?;
        out.append(point)?;
    }
    Ok(out)
}

/// Every combination of `engines_out` failed lifting rotors (paper sections 6 and 10,
/// Figure 16), worst first, each redistributed by the optimal trim of `criterion`.
/// Returns a dict: `nominal` (all engines operative: `max_thrust_n`, `max_torque_nm`,
/// `max_power_w`, `total_power_w`) and `cases` (dicts with `failed` names, `trimmed`, the
/// maxima, the ratios to the nominal ones, `total_power_w`, `pitch_deg`, `roll_deg`, or
/// `error`).
#[pyfunction]
#[pyo3(signature = (aircraft, engines_out, speed = 0.0, *, criterion = "max_thrust", climb_rate = None, altitude = None, controls = "all"))]
#[allow(clippy::too_many_arguments)]
pub fn failures<'py>(
    py: Python<'py>,
    aircraft: &PyAircraft,
    engines_out: usize,
    speed: f64,
    criterion: &str,
    climb_rate: Option<f64>,
    altitude: Option<f64>,
    controls: &str,
) -> PyResult<Bound<'py, PyDict>> {
    check_speed(speed)?;
    let ac = &aircraft.external;
    let c = condition(climb_rate, altitude, controls, 0.0);
    let fc = c.at_py(ac, speed)?;
    let opts =
        OptimalTrimOptions { criterion: self::criterion(criterion)?, strategy_starts: false, trim: c.options(), ..Default::default() };
    let env = Environment::default();
    let a = py.detach(|| failure_cases(ac, &fc, &env, engines_out, &opts)).map_err(|e| VtolError::new_err(chain(&e)))?;
    let d = PyDict::new(py);
    let n = PyDict::new(py);
    n.set_item("max_thrust_n", a.nominal.max_thrust_n)?;
    n.set_item("max_torque_nm", a.nominal.max_torque_nm)?;
    n.set_item("max_power_w", a.nominal.max_power_w)?;
    n.set_item("total_power_w", a.nominal.optimum.trim.total_power_w)?;
    d.set_item("nominal", n)?;
    let cases = PyList::empty(py);
    for k in &a.cases {
        let e = PyDict::new(py);
        e.set_item("failed", k.failed_names.clone())?;
        match &k.outcome {
            Ok(r) => {
                e.set_item("trimmed", true)?;
                e.set_item("max_thrust_n", r.max_thrust_n)?;
                e.set_item("max_torque_nm", r.max_torque_nm)?;
                e.set_item("max_power_w", r.max_power_w)?;
                e.set_item("thrust_ratio", r.thrust_ratio)?;
                e.set_item("torque_ratio", r.torque_ratio)?;
                e.set_item("power_ratio", r.power_ratio)?;
                e.set_item("total_power_w", r.optimum.trim.total_power_w)?;
                e.set_item("pitch_deg", r.optimum.trim.pitch_rad.to_degrees())?;
                e.set_item("roll_deg", r.optimum.trim.roll_rad.to_degrees())?;
            }
            Err(err) => {
                e.set_item("trimmed", false)?;
                e.set_item("error", err)?;
            }
        }
        cases.append(e)?;
    }
    d.set_item("cases", cases)?;
    Ok(d)
}

/// The attainable set of control accelerations at the trim at `speed` (paper sections 7
/// and 10): per axis (`du dv dw dp dq dr`) the range and authority, the vertices and the
/// control-effectiveness columns `b`, and the zonogon of the two `axes`. With `baseline`
/// (overrides, e.g. `{"lift_rotors.cant_deg": 0}`) also the authority normalised by the
/// baseline's.
#[pyfunction]
#[pyo3(signature = (aircraft, speed = 0.0, *, axes = ("roll".to_string(), "yaw".to_string()), baseline = None, climb_rate = None, altitude = None, controls = "all"))]
#[allow(clippy::too_many_arguments)]
pub fn attainable<'py>(
    py: Python<'py>,
    aircraft: &PyAircraft,
    speed: f64,
    axes: (String, String),
    baseline: Option<&Bound<'py, PyDict>>,
    climb_rate: Option<f64>,
    altitude: Option<f64>,
    controls: &str,
) -> PyResult<Bound<'py, PyDict>> {
    check_speed(speed)?;
    let (i, j) = (axis_index(&axes.0), axis_index(&axes.1));
    let (i, j) = (i.map_err(|e| PyValueError::new_err(chain(&e)))?, j.map_err(|e| PyValueError::new_err(chain(&e)))?);
    let c = condition(climb_rate, altitude, controls, 0.0);
    let env = c.environment()?;
    let compute = |ac: &vtol_dynamics::prelude::Aircraft| -> PyResult<_> {
        let fc = c.at_py(ac, speed)?;
        let t = trim(ac, &fc, &env, &c.options()).map_err(|e| TrimError::new_err(format!("cannot trim at {speed} m/s: {}", chain(&e))))?;
        attainable_set(ac, &t, &env, &default_effectors(ac)).map_err(|e| VtolError::new_err(chain(&e)))
    };
    let a = compute(&aircraft.external)?;
    let d = PyDict::new(py);
    d.set_item("axes", AXES.to_vec())?;
    d.set_item("effectors", a.names.clone())?;
    d.set_item("min", array1(py, &a.min))?;
    d.set_item("max", array1(py, &a.max))?;
    d.set_item("centre", array1(py, &a.centre))?;
    d.set_item("authority", array1(py, &a.authority))?;
    d.set_item("vertex_min", array1(py, &a.vertex_min))?;
    d.set_item("vertex_max", array1(py, &a.vertex_max))?;
    d.set_item("b", array2(py, a.b.len(), 6, |r, k| a.b[r][k]))?;
    d.set_item("vertices", array2(py, a.vertices.len(), 6, |r, k| a.vertices[r][k]))?;
    let poly = a.zonogon(i, j);
    d.set_item("zonogon", array2(py, poly.len(), 2, |r, k| if k == 0 { poly[r].0 } else { poly[r].1 }))?;
    if let Some(b) = baseline {
        let mut set = Vec::new();
        for (k, v) in b.iter() {
            let value: String = match v.extract::<String>() {
                Ok(s) => s,
                Err(_) => v.str()?.extract()?,
            };
            set.push(format!("{}={value}", k.extract::<String>()?));
        }
        let overrides = parse_overrides(&set).py()?;
        let (_, base) = vtol_dynamics::prelude::load_aircraft(
            &aircraft.text,
            &aircraft.source,
            &overrides,
            vtol_dynamics::prelude::ActuatorMode::External,
        )
        .py()?;
        let base = compute(&base)?;
        let norm: Vec<f64> = normalised(&a, &base).iter().map(|v| v.unwrap_or(f64::NAN)).collect();
        d.set_item("normalised_authority", array1(py, &norm))?;
    }
    Ok(d)
}

/// A design-parameter sweep (paper section 10): the trim and eigenmodes at `speed` for
/// each value of the description's numeric field `parameter` (a dotted path, as `set`
/// takes it). Returns one dict per value: `value`, `trimmed`, `total_power_w`, `pitch_deg`,
/// `roll_deg`, `modes` (dicts: `eigenvalue_re`, `eigenvalue_im`, `label`, `damping_ratio`,
/// `natural_frequency_rad_s`), or `error`.
#[pyfunction]
#[pyo3(signature = (aircraft, parameter, values, speed = 0.0, *, climb_rate = None, altitude = None, controls = "all"))]
#[allow(clippy::too_many_arguments)]
pub fn sweep<'py>(
    py: Python<'py>,
    aircraft: &PyAircraft,
    parameter: &str,
    values: Vec<f64>,
    speed: f64,
    climb_rate: Option<f64>,
    altitude: Option<f64>,
    controls: &str,
) -> PyResult<Bound<'py, PyList>> {
    check_speed(speed)?;
    let c = condition(climb_rate, altitude, controls, 0.0);
    let env = c.environment()?;
    let fc = c.at_py(&aircraft.external, speed)?;
    let base = parse_overrides(&aircraft.set).py()?;
    let opts = c.options();
    let points = py
        .detach(|| sweep_parameter(&aircraft.text, &aircraft.source, &base, parameter, &values, &fc, &env, &opts))
        .map_err(|e| VtolError::new_err(chain(&e)))?;
    let out = PyList::empty(py);
    for p in &points {
        let d = PyDict::new(py);
        d.set_item("value", p.value)?;
        match &p.outcome {
            Ok(s) => {
                d.set_item("trimmed", true)?;
                d.set_item("total_power_w", s.total_power_w)?;
                d.set_item("pitch_deg", s.trim.pitch_rad.to_degrees())?;
                d.set_item("roll_deg", s.trim.roll_rad.to_degrees())?;
                let modes = PyList::empty(py);
                for m in &s.modes {
                    let md = PyDict::new(py);
                    md.set_item("eigenvalue_re", m.eigenvalue_re)?;
                    md.set_item("eigenvalue_im", m.eigenvalue_im)?;
                    md.set_item("label", &m.label)?;
                    md.set_item("damping_ratio", m.damping_ratio)?;
                    md.set_item("natural_frequency_rad_s", m.natural_frequency_rad_s)?;
                    modes.append(md)?;
                }
                d.set_item("modes", modes)?;
            }
            Err(e) => {
                d.set_item("trimmed", false)?;
                d.set_item("error", e)?;
            }
        }
        out.append(d)?;
    }
    Ok(out)
}

/// Fits the 13-parameter analytic full-range airfoil (paper 5.3) to a polar: `polar` is an
/// array of rows `(alpha_deg, cl, cd[, cm])`, or the text of a polar file (OpenFOAM
/// `(alpha cl cd)` lines, a CACTUS table at `reynolds`, or whitespace columns). Returns a
/// dict: `airfoil` (the 13 parameters by name), `rms_cl`, `rms_cd`, `max_abs_cl`,
/// `max_abs_cd`, `points`.
#[pyfunction]
#[pyo3(signature = (polar, *, reynolds = None))]
pub fn fit_airfoil<'py>(py: Python<'py>, polar: &Bound<'py, PyAny>, reynolds: Option<f64>) -> PyResult<Bound<'py, PyDict>> {
    let rows: Vec<[f64; 4]> = if let Ok(text) = polar.extract::<String>() {
        parse_polar(&text, reynolds).map_err(|e| PyValueError::new_err(chain(&e)))?
    } else {
        let v: Vec<Vec<f64>> = polar.call_method0("tolist").and_then(|l| l.extract()).or_else(|_| polar.extract())?;
        v.iter()
            .map(|r| match r.len() {
                3 => Ok([r[0], r[1], r[2], 0.0]),
                4 => Ok([r[0], r[1], r[2], r[3]]),
                n => Err(PyValueError::new_err(format!("polar must have shape (rows, 3) or (rows, 4), got a row of {n}"))),
            })
            .collect::<PyResult<_>>()?
    };
    if rows.is_empty() {
        return Err(PyValueError::new_err("the polar has no rows `alpha cl cd`"));
    }
    let f = fit(&rows).map_err(|e| VtolError::new_err(chain(&e)))?;
    let a = &f.airfoil;
    let p = PyDict::new(py);
    for (k, v) in [
        ("cn1", a.cn1),
        ("cn2", a.cn2),
        ("cn3", a.cn3),
        ("cn4", a.cn4),
        ("relative_thickness", a.relative_thickness),
        ("drag_at_90", a.drag_at_90),
        ("friction_drag", a.friction_drag),
        ("angle_of_attack_no_lift_deg", a.angle_of_attack_no_lift_deg),
        ("lift_slope_per_rad", a.lift_slope_per_rad),
        ("linear_lift_range_deg", a.linear_lift_range_deg),
        ("drag_bucket_drop", a.drag_bucket_drop),
        ("linear_range_flatness", a.linear_range_flatness),
        ("linear_range_center_deg", a.linear_range_center_deg),
    ] {
        p.set_item(k, v)?;
    }
    let d = PyDict::new(py);
    d.set_item("airfoil", p)?;
    d.set_item("rms_cl", f.rms_cl)?;
    d.set_item("rms_cd", f.rms_cd)?;
    d.set_item("max_abs_cl", f.max_cl)?;
    d.set_item("max_abs_cd", f.max_cd)?;
    d.set_item("points", f.points)?;
    Ok(d)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(optimal_trim, m)?)?;
    m.add_function(wrap_pyfunction!(failures, m)?)?;
    m.add_function(wrap_pyfunction!(attainable, m)?)?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    m.add_function(wrap_pyfunction!(fit_airfoil, m)?)?;
    Ok(())
}
