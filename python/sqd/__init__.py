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
    PreviewController,
    PreviewGains,
    RiccatiError,
    SimulationError,
    SqdError,
    SqdTracker,
    TrackerStatus,
    UrdfError,
    __version__,
    preview_gains,
    previewed_zmp,
)
from ._sqd import local_optimization, optimize_pattern, sagittal_commands
from ._pattern import PatternSolution

__all__ = [
    "InvalidInputError",
    "LogError",
    "PatternFileError",
    "PreviewController",
    "PreviewGains",
    "RiccatiError",
    "SimulationError",
    "SqdError",
    "SqdTracker",
    "TrackerStatus",
    "UrdfError",
    "__version__",
    "PatternSolution",
    "local_optimization",
    "optimize_pattern",
    "sagittal_commands",
    "preview_gains",
    "previewed_zmp",
]
