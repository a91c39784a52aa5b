//! `vtol.Aircraft`: a description loaded and built, its effectors, and the analyses at one
//! flight condition (trim, linearization) that return plain data with numpy arrays.

use std::path::PathBuf;

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use vtol_dynamics::description::EffectorKind;
use vtol_dynamics::linearize::linearize;
use vtol_dynamics::modes::modes;
use vtol_dynamics::prelude::{load_aircraft, parse_overrides, ActuatorMode, Aircraft, SimulationError, TrimResult};
use vtol_dynamics::units::rad_s_to_rpm;

use crate::arrays::{array1, array2};
use crate::condition::Condition;
use crate::errors::IntoPy;

/// An aircraft description (TOML) loaded with `set` overrides and built.
///
/// `Aircraft.load(path, set={"envelope.cruise_speed_m_s": 9})` reads a file;
/// `Aircraft.from_toml(text, name)` a string. A bad file raises `vtol.AircraftError` whose
/// message locates every problem as `file:line: key: message`.
#[pyclass(module = "vtol._vtol", name = "Aircraft", frozen)]
pub struct PyAircraft {
    /// Built with the engine running the actuators (what `Simulation` steps).
    pub internal: Aircraft,
    /// Built with the effectors taken as achieved (what trim and the analyses use).
    pub external: Aircraft,
    pub source: String,
    /// The description text and the override specifications it was loaded with (the
    /// analyses that rebuild it with other values start from them).
    pub text: String,
    pub set: Vec<String>,
    pub warnings: Vec<String>,
}

/// `set={"path": value}` as `PATH=VALUE` override specifications.
fn override_specs(set: Option<&Bound<'_, PyDict>>) -> PyResult<Vec<String>> {
    let mut specs = Vec::new();
    if let Some(set) = set {
        for (k, v) in set.iter() {
            let key: String = k.extract()?;
            let value: String = match v.extract::<String>() {
                Ok(s) => s,
                Err(_) => v.str()?.extract()?,
            };
            specs.push(format!("{key}={value}"));
        }
    }
    Ok(specs)
}

impl PyAircraft {
    fn build(text: &str, source: &str, set: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let set = override_specs(set)?;
        let overrides = parse_overrides(&set).py()?;
        let (loaded, internal) = load_aircraft(text, source, &overrides, ActuatorMode::Internal).py()?;
        let external = internal.with_actuator_mode(ActuatorMode::External);
        let warnings = loaded.warnings.iter().map(|w| w.describe(source)).collect();
        Ok(Self { internal, external, source: source.to_string(), text: text.to_string(), set, warnings })
    }
}

/// Lower-case name of an effector kind (`rotor_speed`, `collective_pitch`, `thrust`,
/// `tilt`, `translation`, `deflection`).
pub fn kind_name(kind: EffectorKind) -> &'static str {
    match kind {
        EffectorKind::RotorSpeed => "rotor_speed",
        EffectorKind::CollectivePitch => "collective_pitch",
        EffectorKind::Thrust => "thrust",
        EffectorKind::Tilt => "tilt",
        EffectorKind::Translation => "translation",
        EffectorKind::Deflection => "deflection",
    }
}

#[pymethods]
impl PyAircraft {
    /// Reads, parses, validates and builds the aircraft file at `path` with `set` overrides
    /// (`{"dotted.path": value}`; a unique suffix of the path is enough).
    #[staticmethod]
    #[pyo3(signature = (path, set = None))]
    fn load(path: PathBuf, set: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let text = std::fs::read_to_string(&path).map_err(|source| SimulationError::Read { path: path.clone(), source }).py()?;
        Self::build(&text, &path.display().to_string(), set)
    }

    /// Parses and builds a description given as text, named `name` in messages.
    #[staticmethod]
    #[pyo3(signature = (text, name = "<string>", set = None))]
    fn from_toml(text: &str, name: &str, set: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        Self::build(text, name, set)
    }

    /// The legal but suspicious values of the file (`file:line: key: message`), as
    /// `vtol check` prints them; empty when there are none. Errors were raised at load.
    fn check(&self) -> Vec<String> {
        self.warnings.clone()
    }

    /// The aircraft's name.
    #[getter]
    fn name(&self) -> &str {
        &self.internal.name
    }

    /// The content hash of the description after overrides (64 hex digits).
    #[getter]
    fn hash(&self) -> String {
        self.internal.hash.hex()
    }

    /// The file (or name) the description came from.
    #[getter]
    fn source(&self) -> &str {
        &self.source
    }

