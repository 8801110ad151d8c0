//! How robust the closed-loop walk of [`crate::walk`] is (issue 7): pushes on
//! the base, errors of the controller's model, sensor noise and delay, and a
//! push that must make the robot fall.
//!
//! Every experiment is a [`walk`] of the same pattern with the caller's
//! [`WalkSettings`] (the walk's defaults in `sqd robustness`) and one change:
//!
//! - **push**: an impulse `J = Δv · M` (N·s; `M` the simulated robot's total
//!   mass, so `Δv` is the whole-body velocity change) on the root link, forward
//!   (+x), backward, left (+y) or right, delivered in one physics step at a
//!   [`PushInstant`] of the unpushed walk: in single support the cycle at
//!   which Algorithm 1 reaches the middle node of the pattern's middle
//!   single-support phase; in double support, among the cycles in which
//!   Algorithm 1 is in the pattern's double-support phase that follows it,
//!   the one with both feet most loaded (largest smaller vertical force).
//!   The runs are deterministic, so a pushed run is the unpushed one up to
//!   that cycle;
//! - **model error** ([`ModelError`]): the simulated robot differs from the
//!   robot model the pattern and the controller use (all link masses and
//!   inertias scaled; the whole-body CoM moved horizontally by moving the root
//!   link's CoM; all link inertias scaled);
//! - **sensor error** ([`SensorError`]): Gaussian noise on the ZMP and the CoM
//!   velocity the controller reads ([`InputNoise`]) and a sensor delay
//!   ([`crate::sim::SensorNoise::delay_cycles`]).
//!
//! A run **survives** ([`survived`]) when the walk's own fall criterion never
//! fires (base height within 10 cm of the pattern's, trunk tilt below 10°,
//! checked every cycle until the end of the settle time) and Algorithm 1
//! reaches the last node within `max_time`. The walked distance is reported,
//! not required (a push may shorten or lengthen the steps' landing).
//!
//! Largest survived values are found by [`bisect`] on a grid of the stated
//! resolution, assuming survival is monotone in the magnitude (not checked:
//! a value below the reported one could still fail).

use std::fmt::Write as _;

use serde_json::{json, Value};
use sqd_core::walking_pattern::Contact;

use crate::robot_model::RobotModel;
use crate::sim::{Disturbance, RobotDescription};
use crate::spatial_pattern::SpatialPattern;
use crate::urdf_rs::Inertia;
use crate::walk::{pattern_nodes, walk, InputNoise, WalkError, WalkSettings, WalkSummary};

/// Horizontal direction of a push (world frame, x forward, y left).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    /// +x.
    Forward,
    /// −x.
    Backward,
    /// +y.
    Left,
    /// −y.
    Right,
}

impl Direction {
    /// The four directions.
    pub const ALL: [Direction; 4] = [
        Direction::Forward,
        Direction::Backward,
        Direction::Left,
        Direction::Right,
    ];

    /// Unit vector `[x, y]`.
    pub fn unit(self) -> [f64; 2] {
        match self {
            Direction::Forward => [1.0, 0.0],
            Direction::Backward => [-1.0, 0.0],
            Direction::Left => [0.0, 1.0],
            Direction::Right => [0.0, -1.0],
        }
    }

    /// Lower-case name (`"forward"`, ...).
    pub fn name(self) -> &'static str {
        match self {
            Direction::Forward => "forward",
            Direction::Backward => "backward",
            Direction::Left => "left",
            Direction::Right => "right",
        }
    }
}

/// Phase of the gait in which a push is applied.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    /// One foot loaded, the other swinging.
    SingleSupport,
    /// Both feet loaded.
    DoubleSupport,
}

impl Phase {
    /// Both phases.
    pub const ALL: [Phase; 2] = [Phase::SingleSupport, Phase::DoubleSupport];

    /// Name (`"single support"`, `"double support"`).
    pub fn name(self) -> &'static str {
        match self {
            Phase::SingleSupport => "single support",
            Phase::DoubleSupport => "double support",
        }
    }
}

/// An impulse on the root link.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Push {
    /// Direction.
    pub direction: Direction,
    /// Phase (the instant is the experiment's [`PushInstant`] of this phase).
    pub phase: Phase,
    /// Whole-body velocity change `Δv = J / M` (m/s), `>= 0`.
    pub dv: f64,
}

/// Which property of the simulated robot differs from the model.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModelErrorKind {
    /// Every link's mass and inertia scaled by `1 + value` (the robot is
    /// heavier or lighter than modelled; the mass distribution is kept).
    Mass,
    /// The whole-body CoM moved by `value` (m) along the root link's x
    /// (forward): the root link's CoM moved by `value · M / m_root`.
    ComX,
    /// As [`Self::ComX`] along the root link's y (left).
    ComY,
    /// Every link's inertia tensor scaled by `1 + value` (masses kept).
    Inertia,
}

impl ModelErrorKind {
    /// The four kinds.
    pub const ALL: [ModelErrorKind; 4] = [
        ModelErrorKind::Mass,
        ModelErrorKind::ComX,
        ModelErrorKind::ComY,
        ModelErrorKind::Inertia,
    ];

    /// Name (`"mass"`, `"com_x"`, `"com_y"`, `"inertia"`).
    pub fn name(self) -> &'static str {
        match self {
            ModelErrorKind::Mass => "mass",
            ModelErrorKind::ComX => "com_x",
            ModelErrorKind::ComY => "com_y",
            ModelErrorKind::Inertia => "inertia",
        }
    }

    /// Unit of the value (`"relative"` or `"m"`).
    pub fn unit(self) -> &'static str {
        match self {
            ModelErrorKind::Mass | ModelErrorKind::Inertia => "relative",
            ModelErrorKind::ComX | ModelErrorKind::ComY => "m",
        }
    }
}

