"""The Python package computes what the `vtol` command computes, bit for bit: the
simulate history (its CSV), the trim point and the linear model (their --json)."""

import numpy as np
import pytest

import vtol
from conftest import AIRCRAFT, cli_json, run_cli


def read_csv(path):
    with open(path) as f:
        header = f.readline().strip().split(",")
        rows = [[float(v) for v in line.split(",")] for line in f if line.strip()]
    return header, np.array(rows)


CASES = [
    # (file, speed, steps [(effector, delta in file units, time)], ramps, wind)
    ("quadrotor.toml", 5.0, [("motor_1", 200.0, 0.5)], [("motor_3", -150.0, 1.0, 1.5)], None),
    ("quadrotor.toml", None, [], [], None),
    ("lift_cruise.toml", 20.0, [("elevator", 2.0, 0.4)], [("pusher", 100.0, 0.2, 0.8)], (1.0, 2.0, 0.0)),
]


@pytest.mark.parametrize("name,speed,steps,ramps,wind", CASES)
def test_simulate_equals_cli_bit_for_bit(tmp_path, name, speed, steps, ramps, wind):
    args = ["simulate", AIRCRAFT / name, "--duration", "1.2", "--dt", "0.004", "-o", tmp_path / "h.csv"]
    if speed is not None:
        args += ["--speed", str(speed)]
    for e, d, t in steps:
        args += [f"--step={e}={d}@{t}"]
    for e, d, t0, t1 in ramps:
        args += [f"--ramp={e}={d}@{t0}..{t1}"]
    if wind is not None:
        args += ["--wind-ned=" + ",".join(map(str, wind))]
    run_cli(*args)
    header, cli = read_csv(tmp_path / "h.csv")

    ac = vtol.Aircraft.load(AIRCRAFT / name)
    h = vtol.simulate(ac, 1.2, 0.004, speed=speed, steps=steps, ramps=ramps, wind_ned=wind)
    assert h["columns"] == header
    assert h["table"].shape == cli.shape
    assert np.array_equal(h["table"], cli), np.argwhere(h["table"] != cli)[:5]
    assert h["state"].shape == (cli.shape[0], ac.n_states)
    assert (h["trim"] is None) == (speed is None)


def test_simulation_steps_as_simulate(quadrotor):
    """Simulation.trim + step(u) is the same stepper as simulate (held commands)."""
    h = vtol.simulate(quadrotor, 0.4, 0.004, speed=5.0)
    sim = vtol.Simulation(quadrotor, dt=0.004)
    sim.trim(5.0)
    out = np.empty(quadrotor.n_states)
    for k in range(1, h["state"].shape[0]):
        sim.step(sim.commands, out=out)
        assert np.array_equal(out, h["state"][k])


@pytest.mark.parametrize("name,speed,controls", [("quadrotor.toml", 5.0, "all"), ("lift_cruise.toml", 20.0, "all"), ("lift_cruise.toml", 40.0, "airplane")])
def test_trim_equals_cli_json(name, speed, controls):
    cli = cli_json("trim", AIRCRAFT / name, "--speed", str(speed), "--controls", controls, "--no-plot")
    p = cli["points"][0]
    ac = vtol.Aircraft.load(AIRCRAFT / name)
    assert cli["hash"] == ac.hash
    t = ac.trim(speed, controls=controls)
    assert t.pitch_deg == p["pitch_deg"] and t.roll_deg == p["roll_deg"] and t.alpha_deg == p["alpha_deg"]
    assert list(t.effectors) == [e["value_si"] for e in p["effectors"]]
    assert list(t.effectors_file_units) == [e["value"] for e in p["effectors"]]
    assert t.at_limits == [e["name"] for e in p["effectors"] if e["at_limit"]]
    assert t.total_power_w == p["total_power_w"]
    assert list(t.residual) == p["residual"] and t.residual_norm == p["residual_norm"]
    assert list(t.rotor_thrust_n) == [r["thrust_n"] for r in p["rotors"]]
    assert list(t.rotor_power_w) == [r["power_w"] for r in p["rotors"]]


@pytest.mark.parametrize("name,speed,actuators", [("quadrotor.toml", 5.0, "external"), ("quadrotor.toml", 0.0, "internal"), ("lift_cruise.toml", 30.0, "external")])
def test_linearize_equals_cli_json(name, speed, actuators):
    cli = cli_json("linearize", AIRCRAFT / name, "--speed", str(speed), "--actuators", actuators)
    ac = vtol.Aircraft.load(AIRCRAFT / name)
    lm = ac.linearize(speed, actuators=actuators)
    assert np.array_equal(lm.A, np.array(cli["a"]))
    assert np.array_equal(lm.B, np.array(cli["b"]))
    assert lm.state_names == cli["state_names"] and lm.input_names == cli["input_names"]
    assert len(lm.modes) == len(cli["modes"])
    for m, c in zip(lm.modes, cli["modes"]):
        assert m.eigenvalue == (c["eigenvalue_re"], c["eigenvalue_im"])
        assert m.label == c["label"] and m.damping_ratio == c["damping_ratio"]
        assert m.natural_frequency_rad_s == c["natural_frequency_rad_s"]
    assert lm.trim.pitch_deg == cli["trim"]["pitch_deg"]
