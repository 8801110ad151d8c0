//! `sqd.Robot`, `sqd.plan_walk` and `sqd.SpatialPattern`: the robot model and the
//! spatial walking pattern (Section II.A and eq 9) for Python.

use std::path::PathBuf;
use std::sync::Arc;

use numpy::PyArray1;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyTuple};
use sqd_core::ddp::{DdpResult, DdpSettings};
use sqd_core::walking_pattern::FootstepPlan;
use sqd_sim::robot_model::{LoadOptions, RobotModel};
use sqd_sim::spatial_pattern::{plan_walk as plan, PlanError, SpatialPattern, WalkOptions};
use sqd_sim::urdf::UrdfSource;

use crate::convert::{self, Int};
use crate::errors;
use crate::sagittal::{status_from_name, status_name, STATUSES};

/// Largest `n_steps` of a step plan (10^5 steps, 50 km at 0.5 m): the plan
/// allocates per step, so an absurd count is an error, not an out-of-memory abort.
pub const MAX_STEPS: usize = 100_000;

/// `__reduce__`'s answer for a class that rebuilds itself with its static
/// `_from_state(*state)`.
fn reduce_via_from_state<'py>(
    slf: &Bound<'py, PyAny>,
    state: Bound<'py, PyTuple>,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
    Ok((slf.get_type().getattr("_from_state")?, state))
}

/// A humanoid robot model loaded from a URDF (root link = floating base).
///
/// Immutable: ``copy.copy`` and ``copy.deepcopy`` return the robot itself, and
/// it pickles (e.g. to a ``multiprocessing`` worker) by its URDF text.
#[pyclass(name = "Robot", module = "sqd._sqd", frozen)]
pub struct PyRobot {
    pub(crate) model: Arc<RobotModel>,
}

#[pymethods]
impl PyRobot {
    /// The built-in HRP-2Kai/JVRC-1 class humanoid (62.4 kg, 1.711 m, 12 leg joints).
    ///
    /// Raises:
    ///     UrdfError: never for the shipped model (kept for symmetry with from_urdf).
    #[staticmethod]
    fn default() -> PyResult<Self> {
        let model = RobotModel::builtin().map_err(|e| errors::urdf_error(&e))?;
        Ok(Self {
            model: Arc::new(model),
        })
    }

    /// Loads a URDF file.
    ///
    /// Args:
    ///     path: the URDF file.
    ///     package_dirs: roots for ``package://`` URIs (default: the folders above the file).
    ///     foot_links: (left, right) sole link names instead of the automatic choice.
    ///
    /// Raises:
    ///     UrdfError: the file is unreadable, malformed, or not a usable biped
    ///         (the message names the element).
    #[staticmethod]
    #[pyo3(signature = (path, *, package_dirs=None, foot_links=None))]
    fn from_urdf(
        py: Python<'_>,
        path: PathBuf,
        package_dirs: Option<Vec<PathBuf>>,
        foot_links: Option<(String, String)>,
    ) -> PyResult<Self> {
        let options = LoadOptions {
            package_dirs: package_dirs.unwrap_or_default(),
            foot_links: foot_links.map(|(l, r)| [l, r]),
        };
        let model = py
            .detach(|| RobotModel::from_file(&path, &options))
            .map_err(|e| errors::urdf_error(&e))?;
        Ok(Self {
            model: Arc::new(model),
        })
    }

    /// Total mass, kg (sum of the URDF link masses).
    #[getter]
    fn mass(&self) -> f64 {
        self.model.total_mass()
    }

    /// Robot name from the URDF.
    #[getter]
    fn name(&self) -> String {
        self.model.name().to_owned()
    }

