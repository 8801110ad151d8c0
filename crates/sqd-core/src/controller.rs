//! The per-cycle gait controller: everything the robot computes every control
//! cycle `T`, from the sensors to the joint targets (DESIGN.md §1).
//!
//! ```text
//! sensors ─► sole anchor (sole_anchor.rs)                → CoM, ZMP on the pattern's soles
//!         ─► CoM bias calibration (com_bias.rs)           → CoM bias b (x: sensor offset, y: pelvis)
//!         ─► Algorithm 1 (tracker.rs; eqs 8, 6, 11, 12)  → k, h, p_k, v_k
//!         ─► Algorithm 2 (previewed_zmp.rs)               → p_y^prev[0..=L]
//!         ─► cart-table preview control (preview.rs)      → lateral CoM y, ẏ
//!         ─► stabilizer (stabilizer.rs)                   → CoM offset δ, ankle offsets
//!         ─► foot force control (foot_force_control.rs)   → sole height offsets
//!         ─► merge into the sagittal pose (leg IK)        → joint targets q
//! ```
//!
//! # The merge of the lateral CoM into the sagittal pose
//!
//! The kinematic pattern (`walking_pattern.rs`) is sagittal: the hip (the root
//! link) moves on `y = 0` and its poses `q*_k` put the soles where the step
//! plan says. Line 24 of Algorithm 1 interpolates the pattern node (hip
//! position, hip height, sole poses, CoM) at `(k, h)`. The pelvis is then
//! shifted horizontally by
//!
//! ```text
//! Δ = (δ_x,  y_com − y*_com + δ_y − b_y)
//! ```
//!
//! (`y_com` from the preview controller, `y*_com` the pattern's own lateral CoM,
//! `δ` the stabilizer's CoM offset, `b_y` the calibrated lateral CoM bias,
//! faded in; the sagittal one is a sensor offset, [`crate::com_bias`]), the soles are kept at the pattern's poses
//! (rotated by the stabilizer's ankle offsets, raised or lowered by the foot
//! force control's height offsets), and the legs are re-solved:
//!
//! - every loaded leg is solved by [`Leg::inverse_stretched`]: its five other
//!   joints with the knee exactly stretched, and the pelvis height `z_i` at
//!   which that leg is exactly stretched — the highest it can reach;
//! - if a loaded leg's pattern knee is stretched (within
//!   [`GaitSettings::stretched_knee_band`]), the pelvis height is
//!   `min_i z_i`: the support knee stays **exactly stretched** (a horizontal
//!   hip shift with a stretched leg changes the hip height by `≈ −Δ²/(2ℓ)`,
//!   1.7 mm for 5 cm — a stretched knee cannot absorb it, and a 3 mm mismatch
//!   would bend it by 10°), and in double support the other leg, which could
//!   reach higher, bends slightly; otherwise the pattern's height, lowered to
//!   `min_i z_i` if a loaded leg cannot reach it;
//! - the legs not at that height (the swing leg, the bent leg of a double
//!   support) are solved by [`Leg::inverse`]; a swing leg in the pelvis frame
//!   pitched by `g θ`, the measured trunk pitch `θ`
//!   ([`GaitInput::base_pitch`]) times [`GaitSettings::swing_pitch_gain`]
//!   (default 0: upright). The pattern assumes an upright pelvis, but the
//!   stance leg's servos and contact let the trunk lean: a pitch `θ` lowers
//!   a swing heel `d` ahead of the hip by `≈ d·θ` (2.4 mm for `d` = 0.35 m
//!   at the 0.4° the built-in robot leans late in single support), so the
//!   foot lands early, at speed, and short of its footprint; with `g = 1`
//!   the swing sole follows the pattern in the world frame (the trade-off
//!   against push margins is on the setting). Only the swing leg: a loaded
//!   leg's sole is held by the ground, and rotating its target would feed
//!   the trunk pitch back through the ankle (measured: it rocks the robot).
//!   The roll is compensated differently: a swing sole's *orientation* is
//!   counter-rotated by `g_r φ`, the measured trunk roll `φ`
//!   ([`GaitInput::base_roll`]) times [`GaitSettings::swing_roll_gain`]
//!   (default 1), so it stays level in the world, while its position stays
//!   in the upright pelvis frame. A push sideways rolls the trunk on the
//!   stance foot's edge by up to 2.4° (the built-in robot, 0.09 m/s to the
//!   right in single support), which tilts the swing sole with it: it lands
//!   early on its outer edge, whose centre of pressure throws the CoM back
//!   over the old stance foot, and the robot falls to that side. A level
//!   sole lands flat. Rotating the whole target about the pelvis as for the
//!   pitch made the walk worse in 3 of 6 variants (measured 2026-12-12): it
//!   keeps the foot where it would be under an upright pelvis, which a roll
//!   about the stance sole has carried sideways by `≈ z·φ` (3 cm for 2°),
//!   and after the push above that foot landed on a corner and the robot
//!   yawed (2026-12-13). Levelling the orientation alone leaves the swing
//!   sole lowered by `≈ |y_sw − y_st|·φ` (the lateral distance of the feet),
//!   as before. The correction is applied while the pattern swings the leg
//!   and ends at the pattern's touchdown, when the sole is on the ground:
//!   its ankle roll target then steps back by `g_r φ` (not measured as a
//!   disturbance; `|φ|` stays below 0.42° in the unpushed walk of the
//!   built-in robot and reaches about 2° after the pushes of `sqd
//!   robustness`). The figures of the levelling are on the setting.
//!
//! Both solves are warm-started from the previous cycle and capped at
//! [`IkSettings::max_iterations`] Newton iterations.
//!
//! # Bound on the work per cycle
//!
//! - Algorithm 1: at most `min(N − k, tracker.max_iterations)` SQD steps
//!   (default cap 32; a 0.5 m/s walk needs 1–3);
//! - Algorithm 2: at most `min(N − k, nodes within T_prev)` SQD steps plus
//!   `L + 1` samples;
//! - preview control: one dot product of length `L`;
//! - sole anchor, CoM bias, stabilizer and foot force control: constant;
//! - IK: at most `6 · ik.max_iterations` Newton iterations (two stretched
//!   solves, and up to two free solves of at most twice that each, their
//!   knee-locked retry included), each a 6 × 6 Jacobian and solve;
//!   `ik.max_iterations` is at most [`crate::kinematics::MAX_IK_ITERATIONS`].
//!
//! Nothing allocates; no sensor value can panic or produce a non-finite
//! target (a non-finite reading disables the feedback that uses it for the
//! cycle and is reported in [`GaitFlags`]).

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

use crate::com_bias::ComBias;
use crate::foot_force_control::{FootForceControl, FootForceInput, FootForceSettings};
use crate::kinematics::{IkSettings, IkStatus, Leg, KNEE};
use crate::preview::PreviewController;
use crate::preview_gains::{preview_gains, preview_len, PreviewParams};
use crate::previewed_zmp::{PatternView, PreviewStart, PreviewedZmp};
use crate::sensor_reading::plausible;
use crate::sole_anchor::SoleAnchor;
use crate::sqd::Sqd;
use crate::stabilizer::{
    shrunk_range, Stabilizer, StabilizerInput, StabilizerOutput, StabilizerSettings,
};
use crate::support_region::{sole_extent_x, DEFAULT_ROLLING_EDGE_ANGLE};
use crate::tracker::{SqdTracker, TrackerSettings, TrackerStatus};
use crate::walking_pattern::{Contact, PatternNode, SoleGeometry};
use crate::{Bounds, Error};

/// Longest [`GaitSettings::com_bias_calibration`] (s).
pub const MAX_COM_BIAS_CALIBRATION: f64 = 10.0;

