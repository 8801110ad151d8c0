//! `sqd.Simulator`, `sqd.Sensors`, `sqd.SimRun`, `sqd.Log` and `sqd.load_log`: the
//! rapier humanoid simulator of sqd-sim and its MCAP logs.
//!
//! `Simulator(robot, ...)` takes an `sqd.Robot` (the validated robot model of the
//! robot-model work: one loader), a path to a URDF file, URDF text, or `None` for
//! the built-in robot. See [`description_from_py`].

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::Mutex;

use numpy::{IntoPyArray, PyArray1};
use pyo3::exceptions::PyUserWarning;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use pyo3::{create_exception, IntoPyObjectExt};
use sqd_sim::log::{read_log, LogData, LogSetup, SimLog};
use sqd_sim::sim::{
    Disturbance, LoadError, RobotDescription, SensorNoise, Sensors, SimConfig, SimError, Simulator,
};

use crate::convert::{self, Int};
use crate::errors;
use crate::progress::ProgressBar;
use crate::robot::PyRobot;

create_exception!(
    sqd,
    LogTruncatedWarning,
    PyUserWarning,
    "An MCAP log ended early (its writer was killed or crashed); the data up to the last complete chunk was returned."
);

/// Maps a simulator error onto the exception tree.
pub(crate) fn sim_error(py: Python<'_>, e: SimError) -> PyErr {
    let message = e.to_string();
    match e {
        // OSError(errno, strerror, filename): Python picks the subclass of the
        // errno (FileNotFoundError, PermissionError, IsADirectoryError, ...) and
        // sets `errno` and `filename`; without an errno, the subclass of the kind.
        SimError::Load(LoadError::Urdf(sqd_sim::urdf::UrdfError::Io { path, source })) => {
            match source.raw_os_error() {
                Some(errno) => pyo3::exceptions::PyOSError::new_err((
                    errno,
                    format!("cannot read URDF: {}", source.kind()),
                    path.display().to_string(),
                )),
                None => PyErr::from(std::io::Error::new(source.kind(), message)),
            }
        }
        SimError::Load(_) => errors::UrdfError::new_err(e.to_string()),
        SimError::InvalidInput { .. } | SimError::LengthMismatch { .. } => {
            errors::invalid_input(py, e.to_string())
        }
        SimError::Diverged { .. } => errors::SimulationError::new_err(e.to_string()),
        SimError::Log(_) => errors::LogError::new_err(e.to_string()),
        _ => errors::SimulationError::new_err(e.to_string()),
    }
}

/// Largest `n_cycles` of `Simulator.run` (2·10^6 cycles, 67 min at 2 ms):
/// its arrays take `(8 + 3 n_joints + 17) · 8` bytes per cycle (0.5 kB for 12
/// joints, 1 GB at the cap), so an absurd count must be an error, not an
/// out-of-memory abort. Longer runs: several calls.
const MAX_RUN_CYCLES: usize = 2_000_000;

/// Largest sensor delay, cycles (10^5, 200 s at 2 ms): a buffer of that many
/// cycles is allocated.
const MAX_DELAY_CYCLES: usize = 100_000;

fn log_error(e: sqd_sim::log::LogError) -> PyErr {
    errors::LogError::new_err(e.to_string())
}

/// A read-only bool array of shape `(n,)`.
fn ro_bool<'py>(py: Python<'py>, v: Vec<bool>) -> PyResult<Bound<'py, PyAny>> {
    let a = v.into_pyarray(py).into_any();
    convert::set_readonly(&a)?;
    Ok(a)
}

/// Builds the robot description from the `robot` argument (see the module doc).
fn description_from_py(
    py: Python<'_>,
    robot: Option<&Bound<'_, PyAny>>,
    package_dirs: Option<Vec<PathBuf>>,
) -> PyResult<RobotDescription> {
    let map = |e: LoadError| sim_error(py, SimError::Load(e));
    let robot = robot.filter(|r| !r.is_none());
    let is_model = robot.is_none_or(|r| r.cast::<PyRobot>().is_ok());
    if is_model && package_dirs.is_some() {
        // The built-in robot and an sqd.Robot have their meshes resolved.
        return Err(errors::invalid_input(
            py,
            "`package_dirs` applies to a URDF path or text only; for an sqd.Robot pass it \
             to sqd.Robot.from_urdf"
                .into(),
        ));
    }
    let Some(robot) = robot else {
        return RobotDescription::builtin().map_err(map);
    };
    if let Ok(r) = robot.cast::<PyRobot>() {
        // sqd.Robot: the validated robot model (one loader).
        return Ok(RobotDescription::from_model(&r.get().model));
    }
    let dirs = package_dirs.unwrap_or_default();
    if let Ok(s) = robot.extract::<String>() {
        if s.trim_start().starts_with('<') {
            return RobotDescription::from_urdf_str(&s, &dirs).map_err(map);
        }
    }
    let path: PathBuf = robot.extract().map_err(|_| {
        errors::invalid_input(
            py,
            "robot must be an sqd.Robot, a URDF path, URDF text, or None (built-in)".into(),
        )
    })?;
    RobotDescription::from_urdf_file(&path, &dirs).map_err(map)
}