    /// Names of the movable joints (URDF order): the columns of joint vectors.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.model.joint_names().to_vec()
    }

    /// (left, right) sole link names.
    #[getter]
    fn foot_links<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        PyTuple::new(py, self.model.foot_links().iter())
    }

    /// The URDF text.
    #[getter]
    fn urdf(&self) -> String {
        self.model.urdf_text().to_owned()
    }

    /// CoM at the zero pose in the root-link frame, m, shape (3,).
    #[getter]
    fn com<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        convert::readonly1(py, self.model.com_zero_pose().as_slice().to_vec())
    }

    /// Pickling: the URDF text, its folder, the package roots and the foot
    /// links, from which the same model is rebuilt (the text is not read from
    /// the file again; mesh paths are resolved again, so on another machine the
    /// meshes must be where they were, or unpickling raises ``UrdfError``).
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let model = &slf.get().model;
        let source = model.source();
        let [left, right] = model.foot_links().clone();
        // Paths as str, not pathlib objects: a PosixPath cannot be unpickled on Windows.
        let text_of = |p: &PathBuf| {
            p.to_str().map(str::to_owned).ok_or_else(|| {
                PyTypeError::new_err(format!("cannot pickle Robot: path {p:?} is not UTF-8"))
            })
        };
        let state = (
            source.text.clone(),
            source.dir.as_ref().map(text_of).transpose()?,
            source
                .package_dirs
                .iter()
                .map(text_of)
                .collect::<PyResult<Vec<_>>>()?,
            (left, right),
        );
        reduce_via_from_state(slf.as_any(), state.into_pyobject(py)?)
    }

    /// Rebuilds a robot from the state of ``__reduce__`` (a state of the wrong
    /// types raises ``TypeError``, a bad URDF ``UrdfError``).
    #[staticmethod]
    fn _from_state(
        py: Python<'_>,
        text: String,
        dir: Option<PathBuf>,
        package_dirs: Vec<PathBuf>,
        foot_links: (String, String),
    ) -> PyResult<Self> {
        let feet = [foot_links.0, foot_links.1];
        let model = py
            .detach(|| {
                let source = UrdfSource::from_parts(text, dir, &package_dirs)?;
                RobotModel::from_source(source, Some(&feet))
            })
            .map_err(|e| errors::urdf_error(&e))?;
        Ok(Self {
            model: Arc::new(model),
        })
    }

    /// A robot is immutable: a copy is the robot itself.
    fn __copy__(slf: Py<Self>) -> Py<Self> {
        slf
    }

    /// A robot is immutable: a deep copy is the robot itself.
    fn __deepcopy__(slf: Py<Self>, _memo: &Bound<'_, PyAny>) -> Py<Self> {
        slf
    }

    fn __repr__(&self) -> String {
        format!(
            "Robot(name={:?}, mass={:.3} kg, joints={})",
            self.model.name(),
            self.model.total_mass(),
            self.model.joint_names().len()
        )
    }
}

/// The spatial walking pattern {p*_x, p*_y, v*, q*} on the hip grid x_k = dx·k.
///
/// Immutable: ``copy.copy`` and ``copy.deepcopy`` return the pattern itself,
/// and it pickles with everything it holds, the DDP outcome included.
#[pyclass(name = "SpatialPattern", module = "sqd._sqd", frozen)]
pub struct PyPattern {
    pub(crate) inner: SpatialPattern,
}

