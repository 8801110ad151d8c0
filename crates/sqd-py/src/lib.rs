//! Python bindings of sqd: the extension module `sqd._sqd`.
//!
//! Thin by design: converts numpy arrays, validates, releases the GIL around long
//! work, and maps errors onto the exception tree rooted at `sqd.SqdError`.
#![forbid(unsafe_code)]

use pyo3::prelude::*;

mod convert;
mod errors;
mod preview;
mod progress;
mod robot;
mod robustness;
mod sagittal;
mod sim;
mod tracker;
mod walk;

/// The extension module `sqd._sqd`.
#[pymodule]
fn _sqd(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    // The numpy crate loads numpy's C-API capsule on first use, and loading it
    // runs Python code (an import): were that first use inside a binding with a
    // SIGINT pending (Ctrl-C during a long call with the GIL released), the
    // KeyboardInterrupt would surface as a panic of the numpy crate
    // (PanicException). One array here loads the capsule at import instead,
    // after importing numpy the fallible way: a Ctrl-C during that (slow)
    // import is then a KeyboardInterrupt from `import sqd`.
    m.py().import("numpy")?;
    numpy::PyArray1::<f64>::zeros(m.py(), 0, false);
    errors::register(m)?;
    sim::register(m)?;
    tracker::register(m)?;
    walk::register(m)?;
    sagittal::register(m)?;
    preview::register(m)?;
    robot::register(m)?;
    robustness::register(m)?;
    Ok(())
}
