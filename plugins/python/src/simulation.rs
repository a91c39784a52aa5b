//! `vtol.Simulation`: one aircraft stepped by a fixed dt (zero-order hold of the commands),
//! the engine's `Simulation` front door with numpy in and out. `step(u, n, out)` writes the
//! new state into a preallocated array; the typed views read the state and the loads.

use numpy::PyArrayMethods;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use vtol_dynamics::prelude::{EffectorHealth, RigidBody, Simulation};
use vtol_dynamics::state::ACTUATORS;

use crate::aircraft::{PyAircraft, TrimPoint};
use crate::arrays::{array1, array2, out_array, vector, vector_into};
use crate::condition::Condition;
use crate::errors::IntoPy;

type Array1<'py> = Bound<'py, numpy::PyArray1<f64>>;

/// Starts `sim` from the trim at `speed` as `vtol simulate --speed` does: the rigid body of
/// the trim (of the aircraft with achieved effectors) with the actuators at the trimmed
/// values, carried by the wind.
pub fn start_from_trim(
    sim: &mut Simulation,
    external: &vtol_dynamics::prelude::Aircraft,
    c: &Condition,
    speed: f64,
) -> PyResult<TrimPoint> {
    let still_air = c.environment()?;
    let t = c.trim_one(external, speed, &still_air)?;
    let wind = sim.environment().wind_ned;
    let mut x = t.state[..ACTUATORS].to_vec();
    let mut rb = RigidBody::read(&x);
    rb.velocity_body += rb.attitude.inverse() * wind;
    rb.write(&mut x);
    x.extend_from_slice(&t.effectors);
    let mut env = *sim.environment();
    env.atmosphere = still_air.atmosphere;
    sim.set_environment(env).py()?;
    sim.set_state(&x, &t.effectors).py()?;
    Ok(TrimPoint::new(external, t))
}

/// An effector by name (`str`) or index (`int`).
pub fn effector_index(sim: &Simulation, id: &Bound<'_, PyAny>) -> PyResult<usize> {
    if let Ok(i) = id.extract::<usize>() {
        sim.effector_index(i).py()
    } else {
        let name: String = id.extract()?;
        sim.effector_index(name.as_str()).py()
    }
}

/// One aircraft in flight, stepped by `dt` seconds (RK4, commands held over a step).
///
/// Starts at rest, level at the file's envelope altitude, effectors at their trim
/// reference; `trim(speed)` or `set_state(state, commands)` starts it elsewhere.
#[pyclass(module = "vtol._vtol", name = "Simulation")]
pub struct PySimulation {
    pub sim: Simulation,
    external: vtol_dynamics::prelude::Aircraft,
    scratch: Vec<f64>,
}

#[pymethods]
impl PySimulation {
    #[new]
    #[pyo3(signature = (aircraft, dt = 0.004, *, wind_ned = None))]
    fn new(aircraft: &PyAircraft, dt: f64, wind_ned: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let mut sim = Simulation::new(aircraft.internal.clone(), dt).py()?;
        if let Some(w) = wind_ned {
            let w = vector(w, "wind_ned", 3)?;
            sim.set_wind_ned([w[0], w[1], w[2]]).py()?;
        }
        let m = sim.aircraft().n_effectors();
        Ok(Self { sim, external: aircraft.external.clone(), scratch: Vec::with_capacity(m) })
    }

    /// Trims at `speed` (m/s) and the flight condition given, relative to the air mass and
    /// carried by the wind, and starts there (as `vtol simulate --speed`); the start point
    /// of `reset`. Returns the `TrimPoint`.
    #[pyo3(signature = (speed = 0.0, *, climb_rate = None, climb_angle_deg = None, sideslip_deg = 0.0, turn_rate_deg_s = 0.0, altitude = None, controls = "all", isa_offset_k = 0.0))]
    #[allow(clippy::too_many_arguments)]
    fn trim(
        &mut self,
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
        start_from_trim(&mut self.sim, &self.external, &c, speed)
    }

    /// Starts from a full `state` (`n_states` long, see `state_names`) with `commands`
    /// held (SI, effector order); the start point of `reset`.
    fn set_state(&mut self, state: &Bound<'_, PyAny>, commands: &Bound<'_, PyAny>) -> PyResult<()> {
        let x = vector(state, "state", self.sim.aircraft().n_states())?;
        let u = vector(commands, "commands", self.sim.aircraft().n_effectors())?;
        self.sim.set_state(&x, &u).py()
    }

    /// Back to the start point: its state and commands, clock at 0, every effector healthy.
    fn reset(&mut self) {
        self.sim.reset();
    }

