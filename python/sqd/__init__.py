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
    RiccatiError,
    Sensors,
    SimRun,
    SimulationError,
    Simulator,
    SqdError,
    UrdfError,
    __version__,
    load_log,
)

__all__ = [
    "InvalidInputError",
    "LogError",
    "PatternFileError",
    "RiccatiError",
    "SimulationError",
    "SqdError",
    "UrdfError",
    "__version__",
    # simulator (sqd-sim)
    "Log",
    "LogTruncatedWarning",
    "Sensors",
    "SimRun",
    "Simulator",
    "load_log",
]
