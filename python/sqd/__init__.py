"""sqd — biped gait control based on Spatially Quantized Dynamics.

Python interface to the Rust core (``sqd._sqd``). Units are SI throughout
(metres, seconds, radians); arrays are float64 numpy arrays whose shapes are
given in each docstring. Every error raised by sqd derives from
:class:`SqdError`.
"""

from ._sqd import (
    InvalidInputError,
    LogError,
    PatternFileError,
    RiccatiError,
    Robot,
    SpatialPattern,
    SimulationError,
    SqdError,
    SqdTracker,
    TrackerStatus,
    UrdfError,
    __version__,
    plan_walk,
)
from . import plot
from ._sqd import local_optimization, optimize_pattern, sagittal_commands
from ._pattern import PatternSolution

__all__ = [
    "InvalidInputError",
    "LogError",
    "PatternFileError",
    "RiccatiError",
    "Robot",
    "SpatialPattern",
    "SimulationError",
    "SqdError",
    "SqdTracker",
    "TrackerStatus",
    "UrdfError",
    "__version__",
    "load_pattern",
    "plan_walk",
    "plot",
    "PatternSolution",
    "local_optimization",
    "optimize_pattern",
    "sagittal_commands",
]


def load_pattern(path, *, robot=None):  # type: ignore[no-untyped-def]
    """Loads a saved spatial walking pattern (same as ``SpatialPattern.load``).

    Raises:
        PatternFileError: wrong, truncated or mismatched file.
    """
    return SpatialPattern.load(path, robot=robot)