/// Settings of [`GaitController`]. [`GaitSettings::new`] gives the defaults
/// documented on each field.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GaitSettings {
    /// CoM height `z` of eq 3 and of the cart-table model (m), `> 0`; usually
    /// the pattern's average CoM height. No default.
    pub com_height: f64,
    /// Gravity (m/s²). Default 9.81.
    pub g: f64,
    /// Grid size `dx` (m). Default 0.001.
    pub dx: f64,
    /// ZMP weight `beta` of eq 7. Default 1.
    pub beta: f64,
    /// Lowest speed `eps` (m/s). Default 0.005.
    pub eps: f64,
    /// Algorithm 1: control cycle `T` (`tracker.dt`, s, default 0.002), the
    /// paper's gains `K_v = −0.03`, `K_zmp = −1.5`, and the iteration cap
    /// (default 32 per cycle).
    pub tracker: TrackerSettings,
    /// Preview horizon `T_prev` (s), `>= 0`. Default 1.6 (the paper's).
    pub preview_horizon: f64,
    /// Preview servo ZMP-error weight `Qe`. Default 1.
    pub preview_qe: f64,
    /// Preview servo jerk-increment weight `R`. Default 1e-6.
    pub preview_r: f64,
    /// Stabilizer settings; its `com_height`, `g` and `dt` are overwritten by
    /// the fields above.
    pub stabilizer: StabilizerSettings,
    /// `false` runs without the stabilizer and without the foot force
    /// control (for ablations). Default `true`.
    pub stabilizer_enabled: bool,
    /// Foot force difference control in the heel/toe double support, part of
    /// the stabilizer ([`crate::foot_force_control`]; acts only with
    /// `stabilizer_enabled`); `None`: off. Default `Some` of
    /// [`FootForceSettings::default`].
    pub foot_force_control: Option<FootForceSettings>,
    /// IK settings of the merge. Default: 12 iterations, tolerance 1e-9.
    pub ik: IkSettings,
    /// Sole position error (m) an IK solve may leave before the cycle is
    /// reported as [`GaitFlags::ik_degraded`], `> 0`. Default 1e-4 (0.1 mm: a
    /// solve that stopped at the iteration cap or at full reach this close to
    /// its target is as good as converged for a position servo).
    pub ik_accept_error: f64,
    /// Half width of the sole (m), `> 0`, for the support polygon. Default 0.05.
    pub sole_half_width: f64,
    /// Keeps the ZMP command of eq 12 (x; [`SqdTracker::set_zmp_command_range`])
    /// and the preview controller's ZMP (y; [`PreviewController::step_within`])
    /// this far (m, `>= 0`) inside the pattern's support box, the extents of
    /// the soles the pattern loads at the node (a sole rolling on its heel or
    /// toe by more than [`Self::rolling_edge_angle`] only at that edge);
    /// `None` leaves both unbounded, as the paper prints them. Default
    /// `Some(0.02)`.
    pub zmp_command_margin: Option<f64>,
    /// A loaded sole that the pattern rolls on its heel or toe edge by more
    /// than this angle (rad, in `[0, 1]`) adds only that edge to the
    /// support box along x ([`Self::zmp_command_margin`] and the
    /// stabilizer's clamp): it bears load only there. `None`: a loaded sole
    /// always counts whole. Default `Some(0.01)`.
    ///
    /// Why: in a heel/toe double support the pattern's ZMP moves onto the
    /// front sole while it is still toe-up; counted whole, that sole lets
    /// the commands go where only a flat foot could put the ZMP, the
    /// foot force control then unloads the rear toe, and the robot rests on
    /// the front heel edge with the ZMP on it. 0.01 rad lifts the far edge
    /// of a 0.25 m sole by 2.5 mm, beyond the ~1 mm the contact yields
    /// ([`crate::walking_pattern`] rolls the soles by `θ (1 − s)³` and
    /// `θ s³`, so with the built-in walk's 0.2 and 0.3 rad the edge counts
    /// for the first 63 % of the heel roll and from 32 % of the toe roll
    /// on). Measured on the built-in robot's
    /// default walk (2026-12-12, the `walk_debug` example with `EDGE`): the
    /// measured ZMP is strictly inside the measured support polygon in
    /// 96.9 % of the cycles with `None`, 97.7/97.6/97.4 % with 0.007/0.01/
    /// 0.013 rad, 97.0 % with 0.005 and 0.02; over twelve variants of the
    /// walk (steps, gains, model errors, substeps) 0.01 rad beats `None` in
    /// every one, by 0.3–2.7 points.
    pub rolling_edge_angle: Option<f64>,
    /// Fraction `g` (in `[0, 1]`) of the measured trunk pitch
    /// [`GaitInput::base_pitch`] by which the swing legs' pelvis frame is
    /// pitched in the merge (module docs): 1 solves them in the measured
    /// pelvis frame, so the swing soles follow the pattern in the world
    /// frame; 0 in the upright frame the pattern assumes, the reading
    /// unused. Default 0.
    ///
    /// Why off (measured on the built-in robot, 2026-12-12, on the pattern of
    /// eq 9 alone, `walk_debug` with `SWING_PITCH` and the `robustness`
    /// example; with the planned-support margin of `sqd_sim`'s `plan_walk`,
    /// 2026-12-13, before the swing-sole levelling ([`Self::swing_roll_gain`]
    /// 0; with it, `g = 1` gives 98.6 % against 98.25 % and passes all 8
    /// push cases, but a CoM 1.6 cm behind the model is the most it survives,
    /// less than the 2 cm asked; `g = 0.5` 98.5 %, a mean of 97.0 % against
    /// 96.9 % over 14 variants, 8 of 8 pushes with the backward and left ones
    /// in double support at 0.20 and 0.26 m/s instead of 0.27 and 0.30, CoM
    /// −2.4 … +3.6 cm in x): `g = 0.5` gives 98.5 % and a mean of 97.0 % over 14 walk
    /// variants against 98.1 and 96.6 % at 0, with 7 of 8 push cases but
    /// the backward and left pushes in double support 0.19 and 0.25 m/s
    /// instead of 0.27 and 0.34; `g = 1` 98.9 %, 5 of 8, and a CoM 2 cm
    /// behind the model falls): the trunk leans
    /// 0.3–0.6° forward late in each single support, which puts the swing
    /// heel 2–3 mm below the pattern, so it lands up to 14 nodes early at up
    /// to 3.7 kN and 1.7 cm short of its footprint. `g = 1` removes that:
    /// the ZMP is strictly inside the support polygon in 98.8 % of the
    /// cycles instead of 97.6 %, the walk travels 1.510 m instead of 1.484,
    /// and of seventeen walk variants thirteen gain 0.8–6.7 points (0.45 m
    /// steps: 89.6 → 96.3 %; K_v = K_zmp = 0 no longer falls) while four
    /// lose (without the stabilizer −1.1, without the foot force control
    /// −3.6, the CoM 1 cm ahead of the model −0.3, 0.4 m steps −0.1). But it
    /// closes a loop: a trunk pitched back swings the leg forward, whose
    /// reaction pitches the trunk further back. The push margins fall (7 of
    /// 8 push cases survive 0.15 m/s with `g = 0`, 5 of 8 with `g = 1`;
    /// backward in double support 0.26 → 0.08 m/s) and a CoM 2.5 cm behind
    /// the model makes the walk stall and fall (it walks to −4.0 cm with
    /// `g = 0`). `g = 0.5`: ZMP 98.3 %, 7 of 8, backward in double support
    /// 0.18 m/s, right 0.15; `g = 0.3`: 97.9 %, push margins within 0.02 m/s
    /// of `g = 0`. Low-pass filtering the pitch (0.05–0.5 s) or
    /// compensating only within 1–5 cm of the ground lost the ZMP gain
    /// before it kept the margins.
    pub swing_pitch_gain: f64,
    /// Fraction `g_r` (in `[0, 1]`) of the measured trunk roll
    /// [`GaitInput::base_roll`] by which the swing soles' target orientation
    /// is counter-rotated in the merge (module docs), so that with 1 they
    /// stay level in the world although the trunk rolls; their positions are
    /// unchanged. 0 leaves the reading unused. Default 1.
    ///
    /// Why on (measured on the built-in robot, 2026-12-13, `walk_debug` and
    /// the `robustness` example with `SWING_ROLL`): a push of 0.09 m/s to the
    /// right in single support fell with 0 and is survived up to 0.24 m/s
    /// with 1 (0.15 m/s survived whether it comes 50 ms earlier or up to
    /// 100 ms later), so all 8 push cases pass 0.15 m/s instead of 7;
    /// the other push margins move by −0.17 (forward in double support,
    /// 0.55 → 0.38) to +0.02 m/s, the model-error margins by at most 0.4 cm.
    /// The default walk keeps the ZMP strictly inside the support polygon in
    /// 98.25 % of the cycles instead of 98.12 %; over 14 walk variants
    /// (steps, servos, substeps, gains, friction, physics step) the mean is
    /// 96.9 % instead of 96.6 %: ten better, one equal (0.5 ms physics),
    /// three worse (0.4 m steps −1.1 points, servos kp 1e4 −1.8, two steps
    /// −0.15); without the stabilizer 83.2 % instead of 74.3 %, with
    /// `K_v = K_zmp = 0` 89.8 % instead of 90.3 %. `g_r = 0.5` does not save the
    /// right push (0.08 m/s) and averages 96.4 %. Levelling the swing soles'
    /// pitch the same way (orientation only, half the trunk pitch) averages
    /// 97.2 % but leaves the backward push in double support at 0.13 m/s.
    /// The reading is used as it comes: white noise of 0.2° on it (per
    /// 2 ms cycle) makes the 0.15 m/s right push fall again, 0.1° does not
    /// (`sqd_sim`'s `InputNoise::tilt_std`).
    pub swing_roll_gain: f64,
    /// A loaded leg whose interpolated pattern knee is within this of
    /// stretched (rad) is solved stretched (module docs), `>= 0`. Default 0.05
    /// (3°): between two nodes of a double support the pattern's stretched
    /// leg changes, so the interpolated knee is a little off stretched.
    pub stretched_knee_band: f64,
    /// CoM error (measured − reference, horizontal or vertical) beyond which a
    /// fall is reported (m), `> 0`. Default 0.15.
    pub fall_com_error: f64,
    /// Length of the CoM bias calibration at the start of the walk (s, in
    /// `(0, MAX_COM_BIAS_CALIBRATION]`; [`crate::com_bias`]): the horizontal
    /// CoM error relative to the loaded soles is averaged over this long, and
    /// the correction (x: a sensor offset, y: a pelvis shift) is faded in
    /// over the same time again. Twice this should fit in the pattern's
    /// initial double support, while the robot stands (1.7 s on the built-in
    /// walk); a longer window averages walking errors too. Only with
    /// [`GaitInput::sole_position`]: without it the bias stays zero. `None`:
    /// no calibration. Default `Some(0.4)`. Measured on the built-in robot
    /// (`sqd robustness`): without it a CoM 1.4 cm behind the model's makes
    /// the walk fall.
    pub com_bias_calibration: Option<f64>,
}

impl GaitSettings {
    /// The defaults for a CoM at `com_height` (m).
    pub fn new(com_height: f64) -> Self {
        Self {
            com_height,
            g: crate::sqd::DEFAULT_GRAVITY,
            dx: crate::sqd::DEFAULT_DX,
            beta: crate::sqd::DEFAULT_BETA,
            eps: crate::sqd::DEFAULT_EPS,
            tracker: TrackerSettings {
                kv: -0.03,
                kzmp: -1.5,
                max_iterations: 32,
                ..TrackerSettings::default()
            },
            preview_horizon: 1.6,
            preview_qe: 1.0,
            preview_r: 1e-6,
            stabilizer: StabilizerSettings {
                com_height,
                ..StabilizerSettings::default()
            },
            stabilizer_enabled: true,
            foot_force_control: Some(FootForceSettings::default()),
            ik: IkSettings {
                max_iterations: 12,
                tolerance: 1e-9,
                ..IkSettings::default()
            },
            ik_accept_error: 1e-4,
            sole_half_width: 0.05,
            zmp_command_margin: Some(0.02),
            rolling_edge_angle: Some(DEFAULT_ROLLING_EDGE_ANGLE),
            swing_pitch_gain: 0.0,
            swing_roll_gain: 1.0,
            stretched_knee_band: 0.05,
            fall_com_error: 0.15,
            com_bias_calibration: Some(0.4),
        }
    }
}

/// The robot as the controller needs it: the two legs (base frame), where
/// their joints sit in the robot's joint vector, and the soles.
#[derive(Debug, Clone, Copy)]
pub struct GaitRobot {
    /// Legs, 0 = left, 1 = right.
    pub legs: [Leg; 2],
    /// Index in the joint vector of each leg joint, in leg order.
    pub leg_joints: [[usize; 6]; 2],
    /// Length of the joint vector (joints outside the legs are held at 0).
    pub n_joints: usize,
    /// Sole geometry (toe and heel edges).
    pub sole: SoleGeometry,
}

/// The spatial walking pattern (eq 10 plus Section III's `p_y*`), borrowed.
#[derive(Debug, Clone, Copy)]
pub struct GaitPattern<'a> {
    /// Reference speed `v*_k` (m/s), `N + 1` nodes.
    pub v_star: &'a [f64],
    /// Reference sagittal ZMP `p*_x,k` (m), `N + 1` nodes.
    pub px_star: &'a [f64],
    /// Kinematic pattern nodes `k = 0..=N` (poses, soles, CoM, `p*_y`).
    pub nodes: &'a [PatternNode],
}

