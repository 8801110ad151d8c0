"""sqd — biped gait control based on Spatially Quantized Dynamics.

Python interface to the Rust core (``sqd._sqd``). Units are SI throughout
(metres, seconds, radians); arrays are float64 numpy arrays whose shapes are
given in each docstring. Every error raised by sqd derives from
:class:`SqdError`.
"""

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


def load_pattern(path, *, robot=None):  # type: ignore[no-untyped-def]
    """Loads a saved spatial walking pattern (same as ``SpatialPattern.load``).

    Raises:
        PatternFileError: wrong, truncated or mismatched file.
    """
    return SpatialPattern.load(path, robot=robot)
