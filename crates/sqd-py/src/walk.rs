//! `sqd.simulate`: the closed-loop walk (sqd-sim `walk.rs`) for Python.

use std::path::PathBuf;

use pyo3::prelude::*;
use pyo3::types::PyDict;
use sqd_core::foot_force_control::FootForceSettings;
use sqd_core::stabilizer::StabilizerSettings;
use sqd_sim::sim::RobotDescription;
use sqd_sim::walk::{walk, WalkError, WalkSettings};

use crate::convert::{self, readonly1, readonly_rows, Int};
use crate::errors;
use crate::progress::{report, ProgressBar};
use crate::robot::{PyPattern, PyRobot};

/// The `KeyboardInterrupt` (or other signal exception) that stopped a run,
/// with the `LogError` of finishing its log as its cause if that failed too.
pub(crate) fn interrupted(
    py: Python<'_>,
    interrupt: PyErr,
    result: Result<(), WalkError>,
) -> PyErr {
    if let Err(WalkError::Log(l)) = result {
        interrupt.set_cause(py, Some(errors::LogError::new_err(l.to_string())));
    }
    interrupt
}

pub(crate) fn walk_error(py: Python<'_>, e: WalkError) -> PyErr {
    match e {
        WalkError::Core(c) => errors::core_error(py, c),
        WalkError::Log(l) => errors::LogError::new_err(l.to_string()),
        WalkError::Sim(s) => crate::sim::sim_error(py, s),
        other => errors::SimulationError::new_err(other.to_string()),
    }
}

/// The stabilizer's settings with the entries of `gains`: names of
/// `StabilizerSettings` fields (`com_height`, `g` and `dt` come from the
/// pattern and the simulator) and of `FootForceSettings` fields prefixed
/// `foot_force_`. An unknown name is an `InvalidInputError` naming it; values
/// are range-checked when the controller is built.
fn stabilizer_settings(
    py: Python<'_>,
    gains: Option<&Bound<'_, PyDict>>,
) -> PyResult<(StabilizerSettings, FootForceSettings)> {
    let mut s = StabilizerSettings::default();
    let mut f = FootForceSettings::default();
    let Some(gains) = gains else {
        return Ok((s, f));
    };
    for (key, value) in gains.iter() {
        let name: String = key.extract()?;
        let v = convert::float(&value, &name)?;
        match name.as_str() {
            "zmp_lag" => s.zmp_lag = v,
            "lipm_pole" => s.lipm_pole = Some(v),
            "dcm_pole" => s.dcm_pole = v,
            "zmp_pole" => s.zmp_pole = v,
            "com_share" => s.com_share = v,
            "com_return_time" => s.com_return_time = v,
            "max_com_offset" => s.max_com_offset = v,
            "ankle_damping_pitch" => s.ankle_damping_pitch = v,
            "ankle_damping_roll" => s.ankle_damping_roll = v,
            "ankle_return_time" => s.ankle_return_time = v,
            "max_ankle_offset" => s.max_ankle_offset = v,
            "contact_force" => s.contact_force = v,
            "zmp_margin" => s.zmp_margin = v,
            "foot_force_damping" => f.damping = v,
            "foot_force_return_time" => f.return_time = v,
            "foot_force_max_offset" => f.max_offset = v,
            "foot_force_min_separation" => f.min_separation = v,
            _ => {
                return Err(errors::invalid_input(
                    py,
                    format!("`stabilizer_gains` has no setting `{name}`"),
                ))
            }
        }
    }
    Ok((s, f))
}

