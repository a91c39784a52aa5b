"""A gymnasium environment: hover the quadrotor from rotor-speed actions.

Needs the optional dependency ``gymnasium`` (``pip install vtol[gym]``)::

    from vtol.gym import QuadrotorHover
    env = QuadrotorHover("aircraft/quadrotor.toml")
    obs, info = env.reset(seed=0)
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())

The aircraft starts near its hover trim, displaced by a random offset; the agent commands
the four rotor speeds (normalised to [-1, 1] about the hover speed) at ``control_hz``, the
engine integrates them at ``dt`` with its motor lags. Observation (float32, 13): position
error from the hover point (NED, m), velocity (NED, m/s), attitude quaternion (scalar
first) and body rates (rad/s). Reward: 1 per step alive minus the weighted squared
position error, velocity and rates; the episode ends when the aircraft strays farther than
``max_distance_m`` or tilts past 80 degrees, and is truncated after ``max_steps`` steps.
"""

from __future__ import annotations

from typing import Any, Optional

import numpy as np

try:
    import gymnasium
    from gymnasium import spaces
except ImportError as e:  # pragma: no cover - the message is the point
    raise ImportError("vtol.gym needs gymnasium: pip install 'gymnasium>=1.0' (or pip install vtol[gym])") from e

from . import Aircraft, DivergedError, Simulation


class QuadrotorHover(gymnasium.Env):
    """Hover a multirotor at its trim point from normalised rotor-speed actions."""

    metadata = {"render_modes": []}

    def __init__(
        self,
        aircraft: "str | Aircraft",
        *,
        dt: float = 0.004,
        control_hz: float = 50.0,
        max_steps: int = 500,
        start_offset_m: float = 0.5,
        max_distance_m: float = 5.0,
    ) -> None:
        super().__init__()
        self.aircraft = aircraft if isinstance(aircraft, Aircraft) else Aircraft.load(aircraft)
        self.rotors = [i for i, e in enumerate(self.aircraft.effectors) if e["kind"] == "rotor_speed"]
        if len(self.rotors) != len(self.aircraft.effectors):
            raise ValueError("QuadrotorHover needs an aircraft whose every effector is a rotor speed")
        self.sim = Simulation(self.aircraft, dt=dt)
        trim = self.sim.trim(0.0)
        self.hover_state = self.sim.state
        self.hover_speed = trim.effectors.copy()
        low = np.array([e["min"] for e in self.aircraft.effectors])
        high = np.array([e["max"] for e in self.aircraft.effectors])
        self.span = np.minimum(self.hover_speed - low, high - self.hover_speed)
        self.substeps = max(1, int(round(1.0 / (control_hz * dt))))
        self.max_steps = max_steps
        self.start_offset_m = start_offset_m
        self.max_distance_m = max_distance_m
        self.target = self.hover_state[0:3].copy()
        m = len(self.rotors)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(m,), dtype=np.float32)
        self.observation_space = spaces.Box(-np.inf, np.inf, shape=(13,), dtype=np.float32)
        self._state = np.zeros(self.aircraft.n_states)
        self._u = self.hover_speed.copy()
        self._steps = 0

    def _observation(self) -> np.ndarray:
        x = self._state
        obs = np.empty(13, dtype=np.float32)
        obs[0:3] = x[0:3] - self.target
        obs[3:6] = self.sim.velocity_ned
        obs[6:10] = x[6:10]
        obs[10:13] = x[10:13]
        return obs

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None) -> "tuple[np.ndarray, dict[str, Any]]":
        super().reset(seed=seed)
        x = self.hover_state.copy()
        x[0:3] += self.np_random.uniform(-self.start_offset_m, self.start_offset_m, size=3)
        self.sim.set_state(x, self.hover_speed)
        self.sim.reset()
        self.sim.read_state(self._state)
        self._steps = 0
        return self._observation(), {}

    def step(self, action: np.ndarray) -> "tuple[np.ndarray, float, bool, bool, dict[str, Any]]":
        a = np.clip(np.asarray(action, dtype=np.float64), -1.0, 1.0)
        np.multiply(a, self.span, out=self._u)
        self._u += self.hover_speed
        self._steps += 1
        try:
            self.sim.step(self._u, n=self.substeps, out=self._state)
        except DivergedError:
            return self._observation(), -100.0, True, False, {"diverged": True}
        obs = self._observation()
        distance = float(np.linalg.norm(obs[0:3]))
        qw, qx, qy, qz = (float(v) for v in obs[6:10])
        cos_tilt = 1.0 - 2.0 * (qx * qx + qy * qy)
        terminated = distance > self.max_distance_m or cos_tilt < np.cos(np.radians(80.0))
        reward = 1.0 - distance**2 - 0.1 * float(obs[3:6] @ obs[3:6]) - 0.1 * float(obs[10:13] @ obs[10:13])
        truncated = (not terminated) and self._steps >= self.max_steps
        return obs, float(reward), bool(terminated), bool(truncated), {}