/// The simulated robot's deviation from the robot model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelError {
    /// What differs.
    pub kind: ModelErrorKind,
    /// By how much (relative for mass and inertia, `> −1`; m for the CoM).
    pub value: f64,
}

impl ModelError {
    /// The simulated robot: `description` with this error applied. `root` is
    /// the root link's name, `mass` the description's total mass (kg).
    ///
    /// # Errors
    /// [`WalkError::Core`] (`OutOfRange`) for a non-finite value or a scale
    /// `1 + value <= 0`; [`WalkError::Mismatch`] if `root` is not a link or
    /// has no mass.
    pub fn apply(
        &self,
        description: &RobotDescription,
        root: &str,
    ) -> Result<RobotDescription, WalkError> {
        let v = self.value;
        let relative = matches!(self.kind, ModelErrorKind::Mass | ModelErrorKind::Inertia);
        let min = if relative { -1.0 } else { f64::NEG_INFINITY };
        if !v.is_finite() || v <= min {
            return Err(WalkError::Core(sqd_core::Error::OutOfRange {
                name: "model_error",
                value: v,
                min,
                max: f64::INFINITY,
                strict: true,
            }));
        }
        let mut d = description.clone();
        let total = description.mass();
        let scale_inertia = |i: &mut Inertia, s: f64| {
            i.ixx *= s;
            i.ixy *= s;
            i.ixz *= s;
            i.iyy *= s;
            i.iyz *= s;
            i.izz *= s;
        };
        match self.kind {
            ModelErrorKind::Mass => {
                for l in &mut d.urdf.links {
                    l.inertial.mass.value *= 1.0 + v;
                    scale_inertia(&mut l.inertial.inertia, 1.0 + v);
                }
            }
            ModelErrorKind::Inertia => {
                for l in &mut d.urdf.links {
                    scale_inertia(&mut l.inertial.inertia, 1.0 + v);
                }
            }
            ModelErrorKind::ComX | ModelErrorKind::ComY => {
                let axis = usize::from(self.kind == ModelErrorKind::ComY);
                let link = d
                    .urdf
                    .links
                    .iter_mut()
                    .find(|l| l.name == root)
                    .ok_or_else(|| WalkError::Mismatch(format!("no root link {root}")))?;
                let m = link.inertial.mass.value;
                if !(m.is_finite() && m > 0.0) {
                    return Err(WalkError::Mismatch(format!("root link {root} has no mass")));
                }
                link.inertial.origin.xyz.0[axis] += v * total / m;
            }
        }
        Ok(d)
    }
}

/// Errors of the sensors the controller reads.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorError {
    /// ZMP noise, standard deviation (m), x and y.
    pub zmp_std: f64,
    /// CoM velocity noise, standard deviation (m/s), x and y.
    pub speed_std: f64,
    /// Sensor delay (s), rounded to whole control cycles.
    pub delay: f64,
    /// Noise seed.
    pub seed: u64,
}

/// One robustness run: the walk with at most one push, model error and sensor error.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Trial {
    /// A push.
    pub push: Option<Push>,
    /// A model error.
    pub model_error: Option<ModelError>,
    /// A sensor error.
    pub sensors: Option<SensorError>,
}

/// The survival rule of the module docs: no fall and Algorithm 1 finished.
pub fn survived(summary: &WalkSummary) -> bool {
    !summary.fell && summary.finished
}

/// What a [`Trial`] did.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// [`survived`].
    pub survived: bool,
    /// Time of the push (s), if any.
    pub push_time_s: Option<f64>,
    /// Impulse of the push (N·s, world `[x, y, z]`), if any.
    pub impulse: Option<[f64; 3]>,
    /// Algorithm 1's node when the robot fell, if it fell.
    pub fall_node: Option<usize>,
    /// The walk's metrics.
    pub summary: WalkSummary,
}

/// When a push of a phase is applied (measured on the unpushed walk).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PushInstant {
    /// The phase.
    pub phase: Phase,
    /// Algorithm 1's node at the push.
    pub node: usize,
    /// First node of the pattern's phase.
    pub first_node: usize,
    /// Last node of the pattern's phase.
    pub last_node: usize,
    /// Index (1-based) of the phase among the pattern's phases of its kind.
    pub occurrence: usize,
    /// Number of phases of its kind in the pattern.
    pub of: usize,
    /// Simulation time of the push (s): the start of a control cycle of the
    /// unpushed walk: in single support the first in which Algorithm 1 is at
    /// or past the phase's middle node, in double support the one of the
    /// phase with the largest smaller foot force.
    pub time_s: f64,
    /// Measured vertical foot forces left, right at that cycle of the
    /// unpushed walk (N).
    pub foot_force: [f64; 2],
}

/// Phases of the pattern: `(phase, first node, last node)`, in order.
fn phases(
    model: &RobotModel,
    pattern: &SpatialPattern,
) -> Result<Vec<(Phase, usize, usize)>, WalkError> {
    let nodes = pattern_nodes(model, pattern)?;
    let mut out: Vec<(Phase, usize, usize)> = Vec::new();
    for (k, n) in nodes.iter().enumerate() {
        let swing = n
            .feet
            .iter()
            .filter(|f| f.contact == Contact::Swing)
            .count();
        let phase = match swing {
            0 => Phase::DoubleSupport,
            1 => Phase::SingleSupport,
            _ => continue,
        };
        match out.last_mut() {
            Some((p, _, last)) if *p == phase && *last + 1 == k => *last = k,
            _ => out.push((phase, k, k)),
        }
    }
    Ok(out)
}

