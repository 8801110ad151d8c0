//! The closed-loop walk: spatial walking pattern → [`GaitController`] →
//! [`Simulator`] → MCAP log and summary metrics (the paper's experiment,
//! Sections II.E and III.C, in simulation).
//!
//! Every control cycle `T` the controller reads the simulator's sensors (CoM,
//! CoM velocity, ZMP, foot forces), computes the joint targets, and the
//! simulator runs `T / physics_dt` physics steps with them. The run continues
//! [`WalkSettings::settle_time`] after Algorithm 1 reaches the last node, then
//! the metrics of [`WalkSummary`] are computed from the per-cycle
//! [`WalkRecord`].

use std::path::PathBuf;
use std::time::Instant;

use sqd_core::controller::{
    GaitController, GaitInput, GaitOutput, GaitPattern, GaitRobot, GaitSettings, GaitWorkspace,
    WorkspaceSizes,
};
use sqd_core::foot_force_control::FootForceSettings;
use sqd_core::kinematics::IkStatus;
use sqd_core::nalgebra::{Isometry3, UnitQuaternion, Vector3};
use sqd_core::stabilizer::StabilizerSettings;
use sqd_core::walking_pattern::{Contact, FootPose, PatternNode, SoleGeometry};

use crate::log::{LogSetup, SimLog};
use crate::progress::Progress;
use crate::robot_model::RobotModel;
use crate::sim::{check_servo_gains, Gaussian, RobotDescription, SimConfig, SimError, Simulator};
use crate::spatial_pattern::SpatialPattern;

/// Errors of [`walk`].
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum WalkError {
    /// Bad settings or pattern, as reported by sqd-core.
    #[error(transparent)]
    Core(#[from] sqd_core::Error),
    /// The simulator failed.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// The MCAP log could not be written.
    #[error(transparent)]
    Log(#[from] crate::log::LogError),
    /// The pattern, the robot model and the simulated robot disagree.
    #[error("pattern and robot do not match: {0}")]
    Mismatch(String),
    /// The progress callback asked to stop ([`crate::progress::Progress`]).
    #[error("interrupted by the caller")]
    Interrupted,
    /// The unpushed walk, the reference of every robustness margin, does not
    /// survive ([`crate::robustness::survived`]): there is no margin to measure.
    #[error(
        "the unpushed walk does not survive (fell: {fell}, reached the last node: {finished}): \
         no robustness margin can be measured"
    )]
    NominalFailed {
        /// It fell.
        fell: bool,
        /// Algorithm 1 reached the last node.
        finished: bool,
    },
}

