//! Python bindings of the offline sagittal planning (DESIGN.md §4):
//! `sqd.sagittal_commands`, `sqd.local_optimization` and `sqd.optimize_pattern`.

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use sqd_core::commands::StepPlan;
use sqd_core::ddp::{DdpSettings, DdpStatus, ZmpSupport, MAX_SUPPORT_WEIGHT};
use sqd_sim::offline::{self, OfflineError, PatternOptimizer};
use sqd_sim::spatial_pattern::{MAX_PLAN_NODES, ZMP_SUPPORT_WEIGHT};

use crate::convert::{self, readonly1 as output, sqd_model, vector, vector_of_len, Int};
use crate::errors;
use crate::robot::MAX_STEPS;

/// Maps an offline error onto the exception tree.
fn offline_error(py: Python<'_>, err: OfflineError) -> PyErr {
    match err {
        OfflineError::Core(e) => errors::core_error(py, e),
        OfflineError::Allocation { len } => pyo3::exceptions::PyMemoryError::new_err(format!(
            "cannot allocate a buffer of {len} values"
        )),
        other => errors::invalid_input(py, other.to_string()),
    }
}

/// Validates `plan` and refuses a grid of more than [`MAX_PLAN_NODES`]
/// intervals (the cap of `sqd.plan_walk`), before anything is allocated: a
/// tiny `dx` is an `InvalidInputError` naming it, not a `MemoryError` or the
/// OOM killer.
fn check_grid(py: Python<'_>, plan: &StepPlan) -> PyResult<()> {
    let distance = plan.n_steps as f64 * plan.step_length;
    let too_fine = || {
        errors::invalid_input(
            py,
            format!(
                "`dx` = {} m gives {} grid intervals over n_steps * step_length = {} m, \
                 more than the limit of {MAX_PLAN_NODES}",
                errors::short_float(plan.dx),
                errors::short_float((distance / plan.dx).floor()),
                errors::short_float(distance),
            ),
        )
    };
    match plan.node_len() {
        Ok(len) if len - 1 <= MAX_PLAN_NODES => Ok(()),
        Ok(_) => Err(too_fine()),
        // The core's own cap (u32::MAX intervals) lies beyond this one.
        Err(sqd_core::Error::OutOfRange {
            name: "distance / dx",
            ..
        }) => Err(too_fine()),
        Err(e) => Err(errors::core_error(py, e)),
    }
}

/// Commanded sagittal ZMP and speed of a straight-line step plan (the paper's
/// Fig. 4 example with the defaults).
///
/// The grid is ``x_k = dx*k``, ``k = 0..N``, ``N = floor(n_steps*step_length/dx + 1e-9)``.
/// ``p_cmd`` is a staircase through the support-foot positions ``j*step_length``,
/// switching at the midpoints (the node at a switch point takes the new value);
/// ``v_cmd`` is a trapezoid linear in ``k``: from ``eps`` to ``v_max`` over the
/// first half step, constant, and back to ``eps`` over the last half step.
///
/// Args:
///     step_length: step length (m), > 0.
///     n_steps: number of steps, 1..=100000.
///     v_max: top commanded speed (m/s), >= eps.
///     dx: grid size (m), > 0, with 1 <= N <= 10**6 (the node cap of
///         ``plan_walk``).
///     eps: lowest speed (m/s), > 0.
///
/// Returns:
///     ``(x, p_cmd, v_cmd)``: hip positions (m), commanded ZMP (m) and commanded
///     speed (m/s), each a read-only float64 array of shape ``(N + 1,)``.
///
/// Raises:
///     InvalidInputError: a parameter is non-finite or out of range, or the grid
///         has fewer than 2 nodes or more than 10**6 + 1.
#[pyfunction]
#[pyo3(signature = (*, step_length=0.5, n_steps=Int::new(3), v_max=0.5, dx=0.001, eps=0.005),
       text_signature = "(*, step_length=0.5, n_steps=3, v_max=0.5, dx=0.001, eps=0.005)")]