fn noise_from_dict(py: Python<'_>, d: Option<&Bound<'_, PyDict>>) -> PyResult<SensorNoise> {
    let mut n = SensorNoise::default();
    let Some(d) = d else { return Ok(n) };
    for (k, v) in d.iter() {
        let key: String = k.extract()?;
        match key.as_str() {
            "q_std" => n.q_std = convert::float(&v, "noise['q_std']")?,
            "qd_std" => n.qd_std = convert::float(&v, "noise['qd_std']")?,
            "force_std" => n.force_std = convert::float(&v, "noise['force_std']")?,
            "gyro_std" => n.gyro_std = convert::float(&v, "noise['gyro_std']")?,
            "delay_cycles" => {
                let name = "noise['delay_cycles']";
                let cycles: Int = v.extract().map_err(|_| {
                    pyo3::exceptions::PyTypeError::new_err(format!("`{name}` must be an integer"))
                })?;
                n.delay_cycles = cycles.count(py, name, 0, MAX_DELAY_CYCLES)?;
            }
            _ => {
                return Err(errors::invalid_input(
                    py,
                    format!("unknown noise key '{key}'"),
                ))
            }
        }
    }
    Ok(n)
}

fn disturbances_from_list(
    py: Python<'_>,
    l: Option<&Bound<'_, PyList>>,
) -> PyResult<Vec<Disturbance>> {
    let mut out = Vec::new();
    let Some(l) = l else { return Ok(out) };
    for item in l.iter() {
        let d = item.cast::<PyDict>().map_err(|_| {
            errors::invalid_input(py, "each disturbance is a dict (see the docstring)".into())
        })?;
        let get = |k: &str| d.get_item(k);
        let allowed: &[&str] = if d.contains("impulse")? {
            &["impulse", "time"]
        } else {
            &["force", "start", "duration"]
        };
        for key in d.keys() {
            let key: String = key
                .extract()
                .map_err(|_| errors::invalid_input(py, "disturbance keys are strings".into()))?;
            if !allowed.contains(&key.as_str()) {
                return Err(errors::invalid_input(
                    py,
                    format!(
                        "disturbance key '{key}' is not one of {allowed:?} (an impulse has \
                         'impulse' and 'time', a force 'force', 'start' and 'duration')"
                    ),
                ));
            }
        }
        if let Some(j) = get("impulse")? {
            let time = get("time")?
                .ok_or_else(|| errors::invalid_input(py, "impulse needs 'time'".into()))?;
            out.push(Disturbance::Impulse {
                time: convert::float(&time, "disturbance 'time'")?,
                impulse: convert::fixed::<3>(&j, "disturbance 'impulse'")?,
            });
        } else if let Some(f) = get("force")? {
            let start = get("start")?
                .ok_or_else(|| errors::invalid_input(py, "force needs 'start'".into()))?;
            let duration = get("duration")?
                .ok_or_else(|| errors::invalid_input(py, "force needs 'duration'".into()))?;
            out.push(Disturbance::Force {
                start: convert::float(&start, "disturbance 'start'")?,
                duration: convert::float(&duration, "disturbance 'duration'")?,
                force: convert::fixed::<3>(&f, "disturbance 'force'")?,
            });
        } else {
            return Err(errors::invalid_input(
                py,
                "a disturbance has an 'impulse' or a 'force' key".into(),
            ));
        }
    }
    Ok(out)
}

/// The sensor readings of one control cycle. Every attribute is a read-only float64
/// numpy array (a new copy on each access), SI units, world frame z up, ground z = 0.
#[pyclass(module = "sqd._sqd", name = "Sensors", frozen)]
pub struct PySensors {
    s: Sensors,
}