/// Settings of the walk. `Default` is the paper's experiment (K_v = −0.03,
/// K_zmp = −1.5, T = 2 ms, physics step 1 ms) on this robot: the stabilizer
/// on (ankle damping control, `StabilizerSettings::default`), stiff servos
/// (kp 3e4 N·m/rad, kd 300 N·m·s/rad) with a compliant ankle roll
/// ([`WalkSettings::ankle_roll_servo`]), the CoM and ZMP compared relative to
/// the soles, and the ZMP commands held 2 cm inside the support polygon.
/// Each field says why; `tests/walk.rs` has the measurements.
#[derive(Debug, Clone)]
pub struct WalkSettings {
    /// Speed feedback gain `K_v` of eq 11. Default −0.03 (the paper's).
    pub kv: f64,
    /// ZMP feedback gain `K_zmp` of eq 12. Default −1.5 (the paper's).
    /// Measured with the other defaults (`tests/walk.rs`, 2026-12-13): −0.9
    /// and −2 stay up (ZMP inside 98.1 % each, 98.25 % at −1.5); without the
    /// feedback (K_zmp = K_v = 0) the walk stays up but keeps the ZMP inside
    /// only 89.8 % of the cycles, its soles slipping 5.7 mm (on the eq 9
    /// pattern it fell at 5.0 s, the soles slipping 5.9 cm).
    pub kzmp: f64,
    /// [`TrackerSettings::terminal_ramp_nodes`](sqd_core::tracker::TrackerSettings::terminal_ramp_nodes):
    /// over the last `n` nodes the ZMP weight of eq 8 falls to zero, so
    /// Algorithm 1's speed error vanishes at the last node
    /// (`sqd_core::terminal_ramp`; an extension of the paper). Default 100
    /// (10 cm). Measured on the default walk (2026-12-12, on the eq 9 pattern,
    /// `walk_debug` with `RAMP`; `final_speed_error_mps`, over the pattern's last 0.5 s): 0
    /// (Algorithm 1 as printed) reaches the last node at 5.59 s with a speed
    /// error of 0.17 m/s, and the final pose stops the robot with the ZMP on
    /// its toe edges (95 misses with both feet flat); 50 nodes: 0.13 m/s at
    /// 5.96 s; 100: 0.0020 m/s at 6.31 s (the pattern's t_N is 6.86 s); 200:
    /// 0.0020 m/s at 6.57 s. With the planned-support margin (2026-12-13,
    /// before the swing-sole levelling):
    /// 100 nodes, 0.0034 m/s at 6.20 s; 0: 0.21 m/s at 5.59 s, ZMP 93.4 %;
    /// 200: 0.0020 m/s at 6.52 s, ZMP 97.9 % instead of 98.1 %, a mean of
    /// 97.4 % over 14 walk variants instead of 96.6 % (the final stop of the
    /// 0.4 m steps, 0.45 m steps and kp 1e4 servos no longer rocks), but the
    /// forward push in single support survives 0.20 m/s instead of 0.34 and
    /// the backward ones 0.23/0.23 instead of 0.26/0.27 (the `robustness`
    /// example with `RAMP`), so the default stays 100.
    pub terminal_ramp_nodes: usize,
    /// Run the stabilizer (with its foot force control). Default `true`.
    /// What it buys (measured 2026-12-13 with the other defaults, the swing
    /// soles levelled and the pattern planned with
    /// [`crate::spatial_pattern::WalkOptions::zmp_support_margin`]; `sqd
    /// robustness`, the `robustness` and `walk_debug` examples with
    /// `STAB=0`): the ZMP is inside 98.25 % of the cycles instead of 83.2 %
    /// (without it the final stop rocks on the toes and heels: 388 misses
    /// with both soles flat); the pushes survived (m/s, single/double
    /// support, with/without) forward 0.34/0.38 against 0.31/0.26, backward
    /// 0.25/0.27 against 0.17/0.34, left 0.20/0.30 against 0.24/0.19, right
    /// 0.24/0.20 against 0.25/0.27 — every case passes the 0.15
    /// either way, the stabilizer widens four and narrows four; a CoM model
    /// error of −3.0 … +3.2 cm (x) instead of −2.0 … +1.6 and −6.2 … +7.0
    /// cm (y) instead of −6.0 … +6.2. Before the swing-sole levelling
    /// (`swing_roll_gain` 0): 98.1 % instead of 74.3 %; on the eq 9 pattern
    /// (2026-12-12) 97.6 % instead of 92.0 %.
    pub stabilizer: bool,
    /// Stabilizer settings (`com_height`, `g`, `dt` are taken from the pattern
    /// and the simulator).
    pub stabilizer_settings: StabilizerSettings,
    /// [`GaitSettings::foot_force_control`]: foot force difference control in
    /// the heel/toe double supports, part of the stabilizer
    /// (`sqd_core::foot_force_control`; off with `stabilizer = false`).
    /// Default `Some` of the defaults (D = 4e4 N·s/m, T_z = 0.05 s).
    /// What it buys (measured 2026-12-13 with the other defaults, the swing
    /// soles levelled and the pattern planned with
    /// [`crate::spatial_pattern::WalkOptions::zmp_support_margin`],
    /// `walk_debug` and the `robustness` example with `FFC=0`): the ZMP is
    /// inside 98.25 % of the cycles instead of 93.9 % (misses in the heel/toe
    /// double supports 35 of 236 cycles instead of 157 of 242, in single
    /// support 31 of 1602 instead of 100 of 1876); the backward and right
    /// pushes in double support survive 0.27/0.20 m/s instead of 0.13/0.11
    /// (both below the 0.15 without it), the left and right ones in
    /// single support 0.20/0.24 instead of 0.16/0.19, and a CoM model error
    /// of −3.0 cm (x) instead of −0.8 (the issue's −2 cm falls without it).
    /// It costs the forward pushes (0.34/0.38 m/s in single/double support
    /// instead of 0.37 and at least 0.60) and the backward one in single
    /// support (0.25 instead of at least 0.60). Before the swing-sole
    /// levelling and on the eq 9 pattern it gave 98.1 against 94.4 % and
    /// 97.6 against 93.3 %, with the same pattern of gains and costs.
    pub foot_force_control: Option<FootForceSettings>,
    /// Simulator settings (control cycle `dt` = `T`, physics step, servos).
    /// Default: T = 2 ms, physics 1 ms, servos kp 3e4 N·m/rad, kd 300
    /// N·m·s/rad on every joint.
    pub sim: SimConfig,
    /// Time simulated after Algorithm 1 reaches the last node (s). Default 1.5.
    pub settle_time: f64,
    /// Longest simulated time (s). Default 30.
    pub max_time: f64,
    /// Where to write the MCAP log (`None`: no log).
    pub log: Option<PathBuf>,
    /// Noise on the ZMP and speed the controller reads (default: none).
    pub input_noise: InputNoise,
    /// Give the controller the measured sole positions, so that it compares
    /// the CoM and ZMP with the pattern relative to the loaded soles
    /// (`sqd_core::sole_anchor`) rather than in the world frame.
    pub sole_anchor: bool,
    /// [`GaitSettings::zmp_command_margin`] (m). Default `Some(0.02)`.
    pub zmp_command_margin: Option<f64>,
    /// [`GaitSettings::rolling_edge_angle`] (rad). Default `Some(0.01)`.
    pub rolling_edge_angle: Option<f64>,
    /// [`GaitSettings::swing_pitch_gain`]: the fraction of the measured
    /// trunk pitch (the simulated IMU, [`GaitInput::base_pitch`]) by which
    /// the swing legs are solved in the leaning pelvis frame. Default 0 (the
    /// trade-off of ZMP ratio against push margins is measured there).
    pub swing_pitch_gain: f64,
    /// [`GaitSettings::swing_roll_gain`]: the fraction of the measured trunk
    /// roll (the simulated IMU, [`GaitInput::base_roll`]) by which the swing
    /// soles are turned back to level. Default 1 (a sideways push rolls the
    /// trunk and, unlevelled, the swing sole lands on its edge; measured
    /// there). The simulated IMU is exact unless [`InputNoise::tilt_std`]
    /// adds white noise to it (the simulator's sensor delay applies to it
    /// either way). Measured 2026-12-13 (`walk_debug` with `TILT`, `SEED`
    /// 1 and 2): with 0.05° and 0.1° of noise per cycle the default walk
    /// keeps 97.3–98.3 % and the push of 0.15 m/s to the right in single
    /// support is survived; with 0.2° the walk keeps 97.8–97.9 % but that
    /// push falls, and with 0.5° the walk keeps only 91.3–92.6 %. The
    /// levelling needs a roll estimate good to about 0.1° at the control
    /// rate.
    pub swing_roll_gain: f64,
    /// [`GaitSettings::com_bias_calibration`] (s). Default `Some(0.4)`.
    pub com_bias_calibration: Option<f64>,
    /// Servo gains `(kp N·m/rad, kd N·m·s/rad)` of the two ankle roll joints
    /// ([`ankle_roll_joints`]), unless `sim.joint_gains` names them; `None`:
    /// the common `sim.kp`, `sim.kd`. Default `Some((6000, 60))`, a compliant
    /// ankle roll (HRP-2-class feet carry rubber bushings for the same
    /// reason). Why compliant (measured, `tests/walk.rs`): with the 3e4 of
    /// every other joint the whole stiff robot tips onto the outer edge of its
    /// stance sole in the first half of every single support and onto the
    /// inner edge in the second, the ZMP on that edge. Why 6000 (measured on
    /// the default walk and `sqd robustness`, 2026-12-12, before the terminal
    /// ramp): with kp 3000 the
    /// walk slows in its last single support and crawls to its last node at
    /// 8.4 s (the pattern's t_N is 6.9 s; ZMP inside 92.4 %); with 6000 the
    /// last node comes at 6.2 s (ZMP inside 92.3 %). Pushes (`sqd robustness`, measured before the CoM bias
    /// calibration existed): with 3000 lateral pushes of 0.05–0.14 m/s
    /// toppled it during the crawl and 5 of 8 push cases passed 0.15 m/s;
    /// 6000 passed 7 of 8 (as it does with the calibration), 5000 and 7000
    /// 6 of 8, 8000 7 of 8: the push margins are that sensitive. With the
    /// foot force control and the rolling-edge support box (2026-12-12): the
    /// stiff roll keeps the ZMP inside 94.6 % of the cycles, kp 3000 94.5 %
    /// (last node at 6.85 s: no crawl any more), 6000 97.6 %.
    pub ankle_roll_servo: Option<(f64, f64)>,
}

