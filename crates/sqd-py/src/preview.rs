//! Python face of the lateral control (Section III): the preview-servo gains
//! (`sqd.preview_gains`), the cart-table preview controller
//! (`sqd.PreviewController`) and Algorithm 2 (`sqd.previewed_zmp`).

use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;

use sqd_core::preview::PreviewController as CoreController;
use sqd_core::preview_gains::{
    preview_gains as core_gains, preview_len, PreviewGains as CoreGains, PreviewParams,
};
use sqd_core::previewed_zmp::{PatternView, PreviewStart, PreviewedZmp};

use crate::convert::{self, readonly1, readonly2, Int};
use crate::errors;

/// Largest preview length `L` the bindings allocate for (10 million samples,
/// 80 MB): the core takes any length, but an absurd `horizon / dt` must be an
/// error here, not an out-of-memory abort.
const MAX_PREVIEW_LEN: usize = 10_000_000;

/// `L = floor(horizon / dt + 1e-9)`, refused above [`MAX_PREVIEW_LEN`]: every
/// binding that allocates a preview of `L + 1` samples calls this first.
pub(crate) fn checked_len(py: Python<'_>, dt: f64, horizon: f64) -> PyResult<usize> {
    let too_long = || {
        errors::invalid_input(
            py,
            format!(
                "`horizon` = {} s is {} samples of dt = {} s, more than the limit of {MAX_PREVIEW_LEN}",
                errors::short_float(horizon),
                errors::short_float((horizon / dt).floor()),
                errors::short_float(dt),
            ),
        )
    };
    match preview_len(dt, horizon) {
        Ok(len) if len <= MAX_PREVIEW_LEN => Ok(len),
        Ok(_) => Err(too_long()),
        // The core's own cap (u32::MAX samples) lies beyond this one.
        Err(sqd_core::Error::OutOfRange {
            name: "horizon / dt",
            ..
        }) => Err(too_long()),
        Err(e) => Err(errors::core_error(py, e)),
    }
}

/// Registers the classes and functions of this module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PreviewGains>()?;
    m.add_class::<PreviewController>()?;
    m.add_function(wrap_pyfunction!(preview_gains, m)?)?;
    m.add_function(wrap_pyfunction!(previewed_zmp, m)?)?;
    Ok(())
}

/// The gains of the ZMP preview servo (Kajita 2003, DESIGN.md §3 item 9), as
/// returned by `sqd.preview_gains`. Control law for the cart-table state
/// `y = [y, ẏ, ÿ]` and the previewed ZMP `p_ref[0..=L]`:
/// `u = -gi * Σe - gx @ y - gp @ p_ref[1:]`, `e = c y - p_ref[0]`.
#[pyclass(module = "sqd", frozen)]
pub struct PreviewGains {
    core: CoreGains,
    gp: Vec<f64>,
    params: PreviewParams,
}

#[pymethods]
impl PreviewGains {
    /// Integral gain G_I on the summed ZMP error (float; the paper's K_s = -gi).
    #[getter]
    fn gi(&self) -> f64 {
        self.core.gi
    }

    /// State gain G_x on [y, ẏ, ÿ], shape (3,) (the paper's K).
    #[getter]
    fn gx<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        readonly1(py, self.core.gx.to_vec())
    }

    /// Preview gains G_p(j), j = 1..L, shape (L,) (the paper's g_j = -gp[j-1]).
    #[getter]
    fn gp<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        readonly1(py, self.gp.clone())
    }

    /// Stabilising DARE solution P of the augmented system [e; Δy], shape (4, 4).
    #[getter]
    fn p<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let rows = (0..4).flat_map(|i| (0..4).map(move |j| (i, j)));
        let data = rows.map(|(i, j)| self.core.p[(i, j)]).collect();
        Ok(readonly2(py, data, 4)?.cast_into::<PyArray2<f64>>()?)
    }

    /// Preview length L = floor(horizon / dt + 1e-9) (int).
    #[getter]
    fn l(&self) -> usize {
        self.core.len
    }

    /// Preview horizon T_prev (s).
    #[getter]
    fn horizon(&self) -> f64 {
        self.params.horizon
    }

    /// Control period T (s).
    #[getter]
    fn dt(&self) -> f64 {
        self.params.dt
    }

    /// CoM height z (m).
    #[getter]
    fn com_height(&self) -> f64 {
        self.params.com_height
    }

    /// ZMP-error weight Qe.
    #[getter]
    fn qe(&self) -> f64 {
        self.params.qe
    }

    /// Jerk-increment weight R.
    #[getter]
    fn r(&self) -> f64 {
        self.params.r
    }

    /// Gravity g (m/s²).
    #[getter]
    fn g(&self) -> f64 {
        self.params.g
    }

    /// Doubling iterations the DARE solver needed (int).
    #[getter]
    fn dare_iterations(&self) -> usize {
        self.core.dare_iterations
    }

    /// Relative residual of P in the DARE.
    #[getter]
    fn dare_residual(&self) -> f64 {
        self.core.dare_residual
    }

    fn __repr__(&self) -> String {
        format!(
            "PreviewGains(com_height={}, dt={}, horizon={}, qe={}, r={}, g={}, l={}, gi={})",
            self.params.com_height,
            self.params.dt,
            self.params.horizon,
            self.params.qe,
            self.params.r,
            self.params.g,
            self.core.len,
            self.core.gi
        )
    }
}