/// Runs the paper's closed-loop walk in simulation: every 2 ms control cycle
/// Algorithm 1 (with K_v, K_zmp), Algorithm 2, the lateral preview control,
/// the stabilizer and the stretched-leg IK merge compute the joint targets,
/// and the rapier simulator applies them.
///
/// Args:
///     robot: the sqd.Robot (the same URDF drives the controller and the simulator).
///     plan: the sqd.SpatialPattern to walk (sqd.plan_walk).
///     log: path of the MCAP log to write, or None.
///     progress: show a tqdm progress bar in percent of the run (``tqdm.auto``: a
///         widget in Jupyter, text on ``sys.stderr`` elsewhere).
///     kv: speed feedback gain K_v of eq 11 (the paper's -0.03).
///     kzmp: ZMP feedback gain K_zmp of eq 12 (the paper's -1.5).
///     terminal_ramp_nodes: terminal speed ramp of Algorithm 1 and 2 (nodes,
///         an int >= 0): over the last n nodes the ZMP weight of eq 8 falls to
///         zero, so the speed error vanishes at the last node (an extension
///         of the paper; 0 is the paper's Algorithm 1 exactly).
///     stabilizer: run the stabilizer (LIPM tracking realised by ankle
///         damping control, sqd_core::stabilizer, and the foot force control
///         of the heel/toe double supports). False is the ablation.
///     foot_force_control: run the stabilizer's foot force difference
///         control in the heel/toe double supports
///         (sqd_core::foot_force_control; only with stabilizer=True: with
///         stabilizer=False it is off, and the summary says so).
///     stabilizer_gains: dict of stabilizer settings to change, by the
///         names of sqd_core::stabilizer::StabilizerSettings (zmp_lag,
///         lipm_pole, dcm_pole, zmp_pole, com_share, com_return_time,
///         max_com_offset, ankle_damping_pitch, ankle_damping_roll,
///         ankle_return_time, max_ankle_offset, contact_force, zmp_margin)
///         and of sqd_core::foot_force_control::FootForceSettings prefixed
///         foot_force_ (foot_force_damping, foot_force_return_time,
///         foot_force_max_offset, foot_force_min_separation); SI units;
///         None keeps the defaults.
///     sole_anchor: compare the measured CoM and ZMP with the pattern
///         relative to the loaded soles, as the robot's own force sensors and
///         kinematics measure them (sqd_core::sole_anchor); False compares
///         them in the world frame.
///     zmp_command_margin: keep the ZMP command of eq 12 and the lateral
///         preview ZMP this far (m) inside the pattern's support polygon;
///         None leaves them unbounded (eq 12 as printed).
///     rolling_edge_angle: a sole the pattern rolls on its heel or toe by
///         more than this (rad, in [0, 1]) bounds those ZMP commands only at
///         that edge (GaitSettings::rolling_edge_angle); None counts every
///         loaded sole whole.
///     swing_pitch_gain: fraction (in [0, 1]) of the measured trunk pitch
///         by which the swing legs are solved in the leaning pelvis frame, so
///         the swing soles follow the pattern in the world frame
///         (GaitSettings::swing_pitch_gain; 1 raises the ZMP ratio and lowers
///         the push margins, measured there); 0 solves them in the upright
///         pelvis frame the pattern assumes.
///     swing_roll_gain: fraction (in [0, 1]) of the measured trunk roll by
///         which the swing soles are turned back to level, their positions
///         unchanged (GaitSettings::swing_roll_gain; 1, the default, keeps
///         a sideways push from landing the swing foot on its edge); 0
///         leaves the pattern's sole orientation in the upright pelvis frame.
///     com_bias_calibration: length (s) of the CoM bias calibration at the
///         start of the walk (sqd_core::com_bias): the CoM offset from the
///         model measured while the robot stands, then removed; None: off.
///     ankle_roll_servo: (kp N·m/rad, kd N·m·s/rad) of the two ankle roll
///         servos, a compliant ankle roll; None gives them the stiff gains
///         of every other joint (kp 3e4, kd 300).
///     settle_time: simulated time after the pattern ends, s.
///     max_time: longest simulated time, s.
///     dt: control cycle T, s.
///     physics_dt: physics step, s (dt must be a multiple of it).
///
/// Returns:
///     dict with "summary" (dict of the walk metrics: fell, distance_m,
///     walk_time_s, pattern_time_s, final_com_speed_mps (1 s after the last
///     node; None if Algorithm 1 never reached it or the run stopped sooner),
///     max_support_knee_deg,
///     zmp_inside_ratio, min_zmp_margin_m (None without a measured ZMP),
///     zmp_cycles, airborne_cycles, controller_fall_time_s (first cycle with
///     the controller's fall flag, or None), nonfinite_target_cycles,
///     max_foot_slip_m, max_sqd_iterations, sim_realtime_factor,
///     max_cycle_us, com_bias_m, ...) and
///     "record" (dict of per-cycle float64 arrays: t (n,), k, h, x (the
///     node's hip position, m), iterations,
///     speed, speed_ref, zmp_sqd, zmp_ref_x, com (n, 3), com_velocity (n, 3),
///     zmp (n, 2), com_ref (n, 3), zmp_preview_y, foot_force (n, 2), knee
///     (n, 2), foot_pitch (n, 2), contact (n, 2: the pattern's contact of
///     each foot at the node, 0 swing, 1 flat, 2 heel, 3 toe), support (n, 4),
///     zmp_margin,
///     base_position (n, 3), com_offset (n, 2), foot_height_offset (n, 2),
///     sole_anchor (n, 2), legs_t (m,),
///     legs (m, 8, 3)).
///
/// Raises:
///     InvalidInputError: bad gains or times, stabilizer_gains with
///         stabilizer=False (they would act on nothing), or a pattern the
///         controller rejects.
///     SimulationError: the pattern does not match the robot, or the simulation diverged.
///     LogError: the log cannot be written.
///     KeyboardInterrupt: Ctrl-C (checked every 250 control cycles; the log
///         is finished up to there).
///     ImportError: ``progress=True`` without tqdm (a dependency of sqd).
#[pyfunction]
#[pyo3(signature = (robot, plan, *, log=None, progress=true, kv=-0.03, kzmp=-1.5, terminal_ramp_nodes=Int::new(100),
                    stabilizer=true, foot_force_control=true, stabilizer_gains=None, sole_anchor=true, zmp_command_margin=Some(0.02),
                    rolling_edge_angle=Some(0.01), swing_pitch_gain=0.0, swing_roll_gain=1.0, com_bias_calibration=Some(0.4), ankle_roll_servo=Some((6000.0, 60.0)), settle_time=1.5, max_time=30.0, dt=0.002, physics_dt=0.001),
       text_signature = "(robot, plan, *, log=None, progress=True, kv=-0.03, kzmp=-1.5, terminal_ramp_nodes=100, stabilizer=True, foot_force_control=True, stabilizer_gains=None, sole_anchor=True, zmp_command_margin=0.02, rolling_edge_angle=0.01, swing_pitch_gain=0.0, swing_roll_gain=1.0, com_bias_calibration=0.4, ankle_roll_servo=(6000.0, 60.0), settle_time=1.5, max_time=30.0, dt=0.002, physics_dt=0.001)")]
