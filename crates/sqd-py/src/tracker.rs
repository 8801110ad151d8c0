//! `sqd.SqdTracker`: Algorithm 1 (with the feedback of eqs 11–12), one control
//! cycle per `step`, over a spatial walking pattern owned by the Python object.

use numpy::PyArray1;
use pyo3::prelude::*;
use sqd_core::previewed_zmp::{PatternView, PreviewStart, PreviewedZmp};
use sqd_core::tracker::{SqdTracker, TrackerSettings, TrackerStatus};

use crate::convert::{self, readonly1, Int};
use crate::errors;
use crate::preview;

/// Algorithm 1 of the paper ("SQD gait control") with the speed and ZMP
/// feedback of eqs 11-12, stepped one control cycle at a time.
///
/// The state (k, t_k, v_k) persists between cycles; cycle n has
/// t_now = n * dt. The first cycle has h = 0; once k reaches N the walk is
/// finished and every further cycle holds q = q*_N with 0 iterations.
///
/// Every float must be finite and lie in the range given (the core's
/// validation; `[a, b]` includes its bounds, `(a, b]` excludes a).
///
/// Args:
///     v_star: reference speed v*_k of the spatial walking pattern, (N+1,)
///         m/s, N >= 1, each in (0, 1000].
///     p_star: reference ZMP p*_k, (N+1,) m, each in [-1e6, 1e6].
///     com_height: CoM height z of eq 3 (m), in [0.001, 1000].
///     dx: grid size (m), in [1e-6, 1].
///     beta: ZMP weight of eq 7, in [0, 1e12].
///     eps: lowest speed (m/s), in [1e-6, 1000].
///     g: gravity (m/s^2), in [0.001, 1000].
///     dt: control cycle T (s), in [1e-6, 10].
///     kv: speed feedback gain K_v of eq 11 (the paper uses -0.03), in
///         [-1000, 1000].
///     kzmp: ZMP feedback gain K_zmp of eq 12 (the paper uses -1.5), in
///         [-1000, 1000].
///     q_star: optional joint angles q*_k, (N+1, n_joints) rad, n_joints >= 1,
///         finite; when given, each status carries the interpolated q of
///         line 24.
///     max_speed_error: saturation of |v_sens - v*_k| in eq 11 (m/s), in
///         (0, 1000].
///     max_zmp_error: saturation of |p_sens - p*_k| in eq 12 (m), in (0, 1e6].
///     max_iterations: optional cap on loop passes per cycle, an int in
///         [1, 2**63 - 1]; None means exact Algorithm 1 (at most N - k passes).
///     terminal_ramp_nodes: length n of the terminal speed ramp (nodes, an
///         int >= 0): over the last n nodes the ZMP weight beta of eq 8 falls
///         as ((N - k)/n)**2, so the speed error vanishes at the last node
///         (an extension of the paper; previewed_zmp uses it too). 0, the
///         default, is exact Algorithm 1; sqd.simulate uses 100.
///
/// Raises:
///     InvalidInputError: a parameter is non-finite or out of range, an array
///         has the wrong shape or length, or a pattern value is non-finite.
#[pyclass(module = "sqd._sqd", name = "SqdTracker")]
pub struct PySqdTracker {
    tracker: SqdTracker,
    v_star: Vec<f64>,
    p_star: Vec<f64>,
    /// `(N + 1) × n_joints`, row-major, when given.
    q_star: Option<(Vec<f64>, usize)>,
}

/// What one control cycle of Algorithm 1 did.
#[pyclass(module = "sqd._sqd", name = "TrackerStatus", frozen)]
pub struct PyTrackerStatus {
    status: TrackerStatus,
    q: Option<Py<PyArray1<f64>>>,
}

