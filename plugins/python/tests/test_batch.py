"""SimulationBatch: N instances stepped together equal N single simulations bit for bit."""

import numpy as np

import vtol


def test_batch_of_64_equals_64_single_runs(quadrotor):
    n, m = 64, len(quadrotor.effectors)
    rng = np.random.default_rng(7)
    batch = vtol.SimulationBatch(quadrotor, n, dt=0.004)
    trim = batch.trim(3.0)
    winds = rng.normal(0.0, 2.0, size=(n, 3))
    batch.set_wind_ned(winds)
    singles = []
    for i in range(n):
        s = vtol.Simulation(quadrotor, dt=0.004)
        s.trim(3.0)
        s.wind_ned = winds[i]
        singles.append(s)
    out = np.empty((n, quadrotor.n_states))
    for k in range(20):
        u = trim.effectors + rng.normal(0.0, 20.0, size=(n, m))
        batch.step(u, n=5, out=out)
        for i, s in enumerate(singles):
            s.step(u[i], n=5)
    for i, s in enumerate(singles):
        assert np.array_equal(out[i], s.state), i
    assert np.array_equal(batch.states, out)
    assert batch.time_s == singles[0].time_s


def test_a_batch_large_enough_to_be_split_over_threads_equals_single_runs(quadrotor):
    # 300 instances: more than one thread's share (128) on a machine of two or more cores.
    n, m = 300, len(quadrotor.effectors)
    rng = np.random.default_rng(11)
    batch = vtol.SimulationBatch(quadrotor, n, dt=0.004)
    trim = batch.trim(0.0)
    u = trim.effectors + rng.normal(0.0, 30.0, size=(n, m))
    out = np.empty((n, quadrotor.n_states))
    batch.step(u, n=10, out=out)
    for i in range(n):
        s = vtol.Simulation(quadrotor, dt=0.004)
        s.trim(0.0)
        s.step(u[i], n=10)
        assert np.array_equal(out[i], s.state), i


def test_batch_set_states_and_reset(quadrotor):
    batch = vtol.SimulationBatch(quadrotor, 3)
    batch.trim(0.0)
    x0 = batch.states
    batch.step(n=10)
    batch.reset()
    assert np.array_equal(batch.states, x0)
    x = x0.copy()
    x[:, 0] = [0.0, 1.0, 2.0]
    batch.set_states(x, batch.commands)
    assert np.array_equal(batch.states[:, 0], [0.0, 1.0, 2.0])