#[allow(clippy::too_many_arguments)]
pub fn simulate<'py>(
    py: Python<'py>,
    robot: PyRef<'py, PyRobot>,
    plan: PyRef<'py, PyPattern>,
    log: Option<PathBuf>,
    progress: bool,
    kv: f64,
    kzmp: f64,
    terminal_ramp_nodes: Int,
    stabilizer: bool,
    foot_force_control: bool,
    stabilizer_gains: Option<Bound<'py, PyDict>>,
    sole_anchor: bool,
    zmp_command_margin: Option<f64>,
    rolling_edge_angle: Option<f64>,
    swing_pitch_gain: f64,
    swing_roll_gain: f64,
    com_bias_calibration: Option<f64>,
    ankle_roll_servo: Option<(f64, f64)>,
    settle_time: f64,
    max_time: f64,
    dt: f64,
    physics_dt: f64,
) -> PyResult<Bound<'py, PyDict>> {
    for (name, v) in [("settle_time", settle_time), ("max_time", max_time)] {
        if !(0.0..=3600.0).contains(&v) {
            return Err(errors::invalid_input(
                py,
                format!("`{name}` = {v} is outside [0, 3600]"),
            ));
        }
    }
    let terminal_ramp_nodes =
        terminal_ramp_nodes.count(py, "terminal_ramp_nodes", 0, usize::MAX)?;
    let model = robot.model.clone();
    let pattern = plan.inner.clone();
    let description = RobotDescription::from_model(&model);
    if !stabilizer && stabilizer_gains.as_ref().is_some_and(|d| !d.is_empty()) {
        return Err(errors::invalid_input(
            py,
            "`stabilizer_gains` has no effect with stabilizer=False: pass one or the other"
                .to_string(),
        ));
    }
    // The foot force control is part of the stabilizer: off with it.
    let foot_force_control = foot_force_control && stabilizer;
    let (stabilizer_settings, foot_force) = stabilizer_settings(py, stabilizer_gains.as_ref())?;
    let mut settings = WalkSettings {
        kv,
        kzmp,
        terminal_ramp_nodes,
        stabilizer,
        stabilizer_settings,
        foot_force_control: foot_force_control.then_some(foot_force),
        sole_anchor,
        zmp_command_margin,
        rolling_edge_angle,
        swing_pitch_gain,
        swing_roll_gain,
        com_bias_calibration,
        ankle_roll_servo,
        settle_time,
        max_time,
        log,
        ..WalkSettings::default()
    };
    settings.sim.dt = dt;
    settings.sim.physics_dt = physics_dt;
    let (result, interrupt, bar) = py.detach(|| {
        // Made at the first report, so a walk that fails to set up shows none.
        let mut bar: Option<ProgressBar> = None;
        let mut shown = 0usize;
        let mut interrupt = None;
        let result = walk(&model, description, &pattern, &settings, |f| {
            // Every 250 control cycles: Ctrl-C, and the bar.
            let pct = (f * 100.0).round().clamp(0.0, 100.0) as usize;
            let steps = pct.saturating_sub(shown);
            shown = shown.max(pct);
            report(&mut interrupt, |py| {
                if bar.is_none() {
                    bar = Some(ProgressBar::new(py, progress, 100, "%", "sqd walk")?);
                }
                bar.as_ref().map_or(Ok(()), |b| b.advance(py, steps))
            })
        });
        (result, interrupt, bar)
    });
    if let Some(e) = interrupt {
        return Err(interrupted(py, e, result.map(|_| ())));
    }
    let result = result.map_err(|e| walk_error(py, e))?;
    if let Some(bar) = bar {
        bar.finish(py)?;
    }
    let s = &result.summary;
    let summary = PyDict::new(py);
    summary.set_item("fell", s.fell)?;
    summary.set_item("fall_time_s", s.fall_time_s)?;
    summary.set_item("distance_m", s.distance_m)?;
    summary.set_item("walk_time_s", s.walk_time_s)?;
    summary.set_item("pattern_time_s", s.pattern_time_s)?;
    summary.set_item("finished", s.finished)?;
    summary.set_item("final_com_speed_mps", s.final_com_speed_mps)?;
    summary.set_item("max_support_knee_deg", s.max_support_knee_deg)?;
    summary.set_item("zmp_inside_ratio", s.zmp_inside_ratio)?;
    // No cycle with a ZMP (a run stopped at once): no margin, and no
    // Infinity in summary.json.
    summary.set_item(
        "min_zmp_margin_m",
        s.min_zmp_margin_m.is_finite().then_some(s.min_zmp_margin_m),
    )?;
    summary.set_item("zmp_cycles", s.zmp_cycles)?;
    summary.set_item("airborne_cycles", s.airborne_cycles)?;
    summary.set_item("max_foot_slip_m", s.max_foot_slip_m)?;
    summary.set_item("touchdown_pitch_rad", s.touchdown_pitch_rad.clone())?;
    summary.set_item("liftoff_pitch_rad", s.liftoff_pitch_rad.clone())?;
    summary.set_item("max_sqd_iterations", s.max_sqd_iterations)?;
    summary.set_item("sim_realtime_factor", s.sim_realtime_factor)?;
    summary.set_item("max_cycle_us", s.max_cycle_us)?;
    summary.set_item("median_cycle_us", s.median_cycle_us)?;
    summary.set_item("final_speed_error_mps", s.final_speed_error_mps)?;
    summary.set_item("degraded_cycles", s.degraded_cycles)?;
    summary.set_item("controller_fall_time_s", s.controller_fall_time_s)?;
    summary.set_item("nonfinite_target_cycles", s.nonfinite_target_cycles)?;
    summary.set_item("sim_time_s", s.sim_time_s)?;
    summary.set_item("kv", kv)?;
    summary.set_item("kzmp", kzmp)?;
    summary.set_item("terminal_ramp_nodes", terminal_ramp_nodes)?;
    summary.set_item("stabilizer", stabilizer)?;
    summary.set_item("foot_force_control", foot_force_control)?;
    summary.set_item("sole_anchor", sole_anchor)?;
    summary.set_item("zmp_command_margin", zmp_command_margin)?;
    summary.set_item("rolling_edge_angle", rolling_edge_angle)?;
    summary.set_item("swing_pitch_gain", swing_pitch_gain)?;
    summary.set_item("swing_roll_gain", swing_roll_gain)?;
    summary.set_item("com_bias_calibration", com_bias_calibration)?;
    summary.set_item("com_bias_m", s.com_bias_m)?;
    summary.set_item("ankle_roll_servo", ankle_roll_servo)?;

    let r = &result.record;
    let rec = PyDict::new(py);
    let f = |v: &[usize]| v.iter().map(|&x| x as f64).collect::<Vec<f64>>();
    rec.set_item("t", readonly1(py, r.t.clone())?)?;
    rec.set_item("k", readonly1(py, f(&r.k))?)?;
    rec.set_item("h", readonly1(py, r.h.clone())?)?;
    rec.set_item("iterations", readonly1(py, f(&r.iterations))?)?;
    rec.set_item("x", readonly1(py, r.x.clone())?)?;
    rec.set_item("speed", readonly1(py, r.speed.clone())?)?;
    rec.set_item("speed_ref", readonly1(py, r.speed_ref.clone())?)?;
    rec.set_item("zmp_sqd", readonly1(py, r.zmp_sqd.clone())?)?;
    rec.set_item("zmp_ref_x", readonly1(py, r.zmp_ref_x.clone())?)?;
    rec.set_item("com", readonly_rows(py, &r.com)?)?;
    rec.set_item("com_velocity", readonly_rows(py, &r.com_velocity)?)?;
    rec.set_item("zmp", readonly_rows(py, &r.zmp)?)?;
    rec.set_item("com_ref", readonly_rows(py, &r.com_ref)?)?;
    rec.set_item("zmp_preview_y", readonly1(py, r.zmp_preview_y.clone())?)?;
    rec.set_item("foot_force", readonly_rows(py, &r.foot_force)?)?;
    rec.set_item("knee", readonly_rows(py, &r.knee)?)?;
    rec.set_item("foot_pitch", readonly_rows(py, &r.foot_pitch)?)?;
    let contact: Vec<[f64; 2]> = r
        .contact
        .iter()
        .map(|c| [f64::from(c[0]), f64::from(c[1])])
        .collect();
    rec.set_item("contact", readonly_rows(py, &contact)?)?;
    rec.set_item("support", readonly_rows(py, &r.support)?)?;
    rec.set_item("zmp_margin", readonly1(py, r.zmp_margin.clone())?)?;
    rec.set_item("base_position", readonly_rows(py, &r.base_position)?)?;
    rec.set_item("com_offset", readonly_rows(py, &r.com_offset)?)?;
    rec.set_item(
        "foot_height_offset",
        readonly_rows(py, &r.foot_height_offset)?,
    )?;
    rec.set_item("sole_anchor", readonly_rows(py, &r.sole_anchor)?)?;
    let legs_t: Vec<f64> = r.legs.iter().map(|(t, _)| *t).collect();
    let legs: Vec<[f64; 3]> = r.legs.iter().flat_map(|(_, p)| p.iter().copied()).collect();
    rec.set_item("legs_t", readonly1(py, legs_t)?)?;
    let legs_arr = readonly_rows(py, &legs)?.call_method1("reshape", ((r.legs.len(), 8, 3),))?;
    convert::set_readonly(&legs_arr)?;
    rec.set_item("legs", legs_arr)?;

    let out = PyDict::new(py);
    out.set_item("summary", summary)?;
    out.set_item("record", rec)?;
    Ok(out)
}

/// Adds `simulate` to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    Ok(())
}