    /// Total mass, kg.
    #[getter]
    fn mass_kg(&self) -> f64 {
        self.internal.mass_kg
    }

    /// The effectors in command order: dicts with `name`, `kind`, `unit` (the file's),
    /// `min`, `max`, `reference` (SI) and `time_constant_s` of the actuator.
    #[getter]
    fn effectors<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let list = PyList::empty(py);
        for e in &self.internal.effectors {
            let d = PyDict::new(py);
            d.set_item("name", &e.name)?;
            d.set_item("kind", kind_name(e.kind))?;
            d.set_item("unit", &e.unit)?;
            d.set_item("min", e.min)?;
            d.set_item("max", e.max)?;
            d.set_item("reference", e.reference)?;
            d.set_item("time_constant_s", e.actuator.time_constant_s)?;
            list.append(d)?;
        }
        Ok(list)
    }

    /// Effector names in command order.
    #[getter]
    fn effector_names(&self) -> Vec<String> {
        self.internal.effectors.iter().map(|e| e.name.clone()).collect()
    }

    /// Rotor names in rotor order.
    #[getter]
    fn rotor_names(&self) -> Vec<String> {
        self.internal.rotor_names().map(str::to_string).collect()
    }

    /// Length of a simulation's state vector (rigid body, actuators, element states).
    #[getter]
    fn n_states(&self) -> usize {
        self.internal.n_states()
    }

    /// Trims at a flight condition (paper section 6): zero accelerations with the trim
    /// controls (`"all"` effectors or `+`-joined mixer modes such as `"hover+airplane"`).
    /// Returns a `TrimPoint`; raises `vtol.TrimError` when there is no trim.
    #[pyo3(signature = (speed = 0.0, *, climb_rate = None, climb_angle_deg = None, sideslip_deg = 0.0, turn_rate_deg_s = 0.0, altitude = None, controls = "all", isa_offset_k = 0.0))]
    #[allow(clippy::too_many_arguments)]
    fn trim(
        &self,
        speed: f64,
        climb_rate: Option<f64>,
        climb_angle_deg: Option<f64>,
        sideslip_deg: f64,
        turn_rate_deg_s: f64,
        altitude: Option<f64>,
        controls: &str,
        isa_offset_k: f64,
    ) -> PyResult<TrimPoint> {
        let c = Condition { climb_rate, climb_angle_deg, sideslip_deg, turn_rate_deg_s, altitude, controls: controls.into(), isa_offset_k };
        let env = c.environment()?;
        let t = c.trim_one(&self.external, speed, &env)?;
        Ok(TrimPoint::new(&self.external, t))
    }

    /// Trims as `trim` does and linearizes there: `actuators="external"` takes the achieved
    /// effector values as inputs, `"internal"` adds one actuator state per effector.
    /// Returns a `LinearModel` (A, B, names, eigenmodes).
    #[pyo3(signature = (speed = 0.0, *, actuators = "external", climb_rate = None, climb_angle_deg = None, sideslip_deg = 0.0, turn_rate_deg_s = 0.0, altitude = None, controls = "all", isa_offset_k = 0.0))]
    #[allow(clippy::too_many_arguments)]
    fn linearize(
        &self,
        speed: f64,
        actuators: &str,
        climb_rate: Option<f64>,
        climb_angle_deg: Option<f64>,
        sideslip_deg: f64,
        turn_rate_deg_s: f64,
        altitude: Option<f64>,
        controls: &str,
        isa_offset_k: f64,
    ) -> PyResult<LinearModel> {
        let ac = match actuators {
            "external" => &self.external,
            "internal" => &self.internal,
            other => {
                return Err(pyo3::exceptions::PyValueError::new_err(format!(
                    "actuators must be \"external\" or \"internal\", got {other:?}"
                )))
            }
        };
        let c = Condition { climb_rate, climb_angle_deg, sideslip_deg, turn_rate_deg_s, altitude, controls: controls.into(), isa_offset_k };
        let env = c.environment()?;
        let t = c.trim_one(ac, speed, &env)?;
        let lm = linearize(ac, &t.state, &t.effectors, &env);
        let ms = modes(&lm);
        Ok(LinearModel {
            a: (lm.a.nrows(), lm.a.ncols(), lm.a.iter().copied().collect()),
            b: (lm.b.nrows(), lm.b.ncols(), lm.b.iter().copied().collect()),
            state_names: lm.state_names,
            input_names: lm.input_names,
            x0: lm.x0,
            u0: lm.u0,
            modes: ms
                .into_iter()
                .map(|m| Mode {
                    eigenvalue: (m.eigenvalue_re, m.eigenvalue_im),
                    natural_frequency_rad_s: m.natural_frequency_rad_s,
                    damping_ratio: m.damping_ratio,
                    period_s: m.period_s,
                    time_to_half_or_double_s: m.time_to_half_or_double_s,
                    label: m.label,
                    dominant_states: m.dominant_states,
                })
                .collect(),
            trim: TrimPoint::new(ac, t),
        })
    }

    fn __repr__(&self) -> String {
        format!("Aircraft({:?}, {} effectors, hash {})", self.internal.name, self.internal.n_effectors(), &self.internal.hash.hex()[..16])
    }
}

