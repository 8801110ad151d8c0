"""Type stubs of the extension module ``sqd._sqd``, checked against the runtime
by ``python3 -m mypy.stubtest sqd._sqd`` (python/tests/test_stubs.py, with the
allowlist python/tests/stubtest_allowlist.txt).

Containers are typed as the runtime extracts them: ``Simulator``'s
``joint_gains``, ``noise`` and ``log_metadata`` must be dicts and
``disturbances`` a list (a tuple or a ``MappingProxyType`` is refused)."""

import os
from typing import Any, Optional, Sequence, final

import numpy as np
import numpy.typing as npt

from ._pattern import PatternSolution

#: A float64 numpy array.
_F64 = npt.NDArray[np.float64]

__all__ = [
    "__version__",
    "SqdError",
    "InvalidInputError",
    "UrdfError",
    "RiccatiError",
    "PatternFileError",
    "LogError",
    "SimulationError",
    "Simulator",
    "Sensors",
    "SimRun",
    "Log",
    "load_log",
    "LogTruncatedWarning",
    "SqdTracker",
    "TrackerStatus",
    "simulate",
    "sagittal_commands",
    "local_optimization",
    "optimize_pattern",
    "PreviewGains",
    "PreviewController",
    "preview_gains",
    "previewed_zmp",
    "Robot",
    "SpatialPattern",
    "plan_walk",
    "robustness",
    "push_walks",
]

__version__: str
class SqdError(Exception): ...
class InvalidInputError(SqdError, ValueError): ...
class UrdfError(SqdError): ...
class RiccatiError(SqdError): ...
class PatternFileError(SqdError): ...
class LogError(SqdError):
    # Set by ``load_log(strict=True)`` on a truncated file: what was recovered.
    partial: Log
class SimulationError(SqdError): ...

# --- simulator (sqd-sim) -------------------------------------------------------------

from collections.abc import Callable


class LogTruncatedWarning(UserWarning): ...

@final
class Sensors:
    @property
    def t(self) -> float: ...
    @property
    def q(self) -> _F64: ...
    @property
    def qd(self) -> _F64: ...
    @property
    def tau(self) -> _F64: ...
    @property
    def saturated(self) -> npt.NDArray[np.bool_]: ...
    @property
    def base_position(self) -> _F64: ...
    @property
    def base_orientation(self) -> _F64: ...
    @property
    def base_linear_velocity(self) -> _F64: ...
    @property
    def base_angular_velocity(self) -> _F64: ...
    @property
    def com(self) -> _F64: ...
    @property
    def com_velocity(self) -> _F64: ...
    @property
    def angular_momentum(self) -> _F64: ...
    @property
    def zmp(self) -> _F64: ...
    @property
    def foot_wrenches(self) -> _F64: ...
    @property
    def foot_cop(self) -> _F64: ...
    @property
    def foot_contact(self) -> npt.NDArray[np.bool_]: ...
    @property
    def support_polygon(self) -> _F64: ...

@final
class SimRun:
    @property
    def t(self) -> _F64: ...
    @property
    def q(self) -> _F64: ...
    @property
    def qd(self) -> _F64: ...
    @property
    def tau(self) -> _F64: ...
    @property
    def com(self) -> _F64: ...
    @property
    def com_velocity(self) -> _F64: ...
    @property
    def zmp(self) -> _F64: ...
    @property
    def base_position(self) -> _F64: ...
    @property
    def base_orientation(self) -> _F64: ...
    @property
    def foot_wrenches(self) -> _F64: ...
    @property
    def foot_contact(self) -> npt.NDArray[np.bool_]: ...
    def __len__(self) -> int: ...

