"""vtol: flight dynamics of VTOL aircraft of any configuration, from Python.

The engine (Rust, vtol-dynamics) behind one front door, with numpy arrays in and out::

    import vtol
    ac = vtol.Aircraft.load("aircraft/quadrotor.toml")
    sim = vtol.Simulation(ac, dt=0.004)
    sim.trim(speed=5.0)
    sim.step(n=250)
    print(sim.position_ned, sim.euler)

`vtol.gym` (needs the optional dependency `gymnasium`) holds a hover environment.
"""

from ._vtol import (
    Aircraft,
    AircraftError,
    DivergedError,
    LinearModel,
    Mode,
    Simulation,
    SimulationBatch,
    TrimError,
    TrimPoint,
    VtolError,
    __version__,
    attainable,
    failures,
    fit_airfoil,
    optimal_trim,
    simulate,
    sweep,
)

__all__ = [
    "Aircraft",
    "AircraftError",
    "DivergedError",
    "LinearModel",
    "Mode",
    "Simulation",
    "SimulationBatch",
    "TrimError",
    "TrimPoint",
    "VtolError",
    "__version__",
    "attainable",
    "failures",
    "fit_airfoil",
    "optimal_trim",
    "simulate",
    "sweep",
]