/// Seeded zero-mean Gaussian noise added to the controller's input
/// ([`GaitInput`]) on top of the simulator's sensors (whose
/// [`SimConfig::noise`] covers joints, forces and the sensor delay, not the
/// ZMP, the CoM velocity or the trunk attitude). Default: none (no draws).
/// Each deviation is finite and `>= 0` ([`walk`] refuses others, naming
/// the field).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct InputNoise {
    /// Standard deviation of the measured ZMP, x and y (m).
    pub zmp_std: f64,
    /// Standard deviation of the measured CoM velocity, x and y (m/s).
    pub speed_std: f64,
    /// Standard deviation of the IMU's trunk pitch and roll
    /// ([`GaitInput::base_pitch`], [`GaitInput::base_roll`]; rad), drawn
    /// anew every cycle.
    pub tilt_std: f64,
    /// Seed of the generator.
    pub seed: u64,
}

impl InputNoise {
    /// Checks that every deviation is finite and `>= 0`.
    ///
    /// # Errors
    /// [`sqd_core::Error::OutOfRange`] naming the field.
    pub fn validate(&self) -> Result<(), sqd_core::Error> {
        check_within("input_noise.zmp_std", self.zmp_std, f64::INFINITY)?;
        check_within("input_noise.speed_std", self.speed_std, f64::INFINITY)?;
        check_within("input_noise.tilt_std", self.tilt_std, f64::INFINITY)
    }
}

/// `v` finite and in `[0, max]`, else `OutOfRange` naming `name`.
pub(crate) fn check_within(name: &'static str, v: f64, max: f64) -> Result<(), sqd_core::Error> {
    if v.is_finite() && (0.0..=max).contains(&v) {
        Ok(())
    } else {
        Err(sqd_core::Error::OutOfRange {
            name,
            value: v,
            min: 0.0,
            max,
            bounds: sqd_core::Bounds::Closed,
        })
    }
}

impl Default for WalkSettings {
    fn default() -> Self {
        Self {
            kv: -0.03,
            kzmp: -1.5,
            terminal_ramp_nodes: 100,
            stabilizer: true,
            stabilizer_settings: StabilizerSettings::default(),
            foot_force_control: Some(FootForceSettings::default()),
            sim: SimConfig {
                kp: 3.0e4,
                kd: 300.0,
                ..SimConfig::default()
            },
            settle_time: 1.5,
            max_time: 30.0,
            log: None,
            input_noise: InputNoise::default(),
            sole_anchor: true,
            zmp_command_margin: Some(0.02),
            rolling_edge_angle: Some(0.01),
            swing_pitch_gain: 0.0,
            swing_roll_gain: 1.0,
            com_bias_calibration: Some(0.4),
            ankle_roll_servo: Some((6000.0, 60.0)),
        }
    }
}

/// Per-cycle data of the walk (one entry per control cycle; world frame).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct WalkRecord {
    /// Time `t_now` (s).
    pub t: Vec<f64>,
    /// Algorithm 1: node `k`.
    pub k: Vec<usize>,
    /// Algorithm 1: `h`.
    pub h: Vec<f64>,
    /// Algorithm 1: loop passes of the cycle (Fig. 6).
    pub iterations: Vec<usize>,
    /// Hip position of the node, `x_k` (m).
    pub x: Vec<f64>,
    /// SQD node speed `v_k` (m/s) (Fig. 5, bold).
    pub speed: Vec<f64>,
    /// Pattern speed `v*_k` (m/s) (Fig. 5, broken).
    pub speed_ref: Vec<f64>,
    /// SQD node ZMP `p_k` (m).
    pub zmp_sqd: Vec<f64>,
    /// Pattern ZMP `p*_x,k` (m).
    pub zmp_ref_x: Vec<f64>,
    /// Measured CoM `[x, y, z]` (m).
    pub com: Vec<[f64; 3]>,
    /// Measured CoM velocity (m/s).
    pub com_velocity: Vec<[f64; 3]>,
    /// Measured ZMP `[x, y]` (m; NaN without load).
    pub zmp: Vec<[f64; 2]>,
    /// Reference CoM `[x, y, z]` (m).
    pub com_ref: Vec<[f64; 3]>,
    /// Previewed lateral ZMP now (m) (Fig. 9).
    pub zmp_preview_y: Vec<f64>,
    /// Vertical foot forces left, right (N) (Fig. 11).
    pub foot_force: Vec<[f64; 2]>,
    /// Measured knee angles left, right (rad; 0 = stretched).
    pub knee: Vec<[f64; 2]>,
    /// Measured foot pitch left, right (rad; > 0 toe down).
    pub foot_pitch: Vec<[f64; 2]>,
    /// Measured sole-link origin of each foot (m).
    pub foot_position: Vec<[[f64; 3]; 2]>,
    /// Measured yaw of each sole link (rad; 0 = along x).
    pub foot_yaw: Vec<[f64; 2]>,
    /// Contact points carrying normal force in the cycle's last physics
    /// step, per foot (diagnostics: a flat loaded sole shows 3–4).
    pub contact_points: Vec<[usize; 2]>,
    /// Pattern contact of each foot at the node (0 swing, 1 flat, 2 heel, 3 toe).
    pub contact: Vec<[u8; 2]>,
    /// Bounding box of the measured support polygon (see [`support_polygon`])
    /// `[x_min, x_max, y_min, y_max]` (m; NaN without contact).
    pub support: Vec<[f64; 4]>,
    /// Signed distance of the measured ZMP inside the measured support
    /// polygon ([`support_margin`]; m; > 0 strictly inside, <= 0 on or outside
    /// the boundary or with a polygon reduced to an edge or a corner; NaN
    /// when no foot is loaded).
    pub zmp_margin: Vec<f64>,
    /// Measured root link position (m).
    pub base_position: Vec<[f64; 3]>,
    /// Measured root link roll, pitch, yaw (rad).
    pub base_rpy: Vec<[f64; 3]>,
    /// Stabilizer CoM offset `δ` (m).
    pub com_offset: Vec<[f64; 2]>,
    /// Foot force control height offsets of the left and right sole targets
    /// (m; `sqd_core::foot_force_control`).
    pub foot_height_offset: Vec<[f64; 2]>,
    /// The controller's sole anchor `a`, added to the measured CoM and ZMP
    /// (m, x and y; `sqd_core::sole_anchor`).
    pub sole_anchor: Vec<[f64; 2]>,
    /// Wall time of `GaitController::step` (s).
    pub cycle_time: Vec<f64>,
    /// Stick-figure points (hip, knee, ankle, sole of the left then right
    /// leg), m, every `FILMSTRIP_EVERY` cycles: `(t, 8 points)`.
    pub legs: Vec<(f64, [[f64; 3]; 8])>,
}

/// Filmstrip sampling of [`WalkRecord::legs`] (cycles).
pub const FILMSTRIP_EVERY: usize = 50;