/// Lengths of the caller-owned buffers of [`GaitWorkspace`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct WorkspaceSizes {
    /// `preview_gains`: `L = floor(T_prev / T + 1e-9)`.
    pub preview_gains: usize,
    /// `previewed_zmp`: `L + 1`.
    pub previewed_zmp: usize,
    /// `py_star`: `N + 1`.
    pub py_star: usize,
}

impl WorkspaceSizes {
    /// Sizes for a pattern of `nodes = N + 1` nodes, control cycle `dt` (s)
    /// and preview horizon `horizon` (s).
    pub fn new(nodes: usize, dt: f64, horizon: f64) -> Result<Self, Error> {
        let l = preview_len(dt, horizon)?;
        Ok(Self {
            preview_gains: l,
            previewed_zmp: l + 1,
            py_star: nodes,
        })
    }
}

/// Caller-owned buffers of [`GaitController`], sized by [`WorkspaceSizes`].
#[derive(Debug)]
pub struct GaitWorkspace<'a> {
    /// Preview gains `G_p(1..=L)`, written by [`GaitController::new`].
    pub preview_gains: &'a mut [f64],
    /// Previewed lateral ZMP window (m), `L + 1`, written every cycle.
    pub previewed_zmp: &'a mut [f64],
    /// `p*_y,k` copied out of the pattern nodes (m), `N + 1`.
    pub py_star: &'a mut [f64],
}

/// Sensor readings of one cycle (world frame, x forward, y left, z up). Any
/// value is accepted: non-finite readings are handled and reported.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct GaitInput {
    /// Measured whole-body CoM (m).
    pub com: [f64; 3],
    /// Measured CoM velocity (m/s); `x` is `v_sens` of eq 11.
    pub com_velocity: [f64; 3],
    /// Measured ZMP (m); `x` is `p_sens` of eq 12.
    pub zmp: [f64; 2],
    /// Measured vertical force on the left and right sole (N).
    pub foot_force: [f64; 2],
    /// Measured horizontal position of the left and right sole (m), in the
    /// frame of `com` and `zmp`. When given, the CoM and ZMP are compared
    /// with the pattern relative to the loaded soles ([`crate::sole_anchor`]),
    /// as a robot's own force sensors and kinematics measure them; `None`
    /// compares them in the world frame as they are.
    pub sole_position: Option<[[f64; 2]; 2]>,
    /// Measured pitch of the root link (rad; the Euler pitch about the world
    /// y axis, positive tipping the front down, from the IMU). The swing
    /// legs are solved in the pelvis frame pitched by
    /// [`GaitSettings::swing_pitch_gain`] times it, so that the swing soles
    /// follow the pattern in the world frame although the trunk leans
    /// (module docs, the merge); `None` (or a gain of 0) solves them in the
    /// upright pelvis frame the pattern assumes. A reading that is not
    /// [`plausible`] or beyond ±π/2 is reported as
    /// [`GaitFlags::sensor_invalid`] and not used.
    pub base_pitch: Option<f64>,
    /// Measured roll of the root link (rad; the Euler roll of the z-y-x
    /// convention, positive lifting the left (+y) side, from the IMU). The
    /// swing soles' target orientations are counter-rotated by
    /// [`GaitSettings::swing_roll_gain`] times it, so that they stay level
    /// in the world although the trunk rolls (module docs, the merge); `None`
    /// (or a gain of 0) leaves them as the pattern has them in the upright
    /// pelvis frame. A reading that is not [`plausible`] or beyond ±π/2 is
    /// reported as [`GaitFlags::sensor_invalid`] and not used.
    pub base_roll: Option<f64>,
}

/// Degraded modes of one cycle. All `false` in a nominal cycle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct GaitFlags {
    /// A sensor reading was not [`plausible`]:
    /// NaN, infinite or beyond `PLAUSIBLE_READING` (its feedback was skipped).
    pub sensor_invalid: bool,
    /// Algorithm 1 saturated a feedback error or hit its iteration cap.
    pub tracker_saturated: bool,
    /// The stabilizer clamped its ZMP modification, CoM or ankle offset, or
    /// the foot force control its height difference.
    pub stabilizer_saturated: bool,
    /// The IK of a loaded leg left its sole farther than `ik_accept_error`
    /// from the target (reach-limited or out of iterations).
    pub ik_degraded: bool,
    /// The measured CoM is farther than `fall_com_error` from the reference.
    pub fall_detected: bool,
    /// An internal computation failed (a pattern value became unusable): the
    /// previous joint targets were held.
    pub internal_error: bool,
}

/// Everything one cycle produced. `q` is the caller's joint-target buffer.
#[derive(Debug)]
pub struct GaitOutput<'b> {
    /// Joint targets (rad), length `n_joints`.
    pub q: &'b mut [f64],
    /// Algorithm 1's status (k, h, iterations, v_k, p_k, ...).
    pub tracker: TrackerStatus,
    /// Nodes Algorithm 2 integrated this cycle.
    pub preview_nodes: usize,
    /// Previewed lateral ZMP now, `p_y^prev[0]` (m).
    pub previewed_zmp_y: f64,
    /// Lateral CoM state of the preview controller `[y, ẏ, ÿ]` (m, m/s, m/s²).
    pub lateral_com: [f64; 3],
    /// Reference CoM of this cycle `[x, y, z]` (m): the pattern's x and z,
    /// the preview controller's y.
    pub com_ref: [f64; 3],
    /// Reference ZMP `[p_k, c·y]` (m).
    pub zmp_ref: [f64; 2],
    /// Commanded pelvis (root link) position (m).
    pub base_position: [f64; 3],
    /// Support polygon `[x_min, x_max, y_min, y_max]` of the pattern (m).
    pub support: [f64; 4],
    /// The stabilizer's corrections (zero when disabled).
    pub stabilizer: StabilizerOutput,
    /// Height offsets of the left and right sole targets from the foot force
    /// control (m; [`crate::foot_force_control`]; zero when it is off).
    pub foot_height_offset: [f64; 2],
    /// IK status of the left and right leg.
    pub ik_status: [IkStatus; 2],
    /// Remaining sole position error of each leg's IK (m).
    pub ik_error: [f64; 2],
    /// Newton iterations of the IK this cycle (both legs).
    pub ik_iterations: usize,
    /// The anchor `a` added to the measured CoM and ZMP (m, x and y;
    /// [`crate::sole_anchor`]; zero without [`GaitInput::sole_position`]).
    pub sole_anchor: [f64; 2],
    /// The CoM bias in effect this cycle (m, x and y; [`crate::com_bias`]):
    /// zero during the calibration and without it, then the calibrated `b`
    /// faded in (x one cycle behind y: it corrects the readings before the
    /// bias is updated).
    pub com_bias: [f64; 2],
    /// Degraded modes.
    pub flags: GaitFlags,
}

impl<'b> GaitOutput<'b> {
    /// An output writing its joint targets into `q` (length `n_joints`).
    pub fn new(q: &'b mut [f64]) -> Self {
        Self {
            q,
            tracker: TrackerStatus::default(),
            preview_nodes: 0,
            previewed_zmp_y: 0.0,
            lateral_com: [0.0; 3],
            com_ref: [0.0; 3],
            zmp_ref: [0.0; 2],
            base_position: [0.0; 3],
            support: [0.0; 4],
            stabilizer: StabilizerOutput::default(),
            foot_height_offset: [0.0; 2],
            ik_status: [IkStatus::Converged; 2],
            ik_error: [0.0; 2],
            ik_iterations: 0,
            sole_anchor: [0.0; 2],
            com_bias: [0.0; 2],
            flags: GaitFlags::default(),
        }
    }
}

/// The pattern node interpolated at `(k, h)` (line 24 applied to every
/// per-node quantity).
#[derive(Debug, Clone, Copy)]
struct Reference {
    base: Vector3<f64>,
    com: Vector3<f64>,
    q: [[f64; 6]; 2],
    feet: [(Vector3<f64>, f64, Contact); 2],
}

/// What the IK part of the merge did.
#[derive(Debug, Clone, Copy)]
struct MergeReport {
    status: [IkStatus; 2],
    error: [f64; 2],
    iterations: usize,
}

/// The measured trunk tilt the merge compensates on the swing legs, each
/// reading times its gain (rad; module docs).
#[derive(Debug, Clone, Copy)]
struct SwingTilt {
    /// [`GaitSettings::swing_pitch_gain`] × [`GaitInput::base_pitch`].
    pitch: f64,
    /// [`GaitSettings::swing_roll_gain`] × [`GaitInput::base_roll`].
    roll: f64,
}

/// A trunk pitch or roll reading the merge may use: [`plausible`] and within
/// ±π/2 (beyond, the Euler pitch is not defined and the trunk is upside down).
fn tilt_reading_valid(angle: f64) -> bool {
    plausible(angle) && angle.abs() <= core::f64::consts::FRAC_PI_2
}

/// The per-cycle gait controller of the module docs.
#[derive(Debug)]
pub struct GaitController<'a> {
    settings: GaitSettings,
    robot: GaitRobot,
    pattern: GaitPattern<'a>,
    tracker: SqdTracker,
    previewed: PreviewedZmp,
    preview: PreviewController<&'a [f64]>,
    window: &'a mut [f64],
    py_star: &'a [f64],
    stabilizer: Stabilizer,
    foot_force: Option<FootForceControl>,
    q_legs: [[f64; 6]; 2],
    anchor: SoleAnchor,
    com_bias: ComBias,
    /// The faded-in CoM bias of the last cycle (m, x and y).
    com_bias_applied: [f64; 2],
    /// Bound of the preview controller's ZMP (m, y) from the last cycle's
    /// support polygon ([`GaitSettings::zmp_command_margin`]).
    lateral_zmp_range: Option<[f64; 2]>,
    /// The pattern's sole positions (m, x and y) of the last cycle's targets.
    planned_soles: [[f64; 2]; 2],
}

/// Horizontal positions of a node's soles (m).
fn sole_xy(node: &PatternNode) -> [[f64; 2]; 2] {
    let xy = |i: usize| [node.feet[i].position.x, node.feet[i].position.y];
    [xy(0), xy(1)]
}

fn lerp(a: f64, b: f64, h: f64) -> f64 {
    (1.0 - h) * a + h * b
}