@final
class Simulator:
    def __new__(
        cls,
        robot: Any = None,
        *,
        dt: float = 0.002,
        physics_dt: float = 0.001,
        seed: int = 0,
        kp: float = 1.0e4,
        kd: float = 100.0,
        joint_gains: dict[str, tuple[float, float]] | None = None,
        friction: float = 1.0,
        contact_threshold: float = 10.0,
        noise: dict[str, float] | None = None,
        disturbances: list[dict[str, Any]] | None = None,
        package_dirs: Sequence[str | os.PathLike[str]] | None = None,
        log: str | os.PathLike[str] | None = None,
        gait_fields: Sequence[str] = ...,
        log_metadata: dict[str, dict[str, str]] | None = None,
    ) -> Simulator: ...
    @property
    def joint_names(self) -> list[str]: ...
    @property
    def mass(self) -> float: ...
    @property
    def foot_links(self) -> tuple[str, str]: ...
    @property
    def load_report(self) -> list[str]: ...
    @property
    def dt(self) -> float: ...
    @property
    def physics_dt(self) -> float: ...
    @property
    def t(self) -> float: ...
    @property
    def effort_limits(self) -> _F64: ...
    @property
    def saturation_count(self) -> _F64: ...
    def reset(
        self,
        q0: npt.ArrayLike | None = None,
        *,
        base_position: npt.ArrayLike | None = None,
        base_orientation: npt.ArrayLike | None = None,
    ) -> Sensors: ...
    def set_targets(self, q_target: npt.ArrayLike, qd_target: npt.ArrayLike | None = None) -> None: ...
    def step(self, q_target: npt.ArrayLike | None = None) -> Sensors: ...
    def sensors(self) -> Sensors: ...
    def true_sensors(self) -> Sensors: ...
    def link_pose(self, name: str) -> tuple[_F64, _F64]: ...
    def run(
        self,
        n_cycles: int,
        targets: npt.ArrayLike | Callable[[int, Sensors], npt.ArrayLike] | None = None,
        *,
        progress: bool = True,
    ) -> SimRun: ...
    def set_gait(self, name: str, value: float) -> None: ...
    def set_footsteps(self, footsteps: npt.ArrayLike) -> None: ...
    def close_log(self) -> None: ...

@final
class Log:
    @property
    def t(self) -> _F64: ...
    @property
    def joint_names(self) -> list[str]: ...
    @property
    def q(self) -> _F64: ...
    @property
    def qd(self) -> _F64: ...
    @property
    def tau(self) -> _F64: ...
    @property
    def q_target(self) -> _F64: ...
    @property
    def base_position(self) -> _F64: ...
    @property
    def base_orientation(self) -> _F64: ...
    @property
    def gait(self) -> dict[str, _F64]: ...
    @property
    def gait_fields(self) -> list[str]: ...
    @property
    def metadata(self) -> dict[str, dict[str, str]]: ...
    @property
    def robot_description(self) -> str | None: ...
    @property
    def truncated(self) -> bool: ...
    @property
    def error(self) -> str | None: ...
    def __len__(self) -> int: ...

def load_log(path: str | os.PathLike[str], *, strict: bool = False) -> Log:
    """Reads an sqd simulation log (MCAP); a file cut short is read up to its
    last complete chunk (``strict=True``: ``LogError`` with ``partial``).

    A file cut before its first complete chunk holds no sqd data: it raises
    ``LogError`` in both modes, without a ``partial`` attribute ("not an MCAP
    file" when the writer died before its first chunk, about 1 s, and left
    the file empty; "not an sqd simulation log" or a record error otherwise).
    """
@final
class TrackerStatus:
    """What one control cycle of Algorithm 1 did."""

    @property
    def cycle(self) -> int: ...
    @property
    def t(self) -> float: ...
    @property
    def k(self) -> int: ...
    @property
    def x(self) -> float: ...
    @property
    def h(self) -> float: ...
    @property
    def iterations(self) -> int: ...
    @property
    def node_time(self) -> float: ...
    @property
    def speed(self) -> float: ...
    @property
    def zmp(self) -> float: ...
    @property
    def next_speed(self) -> float: ...
    @property
    def node_dt(self) -> float: ...
    @property
    def v_cmd(self) -> float: ...
    @property
    def p_cmd(self) -> float: ...
    @property
    def finished(self) -> bool: ...
    @property
    def q(self) -> _F64 | None: ...
    @property
    def flags(self) -> dict[str, bool]: ...

