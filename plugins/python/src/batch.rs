//! `vtol.SimulationBatch`: N independent instances of one aircraft (per-instance state,
//! commands and wind) stepped in one call with the GIL released, for Monte Carlo studies
//! and vectorised reinforcement-learning environments. Each instance is a front-door
//! `Simulation`, so instance i of a batch steps bit for bit as a single one would.

use numpy::PyArrayMethods;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use vtol_dynamics::prelude::{Aircraft, Simulation, SimulationError};

use crate::aircraft::{PyAircraft, TrimPoint};
use crate::arrays::{array2, matrix, out_array};
use crate::condition::Condition;
use crate::errors::{to_py_in, IntoPy};
use crate::simulation::start_from_trim;

/// Instances a thread takes at the least: below it, starting a thread costs more than the
/// steps it takes over (a thread start is some 10 µs, a quadrotor step about 0.3 µs).
const INSTANCES_PER_THREAD: usize = 128;

/// Steps every instance `n` times (instance i with `commands[i]` when given), the instances
/// split in contiguous chunks over the machine's cores. Instances share nothing, so each
/// steps bit for bit as alone. Returns the first (lowest-index) failure.
fn step_all(sims: &mut [Simulation], commands: Option<&[f64]>, m: usize, n: u64) -> Option<(usize, SimulationError)> {
    let step_chunk = |offset: usize, chunk: &mut [Simulation]| {
        let mut first = None;
        for (k, sim) in chunk.iter_mut().enumerate() {
            let i = offset + k;
            let r = match commands {
                Some(c) => sim.set_commands(&c[i * m..(i + 1) * m]).and_then(|()| sim.step_n(n)),
                None => sim.step_n(n),
            };
            if let (Err(e), None) = (r, &first) {
                first = Some((i, e));
            }
        }
        first
    };
    let cores = std::thread::available_parallelism().map_or(1, |c| c.get());
    let threads = cores.min(sims.len() / INSTANCES_PER_THREAD).max(1);
    if threads == 1 {
        return step_chunk(0, sims);
    }
    let size = sims.len().div_ceil(threads);
    std::thread::scope(|scope| {
        let handles: Vec<_> =
            sims.chunks_mut(size).enumerate().map(|(c, chunk)| scope.spawn(move || step_chunk(c * size, chunk))).collect();
        // A panic in a step is a bug: re-raised here, where pyo3 turns it into a Python exception.
        handles.into_iter().filter_map(|h| h.join().unwrap_or_else(|p| std::panic::resume_unwind(p))).min_by_key(|(i, _)| *i)
    })
}

/// `n` instances of `aircraft` stepped by `dt` seconds together.
#[pyclass(module = "vtol._vtol", name = "SimulationBatch")]
pub struct PyBatch {
    sims: Vec<Simulation>,
    external: Aircraft,
    n_states: usize,
    n_effectors: usize,
    commands: Vec<f64>,
}

#[pymethods]
impl PyBatch {
    #[new]
    #[pyo3(signature = (aircraft, n, dt = 0.004))]
    fn new(aircraft: &PyAircraft, n: usize, dt: f64) -> PyResult<Self> {
        if n == 0 {
            return Err(PyValueError::new_err("a batch needs at least one instance (n ≥ 1)"));
        }
        let one = Simulation::new(aircraft.internal.clone(), dt).py()?;
        let (n_states, n_effectors) = (one.aircraft().n_states(), one.aircraft().n_effectors());
        Ok(Self { sims: vec![one; n], external: aircraft.external.clone(), n_states, n_effectors, commands: Vec::new() })
    }

    /// Number of instances.
    fn __len__(&self) -> usize {
        self.sims.len()
    }