impl<'a> GaitController<'a> {
    /// Validates everything and computes the preview gains (a DARE; not
    /// real-time, call once before the loop).
    ///
    /// Errors: invalid settings, a pattern whose arrays disagree in length
    /// (`v_star`, `px_star`, `nodes` must all have `N + 1 >= 2` entries) or
    /// hold non-finite values, leg joint indices `>= n_joints`, workspace
    /// buffers of the wrong length (see [`WorkspaceSizes`]), Riccati failures.
    pub fn new(
        settings: GaitSettings,
        robot: GaitRobot,
        pattern: GaitPattern<'a>,
        workspace: GaitWorkspace<'a>,
    ) -> Result<Self, Error> {
        let s = settings;
        let sqd = Sqd::new(s.dx, s.com_height, s.beta, s.eps, s.g)?;
        let n_nodes = pattern.nodes.len();
        let tracker = SqdTracker::new(sqd, s.tracker, pattern.v_star, pattern.px_star)?;
        Error::check_len("nodes", pattern.v_star.len(), n_nodes)?;
        for (k, node) in pattern.nodes.iter().enumerate() {
            let finite = node.x.is_finite()
                && node.base_z.is_finite()
                && node.com.iter().all(|v| v.is_finite())
                && node.zmp_y.is_finite()
                && node.q.iter().flatten().all(|v| v.is_finite())
                && node
                    .feet
                    .iter()
                    .all(|f| f.pitch.is_finite() && f.position.iter().all(|v| v.is_finite()));
            if !finite {
                return Err(Error::NonFinite {
                    name: "nodes",
                    index: k,
                });
            }
        }
        s.ik.validate()?;
        let leg_joints = robot.leg_joints.as_flattened();
        for (i, &j) in leg_joints.iter().enumerate() {
            if j >= robot.n_joints {
                return Err(Error::OutOfRange {
                    name: "leg_joints",
                    value: j as f64,
                    min: 0.0,
                    max: robot.n_joints as f64 - 1.0,
                    bounds: Bounds::Closed,
                });
            }
            // Two leg joints on one index: one target would overwrite the other.
            if leg_joints[..i].contains(&j) {
                return Err(Error::Duplicate {
                    name: "leg_joints",
                    value: j,
                });
            }
        }
        Error::check_positive("sole_half_width", s.sole_half_width)?;
        if let Some(m) = s.zmp_command_margin {
            Error::check_range("zmp_command_margin", m, &(0.0..=1.0))?;
        }
        if let Some(a) = s.rolling_edge_angle {
            Error::check_range("rolling_edge_angle", a, &(0.0..=1.0))?;
        }
        Error::check_range("swing_pitch_gain", s.swing_pitch_gain, &(0.0..=1.0))?;
        Error::check_range("swing_roll_gain", s.swing_roll_gain, &(0.0..=1.0))?;
        Error::check_at_least("stretched_knee_band", s.stretched_knee_band, 0.0)?;
        Error::check_positive("fall_com_error", s.fall_com_error)?;
        let com_bias_window = match s.com_bias_calibration {
            Some(t) => {
                Error::check_positive("com_bias_calibration", t)?;
                Error::check_range("com_bias_calibration", t, &(0.0..=MAX_COM_BIAS_CALIBRATION))?;
                // dt was checked positive by the tracker: at least one cycle.
                libm::round(t / s.tracker.dt).max(1.0) as usize
            }
            None => 0,
        };
        Error::check_positive("ik_accept_error", s.ik_accept_error)?;
        Error::check_positive("sole.toe", robot.sole.toe)?;
        Error::check_positive("sole.heel", robot.sole.heel)?;
        // Under the names of these settings (preview_gains would call them
        // horizon, qe and r).
        Error::check_range("preview_horizon", s.preview_horizon, &(0.0..=f64::MAX))?;
        Error::check_positive("preview_qe", s.preview_qe)?;
        Error::check_positive("preview_r", s.preview_r)?;

        let sizes = WorkspaceSizes::new(n_nodes, s.tracker.dt, s.preview_horizon)?;
        Error::check_len(
            "preview_gains",
            sizes.preview_gains,
            workspace.preview_gains.len(),
        )?;
        Error::check_len(
            "previewed_zmp",
            sizes.previewed_zmp,
            workspace.previewed_zmp.len(),
        )?;
        Error::check_len("py_star", sizes.py_star, workspace.py_star.len())?;

        let params = PreviewParams {
            com_height: s.com_height,
            dt: s.tracker.dt,
            horizon: s.preview_horizon,
            qe: s.preview_qe,
            r: s.preview_r,
            g: s.g,
        };
        let gains = preview_gains(&params, workspace.preview_gains)?;
        let gp: &'a [f64] = workspace.preview_gains;
        let mut preview = PreviewController::new(gains, gp)?;
        let first = pattern.nodes.first().copied().unwrap_or_default();
        preview.reset([first.com.y, 0.0, 0.0])?;
        for (dst, node) in workspace.py_star.iter_mut().zip(pattern.nodes) {
            *dst = node.zmp_y;
        }
        let py_star: &'a [f64] = workspace.py_star;
        let previewed = PreviewedZmp::new(sqd, s.tracker.dt, s.preview_horizon)?
            .with_terminal_ramp(s.tracker.terminal_ramp_nodes);
        let stabilizer = Stabilizer::new(StabilizerSettings {
            com_height: s.com_height,
            g: s.g,
            dt: s.tracker.dt,
            ..s.stabilizer
        })?;
        let foot_force = s
            .foot_force_control
            .map(|f| FootForceControl::new(f, robot.sole, s.tracker.dt, s.stabilizer.contact_force))
            .transpose()?;
        Ok(Self {
            settings,
            robot,
            pattern,
            tracker,
            previewed,
            preview,
            window: workspace.previewed_zmp,
            py_star,
            stabilizer,
            foot_force,
            q_legs: first.q,
            anchor: SoleAnchor::new(),
            com_bias: ComBias::new(com_bias_window),
            com_bias_applied: [0.0; 2],
            lateral_zmp_range: None,
            planned_soles: sole_xy(&first),
        })
    }

    /// The settings.
    pub fn settings(&self) -> &GaitSettings {
        &self.settings
    }

    /// Returns to the state before the first cycle (the walk starts again
    /// from node 0; the preview gains are kept).
    pub fn reset(&mut self) {
        self.tracker.reset();
        self.stabilizer.reset();
        if let Some(f) = self.foot_force.as_mut() {
            f.reset();
        }
        let first = self.pattern.nodes.first().copied().unwrap_or_default();
        // The node values were checked finite by `new`, so this cannot fail.
        let _ = self.preview.reset([first.com.y, 0.0, 0.0]);
        self.q_legs = first.q;
        self.anchor.reset();
        self.com_bias.reset();
        self.com_bias_applied = [0.0; 2];
        self.lateral_zmp_range = None;
        // The command range follows the support of the last cycle: none yet.
        let _ = self.tracker.set_zmp_command_range(None);
        self.planned_soles = sole_xy(&first);
    }

    /// Algorithm 1's tracker (its state: k, t_k, v_k).
    pub fn tracker(&self) -> &SqdTracker {
        &self.tracker
    }

    /// The previewed lateral ZMP window of the last cycle (m), `L + 1`.
    pub fn previewed_zmp(&self) -> &[f64] {
        self.window
    }

    /// `true` once Algorithm 1 has reached the last node.
    pub fn finished(&self) -> bool {
        self.tracker.state().finished
    }

    /// The pattern node at `(k, h)`: `(1 − h) node_k + h node_{k+1}`.
    fn reference(&self, k: usize, h: f64) -> Reference {
        let nodes = self.pattern.nodes;
        let a = nodes.get(k).or(nodes.last()).copied().unwrap_or_default();
        let b = nodes.get(k + 1).copied().unwrap_or(a);
        let v3 = |u: &Vector3<f64>, w: &Vector3<f64>| u * (1.0 - h) + w * h;
        let foot = |i: usize| {
            let (fa, fb) = (&a.feet[i], &b.feet[i]);
            let contact = if h < 0.5 { fa.contact } else { fb.contact };
            (
                v3(&fa.position, &fb.position),
                lerp(fa.pitch, fb.pitch, h),
                contact,
            )
        };
        let mut q = [[0.0; 6]; 2];
        for (leg, out) in q.iter_mut().enumerate() {
            for (j, o) in out.iter_mut().enumerate() {
                *o = lerp(a.q[leg][j], b.q[leg][j], h);
            }
        }
        Reference {
            base: Vector3::new(lerp(a.x, b.x, h), 0.0, lerp(a.base_z, b.base_z, h)),
            com: v3(&a.com, &b.com),
            q,
            feet: [foot(0), foot(1)],
        }
    }