/// The walk of one pattern on one robot, with its unpushed run and push instants.
#[derive(Debug)]
pub struct Experiment<'a> {
    model: &'a RobotModel,
    description: RobotDescription,
    pattern: &'a SpatialPattern,
    settings: WalkSettings,
    mass: f64,
    instants: [PushInstant; 2],
    phases: Vec<(Phase, usize, usize)>,
    nominal: WalkSummary,
}

impl<'a> Experiment<'a> {
    /// Runs the unpushed walk and finds the push instants (module docs).
    /// `settings.log` is ignored (no run writes a log).
    ///
    /// # Errors
    /// The errors of [`walk`]; [`WalkError::Mismatch`] if the pattern has no
    /// single-support phase followed by a double-support phase, or the
    /// unpushed walk never reaches it.
    pub fn new(
        model: &'a RobotModel,
        description: RobotDescription,
        pattern: &'a SpatialPattern,
        settings: &WalkSettings,
    ) -> Result<Self, WalkError> {
        let settings = WalkSettings {
            log: None,
            ..settings.clone()
        };
        let ph = phases(model, pattern)?;
        let single: Vec<usize> = (0..ph.len())
            .filter(|&i| ph[i].0 == Phase::SingleSupport)
            .collect();
        let double: Vec<usize> = (0..ph.len())
            .filter(|&i| ph[i].0 == Phase::DoubleSupport)
            .collect();
        let missing = || {
            WalkError::Mismatch(
                "the pattern has no single support followed by a double support".into(),
            )
        };
        let ss = *single.get(single.len() / 2).ok_or_else(missing)?;
        let ds = *double.iter().find(|&&i| i > ss).ok_or_else(missing)?;
        let run = walk(model, description.clone(), pattern, &settings, |_| {})?;
        let rec = &run.record;
        let dt = settings.sim.dt;
        let instant = |i: usize, list: &[usize]| -> Result<PushInstant, WalkError> {
            let (phase, a, b) = ph[i];
            let never =
                || WalkError::Mismatch(format!("the unpushed walk never reached nodes {a}..={b}"));
            let cycle = match phase {
                Phase::SingleSupport => rec.k.iter().position(|&k| k >= (a + b) / 2),
                // The pattern's double support lasts a few cycles of the
                // closed loop, with the heel impact in them: take the most
                // evenly loaded one.
                Phase::DoubleSupport => (0..rec.k.len())
                    .filter(|&c| (a..=b).contains(&rec.k[c]))
                    .max_by(|&c, &d| {
                        let m = |c: usize| rec.foot_force[c][0].min(rec.foot_force[c][1]);
                        m(c).total_cmp(&m(d))
                    }),
            }
            .ok_or_else(never)?;
            Ok(PushInstant {
                phase,
                node: rec.k[cycle],
                first_node: a,
                last_node: b,
                occurrence: list.iter().position(|&j| j == i).map_or(0, |p| p + 1),
                of: list.len(),
                time_s: cycle as f64 * dt,
                foot_force: rec.foot_force[cycle],
            })
        };
        let instants = [instant(ss, &single)?, instant(ds, &double)?];
        Ok(Self {
            model,
            mass: description.mass(),
            description,
            pattern,
            settings,
            instants,
            phases: ph,
            nominal: run.summary,
        })
    }

    /// The push instant of `phase`.
    pub fn instant(&self, phase: Phase) -> &PushInstant {
        match phase {
            Phase::SingleSupport => &self.instants[0],
            Phase::DoubleSupport => &self.instants[1],
        }
    }

    /// The pattern's support phases `(phase, first node, last node)`, in order.
    pub fn phases(&self) -> &[(Phase, usize, usize)] {
        &self.phases
    }

    /// The unpushed walk's metrics.
    pub fn nominal(&self) -> &WalkSummary {
        &self.nominal
    }

    /// Total mass of the simulated robot without model error (kg).
    pub fn mass(&self) -> f64 {
        self.mass
    }

    /// The walk settings every trial starts from.
    pub fn settings(&self) -> &WalkSettings {
        &self.settings
    }

    /// Runs `trial`.
    ///
    /// # Errors
    /// The errors of [`walk`] and [`ModelError::apply`]; `OutOfRange` for a
    /// negative or non-finite push, a negative or non-finite noise or delay.
    pub fn run(&self, trial: &Trial) -> Result<Outcome, WalkError> {
        let mut settings = self.settings.clone();
        let mut push_time = None;
        let mut impulse = None;
        if let Some(p) = trial.push {
            check_nonnegative("dv", p.dv)?;
            let t = self.instant(p.phase).time_s;
            let u = p.direction.unit();
            let j = [u[0] * p.dv * self.mass, u[1] * p.dv * self.mass, 0.0];
            settings.sim.disturbances.push(Disturbance::Impulse {
                time: t,
                impulse: j,
            });
            push_time = Some(t);
            impulse = Some(j);
        }
        if let Some(s) = trial.sensors {
            check_nonnegative("zmp_std", s.zmp_std)?;
            check_nonnegative("speed_std", s.speed_std)?;
            check_nonnegative("delay", s.delay)?;
            settings.input_noise = InputNoise {
                zmp_std: s.zmp_std,
                speed_std: s.speed_std,
                seed: s.seed,
            };
            settings.sim.noise.delay_cycles = (s.delay / settings.sim.dt).round() as usize;
        }
        let description = match trial.model_error {
            Some(e) => e.apply(&self.description, self.model.root_link())?,
            None => self.description.clone(),
        };
        let run = walk(self.model, description, self.pattern, &settings, |_| {})?;
        let rec = &run.record;
        let fall_node = run
            .summary
            .fall_time_s
            .and_then(|tf| rec.t.iter().position(|&t| t >= tf))
            .map(|i| rec.k[i]);
        Ok(Outcome {
            survived: survived(&run.summary),
            push_time_s: push_time,
            impulse,
            fall_node,
            summary: run.summary,
        })
    }
}

