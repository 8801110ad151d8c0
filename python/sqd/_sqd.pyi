"""Type stubs of the extension module ``sqd._sqd`` (checked by mypy.stubtest)."""

import numpy as np
import numpy.typing as npt

__version__: str

class SqdError(Exception): ...
class InvalidInputError(SqdError, ValueError): ...
class UrdfError(SqdError): ...
class RiccatiError(SqdError): ...
class PatternFileError(SqdError): ...
class LogError(SqdError): ...
class SimulationError(SqdError): ...

# Lateral control (Section III): preview-servo gains, preview controller, Algorithm 2.

class PreviewGains:
    """Gains of the ZMP preview servo (Kajita 2003 signs)."""

    @property
    def gi(self) -> float: ...
    @property
    def gx(self) -> npt.NDArray[np.float64]: ...  # (3,)
    @property
    def gp(self) -> npt.NDArray[np.float64]: ...  # (L,)
    @property
    def p(self) -> npt.NDArray[np.float64]: ...  # (4, 4)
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

class PreviewController:
    """Cart-table ZMP preview controller (eqs 17-20)."""

    def __init__(
        self,
        gains: PreviewGains | None = None,
        *,
        com_height: float | None = None,
        dt: float = 0.002,
        horizon: float = 1.6,
        qe: float = 1.0,
        r: float = 1e-6,
        g: float = 9.81,
    ) -> None: ...
    def step(self, p_ref: npt.ArrayLike) -> npt.NDArray[np.float64]: ...  # (L+1,) -> (3,)
    def reset(self, y: npt.ArrayLike | None = None) -> None: ...
    @property
    def y(self) -> npt.NDArray[np.float64]: ...  # (3,)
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
) -> npt.NDArray[np.float64]: ...  # (L+1,)