#[pymethods]
impl PyTrackerStatus {
    /// Cycle number n (0 on the first cycle).
    #[getter]
    fn cycle(&self) -> u64 {
        self.status.cycle
    }
    /// t_now = n * T (s).
    #[getter]
    fn t(&self) -> f64 {
        self.status.t
    }
    /// Current node k (N once finished).
    #[getter]
    fn k(&self) -> usize {
        self.status.k
    }
    /// Hip position of node k, x_k = dx * k (m).
    #[getter]
    fn x(&self) -> f64 {
        self.status.x
    }
    /// Interpolation parameter h of eq 13, in [0, 1].
    #[getter]
    fn h(&self) -> f64 {
        self.status.h
    }
    /// Loop passes executed this cycle (the breaking one included; 0 once finished).
    #[getter]
    fn iterations(&self) -> usize {
        self.status.iterations
    }
    /// Node time t_k (s).
    #[getter]
    fn node_time(&self) -> f64 {
        self.status.node_time
    }
    /// Node speed v_k (m/s).
    #[getter]
    fn speed(&self) -> f64 {
        self.status.speed
    }
    /// Node ZMP p_k of eq 8 (m).
    #[getter]
    fn zmp(&self) -> f64 {
        self.status.zmp
    }
    /// Tentative v_{k+1} (m/s).
    #[getter]
    fn next_speed(&self) -> f64 {
        self.status.next_speed
    }
    /// Delta t = dx / v_k of the last pass (s); 0 once finished.
    #[getter]
    fn node_dt(&self) -> f64 {
        self.status.node_dt
    }
    /// v_cmd of eq 11 (m/s).
    #[getter]
    fn v_cmd(&self) -> f64 {
        self.status.v_cmd
    }
    /// p_cmd of eq 12 (m).
    #[getter]
    fn p_cmd(&self) -> f64 {
        self.status.p_cmd
    }
    /// True once k has reached N.
    #[getter]
    fn finished(&self) -> bool {
        self.status.finished
    }
    /// Joint targets of line 24, (n_joints,) rad, or None without q_star.
    #[getter]
    fn q(&self, py: Python<'_>) -> Option<Py<PyArray1<f64>>> {
        self.q.as_ref().map(|q| q.clone_ref(py))
    }
    /// The degraded modes of this cycle, as a dict of bools.
    #[getter]
    fn flags<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
        let f = self.status.flags;
        let d = pyo3::types::PyDict::new(py);
        d.set_item("speed_sensor_invalid", f.speed_sensor_invalid)?;
        d.set_item("zmp_sensor_invalid", f.zmp_sensor_invalid)?;
        d.set_item("speed_error_saturated", f.speed_error_saturated)?;
        d.set_item("zmp_error_saturated", f.zmp_error_saturated)?;
        d.set_item("iteration_limited", f.iteration_limited)?;
        d.set_item("zmp_command_limited", f.zmp_command_limited)?;
        Ok(d)
    }
    fn __repr__(&self) -> String {
        let s = &self.status;
        format!(
            "TrackerStatus(cycle={}, t={}, k={}, h={}, iterations={}, speed={}, zmp={}, finished={})",
            s.cycle, s.t, s.k, s.h, s.iterations, s.speed, s.zmp, s.finished
        )
    }
}