fn check_nonnegative(name: &'static str, v: f64) -> Result<(), WalkError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(WalkError::Core(sqd_core::Error::OutOfRange {
            name,
            value: v,
            min: 0.0,
            max: f64::INFINITY,
            strict: false,
        }))
    }
}

/// Result of a [`bisect`] search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Margin {
    /// The value tested first (the issue's target).
    pub target: f64,
    /// Whether the run at `target` survived.
    pub target_survived: bool,
    /// Largest value found to survive (0 when only the untested zero is
    /// left: zero is the unperturbed run, assumed to survive).
    pub largest_survived: f64,
    /// Smallest value found to fail (`None`: `upper` survived).
    pub smallest_failed: Option<f64>,
    /// The search's upper bracket.
    pub upper: f64,
    /// The grid step.
    pub resolution: f64,
    /// Runs made.
    pub runs: usize,
}

/// Largest magnitude in `[0, upper]` on the grid `resolution · i` for which
/// `survives` holds, assuming survival is monotone (holds below some
/// threshold, fails above) and that 0 survives. Tests `target` first, then
/// `upper` if `target` survived, then bisects the bracket: at most
/// `2 + ⌈log2(upper / resolution)⌉` calls.
///
/// # Errors
/// `OutOfRange` if `resolution <= 0`, `upper < resolution` or `target` is
/// outside `[0, upper]` (or any is non-finite); the errors of `survives`.
pub fn bisect<E: From<sqd_core::Error>>(
    target: f64,
    upper: f64,
    resolution: f64,
    mut survives: impl FnMut(f64) -> Result<bool, E>,
) -> Result<Margin, E> {
    let range = |name, value: f64, min: f64, max: f64| {
        if value.is_finite() && (min..=max).contains(&value) {
            Ok(())
        } else {
            Err(sqd_core::Error::OutOfRange {
                name,
                value,
                min,
                max,
                strict: false,
            })
        }
    };
    if !(resolution.is_finite() && resolution > 0.0) {
        return Err(sqd_core::Error::OutOfRange {
            name: "resolution",
            value: resolution,
            min: 0.0,
            max: f64::INFINITY,
            strict: true,
        }
        .into());
    }
    range("upper", upper, resolution, f64::MAX)?;
    range("target", target, 0.0, upper)?;
    let n_upper = (upper / resolution).round() as u64;
    let n_target = ((target / resolution).round() as u64).min(n_upper);
    let mut runs = 0usize;
    let mut test = |n: u64| {
        runs += 1;
        survives(n as f64 * resolution)
    };
    let target_survived = test(n_target)?;
    let (mut lo, mut hi) = if target_survived {
        if n_target == n_upper || test(n_upper)? {
            (n_upper, None)
        } else {
            (n_target, Some(n_upper))
        }
    } else {
        (0, Some(n_target))
    };
    while let Some(h) = hi {
        if h <= lo + 1 {
            break;
        }
        let mid = lo + (h - lo) / 2;
        if test(mid)? {
            lo = mid;
        } else {
            hi = Some(mid);
        }
    }
    Ok(Margin {
        target,
        target_survived,
        largest_survived: lo as f64 * resolution,
        smallest_failed: hi.map(|h| h as f64 * resolution),
        upper,
        resolution,
        runs,
    })
}

/// The search of one model error (both signs are searched).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelSearch {
    /// What differs.
    pub kind: ModelErrorKind,
    /// The issue's magnitude.
    pub target: f64,
    /// Upper bracket of the magnitude.
    pub upper: f64,
    /// Grid step of the magnitude.
    pub resolution: f64,
}

/// Settings of [`robustness`].
#[derive(Debug, Clone, PartialEq)]
pub struct RobustnessOptions {
    /// Target push Δv (m/s). Default 0.15 (the issue's).
    pub push_target: f64,
    /// Upper bracket of the push search (m/s). Default 0.6.
    pub push_upper: f64,
    /// Grid step of the push search (m/s). Default 0.01.
    pub push_resolution: f64,
    /// Model-error searches. Default: mass ±10 % (bracket 90 %, step 1 %),
    /// CoM x and y ±2 cm (bracket 10 cm, step 2 mm), inertia ±20 % (bracket
    /// 90 %, step 2 %).
    pub model: Vec<ModelSearch>,
    /// Sensor errors to run. Default: the issue's (ZMP 5 mm, speed 0.01 m/s,
    /// delay 4 ms) with seeds 0, 1, 2; the noise alone and the delay alone
    /// (seed 0).
    pub sensors: Vec<SensorError>,
    /// The push that must make the robot fall. Default 1.0 m/s to the left
    /// in single support.
    pub fall_push: Push,
}

impl Default for RobustnessOptions {
    fn default() -> Self {
        let issue = SensorError {
            zmp_std: 0.005,
            speed_std: 0.01,
            delay: 0.004,
            seed: 0,
        };
        Self {
            push_target: 0.15,
            push_upper: 0.6,
            push_resolution: 0.01,
            model: vec![
                ModelSearch {
                    kind: ModelErrorKind::Mass,
                    target: 0.10,
                    upper: 0.9,
                    resolution: 0.01,
                },
                ModelSearch {
                    kind: ModelErrorKind::ComX,
                    target: 0.02,
                    upper: 0.10,
                    resolution: 0.002,
                },
                ModelSearch {
                    kind: ModelErrorKind::ComY,
                    target: 0.02,
                    upper: 0.10,
                    resolution: 0.002,
                },
                ModelSearch {
                    kind: ModelErrorKind::Inertia,
                    target: 0.20,
                    upper: 0.9,
                    resolution: 0.02,
                },
            ],
            sensors: vec![
                issue,
                SensorError { seed: 1, ..issue },
                SensorError { seed: 2, ..issue },
                SensorError {
                    delay: 0.0,
                    ..issue
                },
                SensorError {
                    zmp_std: 0.0,
                    speed_std: 0.0,
                    ..issue
                },
            ],
            fall_push: Push {
                direction: Direction::Left,
                phase: Phase::SingleSupport,
                dv: 1.0,
            },
        }
    }
}

