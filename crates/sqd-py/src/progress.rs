//! Progress output of long runs: Ctrl-C checks, lines on `sys.stderr`, and
//! tqdm bars.

use std::ops::ControlFlow;

use pyo3::prelude::*;
use pyo3::types::PyDict;

/// `Ok` for the outcome of a progress write, unless it raised something that
/// is not an `Exception` (a `KeyboardInterrupt` that the SIGINT handler raised
/// inside it): progress output must never fail a run, but must not swallow a
/// Ctrl-C either.
fn keep_interrupts<T>(py: Python<'_>, outcome: PyResult<T>) -> PyResult<()> {
    match outcome {
        Err(e) if !e.is_instance_of::<pyo3::exceptions::PyException>(py) => Err(e),
        _ => Ok(()),
    }
}

/// Writes `text` to Python's `sys.stderr` (so that a notebook shows it and
/// `contextlib.redirect_stderr` catches it), with [`keep_interrupts`]' policy.
pub(crate) fn write_stderr(py: Python<'_>, text: &str) -> PyResult<()> {
    if let Ok(err) = py.import("sys").and_then(|m| m.getattr("stderr")) {
        keep_interrupts(py, err.call_method1("write", (text,)))?;
        keep_interrupts(py, err.call_method0("flush"))?;
    }
    Ok(())
}

/// One progress report of a long run (called with the GIL released): takes
/// the GIL, checks for Ctrl-C, then runs `show` (write a line, move a bar). A
/// signal's exception is kept in `interrupt` and the run is told to stop.
pub(crate) fn report(
    interrupt: &mut Option<PyErr>,
    show: impl FnOnce(Python<'_>) -> PyResult<()>,
) -> ControlFlow<()> {
    Python::attach(|py| match py.check_signals().and_then(|()| show(py)) {
        Ok(()) => ControlFlow::Continue(()),
        Err(e) => {
            *interrupt = Some(e);
            ControlFlow::Break(())
        }
    })
}

/// [`report`] with a line of text (if any) for `sys.stderr`.
pub(crate) fn report_line(interrupt: &mut Option<PyErr>, line: Option<&str>) -> ControlFlow<()> {
    report(interrupt, |py| line.map_or(Ok(()), |l| write_stderr(py, l)))
}

/// A `tqdm.auto` progress bar: a widget in Jupyter, text on `sys.stderr`
/// elsewhere (also when that is not a TTY, as a notebook's is not).
/// [`Self::finish`] closes it at the end of a run; a run that fails or is
/// interrupted drops it, which closes it too. `Sync`: a run with the GIL
/// released moves it along in [`report`].
///
/// A `KeyboardInterrupt` raised inside one of tqdm's writes stops the run (as
/// it should), but tqdm's `refresh` has no `finally`, so its class-wide lock
/// stays held by the interrupted thread: other threads' bars then wait. That
/// is tqdm's limitation.
pub(crate) struct ProgressBar {
    bar: Option<Py<PyAny>>,
}

impl ProgressBar {
    /// A bar of `total` steps of `unit`, labelled `desc`; none if `!show`.
    ///
    /// # Errors
    /// `ImportError` if tqdm (a dependency of the package) is missing.
    pub(crate) fn new(
        py: Python<'_>,
        show: bool,
        total: usize,
        unit: &str,
        desc: &str,
    ) -> PyResult<Self> {
        if !show {
            return Ok(Self { bar: None });
        }
        let kw = PyDict::new(py);
        kw.set_item("total", total)?;
        kw.set_item("unit", unit)?;
        kw.set_item("file", py.import("sys")?.getattr("stderr")?)?;
        kw.set_item("desc", desc)?;
        let bar = py
            .import("tqdm.auto")?
            .getattr("tqdm")?
            .call((), Some(&kw))?;
        Ok(Self {
            bar: Some(bar.unbind()),
        })
    }

    /// Moves the bar on by `steps`, with [`keep_interrupts`]' policy.
    pub(crate) fn advance(&self, py: Python<'_>, steps: usize) -> PyResult<()> {
        match &self.bar {
            Some(bar) if steps > 0 => keep_interrupts(py, bar.call_method1(py, "update", (steps,))),
            _ => Ok(()),
        }
    }

    /// Closes the bar at the end of a run, with [`keep_interrupts`]' policy (a
    /// Ctrl-C in its last write is the caller's).
    pub(crate) fn finish(mut self, py: Python<'_>) -> PyResult<()> {
        match self.bar.take() {
            Some(bar) => keep_interrupts(py, bar.call_method0(py, "close")),
            None => Ok(()),
        }
    }
}

impl Drop for ProgressBar {
    /// The close of a run that already failed or was interrupted: whatever
    /// closing raises is dropped (that run's own error is the one to report).
    fn drop(&mut self) {
        if let Some(bar) = self.bar.take() {
            Python::attach(|py| {
                let _ = bar.call_method0(py, "close");
            });
        }
    }
}
