"""Type stubs of the extension module `vtol._vtol` (re-exported by `vtol`)."""

from os import PathLike
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

FloatArray = npt.NDArray[np.float64]
ArrayLike = Union[FloatArray, Sequence[float]]
Effector = Union[str, int]

class VtolError(Exception):
    """Base class of the errors the engine raises."""

class AircraftError(VtolError):
    """The aircraft file cannot be read, is not valid (each problem located as file:line: key), or does not build."""

    problems: List[Tuple[Optional[int], str, str]]
    """(line, key, message) of each problem of an invalid description (absent for a read or build error)."""

class TrimError(VtolError):
    """No trim at the requested flight condition."""

class DivergedError(VtolError):
    """A step produced a non-finite state; the simulation keeps the state before it."""

class Aircraft:
    """An aircraft description (TOML) loaded with `set` overrides and built."""

    @staticmethod
    def load(path: Union[str, PathLike[str]], set: Optional[Mapping[str, Union[float, str]]] = None) -> Aircraft: ...
    @staticmethod
    def from_toml(text: str, name: str = "<string>", set: Optional[Mapping[str, Union[float, str]]] = None) -> Aircraft: ...
    def check(self) -> List[str]:
        """The warnings of the file (`file:line: key: message`); errors were raised at load."""
    @property
    def name(self) -> str: ...
    @property
    def hash(self) -> str:
        """Content hash of the description after overrides, 64 hex digits."""
    @property
    def source(self) -> str: ...
    @property
    def mass_kg(self) -> float: ...
    @property
    def effectors(self) -> List[Dict[str, Any]]:
        """Dicts with name, kind, unit, min, max, reference (SI) and time_constant_s."""
    @property
    def effector_names(self) -> List[str]: ...
    @property
    def rotor_names(self) -> List[str]: ...
    @property
    def n_states(self) -> int: ...
    def trim(
        self,
        speed: float = 0.0,
        *,
        climb_rate: Optional[float] = None,
        climb_angle_deg: Optional[float] = None,
        sideslip_deg: float = 0.0,
        turn_rate_deg_s: float = 0.0,
        altitude: Optional[float] = None,
        controls: str = "all",
        isa_offset_k: float = 0.0,
    ) -> TrimPoint: ...
    def linearize(
        self,
        speed: float = 0.0,
        *,
        actuators: str = "external",
        climb_rate: Optional[float] = None,
        climb_angle_deg: Optional[float] = None,
        sideslip_deg: float = 0.0,
        turn_rate_deg_s: float = 0.0,
        altitude: Optional[float] = None,
        controls: str = "all",
        isa_offset_k: float = 0.0,
    ) -> LinearModel: ...

class TrimPoint:
    """A trim point: condition, attitude, effector values, rotor outputs, residual."""

    airspeed_m_s: float
    climb_angle_deg: float
    sideslip_deg: float
    turn_rate_deg_s: float
    altitude_m: float
    pitch_deg: float
    roll_deg: float
    alpha_deg: float
    state: FloatArray
    effectors: FloatArray
    effectors_file_units: FloatArray
    effector_names: List[str]
    effector_units: List[str]
    at_limits: List[str]
    rotor_thrust_n: FloatArray
    rotor_torque_nm: FloatArray
    rotor_power_w: FloatArray
    rotor_speed_rpm: FloatArray
    total_power_w: float
    residual: FloatArray
    residual_norm: float
    iterations: int

class Mode:
    """One eigenmode of a linear model."""

    eigenvalue: Tuple[float, float]
    natural_frequency_rad_s: float
    damping_ratio: float
    period_s: Optional[float]
    time_to_half_or_double_s: Optional[float]
    label: str
    dominant_states: List[Tuple[str, float]]

class LinearModel:
    """dx/dt = A dx + B du at a trim point, with its eigenmodes."""

    A: FloatArray
    B: FloatArray
    state_names: List[str]
    input_names: List[str]
    x0: FloatArray
    u0: FloatArray
    modes: List[Mode]
    trim: TrimPoint