#[pymethods]
impl PySensors {
    /// Simulation time at the end of the cycle, s.
    #[getter]
    fn t(&self) -> f64 {
        self.s.t
    }
    /// Joint positions, rad, shape (n_joints,).
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        convert::readonly1(py, self.s.q.clone())
    }
    /// Joint velocities, rad/s, shape (n_joints,).
    #[getter]
    fn qd<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        convert::readonly1(py, self.s.qd.clone())
    }
    /// Servo torques τ = kp (q* − q) + kd (q̇* − q̇), N·m, shape (n_joints,).
    #[getter]
    fn tau<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        convert::readonly1(py, self.s.tau.clone())
    }
    /// Whether |τ| exceeded the URDF effort limit during the cycle, bool (n_joints,).
    #[getter]
    fn saturated<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        ro_bool(py, self.s.saturated.clone())
    }
    /// Root link origin, m, shape (3,).
    #[getter]
    fn base_position<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        convert::readonly1(py, self.s.base_position.to_vec())
    }
    /// Root link orientation, quaternion (x, y, z, w), shape (4,).
    #[getter]
    fn base_orientation<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        convert::readonly1(py, self.s.base_orientation.to_vec())
    }
    /// Root link CoM velocity, m/s, shape (3,).
    #[getter]
    fn base_linear_velocity<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        convert::readonly1(py, self.s.base_linear_velocity.to_vec())
    }
    /// Root link angular velocity (IMU gyro), rad/s, world frame, shape (3,).
    #[getter]
    fn base_angular_velocity<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        convert::readonly1(py, self.s.base_angular_velocity.to_vec())
    }
    /// Whole-body centre of mass, m, shape (3,).
    #[getter]
    fn com<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        convert::readonly1(py, self.s.com.to_vec())
    }
    /// Whole-body CoM velocity, m/s, shape (3,).
    #[getter]
    fn com_velocity<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        convert::readonly1(py, self.s.com_velocity.to_vec())
    }
    /// Centroidal angular momentum, N·m·s, shape (3,).
    #[getter]
    fn angular_momentum<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        convert::readonly1(py, self.s.angular_momentum.to_vec())
    }
    /// Total ZMP on the ground, m, shape (2,); NaN without load.
    #[getter]
    fn zmp<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        convert::readonly1(py, self.s.zmp.to_vec())
    }
    /// (left, right) foot wrenches [fx, fy, fz, tx, ty, tz] (N, N·m about the foot link
    /// origin, world axes), cycle averages, shape (2, 6).
    #[getter]
    fn foot_wrenches<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let w = self.s.foot_wrenches();
        convert::readonly2(py, w.iter().flatten().copied().collect(), 6)
    }
    /// (left, right) centres of pressure, m, shape (2, 3); NaN rows without load.
    #[getter]
    fn foot_cop<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        convert::readonly2(py, self.s.feet.iter().flat_map(|f| f.cop).collect(), 3)
    }
    /// (left, right) contact state (normal force above the threshold), bool (2,).
    #[getter]
    fn foot_contact<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        ro_bool(py, self.s.foot_contact.to_vec())
    }
    /// Support polygon (convex hull of the loaded contact points), m, shape (k, 2).
    #[getter]
    fn support_polygon<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let p = &self.s.support_polygon;
        convert::readonly2(py, p.iter().flatten().copied().collect(), 2)
    }

    fn __repr__(&self) -> String {
        format!(
            "Sensors(t={:.4}, com=[{:.4}, {:.4}, {:.4}], zmp=[{:.4}, {:.4}], contact={:?})",
            self.s.t,
            self.s.com[0],
            self.s.com[1],
            self.s.com[2],
            self.s.zmp[0],
            self.s.zmp[1],
            self.s.foot_contact
        )
    }
}

/// A rapier multibody humanoid on flat ground with stiff PD joint servos.
#[pyclass(module = "sqd._sqd", name = "Simulator", frozen)]
pub struct PySimulator {
    inner: Mutex<Simulator>,
}

impl PySimulator {
    /// Runs `f` on the simulator with the GIL released: another thread may
    /// hold the lock for a whole chunk of `run`, and waiting for it, or
    /// stepping, must not stall the interpreter.
    fn with<T: Send>(
        &self,
        py: Python<'_>,
        f: impl FnOnce(&mut Simulator) -> Result<T, SimError> + Send,
    ) -> PyResult<T> {
        py.detach(|| match self.inner.lock() {
            Ok(mut g) => Ok(f(&mut g)),
            Err(_) => Err(()),
        })
        .map_err(|()| {
            errors::SimulationError::new_err("the simulator was poisoned by an earlier panic")
        })?
        .map_err(|e| sim_error(py, e))
    }
}