/// One push search of the report.
#[derive(Debug, Clone)]
pub struct PushMargin {
    /// Direction.
    pub direction: Direction,
    /// Phase.
    pub phase: Phase,
    /// Search result (Δv, m/s).
    pub margin: Margin,
    /// The run at [`Margin::smallest_failed`].
    pub failed: Option<Outcome>,
}

/// One model-error search of the report.
#[derive(Debug, Clone)]
pub struct ModelMargin {
    /// What differs.
    pub kind: ModelErrorKind,
    /// `+1` or `−1`: the sign of the error searched.
    pub sign: f64,
    /// Search result (magnitude).
    pub margin: Margin,
    /// The run at [`Margin::smallest_failed`].
    pub failed: Option<Outcome>,
}

/// Everything [`robustness`] measured.
#[derive(Debug, Clone)]
pub struct RobustnessReport {
    /// The options.
    pub options: RobustnessOptions,
    /// Total mass of the simulated robot (kg).
    pub mass: f64,
    /// The push instants (single, double support).
    pub instants: [PushInstant; 2],
    /// The pattern's support phases `(phase, first node, last node)`.
    pub phases: Vec<(Phase, usize, usize)>,
    /// The unpushed walk.
    pub nominal: WalkSummary,
    /// The eight push searches (direction-major).
    pub pushes: Vec<PushMargin>,
    /// The model-error searches (each kind, + then −).
    pub model: Vec<ModelMargin>,
    /// The sensor-error runs.
    pub sensors: Vec<(SensorError, Outcome)>,
    /// The fall push.
    pub fall: Outcome,
    /// Walks run, the unpushed one included.
    pub walks: usize,
}

/// [`bisect`] over the trials `trial(magnitude)` of `ex`, keeping the
/// outcome of the run at the smallest failed magnitude.
fn search_margin(
    ex: &Experiment<'_>,
    (target, upper, resolution): (f64, f64, f64),
    trial: impl Fn(f64) -> Trial,
) -> Result<(Margin, Option<Outcome>), WalkError> {
    let mut failed: Vec<(f64, Outcome)> = Vec::new();
    let margin = bisect(target, upper, resolution, |m| {
        let o = ex.run(&trial(m))?;
        let ok = o.survived;
        if !ok {
            failed.push((m, o));
        }
        Ok::<bool, WalkError>(ok)
    })?;
    let at = margin.smallest_failed;
    let run = failed
        .into_iter()
        .find(|(m, _)| Some(*m) == at)
        .map(|(_, o)| o);
    Ok((margin, run))
}

/// Runs every experiment of the module docs on `pattern` with `settings`,
/// reporting each finished search with `progress(line)`.
///
/// # Errors
/// The errors of [`Experiment::new`], [`Experiment::run`] and [`bisect`].
pub fn robustness(
    model: &RobotModel,
    description: RobotDescription,
    pattern: &SpatialPattern,
    settings: &WalkSettings,
    options: &RobustnessOptions,
    mut progress: impl FnMut(&str),
) -> Result<RobustnessReport, WalkError> {
    let ex = Experiment::new(model, description, pattern, settings)?;
    let mut walks = 1usize;
    progress(&format!(
        "unpushed walk: survived {}, distance {:.3} m",
        survived(ex.nominal()),
        ex.nominal().distance_m
    ));
    let mut pushes = Vec::new();
    for direction in Direction::ALL {
        for phase in Phase::ALL {
            let (margin, failed) = search_margin(
                &ex,
                (
                    options.push_target,
                    options.push_upper,
                    options.push_resolution,
                ),
                |dv| Trial {
                    push: Some(Push {
                        direction,
                        phase,
                        dv,
                    }),
                    ..Trial::default()
                },
            )?;
            walks += margin.runs;
            progress(&format!(
                "push {} in {}: largest survived {:.3} m/s ({} runs)",
                direction.name(),
                phase.name(),
                margin.largest_survived,
                margin.runs
            ));
            pushes.push(PushMargin {
                direction,
                phase,
                margin,
                failed,
            });
        }
    }
    let mut model_margins = Vec::new();
    for search in &options.model {
        for sign in [1.0, -1.0] {
            let (margin, failed) =
                search_margin(&ex, (search.target, search.upper, search.resolution), |m| {
                    Trial {
                        model_error: Some(ModelError {
                            kind: search.kind,
                            value: sign * m,
                        }),
                        ..Trial::default()
                    }
                })?;
            walks += margin.runs;
            progress(&format!(
                "model error {} {}: largest survived {} ({} runs)",
                search.kind.name(),
                if sign > 0.0 { "+" } else { "-" },
                margin.largest_survived,
                margin.runs
            ));
            model_margins.push(ModelMargin {
                kind: search.kind,
                sign,
                margin,
                failed,
            });
        }
    }
    let mut sensors = Vec::new();
    for s in &options.sensors {
        let o = ex.run(&Trial {
            sensors: Some(*s),
            ..Trial::default()
        })?;
        walks += 1;
        progress(&format!("sensor error {s:?}: survived {}", o.survived));
        sensors.push((*s, o));
    }
    let fall = ex.run(&Trial {
        push: Some(options.fall_push),
        ..Trial::default()
    })?;
    walks += 1;
    progress(&format!(
        "fall push: fell {}, controller fall flag at {:?} s",
        fall.summary.fell, fall.summary.controller_fall_time_s
    ));
    Ok(RobustnessReport {
        options: options.clone(),
        mass: ex.mass(),
        instants: ex.instants,
        phases: ex.phases.clone(),
        nominal: ex.nominal().clone(),
        pushes,
        model: model_margins,
        sensors,
        fall,
        walks,
    })
}