#[pymethods]
impl PyPattern {
    /// Grid size dx, m.
    #[getter]
    fn dx(&self) -> f64 {
        self.inner.dx
    }
    /// Hip positions x_k, m, shape (N+1,).
    #[getter]
    fn x<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        convert::readonly1(py, self.inner.x.clone())
    }
    /// Speeds v*_k, m/s, shape (N+1,).
    #[getter]
    fn v<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        convert::readonly1(py, self.inner.v.clone())
    }
    /// Node times t_k of eq 4, s, shape (N+1,).
    #[getter]
    fn t<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        convert::readonly1(py, self.inner.t.clone())
    }
    /// Whether the DDP of eq 9 converged (None for a loaded pattern).
    #[getter]
    fn converged(&self) -> Option<bool> {
        self.inner
            .ddp
            .map(|d| d.status == sqd_core::ddp::DdpStatus::Converged)
    }
    /// DDP iterations (None for a loaded pattern).
    #[getter]
    fn iterations(&self) -> Option<usize> {
        self.inner.ddp.map(|d| d.iterations)
    }
    /// Global cost J_G of eq 9 at the solution, plus the support term when it
    /// was planned with ``zmp_support_margin`` (None for a loaded pattern).
    #[getter]
    fn cost(&self) -> Option<f64> {
        self.inner.ddp.map(|d| d.cost)
    }
    /// Sagittal ZMP p*_x, m, shape (N+1,).
    #[getter]
    fn px<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        convert::readonly1(py, self.inner.px.clone())
    }
    /// Lateral ZMP pattern p*_y, m, shape (N+1,).
    #[getter]
    fn py<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        convert::readonly1(py, self.inner.py.clone())
    }
    /// Joint angles q*_k, rad, shape (N+1, n_joints), columns = joint_names.
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        convert::readonly2(py, self.inner.q.clone(), self.inner.joint_names.len())
    }
    /// Joint names (columns of q).
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.inner.joint_names.clone()
    }
    /// Root-link position in the world (z up, ground z = 0), m, shape (N+1, 3).
    #[getter]
    fn base_position<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        convert::readonly2(py, self.inner.base_position.clone(), 3)
    }
    /// Root-link orientation quaternion (x, y, z, w), shape (N+1, 4).
    #[getter]
    fn base_orientation<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        convert::readonly2(py, self.inner.base_orientation.clone(), 4)
    }
    /// Whole-body CoM, m, shape (N+1, 3).
    #[getter]
    fn com<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        convert::readonly2(py, self.inner.com.clone(), 3)
    }
    /// Stick-figure points, m, shape (N+1, 2, 4, 3): legs (left, right) ×
    /// (hip, knee, ankle, sole) × xyz, world frame.
    #[getter]
    fn leg_points<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let n = self.inner.x.len();
        let a = convert::readonly2(py, self.inner.leg_points.clone(), 3)?
            .call_method1("reshape", ((n, 2, 4, 3),))?;
        convert::set_readonly(&a)?;
        Ok(a)
    }
    /// CoM height z of eq 3 used for v* and p*_x, m.
    #[getter]
    fn com_height(&self) -> f64 {
        self.inner.com_height
    }
    /// Support footprints (x, y, z), m, shape (n_steps + 1, 3).
    #[getter]
    fn footsteps<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        convert::readonly_rows(py, &self.inner.footsteps)
    }

    /// Saves the pattern (versioned binary format, see sqd-sim `spatial_pattern`).
    ///
    /// Raises:
    ///     PatternFileError: the file cannot be written.
    fn save(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        py.detach(|| self.inner.save(&path))
            .map_err(|e| errors::pattern_file_error(&e))
    }

    /// Loads a pattern file; with ``robot``, checks it was planned for that robot.
    ///
    /// Raises:
    ///     PatternFileError: wrong magic/version, truncated, bad checksum, or
    ///         joint names that differ from ``robot``'s.
    #[staticmethod]
    #[pyo3(signature = (path, *, robot=None))]
    fn load(py: Python<'_>, path: PathBuf, robot: Option<PyRef<'_, PyRobot>>) -> PyResult<Self> {
        let model = robot.map(|r| Arc::clone(&r.model));
        let inner = py
            .detach(|| match &model {
                Some(m) => SpatialPattern::load_for(&path, m),
                None => SpatialPattern::load(&path),
            })
            .map_err(|e| errors::pattern_file_error(&e))?;
        Ok(Self { inner })
    }

    /// Pickling: the pattern file's bytes (``save``) and the DDP outcome,
    /// which the file does not hold.
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let inner = &slf.get().inner;
        let ddp = inner.ddp.map(|d| {
            (
                status_name(d.status),
                d.cost,
                d.iterations,
                d.residual,
                d.active_bounds,
            )
        });
        let state = (PyBytes::new(py, &inner.to_bytes()), ddp);
        reduce_via_from_state(slf.as_any(), state.into_pyobject(py)?)
    }

    /// Rebuilds a pattern from the state of ``__reduce__`` (a state of the
    /// wrong types raises ``TypeError``, bad bytes ``PatternFileError``, an
    /// unknown DDP status ``InvalidInputError``).
    #[staticmethod]
    fn _from_state(
        py: Python<'_>,
        bytes: Vec<u8>,
        ddp: Option<(String, f64, usize, f64, usize)>,
    ) -> PyResult<Self> {
        let mut inner = py
            .detach(|| SpatialPattern::from_bytes(&bytes))
            .map_err(|e| errors::pattern_file_error(&e))?;
        inner.ddp = match ddp {
            None => None,
            Some((status, cost, iterations, residual, active_bounds)) => Some(DdpResult {
                status: status_from_name(&status).ok_or_else(|| {
                    errors::invalid_input(
                        py,
                        format!(
                            "unknown DDP status {status:?} (expected one of {})",
                            STATUSES.map(status_name).join(", ")
                        ),
                    )
                })?,
                cost,
                iterations,
                residual,
                active_bounds,
            }),
        };
        Ok(Self { inner })
    }

    /// A pattern is immutable: a copy is the pattern itself.
    fn __copy__(slf: Py<Self>) -> Py<Self> {
        slf
    }

    /// A pattern is immutable: a deep copy is the pattern itself.
    fn __deepcopy__(slf: Py<Self>, _memo: &Bound<'_, PyAny>) -> Py<Self> {
        slf
    }

    fn __len__(&self) -> usize {
        self.inner.x.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "SpatialPattern(nodes={}, dx={}, com_height={:.4})",
            self.inner.x.len(),
            self.inner.dx,
            self.inner.com_height
        )
    }
}