#[pymethods]
impl PySimulator {
    /// Creates the simulator and places the robot standing at q = 0 on the ground.
    ///
    /// Args:
    ///     robot: ``sqd.Robot``, a URDF file path, URDF text, or ``None`` for the built-in robot.
    ///     dt: control cycle T, s, in (0, 1] (targets held, sensors read once per cycle).
    ///     physics_dt: physics step, s; ``dt`` must be an integer multiple of it,
    ///         at most 1000 physics steps per cycle.
    ///     seed: seed of the sensor noise.
    ///     kp, kd: default servo gains, N·m/rad and N·m·s/rad.
    ///     joint_gains: {joint name: (kp, kd)} overrides.
    ///     friction: Coulomb friction coefficient.
    ///     contact_threshold: normal force above which a foot is in contact, N.
    ///     noise: {"q_std", "qd_std", "force_std", "gyro_std", "delay_cycles"} (all default 0):
    ///         Gaussian noise on the joint positions (rad) and velocities (rad/s),
    ///         the force components of ``foot_wrenches`` (N; the ZMP, CoPs and
    ///         contact flags stay those of the true forces) and the gyro (rad/s),
    ///         and a delay of whole cycles on every reading.
    ///     disturbances: list of {"time": s, "impulse": (3,) N·s} or
    ///         {"start": s, "duration": s, "force": (3,) N} pushes on the root link
    ///         (times finite and >= 0, duration > 0, no other keys).
    ///     package_dirs: roots for ``package://`` mesh URIs of a URDF path or text
    ///         (an ``sqd.InvalidInputError`` with an ``sqd.Robot`` or ``None``:
    ///         their meshes are resolved already).
    ///     log: path of an MCAP log to write (opens in Foxglove), or None.
    ///     gait_fields: extra scalar fields of the log's ``/sqd/gait`` channel (set with ``set_gait``).
    ///     log_metadata: {record name: {key: value}} extra metadata for the log.
    ///
    /// Raises:
    ///     sqd.UrdfError: the robot cannot be loaded (malformed URDF, missing mesh, ...).
    ///     OSError: the URDF file cannot be read (FileNotFoundError,
    ///         PermissionError, IsADirectoryError, ... as the cause).
    ///     sqd.InvalidInputError: a parameter is out of range.
    ///     sqd.LogError: the log cannot be created.
    #[new]
    #[pyo3(signature = (robot=None, *, dt=0.002, physics_dt=0.001, seed=Int::new(0), kp=1.0e4, kd=100.0,
        joint_gains=None, friction=1.0, contact_threshold=10.0, noise=None, disturbances=None,
        package_dirs=None, log=None, gait_fields=Vec::new(), log_metadata=None),
        text_signature = "(robot=None, *, dt=0.002, physics_dt=0.001, seed=0, kp=10000.0, kd=100.0, joint_gains=None, friction=1.0, contact_threshold=10.0, noise=None, disturbances=None, package_dirs=None, log=None, gait_fields=[], log_metadata=None)")]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        robot: Option<&Bound<'_, PyAny>>,
        dt: f64,
        physics_dt: f64,
        seed: Int,
        kp: f64,
        kd: f64,
        joint_gains: Option<BTreeMap<String, (f64, f64)>>,
        friction: f64,
        contact_threshold: f64,
        noise: Option<&Bound<'_, PyDict>>,
        disturbances: Option<&Bound<'_, PyList>>,
        package_dirs: Option<Vec<PathBuf>>,
        log: Option<PathBuf>,
        gait_fields: Vec<String>,
        log_metadata: Option<BTreeMap<String, BTreeMap<String, String>>>,
    ) -> PyResult<Self> {
        let seed = seed.seed(py, "seed")?;
        let desc = description_from_py(py, robot, package_dirs)?;
        let cfg = SimConfig {
            dt,
            physics_dt,
            seed,
            kp,
            kd,
            joint_gains: joint_gains.unwrap_or_default(),
            friction,
            contact_threshold,
            noise: noise_from_dict(py, noise)?,
            disturbances: disturbances_from_list(py, disturbances)?,
            ..SimConfig::default()
        };
        let mut sim = py
            .detach(|| Simulator::new(desc, cfg))
            .map_err(|e| sim_error(py, e))?;
        if let Some(path) = log {
            let setup = LogSetup {
                gait_fields,
                metadata: log_metadata.unwrap_or_default(),
                ..LogSetup::default()
            };
            let l = SimLog::create(&path, &sim, setup).map_err(log_error)?;
            sim.attach_log(l).map_err(|e| sim_error(py, e))?;
        }
        Ok(Self {
            inner: Mutex::new(sim),
        })
    }

    /// Movable joint names (URDF order): the layout of every joint array.
    #[getter]
    fn joint_names(&self, py: Python<'_>) -> PyResult<Vec<String>> {
        self.with(py, |s| Ok(s.joint_names().to_vec()))
    }
    /// Total simulated mass, kg.
    #[getter]
    fn mass(&self, py: Python<'_>) -> PyResult<f64> {
        self.with(py, |s| Ok(s.mass()))
    }
    /// (left, right) foot link names.
    #[getter]
    fn foot_links(&self, py: Python<'_>) -> PyResult<(String, String)> {
        self.with(py, |s| {
            let [l, r] = s.foot_links();
            Ok((l.to_owned(), r.to_owned()))
        })
    }
    /// What the loader substituted or decided (list of sentences).
    #[getter]
    fn load_report(&self, py: Python<'_>) -> PyResult<Vec<String>> {
        self.with(py, |s| Ok(s.load_report().notes.clone()))
    }
    /// Control cycle, s.
    #[getter]
    fn dt(&self, py: Python<'_>) -> PyResult<f64> {
        self.with(py, |s| Ok(s.config().dt))
    }
    /// Physics step, s.
    #[getter]
    fn physics_dt(&self, py: Python<'_>) -> PyResult<f64> {
        self.with(py, |s| Ok(s.config().physics_dt))
    }
    /// Simulation time, s.
    #[getter]
    fn t(&self, py: Python<'_>) -> PyResult<f64> {
        self.with(py, |s| Ok(s.time()))
    }
    /// URDF effort limits, N·m (inf where none), shape (n_joints,).
    #[getter]
    fn effort_limits<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let v = self.with(py, |s| Ok(s.effort_limits()))?;
        convert::readonly1(py, v)
    }
    /// Cycles each joint spent saturated since the last reset, shape (n_joints,).
    #[getter]
    fn saturation_count<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let v = self.with(py, |s| {
            Ok(s.saturation_count()
                .iter()
                .map(|&c| c as f64)
                .collect::<Vec<_>>())
        })?;
        convert::readonly1(py, v)
    }

    /// Restarts at joint angles ``q0`` (rad, (n_joints,), default zeros), velocities zero,
    /// time 0. Without ``base_position`` the robot stands at x = y = 0 with its lowest
    /// point on the ground; ``base_orientation`` is a quaternion (x, y, z, w).
    ///
    /// Raises:
    ///     sqd.InvalidInputError: wrong shape or non-finite values, or a log is
    ///         attached (its time would run backwards: ``close_log()`` first).
    #[pyo3(signature = (q0=None, *, base_position=None, base_orientation=None))]
    fn reset(
        &self,
        py: Python<'_>,
        q0: Option<&Bound<'_, PyAny>>,
        base_position: Option<&Bound<'_, PyAny>>,
        base_orientation: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<PySensors> {
        let n = self.with(py, |s| Ok(s.joint_names().len()))?;
        let q = match q0 {
            Some(a) => convert::vector_of_len(a, "q0", n)?,
            None => vec![0.0; n],
        };
        let base_position = base_position
            .map(|p| convert::fixed::<3>(p, "base_position"))
            .transpose()?;
        let rot = match base_orientation {
            Some(r) => convert::fixed::<4>(r, "base_orientation")?,
            None => [0.0, 0.0, 0.0, 1.0],
        };
        let s = self.with(py, |g| g.reset_with_base(&q, base_position, rot).cloned())?;
        Ok(PySensors { s })
    }

    /// Sets the joint targets q* (rad, (n_joints,)) and optionally their velocities
    /// (rad/s, (n_joints,); default: backward difference over one cycle).
    ///
    /// Raises:
    ///     sqd.InvalidInputError: wrong shape or non-finite values.
    #[pyo3(signature = (q_target, qd_target=None))]
    fn set_targets(
        &self,
        py: Python<'_>,
        q_target: &Bound<'_, PyAny>,
        qd_target: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let n = self.with(py, |s| Ok(s.joint_names().len()))?;
        let q = convert::vector_of_len(q_target, "q_target", n)?;
        match qd_target {
            Some(v) => {
                let qd = convert::vector_of_len(v, "qd_target", n)?;
                self.with(py, |s| s.set_targets_with_velocity(&q, &qd))
            }
            None => self.with(py, |s| s.set_targets(&q)),
        }
    }

    /// One control cycle (``dt``); with ``q_target`` (rad, (n_joints,)) sets the targets
    /// first. Returns the sensors (noise and delay applied). The GIL is released.
    ///
    /// Raises:
    ///     sqd.InvalidInputError: wrong shape or non-finite target.
    ///     sqd.SimulationError: the simulation diverged.
    ///     sqd.LogError: writing the log failed.
    #[pyo3(signature = (q_target=None))]
    fn step(&self, py: Python<'_>, q_target: Option<&Bound<'_, PyAny>>) -> PyResult<PySensors> {
        if let Some(q) = q_target {
            self.set_targets(py, q, None)?;
        }
        let s = self.with(py, |g| g.step().cloned())?;
        Ok(PySensors { s })
    }

    /// The sensors of the last cycle as the controller sees them (noise, delay).
    fn sensors(&self, py: Python<'_>) -> PyResult<PySensors> {
        let s = self.with(py, |s| Ok(s.sensors().clone()))?;
        Ok(PySensors { s })
    }

    /// The noise-free, undelayed state of the last cycle (what the log records).
    fn true_sensors(&self, py: Python<'_>) -> PyResult<PySensors> {
        let s = self.with(py, |s| Ok(s.true_sensors().clone()))?;
        Ok(PySensors { s })
    }

    /// World pose of URDF link ``name``: (position (3,), quaternion x y z w (4,)).
    ///
    /// Raises:
    ///     sqd.InvalidInputError: unknown link.
    fn link_pose<'py>(
        &self,
        py: Python<'py>,
        name: &str,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        let p = self.with(py, |s| Ok(s.link_pose(name)))?;
        let (t, q) =
            p.ok_or_else(|| errors::invalid_input(py, format!("unknown link '{name}'")))?;
        Ok((
            convert::readonly1(py, t.to_vec())?.into_any(),
            convert::readonly1(py, q.to_vec())?.into_any(),
        ))
    }

    /// Runs ``n_cycles`` control cycles and returns the true states as a ``SimRun``.
    ///
    /// Args:
    ///     n_cycles: number of cycles, an int in [0, 2_000_000] (67 min at 2 ms;
    ///         about 0.5 kB of arrays per cycle for 12 joints).
    ///     targets: ``None`` (hold the current targets), an array (n_cycles, n_joints)
    ///         of q* in rad, or a callable ``f(i, sensors) -> q*`` called every cycle
    ///         with the sensors the controller sees.
    ///     progress: show a tqdm progress bar (``tqdm.auto``: a widget in
    ///         Jupyter, text on ``sys.stderr`` elsewhere).
    ///
    /// Raises:
    ///     sqd.InvalidInputError: wrong target shape, or n_cycles out of range.
    ///     sqd.SimulationError: the simulation diverged.
    ///     KeyboardInterrupt: Ctrl-C (checked every 250 cycles).
    ///     ImportError: ``progress=True`` without tqdm (a dependency of sqd).
    #[pyo3(signature = (n_cycles, targets=None, *, progress=true))]
    fn run(
        &self,
        py: Python<'_>,
        n_cycles: Int,
        targets: Option<&Bound<'_, PyAny>>,
        progress: bool,
    ) -> PyResult<PySimRun> {
        let n_cycles = n_cycles.count(py, "n_cycles", 0, MAX_RUN_CYCLES)?;
        let n = self.with(py, |s| Ok(s.joint_names().len()))?;
        enum Targets {
            Hold,
            Table(Vec<f64>),
            Call(Py<PyAny>),
        }
        let tg = match targets {
            None => Targets::Hold,
            Some(t) if t.is_none() => Targets::Hold,
            Some(t) if t.is_callable() => Targets::Call(t.clone().unbind()),
            Some(t) => {
                let (table, _) = convert::matrix(t, "targets", Some(n_cycles), Some(n))?;
                Targets::Table(table)
            }
        };
        // After the targets are checked: a bad call shows no bar.
        let bar = ProgressBar::new(
            py,
            progress && n_cycles > 0,
            n_cycles,
            "cycle",
            "sqd.Simulator.run",
        )?;
        let mut rec = PySimRun::new(n);
        let chunk = 250usize;
        let mut i = 0;
        while i < n_cycles {
            let end = (i + chunk).min(n_cycles);
            match &tg {
                Targets::Call(f) => {
                    for k in i..end {
                        let s = self.with(py, |s| Ok(s.sensors().clone()))?;
                        let q = f.call1(py, (k, PySensors { s }))?;
                        let q = convert::vector_of_len(q.bind(py), "targets(i, sensors)", n)?;
                        let truth = self.with(py, |g| {
                            g.step_with(&q)?;
                            Ok(g.true_sensors().clone())
                        })?;
                        rec.push(&truth);
                    }
                }
                _ => {
                    let table = match &tg {
                        Targets::Table(t) => Some(t),
                        _ => None,
                    };
                    let got = self.with(py, |g| {
                        let mut out = Vec::with_capacity(end - i);
                        for k in i..end {
                            if let Some(t) = table {
                                g.set_targets(&t[k * n..(k + 1) * n])?;
                            }
                            g.step()?;
                            out.push(g.true_sensors().clone());
                        }
                        Ok(out)
                    })?;
                    got.iter().for_each(|s| rec.push(s));
                }
            }
            bar.advance(py, end - i)?;
            py.check_signals()?;
            i = end;
        }
        bar.finish(py)?;
        Ok(rec)
    }

    /// Sets field ``name`` of the log's ``/sqd/gait`` channel for the following cycles.
    ///
    /// Raises:
    ///     sqd.LogError: no log is attached, or the field was not declared in ``gait_fields``.
    fn set_gait(&self, py: Python<'_>, name: &str, value: f64) -> PyResult<()> {
        let r = self.with(py, |s| Ok(s.log_mut().map(|l| l.set_gait(name, value))))?;
        match r {
            None => Err(errors::LogError::new_err(
                "no log is attached (pass log=... to Simulator)",
            )),
            Some(r) => r.map_err(log_error),
        }
    }

    /// Sets the footsteps drawn in the log's scene: array (k, 3) of (x m, y m, yaw rad).
    ///
    /// Raises:
    ///     sqd.LogError: no log is attached, or the log's writer stopped on an error.
    ///     sqd.InvalidInputError: wrong shape.
    fn set_footsteps(&self, py: Python<'_>, footsteps: &Bound<'_, PyAny>) -> PyResult<()> {
        let (flat, _) = convert::matrix(footsteps, "footsteps", None, Some(3))?;
        let steps: Vec<[f64; 3]> = flat.chunks_exact(3).map(|r| [r[0], r[1], r[2]]).collect();
        let ok = self.with(py, |s| match s.log_mut() {
            Some(l) => {
                l.set_footsteps(&steps)?;
                Ok(true)
            }
            None => Ok(false),
        })?;
        if ok {
            Ok(())
        } else {
            Err(errors::LogError::new_err(
                "no log is attached (pass log=... to Simulator)",
            ))
        }
    }

    /// Finishes and closes the log (summary, index, footer). No-op without a log.
    ///
    /// Raises:
    ///     sqd.LogError: finishing the file failed.
    fn close_log(&self, py: Python<'_>) -> PyResult<()> {
        self.with(py, |s| s.finish_log())
    }
}