fn margin_json(m: &Margin) -> Value {
    json!({
        "target": m.target,
        "target_survived": m.target_survived,
        "largest_survived": m.largest_survived,
        "smallest_failed": m.smallest_failed,
        "upper": m.upper,
        "resolution": m.resolution,
        "runs": m.runs,
    })
}

impl Outcome {
    /// The outcome as JSON: survived, fell, fall_time_s,
    /// controller_fall_time_s, nonfinite_target_cycles, finished,
    /// distance_m, walk_time_s, push_time_s, impulse_ns.
    pub fn to_json(&self) -> Value {
        let (o, s) = (self, &self.summary);
        json!({
        "survived": o.survived,
        "fell": s.fell,
        "fall_time_s": s.fall_time_s,
        "controller_fall_time_s": s.controller_fall_time_s,
        "nonfinite_target_cycles": s.nonfinite_target_cycles,
        "finished": s.finished,
        "distance_m": s.distance_m,
        "walk_time_s": s.walk_time_s,
        "push_time_s": o.push_time_s,
        "fall_node": o.fall_node,
        "impulse_ns": o.impulse,
        })
    }
}

fn fmt_opt(v: Option<f64>, digits: usize) -> String {
    v.map_or_else(|| "—".to_owned(), |x| format!("{x:.digits$}"))
}

fn yes(b: bool) -> &'static str {
    if b {
        "yes"
    } else {
        "no"
    }
}

impl RobustnessReport {
    /// How a failed run failed: its fall time, Algorithm 1's node and the
    /// pattern phase it is in, or "did not finish".
    fn failure(&self, o: Option<&Outcome>) -> String {
        let Some(o) = o else {
            return "—".to_owned();
        };
        let Some(t) = o.summary.fall_time_s else {
            return "did not finish".to_owned();
        };
        let Some(k) = o.fall_node else {
            return format!("{t:.2}");
        };
        match self
            .phases
            .iter()
            .position(|&(_, a, b)| (a..=b).contains(&k))
        {
            Some(i) => {
                let (p, a, b) = self.phases[i];
                let last = if i + 1 == self.phases.len() {
                    ", the last"
                } else {
                    ""
                };
                format!("{t:.2} (node {k}: {} {a}–{b}{last})", p.name())
            }
            None => format!("{t:.2} (node {k})"),
        }
    }

    /// The report as JSON (SI units; every number the tables show, and the
    /// search settings).
    pub fn to_json(&self) -> Value {
        let o = &self.options;
        json!({
            "mass_kg": self.mass,
            "survival_rule": "no fall (base height within 10 cm of the pattern's, trunk tilt < 10 deg, until the end of the settle time) and Algorithm 1 reached the last node",
            "nominal": {
                "survived": survived(&self.nominal),
                "distance_m": self.nominal.distance_m,
                "walk_time_s": self.nominal.walk_time_s,
                "fell": self.nominal.fell,
            },
            "phases": self.phases.iter().map(|(p, a, b)| json!([p.name(), a, b])).collect::<Vec<_>>(),
            "instants": self.instants.iter().map(|i| json!({
                "phase": i.phase.name(),
                "node": i.node,
                "phase_nodes": [i.first_node, i.last_node],
                "occurrence": i.occurrence,
                "of": i.of,
                "time_s": i.time_s,
                "foot_force_n": i.foot_force,
            })).collect::<Vec<_>>(),
            "pushes": self.pushes.iter().map(|p| json!({
                "direction": p.direction.name(),
                "phase": p.phase.name(),
                "dv_mps": margin_json(&p.margin),
                "largest_impulse_ns": p.margin.largest_survived * self.mass,
                "failed_run": p.failed.as_ref().map(Outcome::to_json),
            })).collect::<Vec<_>>(),
            "model_errors": self.model.iter().map(|m| json!({
                "kind": m.kind.name(),
                "unit": m.kind.unit(),
                "sign": m.sign,
                "magnitude": margin_json(&m.margin),
                "failed_run": m.failed.as_ref().map(Outcome::to_json),
            })).collect::<Vec<_>>(),
            "sensor_errors": self.sensors.iter().map(|(s, out)| json!({
                "zmp_std_m": s.zmp_std,
                "speed_std_mps": s.speed_std,
                "delay_s": s.delay,
                "seed": s.seed,
                "outcome": out.to_json(),
            })).collect::<Vec<_>>(),
            "fall_push": {
                "direction": o.fall_push.direction.name(),
                "phase": o.fall_push.phase.name(),
                "dv_mps": o.fall_push.dv,
                "outcome": self.fall.to_json(),
            },
            "walks": self.walks,
        })
    }

