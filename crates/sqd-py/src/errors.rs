//! The exception tree of DESIGN.md §2 and the mapping of Rust errors onto it.
//!
//! ```text
//! SqdError(Exception)
//! ├── InvalidInputError(SqdError, ValueError)
//! ├── UrdfError(SqdError)
//! ├── RiccatiError(SqdError)
//! ├── PatternFileError(SqdError)
//! ├── LogError(SqdError)
//! └── SimulationError(SqdError)
//! ```

use pyo3::create_exception;
use pyo3::exceptions::{PyException, PyValueError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::PyType;

/// The `InvalidInputError` class built by [`register`], kept here so raising it
/// does not depend on the module attribute (which user code can rebind).
static INVALID_INPUT: PyOnceLock<Py<PyType>> = PyOnceLock::new();

// Every class is created in module `sqd` (its `__module__`), where the package
// re-exports it: pickle finds a class by `__module__` and `__qualname__`, so
// the exceptions cross process boundaries (multiprocessing, concurrent.futures)
// and tracebacks print `sqd.SqdError`.
create_exception!(
    sqd,
    SqdError,
    PyException,
    "Base class of every error raised by sqd."
);
create_exception!(
    sqd,
    UrdfError,
    SqdError,
    "A URDF file is malformed or describes an unusable robot."
);
create_exception!(
    sqd,
    RiccatiError,
    SqdError,
    "The discrete algebraic Riccati equation has no usable solution."
);
create_exception!(
    sqd,
    PatternFileError,
    SqdError,
    "A spatial walking pattern file is wrong, truncated or mismatched."
);
create_exception!(
    sqd,
    LogError,
    SqdError,
    "An MCAP log cannot be written or read."
);
create_exception!(
    sqd,
    SimulationError,
    SqdError,
    "The simulation cannot continue."
);

/// Adds the exception classes to the module. `InvalidInputError` also derives
/// from `ValueError`, so it is created as a subclass of both.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("SqdError", py.get_type::<SqdError>())?;
    // InvalidInputError(SqdError, ValueError): multiple inheritance is built in Python.
    let builtins = py.import("builtins")?;
    let type_fn = builtins.getattr("type")?;
    let bases = (py.get_type::<SqdError>(), py.get_type::<PyValueError>());
    let doc = pyo3::types::PyDict::new(py);
    doc.set_item(
        "__doc__",
        "An argument is out of range, non-finite, or has the wrong shape. Also a ValueError.",
    )?;
    doc.set_item("__module__", "sqd")?;
    let invalid = type_fn
        .call1(("InvalidInputError", bases, doc))?
        .cast_into::<PyType>()?;
    // A second import (sub-interpreter) keeps the first class.
    let _ = INVALID_INPUT.set(py, invalid.clone().unbind());
    m.add("InvalidInputError", invalid)?;
    m.add("UrdfError", py.get_type::<UrdfError>())?;
    m.add("RiccatiError", py.get_type::<RiccatiError>())?;
    m.add("PatternFileError", py.get_type::<PatternFileError>())?;
    m.add("LogError", py.get_type::<LogError>())?;
    m.add("SimulationError", py.get_type::<SimulationError>())?;
    Ok(())
}

/// `value` for messages, in the core's [`sqd_core::error::ShortFloat`] form
/// (`0.002`, `1e300`), with NaN as Python writes it (`nan`).
pub fn short_float(value: f64) -> String {
    if value.is_nan() {
        "nan".to_string()
    } else {
        sqd_core::error::ShortFloat(value).to_string()
    }
}

/// Raises `sqd.InvalidInputError` with `message` (a plain `ValueError` before
/// the module is initialised, which cannot happen from Python).
pub fn invalid_input(py: Python<'_>, message: String) -> PyErr {
    match INVALID_INPUT.get(py) {
        Some(cls) => PyErr::from_type(cls.bind(py).clone(), message),
        None => PyValueError::new_err(message),
    }
}

/// Maps a core error onto `InvalidInputError` with its message.
pub fn core_error(py: Python<'_>, err: sqd_core::Error) -> PyErr {
    invalid_input(py, err.to_string())
}

/// Maps a core error from the Riccati solver or the preview gains: failures of
/// the equation itself (no stabilising solution, no convergence) become
/// `sqd.RiccatiError`, everything else `InvalidInputError`.
pub fn riccati_error(py: Python<'_>, err: sqd_core::Error) -> PyErr {
    match err {
        sqd_core::Error::NoStabilizingSolution | sqd_core::Error::RiccatiNoConvergence { .. } => {
            RiccatiError::new_err(err.to_string())
        }
        _ => core_error(py, err),
    }
}

/// Maps a URDF loading error onto `sqd.UrdfError`, keeping its message.
pub fn urdf_error(err: &sqd_sim::urdf::UrdfError) -> PyErr {
    UrdfError::new_err(err.to_string())
}

/// Maps a pattern-file error onto `sqd.PatternFileError`, keeping its message.
pub fn pattern_file_error(err: &sqd_sim::spatial_pattern::PatternFileError) -> PyErr {
    PatternFileError::new_err(err.to_string())
}
