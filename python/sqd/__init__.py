"""sqd — biped gait control based on Spatially Quantized Dynamics.

Python interface to the Rust core (``sqd._sqd``). Units are SI throughout
(metres, seconds, radians); arrays are float64 numpy arrays whose shapes are
given in each docstring. Every error raised by sqd derives from
:class:`SqdError`.

Bad arguments, one policy at every entry point (the bindings convert through
``crates/sqd-py/src/convert.rs``):

- a wrong *value* raises :class:`InvalidInputError` (also a ``ValueError``)
  whose message names the parameter and what it got: an array that numpy
  cannot turn into float64 or has the wrong shape or length, a non-finite or
  out-of-range number, an integer of the wrong sign or too large (a Python
  int of any size, e.g. ``n_steps=10**30``, is range-checked, never an
  ``OverflowError``);
- a wrong *type* for a scalar (a float or a string where an int is expected,
  a string where a float is) raises ``TypeError`` naming the argument, as
  Python's own functions do; so do calling errors (a keyword-only option
  passed by position, an unknown keyword);
- array arguments accept any array-like (lists, integer arrays): they are
  converted to float64, never rejected for their dtype alone;
- files: :class:`UrdfError`, :class:`PatternFileError`, :class:`LogError`
  for a file that is wrong; the numerics: :class:`RiccatiError`,
  :class:`SimulationError`. A file that cannot be opened at all raises the
  ``OSError`` subclass of the cause (``FileNotFoundError``, ...) from
  ``Simulator`` and ``load_log``, but :class:`UrdfError` /
  :class:`PatternFileError` naming the path from ``Robot.from_urdf`` and
  ``SpatialPattern.load`` (their loaders report every file problem as one
  error type); catch both where it matters.

No Rust panic reaches Python.
"""

from __future__ import annotations

import os

from ._sqd import (
    InvalidInputError,
    Log,
    LogError,
    LogTruncatedWarning,
    PatternFileError,
    PreviewController,
    PreviewGains,
    RiccatiError,
    Sensors,
    SimRun,
    Robot,
    SpatialPattern,
    SimulationError,
    Simulator,
    SqdError,
    SqdTracker,
    TrackerStatus,
    UrdfError,
    __version__,
    load_log,
    preview_gains,
    previewed_zmp,
    plan_walk,
    push_walks,
    robustness,
    local_optimization,
    optimize_pattern,
    sagittal_commands,
    simulate,
)
from ._pattern import PatternSolution
from . import plot

__all__ = [
    "InvalidInputError",
    "LogError",
    "PatternFileError",
    "PreviewController",
    "PreviewGains",
    "RiccatiError",
    "Robot",
    "SpatialPattern",
    "SimulationError",
    "SqdError",
    "SqdTracker",
    "TrackerStatus",
    "UrdfError",
    "__version__",
    # simulator (sqd-sim)
    "Log",
    "LogTruncatedWarning",
    "Sensors",
    "SimRun",
    "Simulator",
    "load_log",
    "PatternSolution",
    "local_optimization",
    "optimize_pattern",
    "sagittal_commands",
    "preview_gains",
    "previewed_zmp",
    "load_pattern",
    "plan_walk",
    "plot",
    "simulate",
    # robustness of the walk
    "push_walks",
    "robustness",
]


def load_pattern(path: str | os.PathLike[str], *, robot: Robot | None = None) -> SpatialPattern:
    """Loads a saved spatial walking pattern (same as ``SpatialPattern.load``).

    Raises:
        PatternFileError: wrong, truncated or mismatched file.
    """
    return SpatialPattern.load(path, robot=robot)