/// The walk's metrics (the issue's `summary.json`).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct WalkSummary {
    /// The robot fell: base height off nominal by more than 10 cm, or trunk
    /// tilt above 10°.
    pub fell: bool,
    /// Time of the fall (s), if any.
    pub fall_time_s: Option<f64>,
    /// CoM travel along x, start to end (m).
    pub distance_m: f64,
    /// Time at which Algorithm 1 reached the last node (s; the whole run if it
    /// never did).
    pub walk_time_s: f64,
    /// The pattern's own time of its last node, `t_N` of eq 4 from `v*` (s):
    /// the walk time if the robot followed `v*` exactly.
    pub pattern_time_s: f64,
    /// `true` when Algorithm 1 reached the last node.
    pub finished: bool,
    /// CoM speed 1 s after Algorithm 1 reached the last node (m/s); `None`
    /// when it never did (a fall, or `max_time`) or the run stopped sooner
    /// (`settle_time` < 1 s).
    pub final_com_speed_mps: Option<f64>,
    /// Largest measured support-knee angle in single support (degrees).
    pub max_support_knee_deg: f64,
    /// Fraction of the cycles with a measured ZMP (some foot loaded above the
    /// simulator's contact threshold) in which the ZMP is strictly inside the
    /// measured support polygon ([`support_polygon`], [`support_margin`] > 0).
    pub zmp_inside_ratio: f64,
    /// Smallest signed ZMP margin over the cycles with a measured ZMP (m).
    pub min_zmp_margin_m: f64,
    /// Cycles with a measured ZMP (the denominator of `zmp_inside_ratio`).
    pub zmp_cycles: usize,
    /// Cycles with no foot loaded (both feet off the ground: no ZMP exists).
    pub airborne_cycles: usize,
    /// Largest horizontal slip of a flat loaded sole during one stance (m).
    pub max_foot_slip_m: f64,
    /// Foot pitch at each touchdown (rad, < 0 = heel strike), in order.
    pub touchdown_pitch_rad: Vec<f64>,
    /// Foot pitch at each lift-off (rad, > 0 = toe off), in order.
    pub liftoff_pitch_rad: Vec<f64>,
    /// Largest Algorithm 1 iteration count of a cycle.
    pub max_sqd_iterations: usize,
    /// Simulated time / wall time of the whole loop (controller, physics, log).
    pub sim_realtime_factor: f64,
    /// Slowest `GaitController::step` (µs).
    pub max_cycle_us: f64,
    /// Median `GaitController::step` (µs).
    pub median_cycle_us: f64,
    /// Largest |speed − pattern speed| over the last 0.5 s of the pattern (m/s).
    pub final_speed_error_mps: f64,
    /// Cycles with a degraded mode reported by the controller.
    pub degraded_cycles: usize,
    /// Time of the first cycle in which the controller reported a fall
    /// ([`sqd_core::controller::GaitFlags::fall_detected`]), s.
    pub controller_fall_time_s: Option<f64>,
    /// Cycles in which a joint target of the controller was not finite.
    pub nonfinite_target_cycles: usize,
    /// The CoM bias the controller calibrated and applied (m, x and y; its
    /// value in the last cycle, [`sqd_core::com_bias`]).
    pub com_bias_m: [f64; 2],
    /// Simulated time (s).
    pub sim_time_s: f64,
}

/// What [`walk`] returns.
#[derive(Debug, Clone)]
pub struct WalkResult {
    /// Metrics.
    pub summary: WalkSummary,
    /// Per-cycle data.
    pub record: WalkRecord,
}

fn contact_code(c: Contact) -> u8 {
    match c {
        Contact::Swing => 0,
        Contact::Flat => 1,
        Contact::Heel => 2,
        Contact::Toe => 3,
    }
}

/// Contact of a sole at `pose` (world) from its geometry: in the air when
/// both sole edges are above 1 mm, flat when level, else on the lower edge.
fn classify(pose: &Isometry3<f64>, toe: f64, heel: f64) -> (f64, Contact) {
    let toe_z = (pose * sqd_core::nalgebra::Point3::new(toe, 0.0, 0.0)).z;
    let heel_z = (pose * sqd_core::nalgebra::Point3::new(-heel, 0.0, 0.0)).z;
    let (_, pitch, _) = pose.rotation.euler_angles();
    let contact = if toe_z.min(heel_z) > 1e-3 {
        Contact::Swing
    } else if pitch.abs() < 1e-4 {
        Contact::Flat
    } else if pitch > 0.0 {
        Contact::Toe
    } else {
        Contact::Heel
    };
    (pitch, contact)
}

/// The pattern nodes the controller reads (sole poses by forward kinematics
/// of `q*_k` from the pattern's root pose, contact from the sole geometry).
pub fn pattern_nodes(
    model: &RobotModel,
    pattern: &SpatialPattern,
) -> Result<Vec<PatternNode>, WalkError> {
    let n = pattern.nodes();
    let nj = pattern.joint_names.len();
    if pattern.joint_names.as_slice() != model.joint_names() {
        return Err(WalkError::Mismatch(
            "the pattern's joint names differ from the robot's".into(),
        ));
    }
    let sole = sole_of(model)?;
    let lens = [
        (pattern.v.len(), n),
        (pattern.px.len(), n),
        (pattern.py.len(), n),
        (pattern.q.len(), n * nj),
        (pattern.base_position.len(), 3 * n),
        (pattern.com.len(), 3 * n),
    ];
    if lens.iter().any(|(a, b)| a != b) {
        return Err(WalkError::Mismatch(
            "pattern arrays of inconsistent length".into(),
        ));
    }
    let idx = model.leg_joint_indices();
    let mut nodes = Vec::with_capacity(n);
    for k in 0..n {
        let b = &pattern.base_position[3 * k..3 * k + 3];
        let base = Isometry3::translation(b[0], b[1], b[2]);
        let row = &pattern.q[k * nj..(k + 1) * nj];
        let mut node = PatternNode {
            x: b[0],
            base_z: b[2],
            com: Vector3::new(
                pattern.com[3 * k],
                pattern.com[3 * k + 1],
                pattern.com[3 * k + 2],
            ),
            zmp_y: pattern.py[k],
            ..PatternNode::default()
        };
        for (leg, leg_idx) in idx.iter().enumerate() {
            for (j, &i) in leg_idx.iter().enumerate() {
                node.q[leg][j] = row[i];
            }
            let pose = base * model.legs()[leg].forward(&node.q[leg]);
            let (pitch, contact) = classify(&pose, sole.toe, sole.heel);
            node.feet[leg] = FootPose {
                position: pose.translation.vector,
                pitch,
                contact,
            };
            node.ik[leg] = IkStatus::Converged;
        }
        nodes.push(node);
    }
    Ok(nodes)
}

