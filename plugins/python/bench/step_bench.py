"""Per-step cost from Python, measured in one run (BENCHMARKS.md, "Python package"):

  * the Rust step itself: one `Simulation.step(n=N)` call, N steps inside Rust;
  * `Simulation.step(u)` per call (new commands each call, the Python loop's cost
    included), and `step(u, out=x)` writing the state into a preallocated array: the
    binding overhead is the per-call time minus the Rust step;
  * `SimulationBatch` of 1024 quadrotors, `step(U, out=X)` per call, per aircraft-step;
  * RotorPy's `Multirotor.step()` on the same vehicle (mass, inertia, arm, kt, kq, motor
    lag and speed range of aircraft/quadrotor.toml), when rotorpy is installed.

    python plugins/python/bench/step_bench.py [--rounds 5] [--json out.json]

Each figure is the median over `--rounds` rounds (the machine is shared; the minimum is
printed beside it). CPU time of the process (time.process_time) is used, so time spent
descheduled by other load does not count. The batch releases the GIL and splits its
instances over the machine's cores: its CPU time sums over its threads (the work per
aircraft-step), and its wall time (`*_wall_us`, time.perf_counter) is what a study waits,
about the CPU time over the number of idle cores.
"""

import argparse
import json
import statistics
import time
from pathlib import Path

import numpy as np

import vtol

ROOT = Path(__file__).resolve().parents[3]
QUAD = ROOT / "aircraft" / "quadrotor.toml"


def timed(f, count, clock=time.process_time):
    t0 = clock()
    f()
    return (clock() - t0) / count


def rounds(f, count, n, clock=time.process_time):
    xs = [timed(f, count, clock) for _ in range(n)]
    return statistics.median(xs), min(xs)


def ours(n_rounds):
    ac = vtol.Aircraft.load(QUAD)
    sim = vtol.Simulation(ac, dt=0.004)
    trim = sim.trim(0.0)
    u = trim.effectors.copy()
    x = np.empty(ac.n_states)
    calls = 200_000

    def inside():
        sim.reset()
        sim.step(n=calls)

    def per_call():
        sim.reset()
        step = sim.step
        for _ in range(calls):
            step(u)

    def per_call_out():
        sim.reset()
        step = sim.step
        for _ in range(calls):
            step(u, 1, x)

    def per_call_hold():
        sim.reset()
        step = sim.step
        for _ in range(calls):
            step()

    def empty_loop():
        for _ in range(calls):
            pass

    out = {
        "rust_step_us": rounds(inside, calls, n_rounds),
        "python_step_u_us": rounds(per_call, calls, n_rounds),
        "python_step_u_out_us": rounds(per_call_out, calls, n_rounds),
        "python_step_hold_us": rounds(per_call_hold, calls, n_rounds),
        "python_empty_loop_us": rounds(empty_loop, calls, n_rounds),
    }
    n = 1024
    batch = vtol.SimulationBatch(ac, n, dt=0.004)
    batch.trim(0.0)
    U = np.tile(u, (n, 1))
    X = np.empty((n, ac.n_states))
    k = 200

    def batch_calls():
        batch.reset()
        for _ in range(k):
            batch.step(U, 1, X)

    def batch_inside():
        batch.reset()
        batch.step(None, k)

    out["batch_1024_per_aircraft_step_us"] = rounds(batch_calls, k * n, n_rounds)
    out["batch_1024_held_n200_per_aircraft_step_us"] = rounds(batch_inside, k * n, n_rounds)
    out["batch_1024_per_aircraft_step_wall_us"] = rounds(batch_calls, k * n, n_rounds, time.perf_counter)
    return {key: (v[0] * 1e6, v[1] * 1e6) for key, v in out.items()}


def rotorpy_params():
    """aircraft/quadrotor.toml in RotorPy's quad_params (its Multirotor's dict)."""
    arm = 0.225
    kt, kq = 1.2451e-5, 1.9266e-7
    d = arm / np.sqrt(2)
    return {
        "mass": 1.5,
        "Ixx": 0.014,
        "Iyy": 0.014,
        "Izz": 0.025,
        "Ixy": 0.0,
        "Iyz": 0.0,
        "Ixz": 0.0,
        "num_rotors": 4,
        "rotor_pos": {
            "r1": np.array([d, -d, 0.04]),
            "r2": np.array([-d, d, 0.04]),
            "r3": np.array([d, d, 0.04]),
            "r4": np.array([-d, -d, 0.04]),
        },
        "rotor_directions": np.array([1, 1, -1, -1]),
        "rI": np.array([0.0, 0.0, 0.0]),
        "c_Dx": 0.5 * 1.225 * 0.03,
        "c_Dy": 0.5 * 1.225 * 0.03,
        "c_Dz": 0.5 * 1.225 * 0.03,
        "k_eta": kt,
        "k_m": kq / kt,
        "k_d": 0.0,
        "k_z": 0.0,
        "k_h": 0.0,
        "k_flap": 0.0,
        "tau_m": 0.04,
        "rotor_speed_min": 0.0,
        "rotor_speed_max": 8500 * 2 * np.pi / 60,
        "motor_noise_std": 0.0,
    }


def rotorpy(n_rounds):
    try:
        from rotorpy.vehicles.multirotor import Multirotor
    except ImportError as e:
        return {"error": f"rotorpy is not installed ({e}): pip install rotorpy"}
    p = rotorpy_params()
    hover = float(np.sqrt(p["mass"] * 9.81 / (4 * p["k_eta"])))
    quad = Multirotor(p, control_abstraction="cmd_motor_speeds", aero=True)
    state0 = {
        "x": np.zeros(3),
        "v": np.zeros(3),
        "q": np.array([0.0, 0.0, 0.0, 1.0]),
        "w": np.zeros(3),
        "wind": np.zeros(3),
        "rotor_speeds": np.full(4, hover),
    }
    control = {"cmd_motor_speeds": np.full(4, hover)}
    steps = 2000

    def run():
        s = dict(state0)
        for _ in range(steps):
            s = quad.step(s, control, 0.004)

    med, lo = rounds(run, steps, n_rounds)
    return {"rotorpy_step_us": (med * 1e6, lo * 1e6), "hover_rad_s": hover}


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--rounds", type=int, default=5)
    p.add_argument("--json")
    args = p.parse_args()
    r = ours(args.rounds)
    r.update(rotorpy(args.rounds))
    rust = r["rust_step_us"][0]
    for key, v in r.items():
        if isinstance(v, tuple):
            extra = f"  overhead {v[0] - rust:.3f} us" if key.startswith("python_step") else ""
            print(f"{key:44s} median {v[0]:10.3f} us  min {v[1]:10.3f} us{extra}")
        else:
            print(f"{key:44s} {v}")
    if "rotorpy_step_us" in r:
        print(f"RotorPy step / our Python step(u): {r['rotorpy_step_us'][0] / r['python_step_u_us'][0]:.0f}x")
        print(f"RotorPy step / our batch aircraft-step: {r['rotorpy_step_us'][0] / r['batch_1024_per_aircraft_step_us'][0]:.0f}x")
    if args.json:
        Path(args.json).write_text(json.dumps(r, indent=1))


if __name__ == "__main__":
    main()