/// Arrays of a simulated run (one row per control cycle), read-only float64.
#[pyclass(module = "sqd._sqd", name = "SimRun", frozen)]
pub struct PySimRun {
    n: usize,
    nj: usize,
    t: Vec<f64>,
    q: Vec<f64>,
    qd: Vec<f64>,
    tau: Vec<f64>,
    com: Vec<f64>,
    com_velocity: Vec<f64>,
    zmp: Vec<f64>,
    base_position: Vec<f64>,
    base_orientation: Vec<f64>,
    foot_wrenches: Vec<f64>,
    foot_contact: Vec<bool>,
}

impl PySimRun {
    /// An empty run of a robot with `nj` joints.
    fn new(nj: usize) -> Self {
        Self {
            n: 0,
            nj,
            t: Vec::new(),
            q: Vec::new(),
            qd: Vec::new(),
            tau: Vec::new(),
            com: Vec::new(),
            com_velocity: Vec::new(),
            zmp: Vec::new(),
            base_position: Vec::new(),
            base_orientation: Vec::new(),
            foot_wrenches: Vec::new(),
            foot_contact: Vec::new(),
        }
    }

    /// Appends the row of one cycle.
    fn push(&mut self, s: &Sensors) {
        self.n += 1;
        self.t.push(s.t);
        self.q.extend_from_slice(&s.q);
        self.qd.extend_from_slice(&s.qd);
        self.tau.extend_from_slice(&s.tau);
        self.com.extend(s.com);
        self.com_velocity.extend(s.com_velocity);
        self.zmp.extend(s.zmp);
        self.base_position.extend(s.base_position);
        self.base_orientation.extend(s.base_orientation);
        self.foot_wrenches
            .extend(s.foot_wrenches().into_iter().flatten());
        self.foot_contact.extend(s.foot_contact);
    }
}

