//! `sqd.robustness` and `sqd.push_walks`: the robustness experiments of the
//! walk (sqd-sim `robustness/`) for Python.

use pyo3::prelude::*;
use pyo3::types::PyDict;
use sqd_sim::robustness::{
    robustness, Direction, Experiment, Phase, Push, RobustnessOptions, Trial, MAX_PUSH_DV,
};
use sqd_sim::sim::RobotDescription;
use sqd_sim::walk::{WalkError, WalkSettings};

use crate::errors;
use crate::progress::report_line;
use crate::robot::{PyPattern, PyRobot};
use crate::walk::walk_error;

/// Parses a JSON text into a Python object.
fn from_json<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (text,))
}

/// Runs every robustness experiment of the walk of `plan` on `robot` with
/// the walk's default settings (those of sqd.simulate): pushes on the base
/// (forward, backward, left, right, in single and double support; bisection
/// on the whole-body velocity change Δv = impulse / mass, grid 0.01 m/s,
/// bracket [0, 0.6] m/s), model errors of the simulated robot (mass ±10 %,
/// CoM x and y ±2 cm, link inertia ±20 %, each then bisected to its largest
/// survived value), sensor noise and delay (ZMP 5 mm, speed 0.01 m/s,
/// 4 ms), and a 1.0 m/s sideways push that must make it fall. About 110
/// walks (108 on the default walk: 86 s of CPU on a 2.1 GHz Xeon).
///
/// Args:
///     robot: the sqd.Robot (model of the controller and, with the model
///         errors applied, the simulated robot).
///     plan: the sqd.SpatialPattern to walk (sqd.plan_walk).
///     progress: print one line per finished search on sys.stderr.
///
/// Returns:
///     dict with "report" (the measurements as a JSON-compatible dict: SI
///     units; keys nominal, instants, pushes, model_errors, sensor_errors,
///     fall_push, walks) and "markdown" (str: the tables).
///
/// Raises:
///     InvalidInputError: a pattern the controller rejects.
///     SimulationError: the pattern does not match the robot, has no single
///         support followed by a double support, or a simulation diverged.
///     KeyboardInterrupt: Ctrl-C (checked after every search, a few walks).
#[pyfunction]
#[pyo3(name = "robustness", signature = (robot, plan, *, progress=true))]
pub fn robustness_report<'py>(
    py: Python<'py>,
    robot: PyRef<'py, PyRobot>,
    plan: PyRef<'py, PyPattern>,
    progress: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let model = robot.model.clone();
    let pattern = plan.inner.clone();
    let (result, interrupt) = py.detach(move || {
        let mut interrupt = None;
        let result = robustness(
            &model,
            RobotDescription::from_model(&model),
            &pattern,
            &WalkSettings::default(),
            &RobustnessOptions::default(),
            // After every search (a few walks): Ctrl-C, and the line on sys.stderr.
            |line| {
                let text = progress.then(|| format!("sqd robustness: {line}\n"));
                report_line(&mut interrupt, text.as_deref())
            },
        )
        .map(|r| (r.to_json().to_string(), r.markdown()));
        (result, interrupt)
    });
    if let Some(e) = interrupt {
        return Err(e);
    }
    let (json, markdown) = result.map_err(|e| walk_error(py, e))?;
    let out = PyDict::new(py);
    out.set_item("report", from_json(py, &json)?)?;
    out.set_item("markdown", markdown)?;
    Ok(out)
}

/// Walks `plan` once unpushed (to find the push instants), then once per
/// push, with the walk's default settings.
///
/// Args:
///     robot: the sqd.Robot.
///     plan: the sqd.SpatialPattern to walk.
///     pushes: list of (direction, phase, dv): direction "forward",
///         "backward", "left" or "right"; phase "single_support" (middle of
///         the pattern's middle single support) or "double_support" (the
///         double support after it); dv the whole-body velocity change
///         impulse / mass, m/s, in [0, 10].
///     progress: print a line per walk on sys.stderr.
///
/// Returns:
///     list of dicts, one per push: survived (no fall and Algorithm 1
///     finished), fell, fall_time_s, controller_fall_time_s (first cycle with
///     the controller's fall flag), nonfinite_target_cycles, finished,
///     distance_m, walk_time_s, push_time_s, fall_node (Algorithm 1's node at
///     the fall), impulse_ns ([x, y, z], N·s).
///
/// Raises:
///     InvalidInputError: an unknown direction or phase, a dv outside
///         [0, 10] m/s or not finite (checked before any walk).
///     KeyboardInterrupt: Ctrl-C (checked between walks).
///     SimulationError: as sqd.robustness.
#[pyfunction]
#[pyo3(signature = (robot, plan, *, pushes, progress=true))]
pub fn push_walks<'py>(
    py: Python<'py>,
    robot: PyRef<'py, PyRobot>,
    plan: PyRef<'py, PyPattern>,
    pushes: Vec<(String, String, f64)>,
    progress: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let mut parsed = Vec::with_capacity(pushes.len());
    for (d, p, dv) in &pushes {
        let direction = Direction::ALL
            .into_iter()
            .find(|x| x.name() == d)
            .ok_or_else(|| {
                errors::invalid_input(
                    py,
                    format!("`direction` = {d:?} is not forward, backward, left or right"),
                )
            })?;
        let phase = match p.as_str() {
            "single_support" => Phase::SingleSupport,
            "double_support" => Phase::DoubleSupport,
            _ => {
                return Err(errors::invalid_input(
                    py,
                    format!("`phase` = {p:?} is not single_support or double_support"),
                ))
            }
        };
        if !(0.0..=MAX_PUSH_DV).contains(dv) {
            return Err(errors::invalid_input(
                py,
                format!("`dv` = {dv:e} m/s is outside [0, {MAX_PUSH_DV}] (or not finite)"),
            ));
        }
        parsed.push(Push {
            direction,
            phase,
            dv: *dv,
        });
    }
    let model = robot.model.clone();
    let pattern = plan.inner.clone();
    let (result, interrupt) = py.detach(move || {
        let mut interrupt = None;
        let result = (|| {
            let ex = Experiment::new(
                &model,
                RobotDescription::from_model(&model),
                &pattern,
                &WalkSettings::default(),
            )?;
            let mut out = Vec::with_capacity(parsed.len());
            for (i, p) in parsed.iter().enumerate() {
                // Between walks: Ctrl-C.
                if report_line(&mut interrupt, None).is_break() {
                    return Err(WalkError::Interrupted);
                }
                let outcome = ex.run(&Trial {
                    push: Some(*p),
                    ..Trial::default()
                })?;
                let line = progress.then(|| {
                    format!(
                        "sqd push_walks: {}/{}: {} in {}, dv {} m/s: survived {}\n",
                        i + 1,
                        parsed.len(),
                        p.direction.name(),
                        p.phase.name(),
                        p.dv,
                        outcome.survived
                    )
                });
                if report_line(&mut interrupt, line.as_deref()).is_break() {
                    return Err(WalkError::Interrupted);
                }
                out.push(outcome.to_json());
            }
            Ok(serde_json::Value::Array(out).to_string())
        })();
        (result, interrupt)
    });
    if let Some(e) = interrupt {
        return Err(e);
    }
    let json = result.map_err(|e| walk_error(py, e))?;
    from_json(py, &json)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(robustness_report, m)?)?;
    m.add_function(wrap_pyfunction!(push_walks, m)?)?;
    Ok(())
}