/// The model's sole geometry, or the mismatch error saying why it has none.
fn sole_of(model: &RobotModel) -> Result<SoleGeometry, WalkError> {
    model.sole().map_err(|miss| {
        WalkError::Mismatch(format!(
            "the robot has no sole box on foot link `{}`: {miss}",
            model.foot_links()[0]
        ))
    })
}

/// A sole corner counts as touching the ground when it is at most this high
/// (m): 1 mm, the order of the contact solver's allowed penetration and
/// speculative margin; a sole pitched by 0.5° already lifts its far edge 2 mm.
pub const SOLE_CONTACT_TOLERANCE: f64 = 1e-3;

/// The measured support polygon: the convex hull (counter-clockwise) of the
/// bottom corners `(+toe | −heel, ±half_width, 0)` (sole frame) of every
/// loaded sole (`loaded[i]`: its normal force is above the contact
/// threshold) that are within [`SOLE_CONTACT_TOLERANCE`] of the ground
/// `z = 0`. A flat sole gives its four corners; a sole rolling on its heel
/// or toe edge gives that edge's two corners (heel strike, toe-off), a sole
/// on a corner one point. `soles[i]`: world pose of sole `i`.
pub fn support_polygon(
    soles: &[Isometry3<f64>; 2],
    loaded: [bool; 2],
    sole: &SoleGeometry,
    half_width: f64,
) -> Vec<[f64; 2]> {
    let mut pts = Vec::with_capacity(8);
    for (pose, _) in soles.iter().zip(loaded).filter(|(_, l)| *l) {
        for x in [sole.toe, -sole.heel] {
            for y in [half_width, -half_width] {
                let c = pose * sqd_core::nalgebra::Point3::new(x, y, 0.0);
                if c.z <= SOLE_CONTACT_TOLERANCE {
                    pts.push([c.x, c.y]);
                }
            }
        }
    }
    crate::sim::convex_hull(&pts)
}