#[pymethods]
impl PySimRun {
    /// Times, s, (n,).
    #[getter]
    fn t<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        convert::readonly1(py, self.t.clone())
    }
    /// Joint positions, rad, (n, n_joints).
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        convert::readonly2(py, self.q.clone(), self.nj)
    }
    /// Joint velocities, rad/s, (n, n_joints).
    #[getter]
    fn qd<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        convert::readonly2(py, self.qd.clone(), self.nj)
    }
    /// Servo torques, N·m, (n, n_joints).
    #[getter]
    fn tau<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        convert::readonly2(py, self.tau.clone(), self.nj)
    }
    /// CoM, m, (n, 3).
    #[getter]
    fn com<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        convert::readonly2(py, self.com.clone(), 3)
    }
    /// CoM velocity, m/s, (n, 3).
    #[getter]
    fn com_velocity<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        convert::readonly2(py, self.com_velocity.clone(), 3)
    }
    /// ZMP, m, (n, 2).
    #[getter]
    fn zmp<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        convert::readonly2(py, self.zmp.clone(), 2)
    }
    /// Root link position, m, (n, 3).
    #[getter]
    fn base_position<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        convert::readonly2(py, self.base_position.clone(), 3)
    }
    /// Root link orientation (x, y, z, w), (n, 4).
    #[getter]
    fn base_orientation<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        convert::readonly2(py, self.base_orientation.clone(), 4)
    }
    /// Foot wrenches, (n, 2, 6): [fx, fy, fz, tx, ty, tz] per foot.
    #[getter]
    fn foot_wrenches<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let a = convert::readonly2(py, self.foot_wrenches.clone(), 12)?;
        a.call_method1("reshape", (self.n, 2, 6))
    }
    /// Foot contact states, bool (n, 2).
    #[getter]
    fn foot_contact<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let a = ro_bool(py, self.foot_contact.clone())?;
        a.call_method1("reshape", (self.n, 2))
    }
    fn __len__(&self) -> usize {
        self.n
    }
}