/// Gains of the ZMP preview servo for the lateral CoM (Kajita et al. 2003;
/// paper eqs 17-20), from the DARE of the augmented cart-table system.
///
/// Args:
///     com_height: CoM height z of the cart-table model (m), > 0.
///     dt: control period T (s), > 0.
///     horizon: preview horizon T_prev (s), >= 0; L = floor(horizon/dt + 1e-9),
///         at most 10**7.
///     qe: weight of the squared ZMP error, > 0.
///     r: weight of the squared jerk increment, > 0 (and r / qe > 0: not
///         underflowing).
///     g: gravity (m/s²), > 0.
///
/// Every float must be finite.
///
/// Returns:
///     PreviewGains with gi (float), gx (3,), gp (L,), p (4, 4), l, horizon.
///
/// Raises:
///     InvalidInputError: a parameter is non-finite or out of range.
///     RiccatiError: the Riccati equation has no usable solution.
#[pyfunction]
#[pyo3(signature = (*, com_height, dt=0.002, horizon=1.6, qe=1.0, r=1e-6, g=9.81))]
fn preview_gains(
    py: Python<'_>,
    com_height: f64,
    dt: f64,
    horizon: f64,
    qe: f64,
    r: f64,
    g: f64,
) -> PyResult<PreviewGains> {
    convert::finite(
        py,
        &[
            ("com_height", com_height),
            ("dt", dt),
            ("horizon", horizon),
            ("qe", qe),
            ("r", r),
            ("g", g),
        ],
    )?;
    let len = checked_len(py, dt, horizon)?;
    let params = PreviewParams {
        com_height,
        dt,
        horizon,
        qe,
        r,
        g,
    };
    let mut gp = vec![0.0; len];
    // Up to 10^7 gains: the GIL is released.
    let core = py
        .detach(|| core_gains(&params, &mut gp))
        .map_err(|e| errors::riccati_error(py, e))?;
    Ok(PreviewGains { core, gp, params })
}

/// The cart-table ZMP preview controller of the lateral CoM (paper eqs 17-20,
/// Kajita 2003 signs): one `step` per control cycle with the previewed ZMP
/// window p_ref (L+1,), p_ref[0] being the reference now.
///
/// Build it from `gains` (a PreviewGains, which fixes every parameter) or from
/// the keywords of `sqd.preview_gains` (then `com_height` is required and the
/// others default as there: dt 0.002 s, horizon 1.6 s, qe 1, r 1e-6,
/// g 9.81 m/s²). Starts at rest at the origin.
///
/// Args:
///     gains: PreviewGains, or None to compute them from the keywords.
///     com_height, dt, horizon, qe, r, g: as for `sqd.preview_gains`; only
///         without `gains`.
///
/// Raises:
///     InvalidInputError: both or neither of `gains` / `com_height` given,
///         `gains` with any of dt, horizon, qe, r, g (they would be ignored),
///         or invalid parameters.
///     RiccatiError: the Riccati equation has no usable solution.
#[pyclass(module = "sqd")]
pub struct PreviewController {
    core: CoreController<Vec<f64>>,
    gains: Py<PreviewGains>,
}