@final
class SqdTracker:
    """Algorithm 1 (SQD gait control) with the feedback of eqs 11-12, one cycle per step."""

    def __new__(
        cls,
        v_star: npt.ArrayLike,
        p_star: npt.ArrayLike,
        *,
        com_height: float,
        dx: float = 0.001,
        beta: float = 1.0,
        eps: float = 0.005,
        g: float = 9.81,
        dt: float = 0.002,
        kv: float = 0.0,
        kzmp: float = 0.0,
        q_star: npt.ArrayLike | None = None,
        max_speed_error: float = 1.0,
        max_zmp_error: float = 0.5,
        max_iterations: int | None = None,
        terminal_ramp_nodes: int = 0,
    ) -> SqdTracker: ...
    def step(self, v_sens: float, p_sens: float) -> TrackerStatus: ...
    def set_zmp_command_range(self, zmp_range: tuple[float, float] | None) -> None: ...
    def previewed_zmp(self, py_star: npt.ArrayLike, *, horizon: float = 1.6) -> _F64:
        """Algorithm 2 after the last cycle: previewed lateral ZMP (m), shape ``(L + 1,)``."""
    def reset(self) -> None: ...
    @property
    def n(self) -> int: ...
    @property
    def k(self) -> int: ...
    @property
    def finished(self) -> bool: ...
    @property
    def cycles(self) -> int: ...

def sagittal_commands(
    *,
    step_length: float = 0.5,
    n_steps: int = 3,
    v_max: float = 0.5,
    dx: float = 0.001,
    eps: float = 0.005,
) -> tuple[_F64, _F64, _F64]:
    """``(x, p_cmd, v_cmd)``, each of shape ``(N + 1,)`` (m, m, m/s)."""

def local_optimization(
    p_cmd: npt.ArrayLike,
    v_cmd: npt.ArrayLike,
    *,
    com_height: float,
    dx: float = 0.001,
    beta: float = 1.0,
    eps: float = 0.005,
    g: float = 9.81,
) -> tuple[_F64, _F64]:
    """``(v, p)`` of shapes ``(N + 1,)`` (m/s) and ``(N,)`` (m)."""

def optimize_pattern(
    p_cmd: npt.ArrayLike,
    v_cmd: npt.ArrayLike,
    *,
    com_height: float,
    dx: float = 0.001,
    beta: float = 1.0,
    eps: float = 0.005,
    g: float = 9.81,
    p_init: npt.ArrayLike | None = None,
    max_iter: int = 200,
    tol: float = 1e-10,
    zmp_bounds: tuple[npt.ArrayLike, npt.ArrayLike] | None = None,
    zmp_bounds_weight: float = 1000.0,
) -> PatternSolution:
    """Eq 9 by control-limited DDP (with an exterior penalty keeping p inside zmp_bounds, shapes (N,))."""

@final
class PreviewGains:
    """Gains of the ZMP preview servo (Kajita 2003 signs)."""

    @property
    def gi(self) -> float: ...
    @property
    def gx(self) -> _F64: ...  # (3,)
    @property
    def gp(self) -> _F64: ...  # (L,)
    @property
    def p(self) -> _F64: ...  # (4, 4)
    @property
    def l(self) -> int: ...
    @property
    def horizon(self) -> float: ...
    @property
    def dt(self) -> float: ...
    @property
    def com_height(self) -> float: ...
    @property
    def qe(self) -> float: ...
    @property
    def r(self) -> float: ...
    @property
    def g(self) -> float: ...
    @property
    def dare_iterations(self) -> int: ...
    @property
    def dare_residual(self) -> float: ...

def preview_gains(
    *,
    com_height: float,
    dt: float = 0.002,
    horizon: float = 1.6,
    qe: float = 1.0,
    r: float = 1e-6,
    g: float = 9.81,
) -> PreviewGains: ...

@final
class PreviewController:
    """Cart-table ZMP preview controller (eqs 17-20)."""

    def __new__(
        cls,
        gains: PreviewGains | None = None,
        *,
        com_height: float | None = None,
        dt: float | None = None,
        horizon: float | None = None,
        qe: float | None = None,
        r: float | None = None,
        g: float | None = None,
    ) -> PreviewController: ...
    def step(self, p_ref: npt.ArrayLike, *, zmp_range: tuple[float, float] | None = None) -> _F64: ...  # (L+1,) -> (3,)
    def reset(self, y: npt.ArrayLike | None = None) -> None: ...
    @property
    def y(self) -> _F64: ...  # (3,)
    @property
    def zmp(self) -> float: ...
    @property
    def error_sum(self) -> float: ...
    @property
    def window_len(self) -> int: ...
    @property
    def gains(self) -> PreviewGains: ...