/// A trim point: the condition, attitude, effector values, rotor outputs and residual.
#[pyclass(module = "vtol._vtol", frozen)]
pub struct TrimPoint {
    r: TrimResult,
    names: Vec<String>,
    units: Vec<String>,
    file_values: Vec<f64>,
}

impl TrimPoint {
    pub fn new(ac: &Aircraft, r: TrimResult) -> Self {
        let names = ac.effectors.iter().map(|e| e.name.clone()).collect();
        let units = ac.effectors.iter().map(|e| e.unit.clone()).collect();
        let file_values = ac.effectors.iter().zip(&r.effectors).map(|(e, v)| e.from_si(*v)).collect();
        Self { r, names, units, file_values }
    }

    pub fn result(&self) -> &TrimResult {
        &self.r
    }
}

#[pymethods]
impl TrimPoint {
    /// Airspeed, m/s.
    #[getter]
    fn airspeed_m_s(&self) -> f64 {
        self.r.condition.airspeed_m_s
    }
    /// Flight-path angle, deg.
    #[getter]
    fn climb_angle_deg(&self) -> f64 {
        self.r.condition.climb_angle_rad.to_degrees()
    }
    /// Sideslip, deg.
    #[getter]
    fn sideslip_deg(&self) -> f64 {
        self.r.condition.sideslip_rad.to_degrees()
    }
    /// Turn rate, deg/s.
    #[getter]
    fn turn_rate_deg_s(&self) -> f64 {
        self.r.condition.turn_rate_rad_s.to_degrees()
    }
    /// Altitude, m.
    #[getter]
    fn altitude_m(&self) -> f64 {
        self.r.condition.altitude_m
    }
    /// Pitch attitude, deg.
    #[getter]
    fn pitch_deg(&self) -> f64 {
        self.r.pitch_rad.to_degrees()
    }
    /// Roll attitude, deg.
    #[getter]
    fn roll_deg(&self) -> f64 {
        self.r.roll_rad.to_degrees()
    }
    /// Angle of attack, deg.
    #[getter]
    fn alpha_deg(&self) -> f64 {
        self.r.alpha_rad.to_degrees()
    }
    /// The full state at the trim point.
    #[getter]
    fn state<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        array1(py, &self.r.state)
    }
    /// Effector values, SI, command order.
    #[getter]
    fn effectors<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        array1(py, &self.r.effectors)
    }
    /// Effector values in the file's units (`effector_units`).
    #[getter]
    fn effectors_file_units<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        array1(py, &self.file_values)
    }
    /// Effector names, command order.
    #[getter]
    fn effector_names(&self) -> Vec<String> {
        self.names.clone()
    }
    /// The file's unit of each effector.
    #[getter]
    fn effector_units(&self) -> Vec<String> {
        self.units.clone()
    }
    /// Names of the effectors at a limit.
    #[getter]
    fn at_limits(&self) -> Vec<String> {
        self.r.at_limits.iter().map(|&i| self.names[i].clone()).collect()
    }
    /// Rotor thrust, N, rotor order.
    #[getter]
    fn rotor_thrust_n<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        array1(py, &self.r.rotors.iter().map(|r| r.thrust_n).collect::<Vec<_>>())
    }
    /// Rotor torque, N·m.
    #[getter]
    fn rotor_torque_nm<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        array1(py, &self.r.rotors.iter().map(|r| r.torque_nm).collect::<Vec<_>>())
    }
    /// Rotor shaft power, W.
    #[getter]
    fn rotor_power_w<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        array1(py, &self.r.rotors.iter().map(|r| r.power_w).collect::<Vec<_>>())
    }
    /// Rotor speed, rpm.
    #[getter]
    fn rotor_speed_rpm<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        array1(py, &self.r.rotors.iter().map(|r| rad_s_to_rpm(r.speed_rad_s)).collect::<Vec<_>>())
    }
    /// Total rotor power, W.
    #[getter]
    fn total_power_w(&self) -> f64 {
        self.r.total_power_w
    }
    /// The six acceleration residuals at the solution.
    #[getter]
    fn residual<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        array1(py, &self.r.residual)
    }
    /// Norm of the residual.
    #[getter]
    fn residual_norm(&self) -> f64 {
        self.r.residual_norm
    }
    /// Solver iterations.
    #[getter]
    fn iterations(&self) -> usize {
        self.r.iterations
    }
    fn __repr__(&self) -> String {
        format!(
            "TrimPoint(airspeed {} m/s, pitch {:.3} deg, roll {:.3} deg, power {:.1} W, residual {:.1e})",
            self.r.condition.airspeed_m_s,
            self.r.pitch_rad.to_degrees(),
            self.r.roll_rad.to_degrees(),
            self.r.total_power_w,
            self.r.residual_norm
        )
    }
}