/// An sqd simulation log read back from MCAP (see ``sqd.load_log``). Arrays are
/// read-only float64 with one row per logged cycle.
#[pyclass(module = "sqd._sqd", name = "Log", frozen)]
pub struct PyLog {
    d: LogData,
}

#[pymethods]
impl PyLog {
    /// Sample times (simulation time), s, (n,).
    #[getter]
    fn t<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        convert::readonly1(py, self.d.t.clone())
    }
    /// Movable joint names: the columns of q, qd, tau, q_target.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.d.joint_names.clone()
    }
    /// Joint positions, rad, (n, n_joints).
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        convert::readonly2(py, self.d.q.clone(), self.d.joint_names.len())
    }
    /// Joint velocities, rad/s, (n, n_joints).
    #[getter]
    fn qd<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        convert::readonly2(py, self.d.qd.clone(), self.d.joint_names.len())
    }
    /// Servo torques, N·m, (n, n_joints).
    #[getter]
    fn tau<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        convert::readonly2(py, self.d.tau.clone(), self.d.joint_names.len())
    }
    /// Joint targets, rad, (n, n_joints).
    #[getter]
    fn q_target<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        convert::readonly2(py, self.d.q_target.clone(), self.d.joint_names.len())
    }
    /// Root link position, m, (n, 3).
    #[getter]
    fn base_position<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        convert::readonly_rows(py, &self.d.base_position)
    }
    /// Root link orientation (x, y, z, w), (n, 4).
    #[getter]
    fn base_orientation<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        convert::readonly_rows(py, &self.d.base_orientation)
    }
    /// ``/sqd/gait`` scalars: {field: array (n,)} (NaN where unset).
    #[getter]
    fn gait<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (k, v) in &self.d.gait {
            d.set_item(k, convert::readonly1(py, v.clone())?)?;
        }
        Ok(d)
    }
    /// Gait field names in column order.
    #[getter]
    fn gait_fields(&self) -> Vec<String> {
        self.d.gait_fields.clone()
    }
    /// Metadata records: {name: {key: value}} (``"sqd.sim"`` holds every simulator parameter).
    #[getter]
    fn metadata(&self) -> BTreeMap<String, BTreeMap<String, String>> {
        self.d.metadata.clone()
    }
    /// The URDF text from ``/robot_description`` (None if absent).
    #[getter]
    fn robot_description(&self) -> Option<String> {
        self.d.robot_description.clone()
    }
    /// True when the file ended early (e.g. its writer was killed).
    #[getter]
    fn truncated(&self) -> bool {
        self.d.truncated.is_some()
    }
    /// Why reading stopped early (None for a complete file).
    #[getter]
    fn error(&self) -> Option<String> {
        self.d.truncated.clone()
    }
    fn __len__(&self) -> usize {
        self.d.len()
    }
    fn __repr__(&self) -> String {
        format!(
            "Log(n={}, joints={}, t_end={:.3}, truncated={})",
            self.d.len(),
            self.d.joint_names.len(),
            self.d.t.last().copied().unwrap_or(0.0),
            self.d.truncated.is_some()
        )
    }
}