fn sagittal_commands<'py>(
    py: Python<'py>,
    step_length: f64,
    n_steps: Int,
    v_max: f64,
    dx: f64,
    eps: f64,
) -> PyResult<Bound<'py, PyTuple>> {
    convert::finite(
        py,
        &[
            ("step_length", step_length),
            ("v_max", v_max),
            ("dx", dx),
            ("eps", eps),
        ],
    )?;
    let plan = StepPlan {
        n_steps: n_steps.count(py, "n_steps", 1, MAX_STEPS)?,
        step_length,
        v_max,
        dx,
        eps,
    };
    check_grid(py, &plan)?;
    let c = offline::sagittal_commands(&plan).map_err(|e| offline_error(py, e))?;
    PyTuple::new(
        py,
        [output(py, c.x)?, output(py, c.p_cmd)?, output(py, c.v_cmd)?],
    )
}

/// The local optimisation (eq 8) over the whole grid, offline (the bold lines
/// of the paper's Fig. 4).
///
/// For ``k = 0..N-1`` the ZMP ``p_k`` of eq 8 targets ``v_cmd[k]`` and
/// ``v[k+1] = max(eq 6, eps)``, from ``v[0] = eps``.
///
/// Args:
///     p_cmd: commanded ZMP (m), shape ``(N + 1,)``.
///     v_cmd: commanded speed (m/s), shape ``(N + 1,)``.
///     com_height: CoM height z of eq 3 (m), in [0.001, 1000].
///     dx: grid size (m), in [1e-6, 1].
///     beta: ZMP weight of eq 7, in [0, 1e12].
///     eps: lowest speed (m/s), in [1e-6, 1000].
///     g: gravity (m/s^2), in [0.001, 1000].
///
/// Returns:
///     ``(v, p)``: speeds (m/s), shape ``(N + 1,)``, and ZMP (m), shape ``(N,)``
///     (``p_N`` is not produced), read-only float64 arrays.
///
/// Raises:
///     InvalidInputError: non-finite or out-of-range values, arrays that are not
///         1-D, of different lengths or with fewer than 2 nodes, or a result
///         that overflows.
#[pyfunction]
#[pyo3(signature = (p_cmd, v_cmd, *, com_height, dx=0.001, beta=1.0, eps=0.005, g=9.81))]
#[allow(clippy::too_many_arguments)]
fn local_optimization<'py>(
    py: Python<'py>,
    p_cmd: &Bound<'py, PyAny>,
    v_cmd: &Bound<'py, PyAny>,
    com_height: f64,
    dx: f64,
    beta: f64,
    eps: f64,
    g: f64,
) -> PyResult<Bound<'py, PyTuple>> {
    let sqd = sqd_model(py, dx, com_height, beta, eps, g)?;
    let (p_cmd, v_cmd) = (vector(p_cmd, "p_cmd")?, vector(v_cmd, "v_cmd")?);
    let (v, p) = py
        .detach(|| offline::local_optimization(&sqd, &p_cmd, &v_cmd))
        .map_err(|e| offline_error(py, e))?;
    PyTuple::new(py, [output(py, v)?, output(py, p)?])
}

/// The Python name of a DDP status.
pub(crate) fn status_name(status: DdpStatus) -> &'static str {
    match status {
        DdpStatus::Converged => "converged",
        DdpStatus::MaxIterations => "max_iterations",
        DdpStatus::LineSearchFailed => "line_search_failed",
        DdpStatus::NonFinite => "non_finite",
    }
}

/// Every DDP status.
pub(crate) const STATUSES: [DdpStatus; 4] = [
    DdpStatus::Converged,
    DdpStatus::MaxIterations,
    DdpStatus::LineSearchFailed,
    DdpStatus::NonFinite,
];

/// The DDP status named `name` by [`status_name`] (None for another name).
pub(crate) fn status_from_name(name: &str) -> Option<DdpStatus> {
    STATUSES.into_iter().find(|&s| status_name(s) == name)
}