/// One eigenmode of a linear model.
#[pyclass(module = "vtol._vtol", frozen, get_all)]
pub struct Mode {
    /// (real, imaginary) part of the eigenvalue, 1/s.
    eigenvalue: (f64, f64),
    natural_frequency_rad_s: f64,
    damping_ratio: f64,
    period_s: Option<f64>,
    time_to_half_or_double_s: Option<f64>,
    /// `short period`, `phugoid`, `roll subsidence`, ...
    label: String,
    /// (state name, weight) of the states that dominate the eigenvector.
    dominant_states: Vec<(String, f64)>,
}

#[pymethods]
impl Mode {
    fn __repr__(&self) -> String {
        format!("Mode({:?}, {} {:+}i)", self.label, self.eigenvalue.0, self.eigenvalue.1)
    }
}

/// A linear model `dx/dt = A dx + B du` at a trim point, with its eigenmodes.
#[pyclass(module = "vtol._vtol", frozen)]
pub struct LinearModel {
    /// (rows, columns, column-major entries) as nalgebra stores them.
    a: (usize, usize, Vec<f64>),
    b: (usize, usize, Vec<f64>),
    state_names: Vec<String>,
    input_names: Vec<String>,
    x0: Vec<f64>,
    u0: Vec<f64>,
    modes: Vec<Mode>,
    trim: TrimPoint,
}

fn column_major<'py>(py: Python<'py>, m: &(usize, usize, Vec<f64>)) -> Bound<'py, numpy::PyArray2<f64>> {
    let (rows, cols, v) = m;
    array2(py, *rows, *cols, |i, j| v[j * rows + i])
}

#[pymethods]
impl LinearModel {
    /// State matrix A (reduced state: Euler attitude), SI.
    #[getter(A)]
    fn a<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray2<f64>> {
        column_major(py, &self.a)
    }
    /// Input matrix B, SI.
    #[getter(B)]
    fn b<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray2<f64>> {
        column_major(py, &self.b)
    }
    /// Names of the rows of A.
    #[getter]
    fn state_names(&self) -> Vec<String> {
        self.state_names.clone()
    }
    /// Names of the columns of B (effectors).
    #[getter]
    fn input_names(&self) -> Vec<String> {
        self.input_names.clone()
    }
    /// The linearization point: full state.
    #[getter]
    fn x0<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        array1(py, &self.x0)
    }
    /// The linearization point: inputs (SI).
    #[getter]
    fn u0<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        array1(py, &self.u0)
    }
    /// The eigenmodes, as `vtol linearize` lists them.
    #[getter]
    fn modes<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, Mode>>> {
        self.modes
            .iter()
            .map(|m| {
                Bound::new(
                    py,
                    Mode {
                        eigenvalue: m.eigenvalue,
                        natural_frequency_rad_s: m.natural_frequency_rad_s,
                        damping_ratio: m.damping_ratio,
                        period_s: m.period_s,
                        time_to_half_or_double_s: m.time_to_half_or_double_s,
                        label: m.label.clone(),
                        dominant_states: m.dominant_states.clone(),
                    },
                )
            })
            .collect()
    }
    /// The trim point linearized at.
    #[getter]
    fn trim(&self, py: Python<'_>) -> PyResult<Py<TrimPoint>> {
        let t = &self.trim;
        Py::new(py, TrimPoint { r: t.r.clone(), names: t.names.clone(), units: t.units.clone(), file_values: t.file_values.clone() })
    }
}