#[pymethods]
impl PySqdTracker {
    #[new]
    #[pyo3(signature = (v_star, p_star, *, com_height, dx=0.001, beta=1.0, eps=0.005, g=9.81,
                        dt=0.002, kv=0.0, kzmp=0.0, q_star=None, max_speed_error=1.0,
                        max_zmp_error=0.5, max_iterations=None, terminal_ramp_nodes=Int::new(0)),
                 text_signature = "(v_star, p_star, *, com_height, dx=0.001, beta=1.0, eps=0.005, g=9.81, dt=0.002, kv=0.0, kzmp=0.0, q_star=None, max_speed_error=1.0, max_zmp_error=0.5, max_iterations=None, terminal_ramp_nodes=0)")]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        v_star: &Bound<'_, PyAny>,
        p_star: &Bound<'_, PyAny>,
        com_height: f64,
        dx: f64,
        beta: f64,
        eps: f64,
        g: f64,
        dt: f64,
        kv: f64,
        kzmp: f64,
        q_star: Option<&Bound<'_, PyAny>>,
        max_speed_error: f64,
        max_zmp_error: f64,
        max_iterations: Option<Int>,
        terminal_ramp_nodes: Int,
    ) -> PyResult<Self> {
        let v_star = convert::vector(v_star, "v_star")?;
        let p_star = convert::vector(p_star, "p_star")?;
        let max_iterations = max_iterations
            .map(|m| m.count(py, "max_iterations", 1, usize::MAX))
            .transpose()?;
        let terminal_ramp_nodes =
            terminal_ramp_nodes.count(py, "terminal_ramp_nodes", 0, usize::MAX)?;
        let sqd = convert::sqd_model(py, dx, com_height, beta, eps, g)?;
        convert::finite(
            py,
            &[
                ("dt", dt),
                ("kv", kv),
                ("kzmp", kzmp),
                ("max_speed_error", max_speed_error),
                ("max_zmp_error", max_zmp_error),
            ],
        )?;
        let settings = TrackerSettings {
            dt,
            kv,
            kzmp,
            max_speed_error,
            max_zmp_error,
            max_iterations: max_iterations.unwrap_or(usize::MAX),
            terminal_ramp_nodes,
        };
        let tracker = SqdTracker::new(sqd, settings, &v_star, &p_star)
            .map_err(|e| errors::core_error(py, e))?;
        let q_star = match q_star {
            None => None,
            Some(q) => {
                let (data, [_, width]) = convert::matrix(q, "q_star", Some(v_star.len()), None)?;
                if width == 0 {
                    return Err(errors::invalid_input(
                        py,
                        format!(
                            "`q_star` must have shape ({}, n_joints) with n_joints >= 1, got ({}, 0)",
                            v_star.len(),
                            v_star.len()
                        ),
                    ));
                }
                if let Some(i) = data.iter().position(|v| !v.is_finite()) {
                    return Err(errors::core_error(
                        py,
                        sqd_core::Error::NonFinite {
                            name: "q_star",
                            index: i,
                        },
                    ));
                }
                Some((data, width))
            }
        };
        Ok(Self {
            tracker,
            v_star,
            p_star,
            q_star,
        })
    }

    /// Runs one control cycle with the measured CoM speed v_sens (m/s) and ZMP
    /// p_sens (m) along the walking direction.
    ///
    /// Any float is accepted: a NaN/inf reading drops that feedback for the
    /// cycle, a huge one is saturated; both are reported in status.flags.
    ///
    /// Returns:
    ///     TrackerStatus: k, h, iterations, speed (v_k), zmp (p_k), finished,
    ///     t, ... and q ((n_joints,) rad) when q_star was given.
    ///
    /// Raises:
    ///     InvalidInputError: never for sensor values; only if the stored
    ///         pattern is unusable (cannot happen after a successful __init__).
    fn step(&mut self, py: Python<'_>, v_sens: f64, p_sens: f64) -> PyResult<PyTrackerStatus> {
        let status = self
            .tracker
            .step(&self.v_star, &self.p_star, v_sens, p_sens)
            .map_err(|e| errors::core_error(py, e))?;
        let q = match &self.q_star {
            None => None,
            Some((table, width)) => {
                let mut q = vec![0.0; *width];
                self.tracker
                    .interpolate("q_star", table, *width, &mut q)
                    .map_err(|e| errors::core_error(py, e))?;
                Some(readonly1(py, q)?.unbind())
            }
        };
        Ok(PyTrackerStatus { status, q })
    }

    /// Bounds the ZMP command of eq 12 from the next cycle on: p_cmd is held
    /// inside [lo, hi] (m) widened to contain p*_k, so the feedback never
    /// commands a ZMP beyond the range (the support polygon, say) while the
    /// pattern's own ZMP is never moved; reported as
    /// status.flags["zmp_command_limited"]. None (the default) is eq 12 as
    /// printed.
    ///
    /// Raises:
    ///     InvalidInputError: a bound not finite or outside [-1e6, 1e6] m, or
    ///         lo > hi (the range is then left unchanged).
    #[pyo3(signature = (zmp_range))]
    fn set_zmp_command_range(
        &mut self,
        py: Python<'_>,
        zmp_range: Option<(f64, f64)>,
    ) -> PyResult<()> {
        if let Some((lo, hi)) = zmp_range {
            convert::finite(
                py,
                &[("zmp_command_range.lo", lo), ("zmp_command_range.hi", hi)],
            )?;
        }
        self.tracker
            .set_zmp_command_range(zmp_range.map(|(lo, hi)| [lo, hi]))
            .map_err(|e| errors::core_error(py, e))
    }

    /// Algorithm 2 after the last cycle: the previewed lateral ZMP for the
    /// next `horizon` seconds from this tracker's state (k, t_k, v_k) and
    /// t_now of the last cycle (0 before the first), integrating the SQD
    /// dynamics on the pattern given to __init__ (v*, p*) without feedback;
    /// the same as `sqd.previewed_zmp(v_star, p_star, py_star, k=..., t_k=...,
    /// v_k=..., t_now=..., ...)` with this tracker's model, dt and
    /// terminal_ramp_nodes.
    ///
    /// Args:
    ///     py_star: pattern lateral ZMP p*_y (m), shape (N+1,), finite.
    ///     horizon: preview horizon T_prev (s), >= 0 and at most 10**7
    ///         samples of dt (horizon / dt <= 10**7).
    ///
    /// Returns:
    ///     Previewed lateral ZMP (m), shape (L+1,), L = floor(horizon/dt + 1e-9).
    ///
    /// Raises:
    ///     InvalidInputError: py_star of the wrong shape or non-finite, a
    ///         horizon not finite, negative, or longer than 10**7 samples of dt.
    #[pyo3(signature = (py_star, *, horizon=1.6))]
    fn previewed_zmp<'py>(
        &self,
        py: Python<'py>,
        py_star: &Bound<'_, PyAny>,
        horizon: f64,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let dt = self.tracker.settings().dt;
        convert::finite(py, &[("horizon", horizon)])?;
        // Before allocating the L + 1 samples: an absurd horizon is an error.
        preview::checked_len(py, dt, horizon)?;
        let py_star = convert::vector(py_star, "py_star")?;
        let err = |e| errors::core_error(py, e);
        let alg = PreviewedZmp::new(*self.tracker.sqd(), dt, horizon)
            .map_err(err)?
            .with_terminal_ramp(self.tracker.settings().terminal_ramp_nodes);
        let pattern = PatternView::new(&self.v_star, &self.p_star, &py_star).map_err(err)?;
        let state = self.tracker.state();
        let start = PreviewStart {
            k: state.k,
            t_k: state.node_time,
            v_k: state.speed,
            t_now: self.tracker.time(),
        };
        let mut out = vec![0.0; alg.len() + 1];
        py.detach(|| alg.compute(&pattern, &start, &mut out))
            .map_err(err)?;
        readonly1(py, out)
    }

    /// Returns to the state before the first cycle.
    fn reset(&mut self) {
        self.tracker.reset();
    }

    /// Number of grid intervals N (the pattern has N + 1 nodes).
    #[getter]
    fn n(&self) -> usize {
        self.tracker.intervals()
    }

    /// Current node k.
    #[getter]
    fn k(&self) -> usize {
        self.tracker.state().k
    }

    /// True once the walk is finished.
    #[getter]
    fn finished(&self) -> bool {
        self.tracker.state().finished
    }

    /// Number of cycles run so far.
    #[getter]
    fn cycles(&self) -> u64 {
        self.tracker.state().cycles
    }
}

/// Adds `SqdTracker` and `TrackerStatus` to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PySqdTracker>()?;
    m.add_class::<PyTrackerStatus>()?;
    Ok(())
}