/// The spatial walking pattern of eq 9 by control-limited DDP (Tassa, Mansard,
/// Todorov 2014): the thin lines of the paper's Fig. 4.
///
/// Minimises ``J_G = sum_{k=0..N} (v_k - v_cmd_k)^2 + beta * sum_{k=0..N-1} (p_k - p_cmd_k)^2``
/// over ``p_0..p_{N-1}``, with ``v_0 = eps``, ``v_{k+1}`` by eq 6 and the true
/// constraint ``v_k >= eps``. The GIL is released while it runs.
///
/// Args:
///     p_cmd: commanded ZMP (m), shape ``(N + 1,)``.
///     v_cmd: commanded speed (m/s), shape ``(N + 1,)``.
///     com_height: CoM height z of eq 3 (m), in [0.001, 1000].
///     dx: grid size (m), in [1e-6, 1].
///     beta: ZMP weight of eq 9, in [0, 1e12].
///     eps: lowest speed (m/s), in [1e-6, 1000].
///     g: gravity (m/s^2), in [0.001, 1000].
///     p_init: initial ZMP guess (m), shape ``(N,)``, whose eq 6 rollout keeps
///         ``v >= eps``; ``None`` starts from the local optimisation.
///     max_iter: largest number of DDP iterations, an int in [0, 2**63 - 1].
///     tol: convergence tolerance on the predicted relative cost reduction, > 0.
///     zmp_bounds: ``(lo, hi)``, each of shape ``(N,)`` (m, ``lo <= hi``; a
///         ``(2, N)`` array too), or ``None``: adds ``zmp_bounds_weight * sum_k d_k^2`` to J_G, ``d_k`` the
///         distance of ``p_k`` outside ``[lo_k, hi_k]`` (an exterior penalty, an
///         extension of eq 9: ``sqd.plan_walk`` keeps the ZMP inside the planned
///         support region with it).
///     zmp_bounds_weight: weight of that penalty (per m^2), in (0, 1e12]; the
///         default is the one ``sqd.plan_walk`` uses.
///
/// Returns:
///     PatternSolution: ``v`` (N + 1,) m/s, ``p`` (N,) m, ``t`` (N + 1,) s node
///     times, ``cost`` (J_G, with the penalty when ``zmp_bounds`` is given), ``iterations``, ``status`` (``"converged"``,
///     ``"max_iterations"``, ``"line_search_failed"`` or ``"non_finite"``),
///     ``converged``, ``residual`` (first-order optimality residual: the
///     infinity norm of the Lagrangian's gradient in ``p``, cost/m; it carries
///     the sensitivity of eq 6 and can be very large on plans that brake hard
///     at low speed) and ``active_bounds`` (nodes where ``v_k = eps``).
///
/// Raises:
///     InvalidInputError: non-finite or out-of-range values, arrays that are not
///         1-D or of the wrong lengths, fewer than 2 nodes, or a ``p_init`` whose
///         rollout violates ``v >= eps`` or overflows.
#[pyfunction]
#[pyo3(signature = (p_cmd, v_cmd, *, com_height, dx=0.001, beta=1.0, eps=0.005, g=9.81,
                    p_init=None, max_iter=Int::new(200), tol=1e-10, zmp_bounds=None,
                    zmp_bounds_weight=ZMP_SUPPORT_WEIGHT),
       text_signature = "(p_cmd, v_cmd, *, com_height, dx=0.001, beta=1.0, eps=0.005, g=9.81, p_init=None, max_iter=200, tol=1e-10, zmp_bounds=None, zmp_bounds_weight=1000.0)")]