    /// The report as markdown tables (pushes, model errors, sensor errors,
    /// fall push).
    pub fn markdown(&self) -> String {
        let mut s = String::new();
        let n = &self.nominal;
        let _ = writeln!(
            s,
            "Unpushed walk: survived {}, CoM travel {:.3} m, Algorithm 1 done at {:.2} s. \
             Robot mass M = {:.2} kg; impulse J = Δv · M on the root link in one 1-physics-step pulse.\n",
            yes(survived(n)),
            n.distance_m,
            n.walk_time_s,
            self.mass
        );
        let phases: Vec<String> = self
            .phases
            .iter()
            .map(|(p, a, b)| {
                let tag = match p {
                    Phase::SingleSupport => "SS",
                    Phase::DoubleSupport => "DS",
                };
                format!("{tag} {a}–{b}")
            })
            .collect();
        let _ = writeln!(
            s,
            "Pattern support phases (nodes; SS single, DS double support): {}; {} nodes in all.\n",
            phases.join(", "),
            self.phases.last().map_or(0, |p| p.2 + 1)
        );
        for i in &self.instants {
            let _ = writeln!(
                s,
                "- {} push: t = {:.3} s of the unpushed walk, Algorithm 1 at node {} of the pattern's \
                 {} phase {} of {} (nodes {}–{}), measured foot forces L/R {:.0} / {:.0} N",
                i.phase.name(),
                i.time_s,
                i.node,
                i.phase.name(),
                i.occurrence,
                i.of,
                i.first_node,
                i.last_node,
                i.foot_force[0],
                i.foot_force[1]
            );
        }
        let o = &self.options;
        let _ = writeln!(
            s,
            "\n### Pushes (bisection on Δv, grid {} m/s, bracket [0, {}] m/s; target ≥ {} m/s)\n",
            o.push_resolution, o.push_upper, o.push_target
        );
        let _ = writeln!(
            s,
            "| direction | phase | survives {} m/s | largest survived Δv (m/s) | impulse (N·s) | smallest failed Δv (m/s) | that run fell at (s, node: phase) | runs |",
            o.push_target
        );
        let _ = writeln!(s, "|---|---|---|---|---|---|---|---|");
        for p in &self.pushes {
            let m = &p.margin;
            let _ = writeln!(
                s,
                "| {} | {} | {} | {:.2}{} | {:.1} | {} | {} | {} |",
                p.direction.name(),
                p.phase.name(),
                yes(m.target_survived),
                m.largest_survived,
                if m.smallest_failed.is_none() {
                    " (= bracket)"
                } else {
                    ""
                },
                m.largest_survived * self.mass,
                fmt_opt(m.smallest_failed, 2),
                self.failure(p.failed.as_ref()),
                m.runs
            );
        }
        let met = self
            .pushes
            .iter()
            .filter(|p| p.margin.target_survived)
            .count();
        let _ = writeln!(
            s,
            "\nTarget Δv ≥ {} m/s met in {met} of {} cases.",
            o.push_target,
            self.pushes.len()
        );
        let _ = writeln!(
            s,
            "\n### Model errors (simulated robot vs the controller's model)\n"
        );
        let _ = writeln!(
            s,
            "| error | sign | issue's value | survives it | largest survived | smallest failed | that run fell at (s, node: phase) | grid, bracket | runs |"
        );
        let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|");
        for m in &self.model {
            let g = &m.margin;
            let (scale, unit) = match m.kind.unit() {
                "m" => (100.0, "cm"),
                _ => (100.0, "%"),
            };
            let v = |x: f64| format!("{:.1} {unit}", x * scale);
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {}{} | {} | {} | {}, {} | {} |",
                m.kind.name(),
                if m.sign > 0.0 { "+" } else { "−" },
                v(g.target),
                yes(g.target_survived),
                v(g.largest_survived),
                if g.smallest_failed.is_none() {
                    " (= bracket)"
                } else {
                    ""
                },
                g.smallest_failed.map_or_else(|| "—".to_owned(), v),
                self.failure(m.failed.as_ref()),
                v(g.resolution),
                v(g.upper),
                g.runs
            );
        }
        let _ = writeln!(s, "\n### Sensor noise and delay\n");
        let _ = writeln!(
            s,
            "| ZMP σ (mm) | speed σ (m/s) | delay (ms) | seed | survived | CoM travel (m) | fell at (s) |"
        );
        let _ = writeln!(s, "|---|---|---|---|---|---|---|");
        for (e, out) in &self.sensors {
            let _ = writeln!(
                s,
                "| {:.1} | {:.3} | {:.0} | {} | {} | {:.3} | {} |",
                e.zmp_std * 1e3,
                e.speed_std,
                e.delay * 1e3,
                e.seed,
                yes(out.survived),
                out.summary.distance_m,
                fmt_opt(out.summary.fall_time_s, 2)
            );
        }
        let f = &self.fall;
        let fp = &o.fall_push;
        let _ = writeln!(s, "\n### A push that must make it fall\n");
        let _ = writeln!(
            s,
            "| push | fell (walk criterion) at (s) | controller `fall_detected` first at (s) | cycles with non-finite targets |"
        );
        let _ = writeln!(s, "|---|---|---|---|");
        let _ = writeln!(
            s,
            "| {} m/s {} in {} (t = {}) | {} | {} | {} |",
            fp.dv,
            fp.direction.name(),
            fp.phase.name(),
            fmt_opt(f.push_time_s, 3),
            fmt_opt(f.summary.fall_time_s, 3),
            fmt_opt(f.summary.controller_fall_time_s, 3),
            f.summary.nonfinite_target_cycles
        );
        let _ = writeln!(s, "\n{} walks in all.", self.walks);
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Bisection against a known threshold: the result brackets it within
    /// one grid step, whatever the threshold's position.
    #[test]
    fn bisect_brackets_a_threshold() {
        for threshold in [0.0, 0.004, 0.05, 0.149, 0.15, 0.151, 0.37, 0.599, 0.6, 5.0] {
            let mut calls = 0;
            let m = bisect::<sqd_core::Error>(0.15, 0.6, 0.01, |x| {
                calls += 1;
                Ok(x <= threshold + 1e-12)
            })
            .unwrap();
            assert_eq!(m.runs, calls);
            // 60 grid steps: target, upper, then ⌈log2 60⌉ = 6 halvings at most.
            assert!(m.runs <= 8, "{threshold}: {} runs", m.runs);
            assert_eq!(m.target_survived, threshold >= 0.15);
            assert!(
                m.largest_survived <= threshold + 1e-12,
                "{threshold}: {m:?}"
            );
            match m.smallest_failed {
                Some(f) => {
                    assert!(f > threshold, "{threshold}: {m:?}");
                    assert!((f - m.largest_survived - 0.01).abs() < 1e-9, "{m:?}");
                }
                None => assert!(threshold >= 0.6 && m.largest_survived == 0.6),
            }
        }
    }