/// Plans the spatial walking pattern of a straight walk (Section II.A, eq 9).
///
/// Args:
///     robot: the robot.
///     n_steps: steps; footprints at j·step_length, j = 0..n_steps, both feet
///         side by side at the start and the end.
///     step_length: m. step_width: distance between sole centres, m.
///     swing_height: swing clearance bump, m.
///     heel_strike_angle, toe_off_angle: foot angles, rad.
///     double_support: double-support extent in hip travel, m, in [0, step_length/2).
///     dx: grid size, m. v_max: top commanded speed, m/s. eps: lowest speed, m/s.
///     beta: ZMP weight. g: gravity, m/s². com_height: z of eq 3, m
///         (default: the pattern's average CoM height).
///     max_iter, tol: DDP iteration limit and convergence tolerance (eq 9).
///     zmp_support_margin: keep the DDP's ZMP p* this far (m, in [0, half the
///         sole length)) inside the support region the kinematic pattern plans
///         along x (a sole rolled on its heel or toe by more than
///         zmp_support_rolling_angle counts only at that edge), by
///         a penalty of weight 1000 per m² added to eq 9 (an extension of the
///         paper: with β = 1 eq 9 alone puts p* at the foot centres through
///         each heel/toe double support, where only the rolling edges carry
///         the robot); None solves eq 9 as printed.
///     zmp_support_rolling_angle: for zmp_support_margin, a sole the pattern
///         rolls on its heel or toe by more than this angle (rad, in [0, 1])
///         supports p* only at that edge; None: every loaded sole counts whole.
///         0.0015 keeps p* on the front heel longer: measured, the default walk
///         keeps its ZMP inside in 98.68 % of cycles instead of 98.25 %, but the
///         push margins thin (see WalkOptions::zmp_support_rolling_angle).
///
/// Returns:
///     SpatialPattern with x, v (DDP of eq 9, with the support term unless
///     zmp_support_margin is None), t, px, py (N+1,), q (N+1, n_joints),
///     base_position (N+1, 3), base_orientation (N+1, 4), com (N+1, 3),
///     com_height, footsteps, and the DDP outcome (converged, iterations, cost).
///
/// Raises:
///     InvalidInputError: a parameter is out of range or the plan is out of reach.
///     UrdfError: the robot's soles have no sole box.
#[pyfunction]
#[pyo3(signature = (robot, *, n_steps=Int::new(3), step_length=0.5, step_width=0.19, swing_height=0.05,
    heel_strike_angle=0.2, toe_off_angle=0.3, double_support=0.08, dx=0.001, v_max=0.5,
    eps=0.005, beta=1.0, g=9.81, com_height=None, max_iter=Int::new(200), tol=1e-10,
    zmp_support_margin=WalkOptions::default().zmp_support_margin,
    zmp_support_rolling_angle=WalkOptions::default().zmp_support_rolling_angle),
    text_signature = "(robot, *, n_steps=3, step_length=0.5, step_width=0.19, swing_height=0.05, heel_strike_angle=0.2, toe_off_angle=0.3, double_support=0.08, dx=0.001, v_max=0.5, eps=0.005, beta=1.0, g=9.81, com_height=None, max_iter=200, tol=1e-10, zmp_support_margin=0.04, zmp_support_rolling_angle=0.01)")]