#[pymethods]
impl PreviewController {
    #[new]
    #[pyo3(signature = (gains=None, *, com_height=None, dt=None, horizon=None, qe=None, r=None, g=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        gains: Option<Py<PreviewGains>>,
        com_height: Option<f64>,
        dt: Option<f64>,
        horizon: Option<f64>,
        qe: Option<f64>,
        r: Option<f64>,
        g: Option<f64>,
    ) -> PyResult<Self> {
        let gains = match (gains, com_height) {
            (Some(gains), None) => {
                let given: Vec<&str> = [
                    ("dt", dt),
                    ("horizon", horizon),
                    ("qe", qe),
                    ("r", r),
                    ("g", g),
                ]
                .iter()
                .filter(|(_, value)| value.is_some())
                .map(|(name, _)| *name)
                .collect();
                if !given.is_empty() {
                    return Err(errors::invalid_input(
                        py,
                        format!(
                            "`{}` cannot be given with `gains`, which fix every parameter: \
                             pass them to sqd.preview_gains instead",
                            given.join("`, `")
                        ),
                    ));
                }
                gains
            }
            (None, Some(com_height)) => {
                let d = PreviewParams::new(com_height);
                let gains = preview_gains(
                    py,
                    com_height,
                    dt.unwrap_or(d.dt),
                    horizon.unwrap_or(d.horizon),
                    qe.unwrap_or(d.qe),
                    r.unwrap_or(d.r),
                    g.unwrap_or(d.g),
                )?;
                Py::new(py, gains)?
            }
            (Some(_), Some(_)) => {
                return Err(errors::invalid_input(
                    py,
                    "give either `gains` or `com_height` (with the other keywords), not both"
                        .to_string(),
                ))
            }
            (None, None) => {
                return Err(errors::invalid_input(
                    py,
                    "give either `gains` or `com_height` (with the other keywords)".to_string(),
                ))
            }
        };
        let g = gains.get();
        let core =
            CoreController::new(g.core, g.gp.clone()).map_err(|e| errors::core_error(py, e))?;
        Ok(Self { core, gains })
    }

    /// One control cycle: the jerk of eq 19 from the current state, the error
    /// sum (eq 20) and the window, then the cart-table update (eq 17).
    ///
    /// Args:
    ///     p_ref: previewed ZMP (m), shape (L+1,), p_ref[j] at t_now + j*dt.
    ///     zmp_range: (lo, hi) (m), finite, lo <= hi, or None: hold the new
    ///         state's ZMP inside it (the support polygon, say) by the jerk
    ///         that puts it on the nearer bound when eq 19's would leave it.
    ///
    /// Returns:
    ///     The new state y = [y, ẏ, ÿ] (m, m/s, m/s²), shape (3,): the lateral
    ///     CoM for the next instant.
    ///
    /// Raises:
    ///     InvalidInputError: wrong length or non-finite values, a zmp_range
    ///         not finite or with lo > hi (state unchanged).
    #[pyo3(signature = (p_ref, *, zmp_range=None))]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        p_ref: &Bound<'py, PyAny>,
        zmp_range: Option<(f64, f64)>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        if let Some((lo, hi)) = zmp_range {
            convert::finite(py, &[("zmp_range.lo", lo), ("zmp_range.hi", hi)])?;
        }
        let window = convert::vector(p_ref, "p_ref")?;
        let step = self
            .core
            .step_within(&window, zmp_range.map(|(lo, hi)| [lo, hi]))
            .map_err(|e| errors::core_error(py, e))?;
        readonly1(py, step.state.to_vec())
    }

    /// Puts the controller at state `y` (default zeros), shape (3,), and clears
    /// the error sum.
    ///
    /// Raises:
    ///     InvalidInputError: `y` is not 3 finite floats.
    #[pyo3(signature = (y=None))]
    fn reset(&mut self, py: Python<'_>, y: Option<&Bound<'_, PyAny>>) -> PyResult<()> {
        let y = match y {
            Some(y) => convert::fixed::<3>(y, "y")?,
            None => [0.0; 3],
        };
        self.core.reset(y).map_err(|e| errors::core_error(py, e))
    }

    /// State y = [y, ẏ, ÿ] (m, m/s, m/s²), shape (3,).
    #[getter]
    fn y<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        readonly1(py, self.core.state().to_vec())
    }

    /// ZMP c y of the current state (m).
    #[getter]
    fn zmp(&self) -> f64 {
        self.core.zmp()
    }

    /// Summed ZMP error Σ (c y_i - p_ref_i) over past steps (m; Kajita 2003
    /// sign, the paper's e^sum is its negative).
    #[getter]
    fn error_sum(&self) -> f64 {
        self.core.error_sum()
    }

    /// Length L+1 of the window `step` takes.
    #[getter]
    fn window_len(&self) -> usize {
        self.core.window_len()
    }

    /// The PreviewGains in use.
    #[getter]
    fn gains(&self, py: Python<'_>) -> Py<PreviewGains> {
        self.gains.clone_ref(py)
    }
}