/// Reads an sqd simulation log (MCAP) into arrays.
///
/// A file cut short (its writer killed or crashed) is read up to its last complete
/// chunk: the data is returned with ``log.truncated = True`` and ``log.error`` set,
/// and a ``sqd.LogTruncatedWarning`` is issued. With ``strict=True`` a truncated file
/// raises ``sqd.LogError`` instead, whose ``partial`` attribute holds the recovered ``Log``.
/// A file cut before its first complete chunk holds no sqd data: it raises
/// ``sqd.LogError`` in both modes, without ``partial`` ("not an MCAP file" when
/// the writer died before its first chunk, about 1 s, so the file is empty;
/// "not an sqd simulation log" or a record error otherwise).
///
/// Args:
///     path: the ``.mcap`` file.
///     strict: raise instead of warn on a truncated file.
///
/// Returns:
///     sqd.Log
///
/// Raises:
///     FileNotFoundError: the file does not exist.
///     sqd.LogError: the file is not an sqd log, a message does not decode, or
///         (``strict=True``) the file is truncated.
#[pyfunction]
#[pyo3(signature = (path, *, strict=false))]
fn load_log(py: Python<'_>, path: PathBuf, strict: bool) -> PyResult<Py<PyAny>> {
    if !path.exists() {
        return Err(pyo3::exceptions::PyFileNotFoundError::new_err(
            path.display().to_string(),
        ));
    }
    let d = py.detach(|| read_log(&path)).map_err(log_error)?;
    let reason = d.truncated.clone();
    let log = Bound::new(py, PyLog { d })?.into_any();
    if let Some(reason) = reason {
        let msg = format!(
            "{} is truncated ({reason}); returning the {} samples up to its last complete chunk",
            path.display(),
            log.len()?
        );
        if strict {
            let err = errors::LogError::new_err(msg);
            err.value(py).setattr("partial", &log)?;
            return Err(err);
        }
        PyErr::warn(
            py,
            &py.get_type::<LogTruncatedWarning>(),
            &std::ffi::CString::new(msg)?,
            1,
        )?;
    }
    log.into_py_any(py)
}

/// Adds the simulator classes and `load_log` to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PySimulator>()?;
    m.add_class::<PySensors>()?;
    m.add_class::<PySimRun>()?;
    m.add_class::<PyLog>()?;
    m.add_function(wrap_pyfunction!(load_log, m)?)?;
    m.add(
        "LogTruncatedWarning",
        m.py().get_type::<LogTruncatedWarning>(),
    )?;
    Ok(())
}