#[allow(clippy::too_many_arguments)]
fn plan_walk(
    py: Python<'_>,
    robot: PyRef<'_, PyRobot>,
    n_steps: Int,
    step_length: f64,
    step_width: f64,
    swing_height: f64,
    heel_strike_angle: f64,
    toe_off_angle: f64,
    double_support: f64,
    dx: f64,
    v_max: f64,
    eps: f64,
    beta: f64,
    g: f64,
    com_height: Option<f64>,
    max_iter: Int,
    tol: f64,
    zmp_support_margin: Option<f64>,
    zmp_support_rolling_angle: Option<f64>,
) -> PyResult<PyPattern> {
    let n_steps = n_steps.count(py, "n_steps", 1, MAX_STEPS)?;
    let max_iter = max_iter.count(py, "max_iter", 0, usize::MAX)?;
    convert::finite(
        py,
        &[
            ("step_length", step_length),
            ("step_width", step_width),
            ("swing_height", swing_height),
            ("heel_strike_angle", heel_strike_angle),
            ("toe_off_angle", toe_off_angle),
            ("double_support", double_support),
            ("dx", dx),
            ("v_max", v_max),
            ("eps", eps),
            ("beta", beta),
            ("g", g),
            ("tol", tol),
        ],
    )?;
    if let Some(z) = com_height {
        convert::finite(py, &[("com_height", z)])?;
    }
    if let Some(m) = zmp_support_margin {
        convert::finite(py, &[("zmp_support_margin", m)])?;
    }
    if let Some(a) = zmp_support_rolling_angle {
        convert::finite(py, &[("zmp_support_rolling_angle", a)])?;
    }
    let options = WalkOptions {
        plan: FootstepPlan {
            n_steps,
            step_length,
            step_width,
            swing_height,
            heel_strike_angle,
            toe_off_angle,
            double_support,
            dx,
        },
        v_max,
        eps,
        beta,
        g,
        com_height,
        ddp: DdpSettings {
            max_iter,
            tol,
            ..DdpSettings::default()
        },
        zmp_support_margin,
        zmp_support_rolling_angle,
    };
    let model = Arc::clone(&robot.model);
    let result = py.detach(|| plan(&model, &options));
    match result {
        Ok(inner) => Ok(PyPattern { inner }),
        Err(PlanError::Core(e)) => Err(errors::core_error(py, e)),
        Err(PlanError::Offline(sqd_sim::offline::OfflineError::Core(e))) => {
            Err(errors::core_error(py, e))
        }
        Err(e @ PlanError::NoSoleBox { .. }) => {
            Err(crate::errors::UrdfError::new_err(e.to_string()))
        }
        Err(e) => Err(errors::invalid_input(py, e.to_string())),
    }
}

/// Adds Robot, SpatialPattern and plan_walk to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyRobot>()?;
    m.add_class::<PyPattern>()?;
    m.add_function(wrap_pyfunction!(plan_walk, m)?)?;
    Ok(())
}