    /// Trims once at `speed` and the flight condition given (as `Simulation.trim`, in the
    /// wind of instance 0) and starts every instance there (winds kept per instance).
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
        let t = start_from_trim(&mut self.sims[0], &self.external, &c, speed)?;
        let (x, u, env) = (self.sims[0].state().to_vec(), self.sims[0].commands().to_vec(), *self.sims[0].environment());
        for (i, sim) in self.sims.iter_mut().enumerate().skip(1) {
            let mut e = env;
            e.wind_ned = sim.environment().wind_ned;
            sim.set_environment(e).map_err(|e| to_py_in(e, &format!("instance {i}: ")))?;
            sim.set_state(&x, &u).map_err(|e| to_py_in(e, &format!("instance {i}: ")))?;
        }
        Ok(t)
    }

    /// Starts instance i from `states[i]` with `commands[i]` held (shapes `(n, n_states)`
    /// and `(n, n_effectors)`).
    fn set_states(&mut self, states: &Bound<'_, PyAny>, commands: &Bound<'_, PyAny>) -> PyResult<()> {
        let n = self.sims.len();
        let x = matrix(states, "states", n, self.n_states)?;
        let u = matrix(commands, "commands", n, self.n_effectors)?;
        for (i, sim) in self.sims.iter_mut().enumerate() {
            let (xs, us) = (&x[i * self.n_states..(i + 1) * self.n_states], &u[i * self.n_effectors..(i + 1) * self.n_effectors]);
            sim.set_state(xs, us).map_err(|e| to_py_in(e, &format!("instance {i}: ")))?;
        }
        Ok(())
    }

    /// Sets the wind of every instance: shape `(n, 3)`, NED, m/s.
    fn set_wind_ned(&mut self, winds: &Bound<'_, PyAny>) -> PyResult<()> {
        let w = matrix(winds, "winds", self.sims.len(), 3)?;
        for (i, sim) in self.sims.iter_mut().enumerate() {
            sim.set_wind_ned([w[3 * i], w[3 * i + 1], w[3 * i + 2]]).map_err(|e| to_py_in(e, &format!("instance {i}: ")))?;
        }
        Ok(())
    }

    /// Back to each instance's start point.
    fn reset(&mut self) {
        self.sims.iter_mut().for_each(Simulation::reset);
    }

    /// Steps every instance `n` times, instance i with commands `u[i]` (shape
    /// `(n_instances, n_effectors)`, SI; `None` keeps the held commands), with the GIL
    /// released and the instances spread over the machine's cores. With `out` (shape
    /// `(n_instances, n_states)`) the new states are written into it. An error names the
    /// first instance that failed; the others are stepped.
    #[pyo3(signature = (u = None, n = 1, out = None))]
    fn step(&mut self, py: Python<'_>, u: Option<&Bound<'_, PyAny>>, n: u64, out: Option<&Bound<'_, PyAny>>) -> PyResult<()> {
        let count = self.sims.len();
        let m = self.n_effectors;
        let commands = match u {
            Some(u) => {
                self.commands = matrix(u, "u", count, m)?;
                Some(self.commands.as_slice())
            }
            None => None,
        };
        let out = out.map(|o| out_array(o, "out", &[count, self.n_states])).transpose()?;
        let sims = &mut self.sims;
        let first_error = py.detach(|| step_all(sims, commands, m, n));
        if let Some(out) = out {
            let mut w = out.readwrite();
            let dst = w.as_slice_mut().map_err(|e| PyValueError::new_err(e.to_string()))?;
            for (i, sim) in self.sims.iter().enumerate() {
                dst[i * self.n_states..(i + 1) * self.n_states].copy_from_slice(sim.state());
            }
        }
        match first_error {
            Some((i, e)) => Err(to_py_in(e, &format!("instance {i}: "))),
            None => Ok(()),
        }
    }

    /// The states, shape `(n_instances, n_states)` (a copy).
    #[getter]
    fn states<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray2<f64>> {
        array2(py, self.sims.len(), self.n_states, |i, j| self.sims[i].state()[j])
    }

    /// The held commands, shape `(n_instances, n_effectors)`.
    #[getter]
    fn commands<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray2<f64>> {
        array2(py, self.sims.len(), self.n_effectors, |i, j| self.sims[i].commands()[j])
    }

    /// Simulated time of instance 0, s (every instance steps together).
    #[getter]
    fn time_s(&self) -> f64 {
        self.sims[0].time_s()
    }

    fn __repr__(&self) -> String {
        format!("SimulationBatch({:?}, {} instances)", self.sims[0].aircraft().name, self.sims.len())
    }

    /// Number of effectors (columns of `u`).
    #[getter]
    fn n_effectors(&self) -> usize {
        self.n_effectors
    }

    /// Length of each state (columns of `states`).
    #[getter]
    fn n_states(&self) -> usize {
        self.n_states
    }
}