    /// Steps `n` times with commands `u` (SI, effector order; `None` keeps the held
    /// commands). With `out` (float64, shape `(n_states,)`) the new state is written into
    /// it. NaN or infinite commands are refused (`ValueError`), a wrong shape raises
    /// `ValueError` naming the expected one, a diverged step `vtol.DivergedError`.
    #[pyo3(signature = (u = None, n = 1, out = None))]
    fn step(&mut self, u: Option<&Bound<'_, PyAny>>, n: u64, out: Option<&Bound<'_, PyAny>>) -> PyResult<()> {
        if let Some(u) = u {
            let m = self.sim.aircraft().n_effectors();
            vector_into(u, "u", m, &mut self.scratch)?;
            self.sim.set_commands(&self.scratch).py()?;
        }
        let result = self.sim.step_n(n);
        if let Some(out) = out {
            let a = out_array(out, "out", &[self.sim.aircraft().n_states()])?;
            let mut w = a.readwrite();
            w.as_slice_mut().map_err(|e| PyValueError::new_err(e.to_string()))?.copy_from_slice(self.sim.state());
        }
        result.py()
    }

    /// Sets the held command of one effector (name or index), SI.
    fn set_command(&mut self, effector: &Bound<'_, PyAny>, value: f64) -> PyResult<()> {
        let i = effector_index(&self.sim, effector)?;
        self.sim.set_command(i, value).py()
    }

    /// Fails an effector (name or index): `health="failed"` (a rotor goes to its minimum,
    /// others stay where they were) or `"stuck"` (frozen), held at `value` (SI) if given.
    #[pyo3(signature = (effector, health = "failed", value = None))]
    fn fail_effector(&mut self, effector: &Bound<'_, PyAny>, health: &str, value: Option<f64>) -> PyResult<()> {
        let h = match health {
            "failed" => EffectorHealth::Failed,
            "stuck" => EffectorHealth::Stuck,
            "healthy" => EffectorHealth::Healthy,
            other => return Err(PyValueError::new_err(format!("health must be \"failed\", \"stuck\" or \"healthy\", got {other:?}"))),
        };
        let i = effector_index(&self.sim, effector)?;
        self.sim.fail_effector(i, h, value).py()
    }

    /// Makes an effector healthy again.
    fn clear_failure(&mut self, effector: &Bound<'_, PyAny>) -> PyResult<()> {
        let i = effector_index(&self.sim, effector)?;
        self.sim.clear_failure(i).py()
    }

    /// Copies the state into `out` (float64, shape `(n_states,)`) without allocating.
    fn read_state(&self, out: &Bound<'_, PyAny>) -> PyResult<()> {
        let a = out_array(out, "out", &[self.sim.aircraft().n_states()])?;
        let mut w = a.readwrite();
        w.as_slice_mut().map_err(|e| PyValueError::new_err(e.to_string()))?.copy_from_slice(self.sim.state());
        Ok(())
    }