/// Signed distance of `p` inside the support polygon `hull` (a
/// counter-clockwise convex hull as [`crate::sim::convex_hull`] returns it):
/// [`polygon_margin`] for three or more vertices; for a polygon reduced to an
/// edge or a point, minus the distance to it (never positive: a ZMP on an
/// edge means the foot is rotating about it). NaN for an empty hull or a
/// non-finite `p`.
pub fn support_margin(hull: &[[f64; 2]], p: [f64; 2]) -> f64 {
    if !(p[0].is_finite() && p[1].is_finite()) {
        return f64::NAN;
    }
    match hull {
        [] => f64::NAN,
        [a] => -((p[0] - a[0]).powi(2) + (p[1] - a[1]).powi(2)).sqrt(),
        [a, b] => {
            let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
            let l2 = ex * ex + ey * ey;
            let t = if l2 > 0.0 {
                (((p[0] - a[0]) * ex + (p[1] - a[1]) * ey) / l2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let (dx, dy) = (p[0] - a[0] - t * ex, p[1] - a[1] - t * ey);
            -(dx * dx + dy * dy).sqrt()
        }
        _ => polygon_margin(hull, p),
    }
}

/// Signed distance of `p` inside the convex polygon `poly` (counter-clockwise;
/// negative outside). NaN for fewer than 3 vertices or a non-finite `p`.
pub fn polygon_margin(poly: &[[f64; 2]], p: [f64; 2]) -> f64 {
    if poly.len() < 3 || !(p[0].is_finite() && p[1].is_finite()) {
        return f64::NAN;
    }
    let mut margin = f64::INFINITY;
    for i in 0..poly.len() {
        let a = poly[i];
        let b = poly[(i + 1) % poly.len()];
        let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
        let len = (ex * ex + ey * ey).sqrt();
        if len < 1e-12 {
            continue;
        }
        // Left of the edge is inside for a counter-clockwise polygon.
        let d = (ex * (p[1] - a[1]) - ey * (p[0] - a[0])) / len;
        margin = margin.min(d);
    }
    margin
}

/// The rotation of a quaternion `[x, y, z, w]` as the simulator reports it.
fn rotation_of(q: &[f64; 4]) -> UnitQuaternion<f64> {
    UnitQuaternion::from_quaternion(sqd_core::nalgebra::Quaternion::new(q[3], q[0], q[1], q[2]))
}

/// Euler roll (z-y-x convention, about x; rad).
fn roll_of(q: &[f64; 4]) -> f64 {
    rotation_of(q).euler_angles().0
}

/// Euler pitch (z-y-x convention, about y; rad).
fn pitch_of(q: &[f64; 4]) -> f64 {
    rotation_of(q).euler_angles().1
}

/// Euler yaw (z-y-x convention, about z; rad).
fn yaw_of(q: &[f64; 4]) -> f64 {
    rotation_of(q).euler_angles().2
}

/// Angle between the body's z axis and the world's (rad).
fn tilt_of(q: &[f64; 4]) -> f64 {
    let z = rotation_of(q) * Vector3::z();
    z.z.clamp(-1.0, 1.0).acos()
}

/// Gait fields this runner adds to the log's `/sqd/gait` channel (SI units;
/// `cycle_us` in µs; `foot_height_difference` is the foot force control's
/// `z = z_L − z_R`, m, `sqd_core::foot_force_control`).
pub const WALK_GAIT_FIELDS: [&str; 13] = [
    "k",
    "h",
    "iterations",
    "speed",
    "speed_ref",
    "zmp_sqd_x",
    "zmp_ref_x",
    "zmp_ref_y",
    "com_ref_x",
    "com_ref_y",
    "zmp_preview_y",
    "cycle_us",
    "foot_height_difference",
];

/// The ankle roll joint of each leg (left, right; indices in
/// [`RobotModel::joint_names`]): of the two leg joints nearest the sole, the
/// one whose axis at the zero pose (base frame) is closest to x.
pub fn ankle_roll_joints(model: &RobotModel) -> [usize; 2] {
    let idx = model.leg_joint_indices();
    [0, 1].map(|leg| {
        let mut frame = UnitQuaternion::identity();
        let mut best = (4, f64::NEG_INFINITY);
        for (j, joint) in model.legs()[leg].joints().iter().enumerate() {
            frame *= joint.origin.rotation;
            let along_x = (frame * joint.axis.into_inner()).x.abs();
            if j >= 4 && along_x > best.1 {
                best = (j, along_x);
            }
        }
        idx[leg][best.0]
    })
}

/// The simulator settings of the walk: `settings.sim` with
/// [`WalkSettings::ankle_roll_servo`] on the ankle roll joints that
/// `sim.joint_gains` does not already set by name.
fn servo_config(model: &RobotModel, settings: &WalkSettings) -> Result<SimConfig, SimError> {
    let mut config = settings.sim.clone();
    if let Some(gains) = settings.ankle_roll_servo {
        check_servo_gains("ankle_roll_servo", gains)?;
        for i in ankle_roll_joints(model) {
            if let Some(name) = model.joint_names().get(i) {
                config.joint_gains.entry(name.clone()).or_insert(gains);
            }
        }
    }
    Ok(config)
}

/// Runs the walk of `pattern` on the robot (`model` for the controller,
/// `description` for the simulator, both from the same URDF), calling
/// `progress(fraction)` every 250 control cycles; a callback returning
/// `ControlFlow::Break(())` stops the walk with [`WalkError::Interrupted`]
/// (the log, if any, is finished up to that cycle).
pub fn walk<R: Progress>(
    model: &RobotModel,
    description: RobotDescription,
    pattern: &SpatialPattern,
    settings: &WalkSettings,
    mut progress: impl FnMut(f64) -> R,
) -> Result<WalkResult, WalkError> {
    settings.input_noise.validate()?;
    let nodes = pattern_nodes(model, pattern)?;
    let n_nodes = nodes.len();
    let mut sim = Simulator::new(description, servo_config(model, settings)?)?;
    // Joint order: the simulator's names → the model's indices.
    let model_names = model.joint_names();
    let sim_to_model: Vec<usize> =
        sim.joint_names()
            .iter()
            .map(|name| {
                model_names.iter().position(|m| m == name).ok_or_else(|| {
                    WalkError::Mismatch(format!("joint {name} not in the robot model"))
                })
            })
            .collect::<Result<_, _>>()?;
    let nj = model_names.len();
    let foot_links = model.foot_links().clone();
    let idx = *model.leg_joint_indices();

    let mut gait = GaitSettings::new(pattern.com_height);
    gait.dx = pattern.dx;
    gait.tracker.dt = settings.sim.dt;
    gait.tracker.terminal_ramp_nodes = settings.terminal_ramp_nodes;
    gait.tracker.kv = settings.kv;
    gait.tracker.kzmp = settings.kzmp;
    gait.stabilizer = settings.stabilizer_settings;
    gait.stabilizer_enabled = settings.stabilizer;
    gait.foot_force_control = settings.foot_force_control;
    gait.zmp_command_margin = settings.zmp_command_margin;
    gait.rolling_edge_angle = settings.rolling_edge_angle;
    gait.swing_pitch_gain = settings.swing_pitch_gain;
    gait.swing_roll_gain = settings.swing_roll_gain;
    gait.com_bias_calibration = settings.com_bias_calibration;
    let sole = sole_of(model)?;
    let robot = GaitRobot {
        legs: *model.legs(),
        leg_joints: idx,
        n_joints: nj,
        sole,
    };
    let half_width = gait.sole_half_width;
    let sizes = WorkspaceSizes::new(n_nodes, gait.tracker.dt, gait.preview_horizon)?;
    let mut gp = vec![0.0; sizes.preview_gains];
    let mut window = vec![0.0; sizes.previewed_zmp];
    let mut py = vec![0.0; sizes.py_star];
    let mut ctl = GaitController::new(
        gait,
        robot,
        GaitPattern {
            v_star: &pattern.v,
            px_star: &pattern.px,
            nodes: &nodes,
        },
        GaitWorkspace {
            preview_gains: &mut gp,
            previewed_zmp: &mut window,
            py_star: &mut py,
        },
    )?;

    let q0_model = &pattern.q[..nj];
    let to_sim = |q_model: &[f64], q_sim: &mut [f64]| {
        for (s, &m) in q_sim.iter_mut().zip(&sim_to_model) {
            *s = q_model[m];
        }
    };
    let mut q_sim = vec![0.0; nj];
    to_sim(q0_model, &mut q_sim);
    sim.reset(&q_sim)?;
    if let Some(path) = &settings.log {
        let mut setup = LogSetup {
            gait_fields: WALK_GAIT_FIELDS.iter().map(|s| s.to_string()).collect(),
            ..LogSetup::default()
        };
        // Every controller setting of the walk (the simulator's are in
        // `sqd.sim`); the foot force control as it acts: never without the
        // stabilizer.
        let foot_force_control = settings.foot_force_control.filter(|_| settings.stabilizer);
        let meta: std::collections::BTreeMap<String, String> = [
            ("kv", settings.kv.to_string()),
            ("kzmp", settings.kzmp.to_string()),
            ("stabilizer", settings.stabilizer.to_string()),
            (
                "stabilizer_settings",
                format!("{:?}", settings.stabilizer_settings),
            ),
            ("foot_force_control", format!("{foot_force_control:?}")),
            (
                "terminal_ramp_nodes",
                settings.terminal_ramp_nodes.to_string(),
            ),
            ("sole_anchor", settings.sole_anchor.to_string()),
            (
                "zmp_command_margin",
                format!("{:?}", settings.zmp_command_margin),
            ),
            (
                "rolling_edge_angle",
                format!("{:?}", settings.rolling_edge_angle),
            ),
            ("swing_pitch_gain", settings.swing_pitch_gain.to_string()),
            ("swing_roll_gain", settings.swing_roll_gain.to_string()),
            (
                "com_bias_calibration",
                format!("{:?}", settings.com_bias_calibration),
            ),
            (
                "ankle_roll_servo",
                format!("{:?}", settings.ankle_roll_servo),
            ),
            ("input_noise", format!("{:?}", settings.input_noise)),
            ("settle_time", settings.settle_time.to_string()),
            ("max_time", settings.max_time.to_string()),
            ("dx", pattern.dx.to_string()),
            ("com_height", pattern.com_height.to_string()),
            ("nodes", n_nodes.to_string()),
        ]
        .into_iter()
        .map(|(k, v)| (k.to_string(), v))
        .collect();
        setup.metadata.insert("sqd_walk".to_string(), meta);
        let mut log = SimLog::create(path, &sim, setup)?;
        let steps: Vec<[f64; 3]> = pattern
            .footsteps
            .iter()
            .map(|f| [f[0], f[1], 0.0])
            .collect();
        log.set_footsteps(&steps)?;
        sim.attach_log(log)?;
    }

    let mut rec = WalkRecord::default();
    let mut q_model = vec![0.0; nj];
    let dt = settings.sim.dt;
    let max_cycles = (settings.max_time / dt).ceil() as usize;
    let settle_cycles = (settings.settle_time / dt).ceil() as usize;
    let mut finished_at: Option<usize> = None;
    let mut fall_time = None;
    let mut degraded = 0usize;
    let mut controller_fall = None;
    let mut nonfinite_targets = 0usize;
    let mut com_bias = [0.0; 2];
    let noise = settings.input_noise;
    let mut rng = Gaussian::new(noise.seed);
    let wall = Instant::now();
    let mut cycle = 0usize;
    // World poses of the two sole links (position, quaternion x y z w), read
    // once per cycle after the physics step.
    let read_soles = |sim: &Simulator| {
        [0, 1].map(|i| {
            sim.link_pose(&foot_links[i])
                .unwrap_or(([f64::NAN; 3], [f64::NAN; 4]))
        })
    };
    let mut soles = read_soles(&sim);
    while cycle < max_cycles {
        let s = sim.sensors();
        let mut input = GaitInput {
            com: s.com,
            com_velocity: s.com_velocity,
            zmp: s.zmp,
            foot_force: [s.feet[0].wrench[2], s.feet[1].wrench[2]],
            // The soles by kinematics (the simulated link poses; undelayed,
            // they move only in swing, where the anchor does not use them).
            sole_position: settings
                .sole_anchor
                .then(|| soles.map(|(p, _)| [p[0], p[1]])),
            // The simulated IMU.
            base_pitch: Some(pitch_of(&s.base_orientation)),
            base_roll: Some(roll_of(&s.base_orientation)),
        };
        for i in 0..2 {
            input.zmp[i] += rng.sample(noise.zmp_std);
            input.com_velocity[i] += rng.sample(noise.speed_std);
        }
        // Drawn after the others, so that without it the draws are as before.
        for angle in [&mut input.base_pitch, &mut input.base_roll]
            .into_iter()
            .flatten()
        {
            *angle += rng.sample(noise.tilt_std);
        }
        let mut out = GaitOutput::new(&mut q_model);
        let t0 = Instant::now();
        ctl.step(&input, &mut out);
        let step_time = t0.elapsed().as_secs_f64();
        let st = out.tracker;
        let f = out.flags;
        if f.sensor_invalid || f.ik_degraded || f.internal_error || f.tracker_saturated {
            degraded += 1;
        }
        if f.fall_detected && controller_fall.is_none() {
            controller_fall = Some(st.t);
        }
        if out.q.iter().any(|v| !v.is_finite()) {
            nonfinite_targets += 1;
        }
        let (com_ref, zmp_ref, lat, prev_y, delta) = (
            out.com_ref,
            out.zmp_ref,
            out.lateral_com,
            out.previewed_zmp_y,
            out.stabilizer.com_offset,
        );
        let anchor = out.sole_anchor;
        let foot_height = out.foot_height_offset;
        com_bias = out.com_bias;
        to_sim(&q_model, &mut q_sim);
        let kk = st.k.min(n_nodes - 1);
        if let Some(log) = sim.log_mut() {
            let values = [
                st.k as f64,
                st.h,
                st.iterations as f64,
                st.speed,
                pattern.v[kk],
                st.zmp,
                pattern.px[kk],
                zmp_ref[1],
                com_ref[0],
                com_ref[1],
                prev_y,
                step_time * 1e6,
                foot_height[0] - foot_height[1],
            ];
            for (name, v) in WALK_GAIT_FIELDS.iter().zip(values) {
                log.set_gait(name, v)?;
            }
        }
        sim.step_with(&q_sim)?;
        let s = sim.true_sensors();
        // Record.
        let node = &nodes[kk];
        rec.t.push(st.t);
        rec.k.push(st.k);
        rec.h.push(st.h);
        rec.iterations.push(st.iterations);
        rec.x.push(st.x);
        rec.speed.push(st.speed);
        rec.speed_ref.push(pattern.v[kk]);
        rec.zmp_sqd.push(st.zmp);
        rec.zmp_ref_x.push(pattern.px[kk]);
        rec.com.push(s.com);
        rec.com_velocity.push(s.com_velocity);
        rec.zmp.push(s.zmp);
        rec.com_ref.push([com_ref[0], lat[0], com_ref[2]]);
        rec.zmp_preview_y.push(prev_y);
        rec.foot_force
            .push([s.feet[0].wrench[2], s.feet[1].wrench[2]]);
        let knee_of = |leg: usize| {
            let m = idx[leg][sqd_core::kinematics::KNEE];
            sim_to_model
                .iter()
                .position(|&x| x == m)
                .map(|i| s.q[i])
                .unwrap_or(f64::NAN)
        };
        rec.knee.push([knee_of(0), knee_of(1)]);
        soles = read_soles(&sim);
        rec.foot_pitch.push(soles.map(|(_, q)| pitch_of(&q)));
        rec.foot_position.push(soles.map(|(p, _)| p));
        rec.foot_yaw.push(soles.map(|(_, q)| yaw_of(&q)));
        rec.contact_points
            .push([s.feet[0].points.len(), s.feet[1].points.len()]);
        rec.contact.push([
            contact_code(node.feet[0].contact),
            contact_code(node.feet[1].contact),
        ]);
        let hull = if soles
            .iter()
            .all(|(p, q)| p.iter().chain(q).all(|v| v.is_finite()))
        {
            let pose = |(p, q): ([f64; 3], [f64; 4])| {
                Isometry3::from_parts(
                    sqd_core::nalgebra::Translation3::new(p[0], p[1], p[2]),
                    sqd_core::nalgebra::UnitQuaternion::from_quaternion(
                        sqd_core::nalgebra::Quaternion::new(q[3], q[0], q[1], q[2]),
                    ),
                )
            };
            support_polygon(&soles.map(pose), s.foot_contact, &sole, half_width)
        } else {
            Vec::new()
        };
        let bbox = if hull.is_empty() {
            [f64::NAN; 4]
        } else {
            let mut b = [
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::INFINITY,
                f64::NEG_INFINITY,
            ];
            for p in &hull {
                b[0] = b[0].min(p[0]);
                b[1] = b[1].max(p[0]);
                b[2] = b[2].min(p[1]);
                b[3] = b[3].max(p[1]);
            }
            b
        };
        rec.support.push(bbox);
        rec.zmp_margin.push(support_margin(&hull, s.zmp));
        rec.base_position.push(s.base_position);
        let bq = s.base_orientation;
        let (roll, pitch, yaw) = sqd_core::nalgebra::UnitQuaternion::from_quaternion(
            sqd_core::nalgebra::Quaternion::new(bq[3], bq[0], bq[1], bq[2]),
        )
        .euler_angles();
        rec.base_rpy.push([roll, pitch, yaw]);
        rec.com_offset.push(delta);
        rec.foot_height_offset.push(foot_height);
        rec.sole_anchor.push(anchor);
        rec.cycle_time.push(step_time);
        if cycle % FILMSTRIP_EVERY == 0 {
            let mut pts = [[f64::NAN; 3]; 8];
            for leg in 0..2 {
                let q_leg: [f64; 6] = core::array::from_fn(|j| {
                    let m = idx[leg][j];
                    sim_to_model
                        .iter()
                        .position(|&x| x == m)
                        .map(|i| s.q[i])
                        .unwrap_or(0.0)
                });
                let bp = s.base_position;
                let bq = s.base_orientation;
                let base = Isometry3::from_parts(
                    sqd_core::nalgebra::Translation3::new(bp[0], bp[1], bp[2]),
                    sqd_core::nalgebra::UnitQuaternion::from_quaternion(
                        sqd_core::nalgebra::Quaternion::new(bq[3], bq[0], bq[1], bq[2]),
                    ),
                );
                let mut frames = [Isometry3::identity(); 7];
                model.legs()[leg].link_frames(&q_leg, &mut frames);
                for (i, fi) in [2usize, 3, 4, 6].iter().enumerate() {
                    let p = base * sqd_core::nalgebra::Point3::from(frames[*fi].translation.vector);
                    pts[4 * leg + i] = [p.x, p.y, p.z];
                }
            }
            rec.legs.push((st.t, pts));
        }
        // Fall: base height 10 cm off the pattern's, or trunk tilt > 10°.
        let nominal = nodes[kk].base_z;
        if fall_time.is_none()
            && ((s.base_position[2] - nominal).abs() > 0.10
                || tilt_of(&s.base_orientation) > 10f64.to_radians())
        {
            fall_time = Some(st.t);
        }
        if finished_at.is_none() && st.finished {
            finished_at = Some(cycle);
        }
        cycle += 1;
        if cycle % 250 == 0 {
            let frac = match finished_at {
                Some(c0) => ((cycle - c0) as f64 / settle_cycles as f64).min(1.0),
                None => st.k as f64 / (n_nodes - 1) as f64,
            };
            if progress(frac).stop() {
                sim.finish_log()?;
                return Err(WalkError::Interrupted);
            }
        }
        if let Some(c0) = finished_at {
            if cycle >= c0 + settle_cycles {
                break;
            }
        }
        if let Some(tf) = fall_time {
            // Keep half a second after a fall, then stop.
            if st.t > tf + 0.5 {
                break;
            }
        }
    }
    // The last report: the walk is done, so a request to stop changes nothing.
    let _ = progress(1.0);
    // The log's background writer finishes the file here: its time counts.
    sim.finish_log()?;
    let wall_time = wall.elapsed().as_secs_f64();
    let mut summary = summarize(&rec, finished_at, fall_time, wall_time, dt, degraded);
    summary.controller_fall_time_s = controller_fall;
    summary.nonfinite_target_cycles = nonfinite_targets;
    summary.com_bias_m = com_bias;
    summary.pattern_time_s = pattern.t.last().copied().unwrap_or(0.0);
    Ok(WalkResult {
        summary,
        record: rec,
    })
}

fn summarize(
    rec: &WalkRecord,
    finished_at: Option<usize>,
    fall_time: Option<f64>,
    wall_time: f64,
    dt: f64,
    degraded: usize,
) -> WalkSummary {
    let n = rec.t.len();
    let mut s = WalkSummary {
        fell: fall_time.is_some(),
        fall_time_s: fall_time,
        degraded_cycles: degraded,
        sim_time_s: n as f64 * dt,
        ..WalkSummary::default()
    };
    if n == 0 {
        return s;
    }
    s.distance_m = rec.com[n - 1][0] - rec.com[0][0];
    s.finished = finished_at.is_some();
    let end = finished_at.unwrap_or(n - 1);
    s.walk_time_s = rec.t[end];
    s.final_com_speed_mps = finished_at
        .map(|end| end + (1.0 / dt).round() as usize)
        .and_then(|i| rec.com_velocity.get(i))
        .map(|v| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt());
    // Support knee in single support (pattern: one foot loaded, the other swinging).
    let mut knee_max: f64 = 0.0;
    for i in 0..n {
        let c = rec.contact[i];
        for leg in 0..2 {
            if c[leg] != 0 && c[1 - leg] == 0 {
                knee_max = knee_max.max(rec.knee[i][leg].abs());
            }
        }
    }
    s.max_support_knee_deg = knee_max.to_degrees();
    // The margin is finite exactly in the cycles with a measured ZMP (a
    // loaded foot and a finite ZMP).
    s.zmp_cycles = rec.zmp_margin.iter().filter(|m| m.is_finite()).count();
    s.airborne_cycles = n - s.zmp_cycles;
    let inside = rec.zmp_margin.iter().filter(|m| **m > 0.0).count();
    s.zmp_inside_ratio = inside as f64 / s.zmp_cycles.max(1) as f64;
    s.min_zmp_margin_m = rec
        .zmp_margin
        .iter()
        .filter(|m| m.is_finite())
        .fold(f64::INFINITY, |a, &b| a.min(b));
    s.max_sqd_iterations = rec.iterations.iter().copied().max().unwrap_or(0);
    s.sim_realtime_factor = n as f64 * dt / wall_time.max(1e-9);
    let mut times: Vec<f64> = rec.cycle_time.clone();
    times.sort_by(|a, b| a.total_cmp(b));
    s.max_cycle_us = times.last().copied().unwrap_or(0.0) * 1e6;
    s.median_cycle_us = times[times.len() / 2] * 1e6;
    let start = end.saturating_sub((0.5 / dt) as usize);
    s.final_speed_error_mps = (start..=end)
        .map(|i| (rec.speed[i] - rec.speed_ref[i]).abs())
        .fold(0.0, f64::max);
    // Touchdown / lift-off pitches and slip of flat loaded soles, from the
    // pattern's contact sequence and the measured foot pitch.
    for leg in 0..2 {
        for i in 1..n {
            let (a, b) = (rec.contact[i - 1][leg], rec.contact[i][leg]);
            if a == 0 && b != 0 {
                s.touchdown_pitch_rad.push(rec.foot_pitch[i][leg]);
            }
            if a != 0 && b == 0 {
                s.liftoff_pitch_rad.push(rec.foot_pitch[i - 1][leg]);
            }
        }
        // Slip: horizontal drift of the sole while the pattern holds it flat
        // (heel and toe rolls move the sole origin by design).
        let mut anchor: Option<[f64; 3]> = None;
        for i in 0..n {
            let flat = rec.contact[i][leg] == 1 && rec.foot_force[i][leg] > 10.0;
            if !flat {
                anchor = None;
                continue;
            }
            let p = rec.foot_position[i][leg];
            let a = *anchor.get_or_insert(p);
            let d = ((p[0] - a[0]).powi(2) + (p[1] - a[1]).powi(2)).sqrt();
            if d.is_finite() {
                s.max_foot_slip_m = s.max_foot_slip_m.max(d);
            }
        }
    }
    s
}