    #[test]
    fn bisect_rejects_bad_brackets() {
        let ok = |_: f64| Ok::<bool, sqd_core::Error>(true);
        assert!(bisect(0.15, 0.6, 0.0, ok).is_err());
        assert!(bisect(0.7, 0.6, 0.01, ok).is_err());
        assert!(bisect(0.1, f64::NAN, 0.01, ok).is_err());
    }

    /// Every markdown table row has as many cells as its header.
    #[test]
    fn markdown_tables_are_rectangular() {
        let margin = Margin {
            target: 0.15,
            target_survived: false,
            largest_survived: 0.05,
            smallest_failed: Some(0.06),
            upper: 0.6,
            resolution: 0.01,
            runs: 4,
        };
        let outcome = Outcome {
            survived: false,
            push_time_s: Some(1.0),
            impulse: Some([0.0, 62.4, 0.0]),
            fall_node: Some(4),
            summary: WalkSummary {
                fell: true,
                fall_time_s: Some(1.2),
                ..WalkSummary::default()
            },
        };
        let instant = PushInstant {
            phase: Phase::SingleSupport,
            node: 3,
            first_node: 1,
            last_node: 5,
            occurrence: 1,
            of: 2,
            time_s: 1.0,
            foot_force: [600.0, 0.0],
        };
        let options = RobustnessOptions::default();
        let report = RobustnessReport {
            mass: 62.4,
            instants: [instant; 2],
            phases: vec![(Phase::DoubleSupport, 0, 2), (Phase::SingleSupport, 3, 5)],
            nominal: WalkSummary::default(),
            pushes: vec![PushMargin {
                direction: Direction::Left,
                phase: Phase::DoubleSupport,
                margin,
                failed: Some(outcome.clone()),
            }],
            model: vec![ModelMargin {
                kind: ModelErrorKind::ComX,
                sign: -1.0,
                margin,
                failed: None,
            }],
            sensors: vec![(options.sensors[0], outcome.clone())],
            fall: outcome,
            walks: 7,
            options,
        };
        let md = report.markdown();
        let mut header = None;
        let mut rows = 0;
        for line in md.lines() {
            if !line.starts_with('|') {
                header = None;
                continue;
            }
            let cells = line.matches('|').count();
            match header {
                None => header = Some(cells),
                Some(h) => {
                    assert_eq!(cells, h, "{line}");
                    rows += 1;
                }
            }
        }
        // Four tables: separator + one data row each.
        assert_eq!(rows, 8, "{md}");
        assert!(report.to_json()["pushes"][0]["failed_run"]["fell"] == true);
    }

    fn builtin() -> (RobotModel, RobotDescription) {
        let model = RobotModel::builtin().unwrap();
        let d = RobotDescription::from_model(&model);
        (model, d)
    }

    /// Whole-body CoM of the simulated robot at q = 0 (m).
    fn sim_com(d: RobotDescription) -> [f64; 3] {
        let mut sim = crate::sim::Simulator::new(d, crate::sim::SimConfig::default()).unwrap();
        let n = sim.joint_names().len();
        sim.reset(&vec![0.0; n]).unwrap().com
    }

    /// The CoM error moves the simulated robot's whole-body CoM (computed by
    /// the simulator from its bodies) by exactly the error, and nothing else.
    #[test]
    fn com_error_moves_the_simulated_com() {
        let (model, d) = builtin();
        let c0 = sim_com(d.clone());
        for (kind, axis) in [(ModelErrorKind::ComX, 0), (ModelErrorKind::ComY, 1)] {
            let e = ModelError { kind, value: -0.02 };
            let dd = e.apply(&d, model.root_link()).unwrap();
            assert!((dd.mass() - d.mass()).abs() < 1e-12);
            let c = sim_com(dd);
            for a in 0..3 {
                let want = if a == axis { -0.02 } else { 0.0 };
                // rapier stores bodies in f32: positions to ~1e-7 relative (1 m scale).
                assert!(
                    (c[a] - c0[a] - want).abs() < 1e-5,
                    "{kind:?} axis {a}: {c:?} vs {c0:?}"
                );
            }
        }
    }

    #[test]
    fn mass_and_inertia_errors_scale_the_links() {
        let (model, d) = builtin();
        let heavy = ModelError {
            kind: ModelErrorKind::Mass,
            value: 0.1,
        }
        .apply(&d, model.root_link())
        .unwrap();
        assert!((heavy.mass() / d.mass() - 1.1).abs() < 1e-12);
        let soft = ModelError {
            kind: ModelErrorKind::Inertia,
            value: -0.2,
        }
        .apply(&d, model.root_link())
        .unwrap();
        assert_eq!(soft.mass(), d.mass());
        for (a, b) in d.urdf.links.iter().zip(&soft.urdf.links) {
            assert!((b.inertial.inertia.ixx - 0.8 * a.inertial.inertia.ixx).abs() <= 1e-15);
            assert!((b.inertial.inertia.izz - 0.8 * a.inertial.inertia.izz).abs() <= 1e-15);
            assert_eq!(a.inertial.origin.xyz.0, b.inertial.origin.xyz.0);
        }
        let bad = ModelError {
            kind: ModelErrorKind::Mass,
            value: -1.0,
        };
        assert!(bad.apply(&d, model.root_link()).is_err());
    }
}