class Simulation:
    """One aircraft stepped by a fixed dt (RK4, commands held over a step)."""

    def __init__(self, aircraft: Aircraft, dt: float = 0.004, *, wind_ned: Optional[ArrayLike] = None) -> None: ...
    def trim(
        self,
        speed: float = 0.0,
        *,
        climb_rate: Optional[float] = None,
        climb_angle_deg: Optional[float] = None,
        sideslip_deg: float = 0.0,
        turn_rate_deg_s: float = 0.0,
        altitude: Optional[float] = None,
        controls: str = "all",
        isa_offset_k: float = 0.0,
    ) -> TrimPoint: ...
    def set_state(self, state: ArrayLike, commands: ArrayLike) -> None: ...
    def reset(self) -> None: ...
    def step(self, u: Optional[ArrayLike] = None, n: int = 1, out: Optional[FloatArray] = None) -> None:
        """Steps n times with commands u (SI); writes the new state into out if given."""
    def set_command(self, effector: Effector, value: float) -> None: ...
    def fail_effector(self, effector: Effector, health: str = "failed", value: Optional[float] = None) -> None: ...
    def clear_failure(self, effector: Effector) -> None: ...
    def read_state(self, out: FloatArray) -> None: ...
    wind_ned: FloatArray
    @property
    def state(self) -> FloatArray: ...
    @property
    def state_names(self) -> List[str]: ...
    @property
    def effector_names(self) -> List[str]: ...
    @property
    def rotor_names(self) -> List[str]: ...
    @property
    def element_names(self) -> List[str]: ...
    @property
    def commands(self) -> FloatArray: ...
    @property
    def applied_commands(self) -> FloatArray: ...
    @property
    def effector_states(self) -> FloatArray: ...
    @property
    def time_s(self) -> float: ...
    @property
    def steps_done(self) -> int: ...
    @property
    def dt(self) -> float: ...
    @property
    def position_ned(self) -> FloatArray: ...
    @property
    def velocity_ned(self) -> FloatArray: ...
    @property
    def velocity_body(self) -> FloatArray: ...
    @property
    def quaternion(self) -> FloatArray: ...
    @property
    def euler(self) -> FloatArray: ...
    @property
    def rates_body(self) -> FloatArray: ...
    def accelerations(self) -> Dict[str, FloatArray]: ...
    def air_data(self) -> Dict[str, Any]: ...
    def rotor_loads(self) -> Dict[str, FloatArray]: ...
    def element_loads(self) -> FloatArray: ...
    def total_load(self) -> FloatArray: ...
    def total_power_w(self) -> float: ...

class SimulationBatch:
    """N instances of one aircraft stepped together with the GIL released."""

    def __init__(self, aircraft: Aircraft, n: int, dt: float = 0.004) -> None: ...
    def __len__(self) -> int: ...
    def trim(
        self,
        speed: float = 0.0,
        *,
        climb_rate: Optional[float] = None,
        climb_angle_deg: Optional[float] = None,
        sideslip_deg: float = 0.0,
        turn_rate_deg_s: float = 0.0,
        altitude: Optional[float] = None,
        controls: str = "all",
        isa_offset_k: float = 0.0,
    ) -> TrimPoint: ...
    def set_states(self, states: FloatArray, commands: FloatArray) -> None: ...
    def set_wind_ned(self, winds: FloatArray) -> None: ...
    def reset(self) -> None: ...
    def step(self, u: Optional[FloatArray] = None, n: int = 1, out: Optional[FloatArray] = None) -> None: ...
    @property
    def states(self) -> FloatArray: ...
    @property
    def commands(self) -> FloatArray: ...
    @property
    def time_s(self) -> float: ...
    @property
    def n_effectors(self) -> int: ...
    @property
    def n_states(self) -> int: ...

def simulate(
    aircraft: Aircraft,
    duration: float = 10.0,
    dt: float = 0.004,
    *,
    speed: Optional[float] = None,
    steps: Optional[Sequence[Tuple[str, float, float]]] = None,
    ramps: Optional[Sequence[Tuple[str, float, float, float]]] = None,
    wind_ned: Optional[ArrayLike] = None,
    every: int = 1,
    n_steps: Optional[int] = None,
    climb_rate: Optional[float] = None,
    climb_angle_deg: Optional[float] = None,
    sideslip_deg: float = 0.0,
    turn_rate_deg_s: float = 0.0,
    altitude: Optional[float] = None,
    controls: str = "all",
    isa_offset_k: float = 0.0,
) -> Dict[str, Any]:
    """The history arrays: time_s, state, inputs, effectors, rotor_thrust_n, rotor_power_w, columns, table, trim."""

def optimal_trim(
    aircraft: Aircraft,
    speeds: Sequence[float],
    *,
    criterion: str = "power",
    method: str = "kernel",
    climb_rate: Optional[float] = None,
    altitude: Optional[float] = None,
) -> List[Dict[str, Any]]: ...
def failures(
    aircraft: Aircraft,
    engines_out: int,
    speed: float = 0.0,
    *,
    criterion: str = "max_thrust",
    climb_rate: Optional[float] = None,
    altitude: Optional[float] = None,
    controls: str = "all",
) -> Dict[str, Any]: ...
def attainable(
    aircraft: Aircraft,
    speed: float = 0.0,
    *,
    axes: Tuple[str, str] = ("roll", "yaw"),
    baseline: Optional[Mapping[str, Union[float, str]]] = None,
    climb_rate: Optional[float] = None,
    altitude: Optional[float] = None,
    controls: str = "all",
) -> Dict[str, Any]: ...
def sweep(
    aircraft: Aircraft,
    parameter: str,
    values: Sequence[float],
    speed: float = 0.0,
    *,
    climb_rate: Optional[float] = None,
    altitude: Optional[float] = None,
    controls: str = "all",
) -> List[Dict[str, Any]]: ...
def fit_airfoil(polar: Union[str, FloatArray, Sequence[Sequence[float]]], *, reynolds: Optional[float] = None) -> Dict[str, Any]: ...
