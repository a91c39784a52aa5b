"""vtol.gym: the quadrotor hover environment passes gymnasium's own checker."""

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium")

from gymnasium.utils.env_checker import check_env  # noqa: E402

from conftest import AIRCRAFT  # noqa: E402


def test_check_env():
    from vtol.gym import QuadrotorHover

    env = QuadrotorHover(str(AIRCRAFT / "quadrotor.toml"))
    check_env(env, skip_render_check=True)


def test_hover_action_zero_stays_near_the_start():
    from vtol.gym import QuadrotorHover

    env = QuadrotorHover(str(AIRCRAFT / "quadrotor.toml"))
    obs, _ = env.reset(seed=3)
    start = obs[:3].copy()
    for _ in range(50):
        obs, reward, terminated, truncated, _ = env.step(np.zeros(4, dtype=np.float32))
        assert not terminated
    assert np.linalg.norm(obs[:3] - start) < 0.05