/// Algorithm 2: the previewed lateral ZMP for the next `horizon` seconds from
/// Algorithm 1's state after the cycle (k, t_k, v_k, t_now), integrating the
/// SQD dynamics (eq 8 then eq 6, floored at eps) on the pattern commands
/// without feedback, until t_s >= t_now + horizon or s = N; sampled at
/// t_now + j*dt, j = 0..L, linearly in time, holding the last value.
///
/// Args:
///     v_star: pattern speeds v* (m/s), shape (N+1,).
///     px_star: pattern sagittal ZMP p*_x (m), shape (N+1,) or (N,).
///     py_star: pattern lateral ZMP p*_y (m), shape (N+1,), N >= 1.
///     k: current node, an int in [0, N].
///     t_k: its node time (s), in [-1e9, 1e9].
///     v_k: its speed (m/s), >= eps (Algorithm 1's state always is).
///     t_now: current time (s), in [-1e9, 1e9].
///     com_height, dx, beta, eps, g: the SQD model: com_height (m) in
///         [0.001, 1000], dx (m) in [1e-6, 1], beta in [0, 1e12], eps (m/s)
///         in [1e-6, 1000], g (m/s²) in [0.001, 1000].
///     dt: control period T (s), > 0.
///     horizon: T_prev (s), >= 0, at most 10**7 samples of dt.
///     terminal_ramp_nodes: the terminal speed ramp of the SqdTracker being
///         predicted (nodes, an int >= 0; 0, the default, is none).
///
/// Every float must be finite; the pattern values the integration reads too.
///
/// Returns:
///     Previewed lateral ZMP (m), shape (L+1,), L = floor(horizon/dt + 1e-9).
///
/// Raises:
///     InvalidInputError: bad shapes, out-of-range or non-finite inputs.
#[pyfunction]
#[pyo3(signature = (v_star, px_star, py_star, *, k, t_k, v_k, t_now, com_height, dx=0.001, beta=1.0, eps=0.005, g=9.81, dt=0.002, horizon=1.6, terminal_ramp_nodes=Int::new(0)),
    text_signature = "(v_star, px_star, py_star, *, k, t_k, v_k, t_now, com_height, dx=0.001, beta=1.0, eps=0.005, g=9.81, dt=0.002, horizon=1.6, terminal_ramp_nodes=0)")]
#[allow(clippy::too_many_arguments)]
fn previewed_zmp<'py>(
    py: Python<'py>,
    v_star: &Bound<'py, PyAny>,
    px_star: &Bound<'py, PyAny>,
    py_star: &Bound<'py, PyAny>,
    k: Int,
    t_k: f64,
    v_k: f64,
    t_now: f64,
    com_height: f64,
    dx: f64,
    beta: f64,
    eps: f64,
    g: f64,
    dt: f64,
    horizon: f64,
    terminal_ramp_nodes: Int,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let k = k.count(py, "k", 0, usize::MAX)?;
    let terminal_ramp_nodes =
        terminal_ramp_nodes.count(py, "terminal_ramp_nodes", 0, usize::MAX)?;
    convert::finite(
        py,
        &[
            ("t_k", t_k),
            ("v_k", v_k),
            ("t_now", t_now),
            ("dt", dt),
            ("horizon", horizon),
        ],
    )?;
    checked_len(py, dt, horizon)?;
    let v_star = convert::vector(v_star, "v_star")?;
    let px_star = convert::vector(px_star, "px_star")?;
    let py_star = convert::vector(py_star, "py_star")?;
    let err = |e| errors::core_error(py, e);
    let sqd = convert::sqd_model(py, dx, com_height, beta, eps, g)?;
    let alg = PreviewedZmp::new(sqd, dt, horizon)
        .map_err(err)?
        .with_terminal_ramp(terminal_ramp_nodes);
    let pattern = PatternView::new(&v_star, &px_star, &py_star).map_err(err)?;
    let start = PreviewStart { k, t_k, v_k, t_now };
    let mut out = vec![0.0; alg.len() + 1];
    py.detach(|| alg.compute(&pattern, &start, &mut out))
        .map_err(err)?;
    readonly1(py, out)
}
