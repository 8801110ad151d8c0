"""The result of :func:`sqd.optimize_pattern`."""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any

import numpy as np
import numpy.typing as npt

from . import _sqd

FloatArray = npt.NDArray[np.float64]

STATUSES = ("converged", "max_iterations", "line_search_failed", "non_finite")


@dataclass(frozen=True, eq=False)
class PatternSolution:
    """A spatial walking pattern (sagittal part of eq 10) optimised by DDP on eq 9.

    Attributes:
        v: speeds ``v*_0..v*_N`` (m/s), shape ``(N + 1,)``, all ``>= eps``.
        p: ZMP ``p*_0..p*_{N-1}`` (m), shape ``(N,)``.
        t: node times ``t_0..t_N`` of eq 4 (s), shape ``(N + 1,)``.
        cost: ``J_G`` of eq 9 at the result (plus the ``zmp_bounds`` penalty when given).
        iterations: number of DDP iterations done.
        status: ``"converged"``, ``"max_iterations"``, ``"line_search_failed"``
            or ``"non_finite"``.
        converged: ``status == "converged"``.
        residual: first-order optimality residual, the infinity norm of the
            gradient of the Lagrangian of eq 9 with respect to ``p`` (cost/m),
            with the multipliers of the active bounds ``v_k = eps``.
        active_bounds: number of nodes ``k = 1..N`` where ``v_k = eps``.

    The arrays are read-only float64 copies (also after unpickling).
    """

    v: FloatArray
    p: FloatArray
    t: FloatArray
    cost: float
    iterations: int
    status: str
    converged: bool
    residual: float
    active_bounds: int

    def __post_init__(self) -> None:
        for name in ("v", "p", "t"):
            arr = np.array(getattr(self, name), dtype=np.float64, copy=True)
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)
        if self.status not in STATUSES:
            raise _sqd.InvalidInputError(f"unknown status {self.status!r}")

    def __reduce__(self) -> tuple[Any, ...]:
        # Rebuild through __init__ so the arrays come back read-only.
        return (type(self), tuple(getattr(self, f.name) for f in fields(self)))

    def __repr__(self) -> str:
        return (
            f"PatternSolution(N={self.p.shape[0]}, status={self.status!r}, "
            f"cost={self.cost!r}, iterations={self.iterations}, residual={self.residual:.3g}, "
            f"active_bounds={self.active_bounds})"
        )
