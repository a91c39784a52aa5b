"""The API surface: aircraft data, typed views, failures, analyses returning plain data."""

import numpy as np
import pytest

import vtol
from conftest import AIRCRAFT, ROOT


def test_aircraft_data(quadrotor):
    assert quadrotor.name == "quadrotor" and len(quadrotor.hash) == 64
    assert [e["name"] for e in quadrotor.effectors] == quadrotor.effector_names
    e = quadrotor.effectors[0]
    assert e["kind"] == "rotor_speed" and e["min"] < e["reference"] < e["max"]
    assert quadrotor.check() == []


def test_typed_views(quadrotor):
    sim = vtol.Simulation(quadrotor, dt=0.004)
    sim.trim(5.0)
    sim.step(n=25)
    x = sim.state
    assert np.array_equal(sim.position_ned, x[0:3])
    assert np.array_equal(sim.quaternion, x[6:10])
    assert sim.time_s == pytest.approx(0.1)
    assert sim.air_data()["airspeed_m_s"] == pytest.approx(5.0, rel=1e-3)
    loads = sim.rotor_loads()
    assert loads["thrust_n"].shape == (4,) and np.all(loads["thrust_n"] > 0)
    assert sim.total_power_w() == pytest.approx(loads["power_w"].sum())
    assert sim.element_loads().shape == (len(sim.element_names), 6)
    assert sim.accelerations()["linear_ned"].shape == (3,)


def test_failure_changes_the_path(quadrotor):
    a, b = vtol.Simulation(quadrotor), vtol.Simulation(quadrotor)
    a.trim(0.0)
    b.trim(0.0)
    b.fail_effector("motor_1")
    a.step(n=50)
    b.step(n=50)
    assert abs(b.euler[0]) > 1e-3 and abs(a.euler[0]) < 1e-9
    b.reset()
    assert np.array_equal(b.state, a.state) or b.steps_done == 0


def test_optimal_trim_and_failures(lift_cruise):
    pts = vtol.optimal_trim(lift_cruise, [0.0, 30.0])
    assert len(pts) == 2 and pts[0]["optimal"]["trimmed"]
    for p in pts:
        strategies = [s for s in p["strategies"] if s["trimmed"]]
        assert p["optimal"]["total_power_w"] <= min(s["total_power_w"] for s in strategies) * (1 + 1e-6)
    f = vtol.failures(lift_cruise, 1)
    assert len(f["cases"]) == 12 and f["nominal"]["max_thrust_n"] > 0


def test_attainable_and_sweep(quadrotor):
    a = vtol.attainable(quadrotor, 0.0, axes=("roll", "yaw"))
    assert a["b"].shape == (4, 6) and a["zonogon"].shape[1] == 2
    s = vtol.sweep(quadrotor, "mass.mass_kg", [1.0, 1.2])
    assert [p["value"] for p in s] == [1.0, 1.2]
    assert s[1]["total_power_w"] > s[0]["total_power_w"]


def test_fit_airfoil():
    polar = ROOT.parent / "shared" / "data" / "airfoils" / "NACA0012_2e6.dat"
    if not polar.is_file():
        pytest.skip(f"{polar} (the reference data) is missing")
    f = vtol.fit_airfoil(polar.read_text())
    assert f["points"] > 10 and f["rms_cl"] < 0.2 and len(f["airfoil"]) == 13
