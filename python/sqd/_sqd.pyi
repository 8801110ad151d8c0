"""Type stubs of the extension module ``sqd._sqd`` (checked by mypy.stubtest)."""

import numpy as np
import numpy.typing as npt

from ._pattern import PatternSolution

__version__: str

class SqdError(Exception): ...
class InvalidInputError(SqdError, ValueError): ...
class UrdfError(SqdError): ...
class RiccatiError(SqdError): ...
class PatternFileError(SqdError): ...
class LogError(SqdError): ...
class SimulationError(SqdError): ...

def sagittal_commands(
    *,
    step_length: float = 0.5,
    n_steps: int = 3,
    v_max: float = 0.5,
    dx: float = 0.001,
    eps: float = 0.005,
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.float64]]:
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
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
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
) -> PatternSolution:
    """Eq 9 by control-limited DDP."""