#[allow(clippy::too_many_arguments)]
fn optimize_pattern<'py>(
    py: Python<'py>,
    p_cmd: &Bound<'py, PyAny>,
    v_cmd: &Bound<'py, PyAny>,
    com_height: f64,
    dx: f64,
    beta: f64,
    eps: f64,
    g: f64,
    p_init: Option<&Bound<'py, PyAny>>,
    max_iter: Int,
    tol: f64,
    zmp_bounds: Option<Bound<'py, PyAny>>,
    zmp_bounds_weight: f64,
) -> PyResult<Bound<'py, PyAny>> {
    let sqd = sqd_model(py, dx, com_height, beta, eps, g)?;
    convert::finite(
        py,
        &[("tol", tol), ("zmp_bounds_weight", zmp_bounds_weight)],
    )?;
    check_weight(py, zmp_bounds_weight)?;
    let (p_cmd, v_cmd) = (vector(p_cmd, "p_cmd")?, vector(v_cmd, "v_cmd")?);
    let p_init = p_init.map(|p| vector(p, "p_init")).transpose()?;
    let settings = DdpSettings {
        max_iter: max_iter.count(py, "max_iter", 0, usize::MAX)?,
        tol,
        ..DdpSettings::default()
    };
    if v_cmd.len() < 2 {
        return Err(errors::core_error(
            py,
            sqd_core::Error::TooFewNodes {
                name: "v_cmd",
                min: 2,
                got: v_cmd.len(),
            },
        ));
    }
    let n = v_cmd.len() - 1;
    let bounds = zmp_bounds.map(|b| zmp_bounds_of(py, &b, n)).transpose()?;
    let solution = py
        .detach(move || {
            let mut optimizer = PatternOptimizer::new(n)?;
            let support = bounds.as_ref().map(|(lo, hi)| ZmpSupport {
                lo,
                hi,
                weight: zmp_bounds_weight,
            });
            optimizer.optimize_within(&sqd, &p_cmd, &v_cmd, support, p_init.as_deref(), &settings)
        })
        .map_err(|e| offline_error(py, e))?;
    let r = solution.result;
    let kwargs = PyDict::new(py);
    kwargs.set_item("v", output(py, solution.v)?)?;
    kwargs.set_item("p", output(py, solution.p)?)?;
    kwargs.set_item("t", output(py, solution.t)?)?;
    kwargs.set_item("cost", r.cost)?;
    kwargs.set_item("iterations", r.iterations)?;
    kwargs.set_item("status", status_name(r.status))?;
    kwargs.set_item("converged", r.status == DdpStatus::Converged)?;
    kwargs.set_item("residual", r.residual)?;
    kwargs.set_item("active_bounds", r.active_bounds)?;
    py.import("sqd._pattern")?
        .getattr("PatternSolution")?
        .call((), Some(&kwargs))
}

/// The `zmp_bounds` of [`optimize_pattern`] (any sequence of two arrays, or
/// a `(2, n)` array) as `(lo, hi)`, checked with the keywords' names: shapes
/// `(n,)`, finite, `lo <= hi`. (`ZmpSupport` checks the same in sqd-core, but
/// its errors name the Rust fields, `support.lo` and `support.hi`.)
fn zmp_bounds_of(
    py: Python<'_>,
    bounds: &Bound<'_, PyAny>,
    n: usize,
) -> PyResult<(Vec<f64>, Vec<f64>)> {
    let pair = |i: usize, name: &str| -> PyResult<Vec<f64>> {
        let item = bounds.get_item(i).map_err(|_| {
            errors::invalid_input(
                py,
                "`zmp_bounds` must be a pair (lo, hi) of arrays".to_string(),
            )
        })?;
        vector_of_len(&item, name, n)
    };
    if bounds.len().ok() != Some(2) {
        return Err(errors::invalid_input(
            py,
            "`zmp_bounds` must be a pair (lo, hi) of arrays".to_string(),
        ));
    }
    let (lo, hi) = (pair(0, "zmp_bounds[0]")?, pair(1, "zmp_bounds[1]")?);
    for (name, values) in [("zmp_bounds[0]", &lo), ("zmp_bounds[1]", &hi)] {
        if let Some(k) = values.iter().position(|v| !v.is_finite()) {
            return Err(errors::invalid_input(
                py,
                format!(
                    "`{name}` must be finite, got {} at index {k}",
                    errors::short_float(values[k])
                ),
            ));
        }
    }
    if let Some(k) = (0..n).find(|&k| lo[k] > hi[k]) {
        return Err(errors::invalid_input(
            py,
            format!(
                "`zmp_bounds` must have lo <= hi, got lo = {} > hi = {} at index {k}",
                errors::short_float(lo[k]),
                errors::short_float(hi[k])
            ),
        ));
    }
    Ok((lo, hi))
}

/// `zmp_bounds_weight` in `(0, MAX_SUPPORT_WEIGHT]`, checked whether or not
/// bounds are given (so a bad default never waits for its first use).
fn check_weight(py: Python<'_>, weight: f64) -> PyResult<()> {
    if weight > 0.0 && weight <= MAX_SUPPORT_WEIGHT {
        Ok(())
    } else {
        Err(errors::invalid_input(
            py,
            format!(
                "`zmp_bounds_weight` = {} is outside (0, {}]",
                errors::short_float(weight),
                errors::short_float(MAX_SUPPORT_WEIGHT)
            ),
        ))
    }
}

/// Adds the functions of this module to `sqd._sqd`.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(sagittal_commands, m)?)?;
    m.add_function(wrap_pyfunction!(local_optimization, m)?)?;
    m.add_function(wrap_pyfunction!(optimize_pattern, m)?)?;
    Ok(())
}