def previewed_zmp(
    v_star: npt.ArrayLike,
    px_star: npt.ArrayLike,
    py_star: npt.ArrayLike,
    *,
    k: int,
    t_k: float,
    v_k: float,
    t_now: float,
    com_height: float,
    dx: float = 0.001,
    beta: float = 1.0,
    eps: float = 0.005,
    g: float = 9.81,
    dt: float = 0.002,
    horizon: float = 1.6,
    terminal_ramp_nodes: int = 0,
) -> _F64: ...  # (L+1,)

@final
class Robot:
    @staticmethod
    def default() -> Robot: ...
    @staticmethod
    def from_urdf(
        path: str | os.PathLike[str],
        *,
        package_dirs: Optional[Sequence[str | os.PathLike[str]]] = None,
        foot_links: Optional[tuple[str, str]] = None,
    ) -> Robot: ...
    @property
    def mass(self) -> float: ...
    @property
    def name(self) -> str: ...
    @property
    def joint_names(self) -> list[str]: ...
    @property
    def foot_links(self) -> tuple[str, str]: ...
    @property
    def urdf(self) -> str: ...
    @property
    def com(self) -> _F64: ...
    def __copy__(self) -> Robot: ...
    def __deepcopy__(self, memo: object, /) -> Robot: ...

@final
class SpatialPattern:
    @property
    def dx(self) -> float: ...
    @property
    def t(self) -> _F64: ...
    @property
    def converged(self) -> Optional[bool]: ...
    @property
    def iterations(self) -> Optional[int]: ...
    @property
    def cost(self) -> Optional[float]: ...
    @property
    def x(self) -> _F64: ...
    @property
    def v(self) -> _F64: ...
    @property
    def px(self) -> _F64: ...
    @property
    def py(self) -> _F64: ...
    @property
    def q(self) -> _F64: ...
    @property
    def joint_names(self) -> list[str]: ...
    @property
    def base_position(self) -> _F64: ...
    @property
    def base_orientation(self) -> _F64: ...
    @property
    def com(self) -> _F64: ...
    @property
    def leg_points(self) -> _F64: ...
    @property
    def com_height(self) -> float: ...
    @property
    def footsteps(self) -> _F64: ...
    def save(self, path: str | os.PathLike[str]) -> None: ...
    @staticmethod
    def load(path: str | os.PathLike[str], *, robot: Optional[Robot] = None) -> SpatialPattern: ...
    def __copy__(self) -> SpatialPattern: ...
    def __deepcopy__(self, memo: object, /) -> SpatialPattern: ...
    def __len__(self) -> int: ...

def plan_walk(
    robot: Robot,
    *,
    n_steps: int = 3,
    step_length: float = 0.5,
    step_width: float = 0.19,
    swing_height: float = 0.05,
    heel_strike_angle: float = 0.2,
    toe_off_angle: float = 0.3,
    double_support: float = 0.08,
    dx: float = 0.001,
    v_max: float = 0.5,
    eps: float = 0.005,
    beta: float = 1.0,
    g: float = 9.81,
    com_height: Optional[float] = None,
    max_iter: int = 200,
    tol: float = 1e-10,
    zmp_support_margin: Optional[float] = 0.04,
    zmp_support_rolling_angle: Optional[float] = 0.01,
) -> SpatialPattern: ...

def simulate(
    robot: Robot,
    plan: SpatialPattern,
    *,
    log: str | os.PathLike[str] | None = None,
    progress: bool = True,
    kv: float = -0.03,
    kzmp: float = -1.5,
    terminal_ramp_nodes: int = 100,
    stabilizer: bool = True,
    foot_force_control: bool = True,
    stabilizer_gains: dict[str, float] | None = None,
    sole_anchor: bool = True,
    zmp_command_margin: float | None = 0.02,
    rolling_edge_angle: float | None = 0.01,
    swing_pitch_gain: float = 0.0,
    swing_roll_gain: float = 1.0,
    com_bias_calibration: float | None = 0.4,
    ankle_roll_servo: tuple[float, float] | None = (6000.0, 60.0),
    settle_time: float = 1.5,
    max_time: float = 30.0,
    dt: float = 0.002,
    physics_dt: float = 0.001,
) -> dict[str, Any]: ...

def robustness(
    robot: Robot,
    plan: SpatialPattern,
    *,
    progress: bool = True,
) -> dict[str, Any]: ...
def push_walks(
    robot: Robot,
    plan: SpatialPattern,
    *,
    pushes: Sequence[tuple[str, str, float]],
    progress: bool = True,
) -> list[dict[str, Any]]: ...