    /// The steady wind, NED, m/s (the velocity of the air mass).
    #[getter]
    fn wind_ned<'py>(&self, py: Python<'py>) -> Array1<'py> {
        array1(py, &self.sim.environment().wind_ned.to_array())
    }
    #[setter]
    fn set_wind_ned(&mut self, w: &Bound<'_, PyAny>) -> PyResult<()> {
        let w = vector(w, "wind_ned", 3)?;
        self.sim.set_wind_ned([w[0], w[1], w[2]]).py()
    }

    /// The full state (a copy).
    #[getter]
    fn state<'py>(&self, py: Python<'py>) -> Array1<'py> {
        array1(py, self.sim.state())
    }
    /// Names of the state entries.
    #[getter]
    fn state_names(&self) -> Vec<String> {
        self.sim.state_names()
    }
    /// Effector names, command order.
    #[getter]
    fn effector_names(&self) -> Vec<String> {
        self.sim.effector_names().into_iter().map(str::to_string).collect()
    }
    /// Rotor names, rotor order.
    #[getter]
    fn rotor_names(&self) -> Vec<String> {
        self.sim.rotor_names().into_iter().map(str::to_string).collect()
    }
    /// The held commands, SI.
    #[getter]
    fn commands<'py>(&self, py: Python<'py>) -> Array1<'py> {
        array1(py, self.sim.commands())
    }
    /// The commands integrated over the last step, after failures, SI.
    #[getter]
    fn applied_commands<'py>(&self, py: Python<'py>) -> Array1<'py> {
        array1(py, self.sim.applied_commands())
    }
    /// The achieved effector values (actuator states), SI.
    #[getter]
    fn effector_states<'py>(&self, py: Python<'py>) -> Array1<'py> {
        array1(py, self.sim.effector_states())
    }
    /// Simulated time, s.
    #[getter]
    fn time_s(&self) -> f64 {
        self.sim.time_s()
    }
    /// Steps since construction or the last reset.
    #[getter]
    fn steps_done(&self) -> u64 {
        self.sim.steps_done()
    }
    /// The fixed step, s.
    #[getter]
    fn dt(&self) -> f64 {
        self.sim.dt()
    }
    /// Position of the CG, NED, m.
    #[getter]
    fn position_ned<'py>(&self, py: Python<'py>) -> Array1<'py> {
        array1(py, &self.sim.position_ned())
    }
    /// Velocity, NED, m/s.
    #[getter]
    fn velocity_ned<'py>(&self, py: Python<'py>) -> Array1<'py> {
        array1(py, &self.sim.velocity_ned())
    }
    /// Velocity, body axes (FRD), m/s.
    #[getter]
    fn velocity_body<'py>(&self, py: Python<'py>) -> Array1<'py> {
        array1(py, &self.sim.velocity_body())
    }
    /// Attitude quaternion, scalar first.
    #[getter]
    fn quaternion<'py>(&self, py: Python<'py>) -> Array1<'py> {
        array1(py, &self.sim.quaternion())
    }
    /// Roll, pitch, yaw, rad.
    #[getter]
    fn euler<'py>(&self, py: Python<'py>) -> Array1<'py> {
        array1(py, &self.sim.euler())
    }
    /// Body rates p, q, r, rad/s.
    #[getter]
    fn rates_body<'py>(&self, py: Python<'py>) -> Array1<'py> {
        array1(py, &self.sim.rates_body())
    }
    /// Accelerations at the current state: `linear_body`, `linear_ned`, `angular_body`,
    /// `specific_force_body` (arrays of 3).
    fn accelerations<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let a = self.sim.accelerations();
        let d = PyDict::new(py);
        d.set_item("linear_body", array1(py, &a.linear_body))?;
        d.set_item("linear_ned", array1(py, &a.linear_ned))?;
        d.set_item("angular_body", array1(py, &a.angular_body))?;
        d.set_item("specific_force_body", array1(py, &a.specific_force_body))?;
        Ok(d)
    }
    /// Air data at the CG: airspeed, alpha, beta (rad), air-relative body velocity,
    /// dynamic pressure, density, pressure, temperature.
    fn air_data<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let a = self.sim.air_data();
        let d = PyDict::new(py);
        d.set_item("airspeed_m_s", a.airspeed_m_s)?;
        d.set_item("alpha_rad", a.alpha_rad)?;
        d.set_item("beta_rad", a.beta_rad)?;
        d.set_item("velocity_body", array1(py, &a.velocity_body))?;
        d.set_item("dynamic_pressure_pa", a.dynamic_pressure_pa)?;
        d.set_item("density_kg_m3", a.density_kg_m3)?;
        d.set_item("pressure_pa", a.pressure_pa)?;
        d.set_item("temperature_k", a.temperature_k)?;
        Ok(d)
    }
    /// Per-rotor outputs as arrays in rotor order: `thrust_n`, `torque_nm`, `power_w`,
    /// `induced_velocity_m_s`, `speed_rad_s`.
    fn rotor_loads<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let r = self.sim.rotor_loads();
        let col = |f: fn(&vtol_dynamics::prelude::RotorOutput) -> f64| r.iter().map(f).collect::<Vec<f64>>();
        let d = PyDict::new(py);
        d.set_item("thrust_n", array1(py, &col(|o| o.thrust_n)))?;
        d.set_item("torque_nm", array1(py, &col(|o| o.torque_nm)))?;
        d.set_item("power_w", array1(py, &col(|o| o.power_w)))?;
        d.set_item("induced_velocity_m_s", array1(py, &col(|o| o.induced_velocity_m_s)))?;
        d.set_item("speed_rad_s", array1(py, &col(|o| o.speed_rad_s)))?;
        Ok(d)
    }
    /// Loads of every element, body axes at the CG: shape `(n_elements, 6)`, force (N)
    /// then moment (N·m).
    fn element_loads<'py>(&mut self, py: Python<'py>) -> Bound<'py, numpy::PyArray2<f64>> {
        let w = self.sim.element_loads();
        array2(py, w.len(), 6, |i, j| if j < 3 { w[i].force[j] } else { w[i].moment[j - 3] })
    }
    /// Element names, in the order of `element_loads`.
    #[getter]
    fn element_names(&self) -> Vec<String> {
        self.sim.element_names().into_iter().map(str::to_string).collect()
    }
    /// Total load at the CG, body axes: force (N) then moment (N·m), shape `(6,)`.
    fn total_load<'py>(&mut self, py: Python<'py>) -> Array1<'py> {
        let w = self.sim.total_load();
        let mut v = w.force.to_array().to_vec();
        v.extend(w.moment.to_array());
        array1(py, &v)
    }
    /// Total rotor power, W.
    fn total_power_w(&mut self) -> f64 {
        self.sim.total_power_w()
    }
    fn __repr__(&self) -> String {
        format!("Simulation({:?}, dt {} s, t {} s)", self.sim.aircraft().name, self.sim.dt(), self.sim.time_s())
    }
}