    /// Support polygon `[x_min, x_max, y_min, y_max]` of the loaded feet
    /// (both feet when the pattern has neither loaded); along x a sole
    /// rolling on an edge counts as that edge
    /// ([`GaitSettings::rolling_edge_angle`]).
    fn support(&self, r: &Reference) -> [f64; 4] {
        let sole = self.robot.sole;
        let w = self.settings.sole_half_width;
        let mut b = [
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        let any = r.feet.iter().any(|f| f.2 != Contact::Swing);
        for (p, pitch, contact) in r.feet.iter() {
            if any && *contact == Contact::Swing {
                continue;
            }
            let (x_min, x_max) = sole_extent_x(
                p.x,
                *pitch,
                *contact,
                &sole,
                self.settings.rolling_edge_angle,
            );
            b[0] = b[0].min(x_min);
            b[1] = b[1].max(x_max);
            b[2] = b[2].min(p.y - w);
            b[3] = b[3].max(p.y + w);
        }
        b
    }

    /// One control cycle (module docs): reads `input`, writes the joint
    /// targets and the status into `out`. Allocation-free, bounded, never
    /// panics; `out.q` must have length `n_joints` (otherwise nothing is
    /// written to it and `flags.internal_error` is set).
    pub fn step(&mut self, input: &GaitInput, out: &mut GaitOutput<'_>) {
        let mut flags = GaitFlags {
            sensor_invalid: !(input.com.iter().all(|v| plausible(*v))
                && input.com_velocity.iter().all(|v| plausible(*v))
                && input.zmp.iter().all(|v| plausible(*v))
                && input.foot_force.iter().all(|v| plausible(*v))
                && input
                    .sole_position
                    .is_none_or(|s| s.iter().flatten().all(|v| plausible(*v)))
                && input.base_pitch.is_none_or(tilt_reading_valid)
                && input.base_roll.is_none_or(tilt_reading_valid)),
            ..GaitFlags::default()
        };
        if out.q.len() != self.robot.n_joints {
            out.flags = GaitFlags {
                internal_error: true,
                ..flags
            };
            return;
        }
        // The CoM and ZMP relative to the loaded soles, on the pattern's soles.
        let anchor = match input.sole_position {
            Some(soles) => self.anchor.update(
                &self.planned_soles,
                &soles,
                &input.foot_force,
                self.settings.stabilizer.contact_force,
            ),
            None => [0.0; 2],
        };
        // The sagittal CoM bias is a sensor offset (com_bias.rs).
        let bias_x = self.com_bias_applied[0];
        let com = [
            input.com[0] + anchor[0] - bias_x,
            input.com[1] + anchor[1],
            input.com[2],
        ];
        let zmp = [input.zmp[0] + anchor[0] - bias_x, input.zmp[1] + anchor[1]];

        // Algorithm 1.
        let pattern = self.pattern;
        let status = match self.tracker.step(
            pattern.v_star,
            pattern.px_star,
            input.com_velocity[0],
            zmp[0],
        ) {
            Ok(st) => st,
            Err(_) => {
                flags.internal_error = true;
                self.hold(out, flags);
                return;
            }
        };
        let tf = status.flags;
        flags.tracker_saturated =
            tf.speed_error_saturated || tf.zmp_error_saturated || tf.iteration_limited;
        let state = *self.tracker.state();
        let mut reference = self.reference(state.k, state.h);

        // Algorithm 2 and the cart-table preview controller.
        let lateral = PatternView::new(pattern.v_star, pattern.px_star, self.py_star)
            .and_then(|view| {
                self.previewed.compute(
                    &view,
                    &PreviewStart {
                        k: state.k,
                        t_k: state.node_time,
                        v_k: state.speed,
                        t_now: status.t,
                    },
                    self.window,
                )
            })
            .and_then(|info| {
                self.preview
                    .step_within(self.window, self.lateral_zmp_range)
                    .map(|st| (info, st))
            });
        let (info, lateral) = match lateral {
            Ok(v) => v,
            Err(_) => {
                flags.internal_error = true;
                self.hold(out, flags);
                return;
            }
        };

        // Stabilizer.
        let h = state.h;
        let speed_ref = if status.finished {
            0.0
        } else {
            lerp(status.speed, status.next_speed, h)
        };
        let com_ref = [reference.com.x, lateral.state[0], reference.com.z];
        let zmp_ref = [status.zmp, lateral.zmp];
        let support = self.support(&reference);
        // The support box as the biased feedback sees it (com_bias.rs: the
        // measured x is less the bias, so the soles are too).
        let support_seen = [
            support[0] - bias_x,
            support[1] - bias_x,
            support[2],
            support[3],
        ];
        if let Some(m) = self.settings.zmp_command_margin {
            // For the next cycle.
            let range = shrunk_range(support_seen[0], support_seen[1], m);
            if self.tracker.set_zmp_command_range(Some(range)).is_err() {
                flags.internal_error = true;
            }
            self.lateral_zmp_range = Some(shrunk_range(support[2], support[3], m));
        }
        let stab_in = StabilizerInput {
            com_ref: [com_ref[0], com_ref[1]],
            com_velocity_ref: [speed_ref, lateral.state[1]],
            zmp_ref,
            com: [com[0], com[1]],
            com_velocity: [input.com_velocity[0], input.com_velocity[1]],
            zmp,
            foot_force: input.foot_force,
            support: support_seen,
        };
        let mut stab = StabilizerOutput::default();
        let mut foot_height = [0.0; 2];
        if self.settings.stabilizer_enabled {
            self.stabilizer.step(&stab_in, &mut stab);
            flags.stabilizer_saturated =
                stab.zmp_saturated || stab.com_saturated || stab.ankle_saturated;
            if let Some(control) = self.foot_force.as_mut() {
                let f = control.step(&FootForceInput {
                    // In the frame of the biased feedback, as zmp_ref is.
                    sole_x: reference.feet.map(|(p, _, _)| p.x - bias_x),
                    double_support: reference.feet.iter().all(|f| f.2 != Contact::Swing),
                    zmp_ref: stab.zmp_desired[0],
                    foot_force: input.foot_force,
                });
                foot_height = f.height_offset;
                flags.stabilizer_saturated |= f.saturated;
            }
        }
        for (foot, dz) in reference.feet.iter_mut().zip(foot_height) {
            foot.0.z += dz;
        }
        let err = [
            com[0] - com_ref[0],
            com[1] - com_ref[1],
            com[2] - com_ref[2],
        ];
        flags.fall_detected = err
            .iter()
            .any(|e| e.is_finite() && e.abs() > self.settings.fall_com_error);

        // Calibrated relative to the loaded soles only: in the world frame a
        // robot standing off the pattern's origin would read as a CoM bias.
        let bias_error = if input.sole_position.is_some() {
            [err[0], err[1]]
        } else {
            [f64::NAN; 2]
        };
        self.com_bias_applied = self.com_bias.update(bias_error);

        // Merge: shift the pelvis, keep the soles, re-solve the legs.
        let shift = Vector3::new(
            stab.com_offset[0],
            lateral.state[0] - reference.com.y + stab.com_offset[1] - self.com_bias_applied[1],
            0.0,
        );
        let ankle = [stab.ankle_left, stab.ankle_right];
        let tilt = |gain: f64, reading: Option<f64>| {
            gain * reading.filter(|a| tilt_reading_valid(*a)).unwrap_or(0.0)
        };
        let swing_tilt = SwingTilt {
            pitch: tilt(self.settings.swing_pitch_gain, input.base_pitch),
            roll: tilt(self.settings.swing_roll_gain, input.base_roll),
        };
        let (base, ik) = self.merge(&reference, shift, ankle, swing_tilt);
        self.planned_soles = [0, 1].map(|i| [reference.feet[i].0.x, reference.feet[i].0.y]);
        // A swing sole a little off its target is harmless; a loaded one is not.
        flags.ik_degraded = (0..2).any(|i| {
            reference.feet[i].2 != Contact::Swing
                && (ik.error[i].is_nan() || ik.error[i] > self.settings.ik_accept_error)
        });

        self.write_targets(out.q);
        out.tracker = status;
        out.preview_nodes = info.nodes;
        out.previewed_zmp_y = self.window.first().copied().unwrap_or(0.0);
        out.lateral_com = lateral.state;
        out.com_ref = com_ref;
        out.zmp_ref = zmp_ref;
        out.base_position = [base.x, base.y, base.z];
        out.support = support;
        out.stabilizer = stab;
        out.foot_height_offset = foot_height;
        out.ik_status = ik.status;
        out.ik_error = ik.error;
        out.ik_iterations = ik.iterations;
        out.sole_anchor = anchor;
        out.com_bias = [bias_x, self.com_bias_applied[1]];
        out.flags = flags;
    }

    /// The joint targets of the leg angles `self.q_legs`: every other joint
    /// held at 0 ([`GaitRobot::n_joints`]).
    fn write_targets(&self, q: &mut [f64]) {
        q.fill(0.0);
        for (leg, idx) in self.robot.leg_joints.iter().enumerate() {
            for (j, &i) in idx.iter().enumerate() {
                if let Some(slot) = q.get_mut(i) {
                    *slot = self.q_legs[leg][j];
                }
            }
        }
    }

    /// Writes the previous targets and the flags (a failed cycle); the other
    /// outputs keep what the caller's `out` held.
    fn hold(&self, out: &mut GaitOutput<'_>, flags: GaitFlags) {
        self.write_targets(out.q);
        out.com_bias = self.com_bias_applied;
        out.flags = flags;
    }

    /// The IK part of the merge (module docs). Updates `self.q_legs` (kept
    /// unchanged for a leg whose solve errs) and returns the pelvis position,
    /// the IK status per leg and the Newton iterations used.
    fn merge(
        &mut self,
        r: &Reference,
        shift: Vector3<f64>,
        ankle: [[f64; 2]; 2],
        swing_tilt: SwingTilt,
    ) -> (Vector3<f64>, MergeReport) {
        let ik = self.settings.ik;
        let base_xy = Vector3::new(r.base.x + shift.x, r.base.y + shift.y, 0.0);
        // Sole targets relative to the pelvis moved down to z = 0 (world axes;
        // the pelvis is upright).
        let sole = |i: usize| {
            let (p, pitch, _) = r.feet[i];
            let rot = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), pitch + ankle[i][0])
                * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), ankle[i][1]);
            Isometry3::from_parts(Translation3::from(p - base_xy), rot)
        };
        let targets = [sole(0), sole(1)];
        let mut report = MergeReport {
            status: [IkStatus::MaxIterations; 2],
            error: [f64::INFINITY; 2],
            iterations: 0,
        };
        let band = self.settings.stretched_knee_band;
        let loaded = |i: usize| r.feet[i].2 != Contact::Swing;
        let stretched =
            |i: usize| loaded(i) && r.q[i][KNEE] <= self.robot.legs[i].knee_stretched() + band;
        // Every loaded leg: the height at which it is exactly stretched, an
        // upper bound of the pelvis height (higher, the leg cannot reach).
        let mut z_reach = f64::INFINITY;
        let mut solved = [None, None];
        for i in 0..2 {
            if !loaded(i) {
                continue;
            }
            let mut q = self.q_legs[i];
            let mut zi = r.base.z;
            if let Ok(rep) = self.robot.legs[i].inverse_stretched(&targets[i], &mut q, &mut zi, &ik)
            {
                report.iterations += rep.iterations;
                if zi.is_finite() && q.iter().all(|v| v.is_finite()) {
                    solved[i] = Some((q, zi, rep));
                    z_reach = z_reach.min(zi);
                }
            }
        }
        // A stretched support leg sets the height exactly (it may rise above
        // the pattern's); otherwise the pattern's height, lowered if a loaded
        // leg could not reach.
        let mut z = if stretched(0) || stretched(1) {
            z_reach
        } else {
            r.base.z.min(z_reach)
        };
        if !z.is_finite() {
            z = r.base.z;
        }
        for i in 0..2 {
            match solved[i] {
                // The leg that sets the height keeps its stretched solution.
                Some((q, zi, rep)) if zi == z => {
                    self.q_legs[i] = q;
                    report.status[i] = rep.status;
                    report.error[i] = rep.position_error;
                }
                _ => {
                    let mut target = targets[i];
                    target.translation.vector.z -= z;
                    if !loaded(i) && swing_tilt.pitch != 0.0 {
                        // Into the measured, pitched pelvis frame.
                        let pelvis =
                            UnitQuaternion::from_axis_angle(&Vector3::y_axis(), swing_tilt.pitch);
                        target = Isometry3::from_parts(Translation3::identity(), pelvis.inverse())
                            * target;
                    }
                    if !loaded(i) && swing_tilt.roll != 0.0 {
                        // Level in the world: the orientation in the rolled
                        // pelvis frame (after the pitch, as in the z-y-x
                        // Euler order), the position in the upright one.
                        target.rotation =
                            UnitQuaternion::from_axis_angle(&Vector3::x_axis(), -swing_tilt.roll)
                                * target.rotation;
                    }
                    let mut q = self.q_legs[i];
                    match self.robot.legs[i].inverse(&target, &mut q, &ik) {
                        Ok(rep) if q.iter().all(|v| v.is_finite()) => {
                            report.iterations += rep.iterations;
                            report.status[i] = rep.status;
                            report.error[i] = rep.position_error;
                            self.q_legs[i] = q;
                        }
                        // Keep the previous angles; the error stays infinite.
                        _ => {}
                    }
                }
            }
        }
        (Vector3::new(base_xy.x, base_xy.y, z), report)
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use std::vec;
    use std::vec::Vec;

    use super::*;
    use crate::commands::StepPlan as SagittalPlan;
    use crate::ddp::{optimize_pattern, DdpSettings, DdpWorkspace};
    use crate::kinematics::LegJoint;
    use crate::mass_model::{MassFrame, MassModel, PointMass};
    use crate::walking_pattern::{generate, Biped, FootstepPlan};

    /// The built-in humanoid's legs (crates/sqd-sim/robots/README.md):
    /// hip yaw-roll-pitch at (0, ±0.095, 0), thigh 0.39 m, shank 0.36 m,
    /// ankle pitch-roll, sole 0.108 m below the ankle.
    fn legs() -> [Leg; 2] {
        let leg = |y: f64| {
            let j = |x: f64, y: f64, z: f64, axis: Vector3<f64>| LegJoint {
                origin: Isometry3::translation(x, y, z),
                axis: nalgebra::Unit::new_normalize(axis),
            };
            Leg::new(
                [
                    j(0.0, y, 0.0, Vector3::z()),
                    j(0.0, 0.0, 0.0, Vector3::x()),
                    j(0.0, 0.0, 0.0, Vector3::y()),
                    j(0.0, 0.0, -0.39, Vector3::y()),
                    j(0.0, 0.0, -0.36, Vector3::y()),
                    j(0.0, 0.0, 0.0, Vector3::x()),
                ],
                Isometry3::translation(0.0, 0.0, -0.108),
                0.0,
            )
            .unwrap()
        };
        [leg(0.095), leg(-0.095)]
    }

    fn masses() -> Vec<PointMass> {
        let base = |m: f64, x: f64, y: f64, z: f64| PointMass {
            frame: MassFrame::Base,
            mass: m,
            com: Vector3::new(x, y, z),
        };
        let mut v = vec![
            base(10.0, 0.0, 0.0, 0.05),
            base(17.2, 0.0, 0.0, 0.38),
            base(3.0, 0.0, 0.0, 0.733),
            base(4.0, 0.0, 0.22, 0.28),
            base(4.0, 0.0, -0.22, 0.28),
        ];
        for leg in 0..2 {
            for (joint, m, z) in [
                (0, 1.0, 0.0),
                (1, 1.2, 0.0),
                (2, 5.0, -0.17),
                (3, 3.0, -0.15),
                (4, 0.6, 0.0),
                (5, 1.3, -0.07),
            ] {
                v.push(PointMass {
                    frame: MassFrame::Leg { leg, joint },
                    mass: m,
                    com: Vector3::new(0.0, 0.0, z),
                });
            }
        }
        v
    }

    struct Walk {
        nodes: Vec<PatternNode>,
        v: Vec<f64>,
        p: Vec<f64>,
        com_height: f64,
    }

    /// The paper's walk: the kinematic pattern of three 0.5 m steps and its
    /// DDP speed/ZMP (eq 9).
    fn walk() -> Walk {
        let masses = masses();
        let biped = Biped {
            legs: legs(),
            sole: SoleGeometry {
                toe: 0.125,
                heel: 0.125,
            },
            masses: MassModel::new(&masses).unwrap(),
        };
        let plan = FootstepPlan::default();
        let n = plan.validate().unwrap();
        let mut nodes = vec![PatternNode::default(); n + 1];
        let summary = generate(&biped, &plan, &IkSettings::default(), &mut nodes).unwrap();
        assert_eq!(summary.unreachable_nodes, 0);
        let sag = SagittalPlan::default();
        let mut x = vec![0.0; n + 1];
        let mut p_cmd = vec![0.0; n + 1];
        let mut v_cmd = vec![0.0; n + 1];
        sag.commands(&mut x, &mut p_cmd, &mut v_cmd).unwrap();
        let sqd = Sqd::new(0.001, summary.com_height, 1.0, 0.005, 9.81).unwrap();
        let mut buf = vec![0.0; DdpWorkspace::required_len(n)];
        let mut ws = DdpWorkspace::new(&mut buf, n).unwrap();
        optimize_pattern(&sqd, &p_cmd, &v_cmd, None, &DdpSettings::default(), &mut ws).unwrap();
        let mut p = ws.p().to_vec();
        p.push(p_cmd[n]);
        Walk {
            nodes,
            v: ws.v().to_vec(),
            p,
            com_height: summary.com_height,
        }
    }

    fn robot() -> GaitRobot {
        GaitRobot {
            legs: legs(),
            leg_joints: [[0, 1, 2, 3, 4, 5], [6, 7, 8, 9, 10, 11]],
            n_joints: 12,
            sole: SoleGeometry {
                toe: 0.125,
                heel: 0.125,
            },
        }
    }

    /// With sensors that report exactly the reference, the controller walks
    /// the pattern to its end: soles where the pattern puts them, stretched
    /// support knees exactly stretched, the pelvis shifted by the lateral CoM.
    #[test]
    fn ideal_sensors_reproduce_the_pattern_with_the_lateral_sway() {
        run_ideal(false);
    }

    /// The same with the stabilizer on, and the sensors of a stiff robot
    /// (CoM moved by the commanded offset, ZMP lagging the desired one by
    /// 10 ms): the merge still keeps the loaded soles in place and the single
    /// support knee stretched, and the corrections are active but small: the
    /// ankles act, no cycle drives an offset to its limit.
    #[test]
    fn with_the_stabilizer_the_merge_keeps_the_soles_and_its_limits() {
        run_ideal(true);
    }

    /// Ideal sensors of a stiff position-controlled robot for the next cycle:
    /// the CoM is where the commanded pelvis puts it (reference plus the
    /// stabilizer's offset), the ZMP the desired one, lagging.
    fn ideal_sensors(out: &GaitOutput<'_>, input: &mut GaitInput, stabilizer: bool) {
        let d = out.stabilizer.com_offset;
        input.com = [out.com_ref[0] + d[0], out.com_ref[1] + d[1], out.com_ref[2]];
        let zmp_target = if stabilizer {
            out.stabilizer.zmp_desired
        } else {
            out.zmp_ref
        };
        input.com_velocity = [
            lerp(out.tracker.speed, out.tracker.next_speed, out.tracker.h),
            out.lateral_com[1],
            0.0,
        ];
        // The measured ZMP lags the commanded one (servo and structure,
        // 10 ms): with an instantaneous ZMP, eq 12 with K_zmp = −1.5 would
        // feed p_k straight back with gain −1.5 per cycle (p_k ≈ p_cmd at
        // speed, since A = −(dx/v)ω² is small) and oscillate.
        let a = 0.002 / 0.01;
        for (z, r) in input.zmp.iter_mut().zip(zmp_target) {
            *z += a * (r - *z);
        }
    }

    /// Where the joint targets of `out` put the soles (m, x and y).
    fn commanded_soles(out: &GaitOutput<'_>, legs: &[Leg; 2]) -> [[f64; 2]; 2] {
        let b = out.base_position;
        let base = Isometry3::translation(b[0], b[1], b[2]);
        [0, 1].map(|leg| {
            let q: [f64; 6] = core::array::from_fn(|j| out.q[6 * leg + j]);
            let p = (base * legs[leg].forward(&q)).translation.vector;
            [p.x, p.y]
        })
    }

    /// Bad settings and robot descriptions are typed errors naming the field.
    #[test]
    fn bad_settings_are_rejected_naming_them() {
        let w = walk();
        let sizes = WorkspaceSizes::new(w.nodes.len(), 0.002, 1.6).unwrap();
        let pattern = GaitPattern {
            v_star: &w.v,
            px_star: &w.p,
            nodes: &w.nodes,
        };
        let build = |settings: GaitSettings, robot: GaitRobot| {
            let (mut gp, mut window, mut py) = (
                vec![0.0; sizes.preview_gains],
                vec![0.0; sizes.previewed_zmp],
                vec![0.0; sizes.py_star],
            );
            let ws = GaitWorkspace {
                preview_gains: &mut gp,
                previewed_zmp: &mut window,
                py_star: &mut py,
            };
            GaitController::new(settings, robot, pattern, ws).map(|_| ())
        };
        let good = GaitSettings::new(w.com_height);
        assert_eq!(build(good, robot()), Ok(()));
        let name_of = |e: Error| match e {
            Error::OutOfRange { name, .. }
            | Error::NonFinite { name, .. }
            | Error::Duplicate { name, .. } => name,
            other => panic!("{other:?}"),
        };
        for bad in [0.0, -0.4, MAX_COM_BIAS_CALIBRATION + 0.1] {
            let s = GaitSettings {
                com_bias_calibration: Some(bad),
                ..good
            };
            let e = build(s, robot()).unwrap_err();
            assert!(matches!(e, Error::OutOfRange { .. }), "{bad}: {e:?}");
            assert_eq!(name_of(e), "com_bias_calibration");
        }
        for bad in [f64::NAN, f64::INFINITY] {
            let s = GaitSettings {
                com_bias_calibration: Some(bad),
                ..good
            };
            let e = build(s, robot()).unwrap_err();
            assert!(matches!(e, Error::NonFinite { .. }), "{bad}: {e:?}");
        }
        // The longest calibration is accepted: the bound is inclusive.
        let longest = GaitSettings {
            com_bias_calibration: Some(MAX_COM_BIAS_CALIBRATION),
            ..good
        };
        assert_eq!(build(longest, robot()), Ok(()));
        type Spoil = fn(&mut IkSettings);
        let ik_cases: [(Spoil, &str); 6] = [
            (|ik| ik.max_iterations = 0, "ik.max_iterations"),
            (
                |ik| ik.max_iterations = crate::kinematics::MAX_IK_ITERATIONS + 1,
                "ik.max_iterations",
            ),
            (|ik| ik.tolerance = 0.0, "ik.tolerance"),
            (|ik| ik.tolerance = f64::NAN, "ik.tolerance"),
            (|ik| ik.max_step = -0.1, "ik.max_step"),
            (|ik| ik.damping = f64::INFINITY, "ik.damping"),
        ];
        for (spoil, name) in ik_cases {
            let mut s = good;
            spoil(&mut s.ik);
            assert_eq!(name_of(build(s, robot()).unwrap_err()), name);
        }
        let mut twice = robot();
        twice.leg_joints[1][0] = twice.leg_joints[0][3];
        assert_eq!(
            build(good, twice),
            Err(Error::Duplicate {
                name: "leg_joints",
                value: 3
            })
        );
        let preview_cases: [(GaitSettings, &str); 4] = [
            (
                GaitSettings {
                    preview_horizon: -1.0,
                    ..good
                },
                "preview_horizon",
            ),
            (
                GaitSettings {
                    preview_horizon: f64::NAN,
                    ..good
                },
                "preview_horizon",
            ),
            (
                GaitSettings {
                    preview_qe: 0.0,
                    ..good
                },
                "preview_qe",
            ),
            (
                GaitSettings {
                    preview_r: f64::INFINITY,
                    ..good
                },
                "preview_r",
            ),
        ];
        for (s, name) in preview_cases {
            assert_eq!(name_of(build(s, robot()).unwrap_err()), name);
        }
        for bad in [-0.01, 1.5, f64::NAN] {
            let s = GaitSettings {
                rolling_edge_angle: Some(bad),
                ..good
            };
            assert_eq!(
                name_of(build(s, robot()).unwrap_err()),
                "rolling_edge_angle"
            );
            let s = GaitSettings {
                swing_pitch_gain: bad,
                ..good
            };
            assert_eq!(name_of(build(s, robot()).unwrap_err()), "swing_pitch_gain");
            let s = GaitSettings {
                swing_roll_gain: bad,
                ..good
            };
            assert_eq!(name_of(build(s, robot()).unwrap_err()), "swing_roll_gain");
        }
        let mut outside = robot();
        outside.leg_joints[1][5] = 12;
        assert_eq!(name_of(build(good, outside).unwrap_err()), "leg_joints");
    }

    /// Translation invariance from the sole anchor: a robot standing 1 cm
    /// behind and 5 mm left of its footprints (CoM, ZMP and soles all
    /// shifted) gets the same joint targets as one on them, cycle by cycle,
    /// over the whole walk; in the world frame (no sole positions) the same
    /// shift changes them (the test can fail).
    #[test]
    fn the_sole_anchor_makes_the_feedback_independent_of_where_the_robot_stands() {
        let w = walk();
        let settings = GaitSettings {
            // The CoM bias calibration would read the world-frame shift as a
            // bias and remove part of it: this test is about the anchor alone.
            com_bias_calibration: None,
            ..GaitSettings::new(w.com_height)
        };
        let sizes = WorkspaceSizes::new(w.nodes.len(), 0.002, 1.6).unwrap();
        let pattern = GaitPattern {
            v_star: &w.v,
            px_star: &w.p,
            nodes: &w.nodes,
        };
        let mut bufs: [_; 3] = core::array::from_fn(|_| {
            (
                vec![0.0; sizes.preview_gains],
                vec![0.0; sizes.previewed_zmp],
                vec![0.0; sizes.py_star],
            )
        });
        let mut ctls = bufs.each_mut().map(|(gp, window, py)| {
            let ws = GaitWorkspace {
                preview_gains: gp,
                previewed_zmp: window,
                py_star: py,
            };
            GaitController::new(settings, robot(), pattern, ws).unwrap()
        });
        let shift = [-0.01, 0.005];
        let legs = legs();
        let mut input = GaitInput {
            com: [w.nodes[0].com.x, w.nodes[0].com.y, w.nodes[0].com.z],
            zmp: [w.p[0], w.nodes[0].zmp_y],
            foot_force: [300.0, 300.0],
            sole_position: Some(sole_xy(&w.nodes[0])),
            ..GaitInput::default()
        };
        let (mut max_anchored, mut max_world) = (0.0f64, 0.0f64);
        for _ in 0..20000 {
            let mut shifted = input;
            for (axis, d) in shift.iter().enumerate() {
                shifted.com[axis] += d;
                shifted.zmp[axis] += d;
            }
            shifted.sole_position = input
                .sole_position
                .map(|soles| soles.map(|s| [s[0] + shift[0], s[1] + shift[1]]));
            let world = GaitInput {
                sole_position: None,
                ..shifted
            };
            let mut q: [[f64; 12]; 3] = [[0.0; 12]; 3];
            let [qa, qb, qc] = &mut q;
            let mut outs = [
                GaitOutput::new(qa),
                GaitOutput::new(qb),
                GaitOutput::new(qc),
            ];
            for ((ctl, inp), out) in ctls
                .iter_mut()
                .zip([&input, &shifted, &world])
                .zip(&mut outs)
            {
                ctl.step(inp, out);
            }
            for j in 0..12 {
                max_anchored = max_anchored.max((outs[0].q[j] - outs[1].q[j]).abs());
                max_world = max_world.max((outs[0].q[j] - outs[2].q[j]).abs());
            }
            for (axis, d) in shift.iter().enumerate() {
                // The anchor measures the shift back out.
                let a = outs[1].sole_anchor[axis] - outs[0].sole_anchor[axis];
                assert!((a + d).abs() < 1e-12, "{a}");
            }
            let finished = outs[0].tracker.finished;
            ideal_sensors(&outs[0], &mut input, false);
            input.sole_position = Some(commanded_soles(&outs[0], &legs));
            if finished {
                break;
            }
        }
        assert!(ctls[0].finished() && ctls[1].finished());
        std::eprintln!("anchored: {max_anchored} rad, world frame: {max_world} rad");
        // Rounding only: the shift enters and leaves as ±1e-2 m sums (1e-18 m),
        // which the warm-started leg IK (stopping at a 1e-9 m residual, next
        // to the stretched knee's singularity) turns into up to ~1e-7 rad.
        assert!(
            max_anchored < 1e-6,
            "anchored targets differ by {max_anchored} rad"
        );
        assert!(
            max_world > 1e-3,
            "world-frame targets differ by only {max_world} rad"
        );
    }

    /// Walks the pattern of `w` to its end under `settings` with the ideal
    /// sensors of a stiff robot ([`ideal_sensors`]) and the trunk readings
    /// `(base_pitch, base_roll)`, calling `each` after every cycle with its
    /// output and the reference it stepped at. Returns the number of cycles.
    fn walk_ideally(
        w: &Walk,
        settings: GaitSettings,
        (base_pitch, base_roll): (Option<f64>, Option<f64>),
        mut each: impl FnMut(&GaitOutput<'_>, &Reference),
    ) -> usize {
        let stabilizer = settings.stabilizer_enabled;
        let sizes = WorkspaceSizes::new(w.nodes.len(), 0.002, 1.6).unwrap();
        let (mut gp, mut window, mut py) = (
            vec![0.0; sizes.preview_gains],
            vec![0.0; sizes.previewed_zmp],
            vec![0.0; sizes.py_star],
        );
        let pattern = GaitPattern {
            v_star: &w.v,
            px_star: &w.p,
            nodes: &w.nodes,
        };
        let ws = GaitWorkspace {
            preview_gains: &mut gp,
            previewed_zmp: &mut window,
            py_star: &mut py,
        };
        let mut ctl = GaitController::new(settings, robot(), pattern, ws).unwrap();
        let mut q = [0.0; 12];
        let mut input = GaitInput {
            com: [w.nodes[0].com.x, w.nodes[0].com.y, w.nodes[0].com.z],
            zmp: [w.p[0], w.nodes[0].zmp_y],
            foot_force: [300.0, 300.0],
            base_pitch,
            base_roll,
            ..GaitInput::default()
        };
        for cycle in 1..=20000 {
            let mut out = GaitOutput::new(&mut q);
            ctl.step(&input, &mut out);
            assert!(!out.flags.sensor_invalid && !out.flags.internal_error);
            let st = *ctl.tracker().state();
            each(&out, &ctl.reference(st.k, st.h));
            ideal_sensors(&out, &mut input, stabilizer);
            if out.tracker.finished {
                return cycle;
            }
        }
        panic!("walk not finished after 20000 cycles");
    }

    /// With a measured trunk pitch and `swing_pitch_gain` 1, the swing soles
    /// follow the pattern in the world frame: forward kinematics from the
    /// pelvis pitched by the reading puts every swing sole on its pattern
    /// pose (within the IK acceptance), while from an upright pelvis the same
    /// joint targets miss it by up to about `d·θ` (the test can fail: without
    /// the compensation the two swap).
    #[test]
    fn a_leaning_trunk_keeps_the_swing_sole_on_the_pattern() {
        let w = walk();
        let settings = GaitSettings {
            swing_pitch_gain: 1.0,
            ..GaitSettings::new(w.com_height)
        };
        let pitch = 0.01;
        let legs = legs();
        let (mut max_pitched, mut max_upright, mut swing_cycles) = (0.0f64, 0.0f64, 0);
        walk_ideally(&w, settings, (Some(pitch), None), |out, r| {
            let b = Translation3::new(
                out.base_position[0],
                out.base_position[1],
                out.base_position[2],
            );
            let pitched = Isometry3::from_parts(
                b,
                UnitQuaternion::from_axis_angle(&Vector3::y_axis(), pitch),
            );
            let upright = Isometry3::from_parts(b, UnitQuaternion::identity());
            for (leg, model) in legs.iter().enumerate() {
                if r.feet[leg].2 != Contact::Swing || out.ik_error[leg] > 1e-4 {
                    continue;
                }
                let ql: [f64; 6] = core::array::from_fn(|j| out.q[6 * leg + j]);
                let sole = model.forward(&ql);
                // Raised or lowered by the foot force control's decaying offset.
                let mut target = r.feet[leg].0;
                target.z += out.foot_height_offset[leg];
                max_pitched =
                    max_pitched.max(((pitched * sole).translation.vector - target).norm());
                max_upright =
                    max_upright.max(((upright * sole).translation.vector - target).norm());
                swing_cycles += 1;
            }
        });
        assert!(swing_cycles > 500, "{swing_cycles} swing cycles checked");
        // The IK acceptance of a converged solve.
        assert!(max_pitched < 1e-4, "pitched pelvis: {max_pitched} m");
        // A sole ~0.4 m from the hip moves by ~0.4 m · 0.01 rad.
        assert!(max_upright > 2e-3, "upright pelvis: {max_upright} m");
    }

    /// With a measured trunk roll `φ` and `swing_roll_gain` 1, the swing
    /// soles stay level: forward kinematics from the pelvis as measured gives
    /// every swing sole the orientation the merge plans for it (the
    /// pattern's, turned by the stabilizer's ankle offsets), while their
    /// positions stay on the pattern in the pelvis frame the merge solves
    /// them in (upright, or pitched with `swing_pitch_gain` 1): the roll
    /// compensation turns the sole only. With gain 0 the sole is tilted by
    /// `φ`. The case with both compensations fails if they are composed in
    /// the wrong order (the measured pelvis is `R_y(θ) R_x(φ)`, z-y-x Euler
    /// angles without the yaw).
    #[test]
    fn a_rolling_trunk_keeps_the_swing_sole_level() {
        let w = walk();
        let legs = legs();
        // (swing_pitch_gain, swing_roll_gain, pitch θ, roll φ, expected tilt).
        let cases = [
            (0.0, 1.0, 0.0, 0.03, 0.0),
            (0.0, 0.0, 0.0, 0.03, 0.03),
            (1.0, 1.0, 0.1, 0.1, 0.0),
        ];
        for (pitch_gain, roll_gain, pitch, roll, expected) in cases {
            let settings = GaitSettings {
                swing_pitch_gain: pitch_gain,
                swing_roll_gain: roll_gain,
                ..GaitSettings::new(w.com_height)
            };
            let measured = UnitQuaternion::from_euler_angles(roll, pitch, 0.0);
            let solved_in = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), pitch_gain * pitch);
            let (mut max_angle, mut max_position, mut swing_cycles) = (0.0f64, 0.0f64, 0);
            walk_ideally(&w, settings, (Some(pitch), Some(roll)), |out, r| {
                let b = Translation3::new(
                    out.base_position[0],
                    out.base_position[1],
                    out.base_position[2],
                );
                for (leg, model) in legs.iter().enumerate() {
                    let (position, sole_pitch, contact) = r.feet[leg];
                    if contact != Contact::Swing || out.ik_error[leg] > 1e-4 {
                        continue;
                    }
                    let ql: [f64; 6] = core::array::from_fn(|j| out.q[6 * leg + j]);
                    let sole = model.forward(&ql);
                    let ankle = [out.stabilizer.ankle_left, out.stabilizer.ankle_right][leg];
                    let planned =
                        UnitQuaternion::from_axis_angle(&Vector3::y_axis(), sole_pitch + ankle[0])
                            * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), ankle[1]);
                    max_angle = max_angle.max((measured * sole.rotation).angle_to(&planned));
                    let mut target = position;
                    target.z += out.foot_height_offset[leg];
                    let solved = Isometry3::from_parts(b, solved_in) * sole;
                    max_position = max_position.max((solved.translation.vector - target).norm());
                    swing_cycles += 1;
                }
            });
            let case = (pitch_gain, roll_gain);
            assert!(
                swing_cycles > 500,
                "{case:?}: {swing_cycles} swing cycles checked"
            );
            // The IK acceptance of a converged solve (its position error).
            assert!(max_position < 1e-4, "{case:?}: sole {max_position} m off");
            // A converged solve meets the orientation to well within this
            // (measured: 1e-15 rad); composing the two compensations in the
            // other order misses by about θφ, 0.01 rad here (measured).
            assert!(
                (max_angle - expected).abs() < 1e-3,
                "{case:?}: swing sole tilted by up to {max_angle} rad, not {expected}"
            );
        }
    }

    /// A sole rolling on its heel or toe by more than `rolling_edge_angle`
    /// bounds the ZMP commands at that edge: in a heel/toe double support the
    /// support box spans exactly the rear toe edge to the front heel edge
    /// (the footprints', about which the pattern rolls the soles); with
    /// `None` it spans the whole soles, rear heel to front toe.
    #[test]
    fn a_rolling_sole_supports_only_at_its_edge() {
        let w = walk();
        let plan = FootstepPlan::default();
        // The footprint under a rolling sole: the nearest multiple of the
        // step length (straight walking from x = 0).
        let footprint = |x: f64| libm::round(x / plan.step_length) * plan.step_length;
        for angle in [Some(0.01), None] {
            let settings = GaitSettings {
                rolling_edge_angle: angle,
                ..GaitSettings::new(w.com_height)
            };
            let mut checked = 0;
            walk_ideally(&w, settings, (None, None), |out, r| {
                let toe = r.feet.iter().find(|f| f.2 == Contact::Toe);
                let heel = r.feet.iter().find(|f| f.2 == Contact::Heel);
                let (Some(rear), Some(front)) = (toe, heel) else {
                    return;
                };
                if angle.is_some() && rear.1.abs() > 0.01 && front.1.abs() > 0.01 {
                    // Line 24 interpolates the sole origin and pitch linearly
                    // between nodes, which leaves the edge off the
                    // footprint's by at most heel·Δθ²/8 ≈ 1 µm (Δθ ≈ 3·0.2
                    // rad/0.08 m · 1 mm per node).
                    let tol = 2e-6;
                    let edges = [footprint(rear.0.x) + 0.125, footprint(front.0.x) - 0.125];
                    for (b, e) in out.support[..2].iter().zip(edges) {
                        assert!((b - e).abs() < tol, "{:?} against {edges:?}", out.support);
                    }
                    checked += 1;
                } else if angle.is_none() {
                    assert!((out.support[0] - (rear.0.x - 0.125)).abs() < 1e-12);
                    assert!((out.support[1] - (front.0.x + 0.125)).abs() < 1e-12);
                    checked += 1;
                }
            });
            // Three heel/toe double supports of 80 nodes, at 1-3 nodes a cycle.
            assert!(checked > 20, "{angle:?}: {checked} cycles checked");
        }
    }

    fn run_ideal(stabilizer: bool) {
        let w = walk();
        let mut settings = GaitSettings::new(w.com_height);
        settings.stabilizer_enabled = stabilizer;
        let legs = legs();
        let mut max_lateral: f64 = 0.0;
        let (mut max_offset, mut max_ankle) = (0.0f64, 0.0f64);
        let mut saturated = 0usize;
        let mut cycles = 0;
        let total = walk_ideally(&w, settings, (None, None), |out, r| {
            cycles += 1;
            if out.flags.ik_degraded {
                panic!(
                    "cycle {cycles}: {:?} {:?} k {} h {} feet {:?} knees {} {} base {:?} stab {:?}",
                    out.ik_status,
                    out.ik_error,
                    out.tracker.k,
                    out.tracker.h,
                    r.feet,
                    r.q[0][KNEE],
                    r.q[1][KNEE],
                    out.base_position,
                    out.stabilizer
                );
            }
            assert!(out.tracker.iterations <= 4);
            if stabilizer {
                saturated +=
                    usize::from(out.stabilizer.com_saturated || out.stabilizer.ankle_saturated);
                for v in out.stabilizer.com_offset {
                    max_offset = max_offset.max(v.abs());
                }
                for v in out
                    .stabilizer
                    .ankle_left
                    .iter()
                    .chain(&out.stabilizer.ankle_right)
                {
                    max_ankle = max_ankle.max(v.abs());
                }
            } else {
                assert_eq!(out.stabilizer, StabilizerOutput::default());
            }
            let ankles = [out.stabilizer.ankle_left, out.stabilizer.ankle_right];
            let base = Isometry3::translation(
                out.base_position[0],
                out.base_position[1],
                out.base_position[2],
            );
            for (leg, leg_model) in legs.iter().enumerate() {
                let ql: [f64; 6] = core::array::from_fn(|j| out.q[6 * leg + j]);
                let sole = base * leg_model.forward(&ql);
                let (mut p, pitch, contact) = r.feet[leg];
                // The foot force control raises or lowers the sole targets
                // (here from the constant 300 N readings), within its limit.
                let dz = out.foot_height_offset[leg];
                assert!(stabilizer || dz == 0.0);
                assert!(dz.abs() <= 0.5 * FootForceSettings::default().max_offset);
                p.z += dz;
                // Within the IK acceptance (0.1 mm) for a loaded sole.
                if contact != Contact::Swing {
                    assert!(
                        (sole.translation.vector - p).norm() < 1e-4,
                        "cycle {cycles} leg {leg}"
                    );
                }
                let (_, pitch_out, _) = sole.rotation.euler_angles();
                // The sole pitch is the pattern's within the IK tolerance
                // (1e-3 rad) plus, with the stabilizer, this leg's ankle
                // offsets (pitch, and roll for its coupling into the Euler
                // pitch), which tilt the sole on purpose.
                // (Zero offsets without it: asserted above.)
                let tol = 1e-3 + ankles[leg][0].abs() + ankles[leg][1].abs();
                assert!(
                    contact == Contact::Swing || (pitch_out - pitch).abs() < tol,
                    "cycle {cycles} leg {leg}: pitch {pitch_out} against {pitch}, tol {tol}"
                );
                let single = r.feet[1 - leg].2 == Contact::Swing;
                if single && contact != Contact::Swing && r.q[leg][KNEE] <= 1e-6 {
                    // In single support the stretched knee stays exactly
                    // stretched whatever the lateral shift.
                    assert_eq!(out.q[6 * leg + KNEE], 0.0, "cycle {cycles}");
                }
            }
            // The pelvis follows the preview CoM laterally, less the CoM bias.
            let dy = out.lateral_com[0] - r.com.y + out.stabilizer.com_offset[1] - out.com_bias[1];
            assert!((out.base_position[1] - dy).abs() < 1e-12);
            max_lateral = max_lateral.max(out.lateral_com[0].abs());
        });
        assert_eq!(total, cycles);
        std::eprintln!(
            "stabilizer {stabilizer}: {cycles} cycles, max CoM offset {max_offset} m, \
             max ankle offset {max_ankle} rad, max lateral CoM {max_lateral} m"
        );
        if stabilizer {
            // The stabilizer clamps its offsets at their limits, so comparing
            // them with the limits proves nothing; what can fail: with sensors
            // this close to the reference (the ZMP lags by 10 ms) no cycle
            // reaches a limit (the clamp reports it), the ankles do act, and
            // their offsets stay small (4e-4 rad measured, 0.4 % of the limit).
            let s = settings.stabilizer;
            assert_eq!(saturated, 0, "cycles with a saturated offset");
            assert!(
                max_ankle > 0.0 && max_ankle < 0.1 * s.max_ankle_offset,
                "max ankle offset {max_ankle} rad"
            );
            // com_share = 0 (the default): the ankles realise all of u and
            // the CoM offset of S4 stays exactly 0.
            assert_eq!(s.com_share, 0.0);
            assert_eq!(max_offset, 0.0);
        }
        // The lateral sway reaches towards the feet at ±0.095 m (at this slow
        // pace, over them).
        assert!(max_lateral > 0.03 && max_lateral < 0.1, "{max_lateral}");
    }
}
