//! `vtol`: the engine as a Python package (PyO3, abi3 for CPython ≥ 3.9), the plug-in use of
//! DESIGN.md ("What users do with it", 3): the `Simulation` front door of vtol-dynamics and
//! its analyses with numpy arrays in and out. The Python side (`python/vtol`) re-exports
//! this extension module and adds the `gymnasium` environment.

mod aircraft;
mod analyses;
mod arrays;
mod batch;
mod condition;
mod errors;
mod history;
mod simulation;

use pyo3::prelude::*;

#[pymodule]
fn _vtol(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("VtolError", py.get_type::<errors::VtolError>())?;
    m.add("AircraftError", py.get_type::<errors::AircraftError>())?;
    m.add("TrimError", py.get_type::<errors::TrimError>())?;
    m.add("DivergedError", py.get_type::<errors::DivergedError>())?;
    m.add_class::<aircraft::PyAircraft>()?;
    m.add_class::<aircraft::TrimPoint>()?;
    m.add_class::<aircraft::LinearModel>()?;
    m.add_class::<aircraft::Mode>()?;
    m.add_class::<simulation::PySimulation>()?;
    m.add_class::<batch::PyBatch>()?;
    m.add_function(wrap_pyfunction!(history::simulate, m)?)?;
    analyses::register(m)?;
    Ok(())
}
