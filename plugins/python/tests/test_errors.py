"""The error cases: a bad file, wrong shapes, NaN commands; never an interpreter crash."""

import subprocess
import sys

import numpy as np
import pytest

import vtol
from conftest import AIRCRAFT


def test_bad_file_raises_aircraft_error_with_file_line_key(tmp_path):
    text = (AIRCRAFT / "quadrotor.toml").read_text()
    lines = text.splitlines()
    k = next(i for i, l in enumerate(lines) if l.strip().startswith("mass_kg"))
    lines[k] = "mass_kg = -1.0"
    bad = tmp_path / "bad.toml"
    bad.write_text("\n".join(lines) + "\n")
    with pytest.raises(vtol.AircraftError) as e:
        vtol.Aircraft.load(bad)
    assert f"{bad}:{k + 1}: mass.mass_kg" in str(e.value) or f"{bad}:{k + 1}:" in str(e.value), str(e.value)
    assert isinstance(e.value, vtol.VtolError)
    assert (k + 1, "mass.mass_kg") in [(line, key) for line, key, _ in e.value.problems], e.value.problems


def test_syntax_error_and_missing_file(tmp_path):
    with pytest.raises(vtol.AircraftError, match=r"x.toml:1:"):
        vtol.Aircraft.from_toml("[aircraft\n", "x.toml")
    with pytest.raises(vtol.AircraftError, match="cannot read"):
        vtol.Aircraft.load(tmp_path / "none.toml")


def test_overrides(quadrotor):
    ac = vtol.Aircraft.load(AIRCRAFT / "quadrotor.toml", set={"envelope.cruise_speed_m_s": 9})
    assert ac.hash != quadrotor.hash
    with pytest.raises(vtol.AircraftError, match="no_such_field"):
        vtol.Aircraft.load(AIRCRAFT / "quadrotor.toml", set={"no_such_field": 1})


def test_wrong_shapes_name_the_expected_shape(quadrotor):
    sim = vtol.Simulation(quadrotor)
    with pytest.raises(ValueError, match=r"\(4,\)"):
        sim.step(np.zeros(3))
    with pytest.raises(ValueError, match=r"\(4,\)"):
        sim.step(np.zeros((2, 4)))
    with pytest.raises(ValueError, match=r"\(17,\)"):
        sim.step(out=np.zeros(3))
    with pytest.raises(ValueError, match=r"\(4,\)"):
        sim.step([1.0, 2.0])
    batch = vtol.SimulationBatch(quadrotor, 8)
    with pytest.raises(ValueError, match=r"\(8, 4\)"):
        batch.step(np.zeros((4, 8)))
    with pytest.raises(ValueError, match=r"\(8, 3\)"):
        batch.set_wind_ned(np.zeros(3))


def test_nan_commands_refused(quadrotor):
    sim = vtol.Simulation(quadrotor)
    sim.trim(0.0)
    x = sim.state
    with pytest.raises(ValueError, match="not finite"):
        sim.step(np.array([np.nan, 0.0, 0.0, 0.0]))
    with pytest.raises(ValueError, match="not finite"):
        sim.set_command("motor_2", float("inf"))
    assert np.array_equal(sim.state, x) and sim.steps_done == 0
    batch = vtol.SimulationBatch(quadrotor, 4)
    u = np.full((4, 4), 400.0)
    u[2, 1] = np.nan
    with pytest.raises(ValueError, match="instance 2"):
        batch.step(u)


def test_other_refusals(quadrotor):
    with pytest.raises(ValueError, match="time step"):
        vtol.Simulation(quadrotor, dt=0.0)
    sim = vtol.Simulation(quadrotor)
    with pytest.raises(KeyError, match="motor_9"):
        sim.set_command("motor_9", 1.0)
    with pytest.raises(IndexError):
        sim.fail_effector(17)
    with pytest.raises(vtol.TrimError, match="climb rate"):
        quadrotor.trim(1.0, climb_rate=5.0)
    with pytest.raises(ValueError, match="quaternion"):
        sim.set_state(np.zeros(quadrotor.n_states), sim.commands)


def test_no_interpreter_crash_on_hostile_inputs(tmp_path):
    """Garbage through every entry point raises Python exceptions; the process lives."""
    script = f"""
import numpy as np, vtol
ac = vtol.Aircraft.load({str(AIRCRAFT / 'quadrotor.toml')!r})
sim = vtol.Simulation(ac)
bad = [None, "x", 1e308, -1e308, float('nan'), np.zeros((0,)), np.zeros((4, 4, 4)), np.array(['a'] * 4), [[1, 2]], object()]
n = 0
for b in bad:
    for call in (lambda: sim.step(b), lambda: sim.step(None, out=b), lambda: sim.set_state(b, b), lambda: ac.trim(b),
                 lambda: vtol.simulate(ac, b), lambda: vtol.Simulation(ac, b), lambda: sim.set_command(b, 1.0),
                 lambda: vtol.SimulationBatch(ac, 2).step(b), lambda: vtol.fit_airfoil(b), lambda: sim.fail_effector(b)):
        try:
            call()
        except Exception:
            n += 1
print("alive", n)
"""
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert "alive" in out.stdout


def test_other_dtypes_and_sequences_are_converted(quadrotor):
    sim = vtol.Simulation(quadrotor)
    sim.trim(0.0)
    u = sim.commands
    sim.step(u.astype(np.float32))
    sim.step(list(u))
    sim.step(u[::-1][::-1].copy())
    with pytest.raises(ValueError, match=r"must have shape \(4,\), got \(2, 2\)"):
        sim.step(np.zeros((2, 2), dtype=np.int64))
