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
    UrdfError,
    __version__,
    preview_gains,
    previewed_zmp,
)

__all__ = [
    "InvalidInputError",
    "LogError",
    "PatternFileError",
    "PreviewController",
    "PreviewGains",
    "RiccatiError",
    "SimulationError",
    "SqdError",
    "UrdfError",
    "__version__",
    "preview_gains",
    "previewed_zmp",
]
