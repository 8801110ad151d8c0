//! The spatial walking pattern `{p*_x, p*_y, v*, q*}` (Section II, eqs 2 and 9):
//! the kinematic pattern of [`sqd_core::walking_pattern`] on a robot model, its
//! sagittal speed and ZMP, and a versioned file format to save and load it.
//!
//! # File format (version 1, little endian)
//! ```text
//! magic      8 bytes  b"SQDPAT\0\0"
//! version    u32      1
//! nodes      u32      N + 1
//! joints     u32      n_joints
//! footsteps  u32      n_footsteps
//! dx         f64      m
//! com_height f64      m
//! names      n_joints × (u32 byte length, UTF-8 bytes)
//! arrays     f64: x (N+1), v (N+1), t (N+1), px (N+1), py (N+1), q ((N+1)·n_joints, row-major),
//!            base_position ((N+1)·3), base_orientation ((N+1)·4, x y z w), com ((N+1)·3),
//!            leg_points ((N+1)·2·4·3), footsteps (n_footsteps·3)
//! checksum   u64      FNV-1a 64 of every preceding byte
//! ```

use std::path::Path;

use sqd_core::commands;
use sqd_core::ddp::{DdpResult, DdpSettings, ZmpSupport};
use sqd_core::kinematics::IkSettings;
use sqd_core::mass_model::MassModel;
use sqd_core::nalgebra::{Isometry3, Point3};
use sqd_core::sqd::{Sqd, DEFAULT_BETA, DEFAULT_EPS, DEFAULT_GRAVITY};
use sqd_core::support_region::{shrunk_support_x, DEFAULT_ROLLING_EDGE_ANGLE};
use sqd_core::walking_pattern::{generate, Biped, FootstepPlan, PatternNode};
use thiserror::Error;

use crate::offline::{sagittal_commands, OfflineError, PatternOptimizer};
use crate::robot_model::{RobotModel, SoleBoxMiss};

/// Magic bytes of a pattern file.
pub const MAGIC: [u8; 8] = *b"SQDPAT\0\0";
/// The file format version written and read.
pub const VERSION: u32 = 1;

/// Why a walk cannot be planned.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum PlanError {
    /// A parameter is invalid.
    #[error(transparent)]
    Core(#[from] sqd_core::Error),
    /// The sagittal optimisation could not run (bad input or out of memory).
    #[error(transparent)]
    Offline(#[from] OfflineError),
    /// The robot's soles have no box to take the heel and toe edges from.
    #[error(
        "foot link `{foot}` has no sole collision box (a box whose bottom face is the link's z = 0 plane): {miss}"
    )]
    NoSoleBox {
        /// The left foot link.
        foot: String,
        /// What the nearest box misses.
        miss: SoleBoxMiss,
    },
    /// A foot cannot reach its planned pose.
    #[error("the step plan is out of the legs' reach at hip x = {x} m (node {node}); shorten the steps or the double support, or raise the heel-strike/toe-off angles")]
    Unreachable {
        /// First unreachable node.
        node: usize,
        /// Its hip position, m.
        x: f64,
    },
}

/// Why a pattern file cannot be read or written.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum PatternFileError {
    /// I/O failure.
    #[error("pattern file I/O: {0}")]
    Io(#[from] std::io::Error),
    /// Not a pattern file.
    #[error("not an sqd pattern file (bad magic bytes)")]
    BadMagic,
    /// A version this library does not read.
    #[error(
        "pattern file version {found} is not supported (this library reads version {supported})"
    )]
    UnsupportedVersion {
        /// Version in the file.
        found: u32,
        /// Version supported.
        supported: u32,
    },
    /// The file ends early.
    #[error("pattern file is truncated: {needed} bytes needed, {got} present")]
    Truncated {
        /// Bytes needed.
        needed: usize,
        /// Bytes present.
        got: usize,
    },
    /// The checksum does not match.
    #[error("pattern file checksum mismatch (stored {stored:#018x}, computed {computed:#018x})")]
    Checksum {
        /// Stored checksum.
        stored: u64,
        /// Computed checksum.
        computed: u64,
    },
    /// The content is inconsistent (bad names, trailing bytes, non-finite values).
    #[error("pattern file is malformed: {0}")]
    Malformed(String),
    /// The pattern does not belong to the given robot.
    #[error("pattern does not match the robot: {0}")]
    Mismatch(String),
}

/// Options of [`plan_walk`]. Defaults: the paper's example.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WalkOptions {
    /// The step plan (steps, width, swing, heel/toe angles, double support, dx).
    pub plan: FootstepPlan,
    /// Top commanded speed, m/s (default 0.5; DESIGN.md §3 item 3).
    pub v_max: f64,
    /// Lowest speed eps, m/s (default 0.005).
    pub eps: f64,
    /// ZMP weight beta (default 1).
    pub beta: f64,
    /// Gravity, m/s² (default 9.81).
    pub g: f64,
    /// CoM height of eq 3, m; `None` = the pattern's average CoM height.
    pub com_height: Option<f64>,
    /// Settings of the DDP of eq 9.
    pub ddp: DdpSettings,
    /// Keep the DDP's ZMP `p*` this far (m, `>= 0`) inside the support
    /// region the kinematic pattern plans along x
    /// ([`sqd_core::support_region`], a sole rolled by more than
    /// [`Self::zmp_support_rolling_angle`] counting only at its edge), by the
    /// penalty of [`sqd_core::ddp::optimize_pattern_within`] with weight
    /// [`ZMP_SUPPORT_WEIGHT`] — an extension of the paper; `None` solves eq 9
    /// as printed. Default `Some(0.04)`.
    ///
    /// Why (measured 2026-12-13 on the built-in robot, the `walk_debug`
    /// example, before the swing-sole levelling of
    /// `GaitSettings::swing_roll_gain`; with it 98.25 % against 97.6 % on
    /// eq 9 alone): eq 9 alone plans `p*` at the foot centres through each
    /// heel/toe double support, up to 16.5 cm outside the rolling edges, and
    /// up to 4.1 mm past the heel or toe in 77 single-support nodes. With
    /// 0.04 m the walk's ZMP is strictly inside the support polygon in 98.1 %
    /// of cycles instead of 97.6 % (single support 32 misses instead of 41,
    /// heel/toe double support 39 instead of 53), and in 22 of 26 ablations
    /// and variants of the walk the ratio rises (by up to 9 points; without
    /// the feedback of eqs 11–12, and with 5000 N·m/rad servos, the walk no
    /// longer falls); it falls with the stabilizer off (92.0 → 74.3 %: the
    /// final stop rocks), with four steps (96.7 → 96.2 %), with the
    /// simulator's default kp 1e4 servos (94.4 → 93.4 %, slip 10.5 mm) and
    /// with 0.45 m steps (93.2 → 93.1 %) — the table in the README. Margins
    /// of 0.03 and 0.05 m give a mean of 96.2 and 96.0 % over 14 of these
    /// walks against 96.6 % at 0.04 (93.0 % for eq 9 alone). Range `[0,
    /// (toe + heel) / 2)`; where a region is narrower than twice the margin
    /// (a rolling edge alone) its midpoint is both bounds
    /// ([`shrunk_support_x`]).
    pub zmp_support_margin: Option<f64>,
    /// For [`Self::zmp_support_margin`]: a sole the kinematic pattern rolls on
    /// its heel or toe edge by more than this angle (rad, in `[0, 1]`)
    /// supports the planned ZMP only at that edge; `None`: every loaded sole
    /// counts whole. Default `Some(`[`DEFAULT_ROLLING_EDGE_ANGLE`]`)` (0.01,
    /// as the controller's `GaitSettings::rolling_edge_angle`).
    ///
    /// A smaller angle keeps `p*` on the front heel until the front sole is
    /// nearly flat in the pattern. Measured 2026-12-13 on the built-in
    /// robot's default walk (`walk_debug` with `ZSUP_EDGE`; the share of
    /// cycles with the ZMP strictly inside the support polygon, and its mean
    /// over 14 variants of the walk): 0.01 rad 98.25 % (mean 96.88 %), 0.005
    /// 98.41 (97.08), 0.003 98.35 (97.32), 0.0015 98.68 (97.47), 0.001 98.83
    /// (97.46), 0 98.77 (95.90); `None` 97.48. But the push margins of the
    /// robustness experiment (the `robustness` example) move with it: at
    /// 0.0015 all 8 pushes still survive 0.15 m/s, the backward one in double
    /// support only just (0.15 against 0.27 m/s at 0.01), four others drop by
    /// 0.02–0.06 m/s and two rise by 0.01 (the CoM-x error survived widens
    /// from −3.0 … +3.2 to −3.2 … +3.4 cm); at 0.001 and 0.003 two of the 8
    /// fall below 0.15 m/s. So the default stays at the controller's angle.
    pub zmp_support_rolling_angle: Option<f64>,
}

/// Weight `w` (per m²) of the support-region penalty of
/// [`WalkOptions::zmp_support_margin`]: against β = 1 on the ZMP command
/// error, 1 cm outside costs as much as a 32 cm error of the command, so
/// on the built-in robot's walk the planned ZMP stays within 0.3 mm of the
/// bounds (the DDP converges in 66 iterations, against 8 for eq 9 alone).
pub const ZMP_SUPPORT_WEIGHT: f64 = 1e3;

impl Default for WalkOptions {
    fn default() -> Self {
        Self {
            plan: FootstepPlan::default(),
            v_max: 0.5,
            eps: DEFAULT_EPS,
            beta: DEFAULT_BETA,
            g: DEFAULT_GRAVITY,
            com_height: None,
            ddp: DdpSettings::default(),
            zmp_support_margin: Some(0.04),
            zmp_support_rolling_angle: Some(DEFAULT_ROLLING_EDGE_ANGLE),
        }
    }
}

/// The spatial walking pattern on the grid `x_k = dx·k`, k = 0..N.
#[derive(Debug, Clone, PartialEq)]
pub struct SpatialPattern {
    /// Grid size, m.
    pub dx: f64,
    /// Hip positions x_k, m, (N+1).
    pub x: Vec<f64>,
    /// Speeds v*_k, m/s, (N+1): the DDP solution of eq 9.
    pub v: Vec<f64>,
    /// Node times t_k of eq 4, s, (N+1).
    pub t: Vec<f64>,
    /// Sagittal ZMP p*_x,k, m, (N+1) (`p_N` = the command, DESIGN.md §3 item 5).
    pub px: Vec<f64>,
    /// Lateral ZMP pattern p*_y,k, m, (N+1).
    pub py: Vec<f64>,
    /// Joint names, the columns of `q`.
    pub joint_names: Vec<String>,
    /// Joint angles q*_k, rad, (N+1)·n_joints row-major.
    pub q: Vec<f64>,
    /// Root-link position in the world, m, (N+1)·3.
    pub base_position: Vec<f64>,
    /// Root-link orientation, quaternion x y z w, (N+1)·4.
    pub base_orientation: Vec<f64>,
    /// Whole-body CoM, m, (N+1)·3.
    pub com: Vec<f64>,
    /// Stick-figure points of each leg in the world, m, (N+1)·2·4·3: for the left
    /// then the right leg, the hip (third hip joint), knee, ankle (fifth joint)
    /// and sole origins.
    pub leg_points: Vec<f64>,
    /// CoM height of eq 3 used for v* and p*_x, m.
    pub com_height: f64,
    /// Support footprints (x, y, z), m, n_steps + 1 rows.
    pub footsteps: Vec<[f64; 3]>,
    /// How the DDP ended (status, cost J_G, iterations); `None` for a loaded file.
    pub ddp: Option<DdpResult>,
}

impl SpatialPattern {
    /// Number of nodes N + 1.
    pub fn nodes(&self) -> usize {
        self.x.len()
    }
}

/// Largest grid of a planned walk, nodes (10^6: 1 km at dx = 1 mm, ~5 s to plan
/// on the dev machine at the measured 5 µs per node): a plan is computed and
/// stored node by node, so a longer one is refused rather than left to run for
/// minutes or exhaust memory.
pub const MAX_PLAN_NODES: usize = 1_000_000;

/// Plans the walk on `model`: the kinematic pattern (q*, base pose, CoM, p*_y)
/// of [`sqd_core::walking_pattern::generate`], its average CoM height (eq 3's
/// z, unless given), the sagittal commands of [`sqd_core::commands`] on the same
/// footprints, and v*, p*_x from the DDP of eq 9 ([`sqd_core::ddp`]), with the
/// planned ZMP kept inside the planned support region when
/// [`WalkOptions::zmp_support_margin`] is set (the default).
///
/// # Errors
/// [`PlanError::Core`] for an invalid plan, among them one of more than
/// [`MAX_PLAN_NODES`] nodes or with steps shorter than `dx`; [`PlanError::Unreachable`] for steps the legs cannot
/// make; [`PlanError::NoSoleBox`], [`PlanError::Offline`].
pub fn plan_walk(model: &RobotModel, options: &WalkOptions) -> Result<SpatialPattern, PlanError> {
    let plan = &options.plan;
    let n = plan.validate()?;
    if plan.step_length < plan.dx {
        // A step shorter than a grid interval has no node of its own.
        return Err(PlanError::Core(sqd_core::Error::OutOfRange {
            name: "step_length",
            value: plan.step_length,
            min: plan.dx,
            max: f64::INFINITY,
            bounds: sqd_core::Bounds::Closed,
        }));
    }
    if n > MAX_PLAN_NODES {
        return Err(PlanError::Core(sqd_core::Error::OutOfRange {
            name: "n_steps * step_length / dx (grid nodes)",
            value: n as f64,
            min: 1.0,
            max: MAX_PLAN_NODES as f64,
            bounds: sqd_core::Bounds::Closed,
        }));
    }
    let sole = model.sole().map_err(|miss| PlanError::NoSoleBox {
        foot: model.foot_links()[0].clone(),
        miss: miss.clone(),
    })?;
    if let Some(m) = options.zmp_support_margin {
        // At half the sole length a flat sole's region is a point.
        let half = 0.5 * (sole.toe + sole.heel);
        if !(m.is_finite() && (0.0..half).contains(&m)) {
            return Err(PlanError::Core(sqd_core::Error::OutOfRange {
                name: "zmp_support_margin",
                value: m,
                min: 0.0,
                max: half,
                bounds: sqd_core::Bounds::ClosedOpen,
            }));
        }
    }
    if let Some(a) = options.zmp_support_rolling_angle {
        crate::walk::check_within("zmp_support_rolling_angle", a, 1.0)?;
    }
    let masses = MassModel::new(model.point_masses())?;
    let biped = Biped {
        legs: *model.legs(),
        sole,
        masses,
    };
    let mut nodes = vec![PatternNode::default(); n + 1];
    let summary = generate(&biped, plan, &IkSettings::default(), &mut nodes)?;
    if let Some(node) = summary.first_unreachable {
        return Err(PlanError::Unreachable {
            node,
            x: plan.dx * node as f64,
        });
    }
    let com_height = match options.com_height {
        Some(h) => h,
        None => summary.com_height,
    };
    let sqd = Sqd::new(plan.dx, com_height, options.beta, options.eps, options.g)?;
    let commands = sagittal_commands(&commands::StepPlan {
        n_steps: plan.n_steps,
        step_length: plan.step_length,
        v_max: options.v_max,
        dx: plan.dx,
        eps: options.eps,
    })?;
    let mut optimizer = PatternOptimizer::new(n)?;
    let bounds = match options.zmp_support_margin {
        Some(margin) => {
            let (mut lo, mut hi) = (vec![0.0; n], vec![0.0; n]);
            shrunk_support_x(
                &nodes,
                &sole,
                options.zmp_support_rolling_angle,
                margin,
                &mut lo,
                &mut hi,
            )?;
            Some((lo, hi))
        }
        None => None,
    };
    let support = bounds.as_ref().map(|(lo, hi)| ZmpSupport {
        lo,
        hi,
        weight: ZMP_SUPPORT_WEIGHT,
    });
    let solution = optimizer.optimize_within(
        &sqd,
        &commands.p_cmd,
        &commands.v_cmd,
        support,
        None,
        &options.ddp,
    )?;
    // p*_N is not produced by eq 9: it is the command (DESIGN.md §3 item 5).
    let mut px = solution.p;
    px.push(commands.p_cmd[n]);
    let nj = model.joint_names().len();
    let idx = model.leg_joint_indices();
    let mut q = vec![0.0; (n + 1) * nj];
    let mut base_position = Vec::with_capacity((n + 1) * 3);
    let mut base_orientation = Vec::with_capacity((n + 1) * 4);
    let mut com = Vec::with_capacity((n + 1) * 3);
    let mut leg_points = Vec::with_capacity((n + 1) * 24);
    for (row, node) in q.chunks_exact_mut(nj).zip(nodes.iter()) {
        let base = Isometry3::translation(node.x, 0.0, node.base_z);
        for (leg, qi) in model.legs().iter().zip(node.q.iter()) {
            let mut frames = [Isometry3::identity(); 7];
            leg.link_frames(qi, &mut frames);
            for f in [2, 3, 4, 6] {
                let p = base * Point3::from(frames[f].translation.vector);
                leg_points.extend_from_slice(&[p.x, p.y, p.z]);
            }
        }
        for (leg, leg_idx) in idx.iter().enumerate() {
            for (i, &j) in leg_idx.iter().enumerate() {
                row[j] = node.q[leg][i];
            }
        }
        base_position.extend_from_slice(&[node.x, 0.0, node.base_z]);
        base_orientation.extend_from_slice(&[0.0, 0.0, 0.0, 1.0]);
        com.extend_from_slice(node.com.as_slice());
    }
    let mut footsteps = vec![[0.0; 3]; plan.n_steps + 1];
    plan.footprints(&mut footsteps)?;
    Ok(SpatialPattern {
        dx: plan.dx,
        x: nodes.iter().map(|n| n.x).collect(),
        v: solution.v,
        t: solution.t,
        px,
        py: nodes.iter().map(|n| n.zmp_y).collect(),
        joint_names: model.joint_names().to_vec(),
        q,
        base_position,
        base_orientation,
        com,
        leg_points,
        com_height,
        footsteps,
        ddp: Some(solution.result),
    })
}

fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bytes {
        h ^= u64::from(*b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

impl SpatialPattern {
    /// Serialises to the version-1 format (module docs).
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut out = Vec::new();
        out.extend_from_slice(&MAGIC);
        let u32le = |out: &mut Vec<u8>, v: usize| out.extend_from_slice(&(v as u32).to_le_bytes());
        out.extend_from_slice(&VERSION.to_le_bytes());
        u32le(&mut out, self.nodes());
        u32le(&mut out, self.joint_names.len());
        u32le(&mut out, self.footsteps.len());
        out.extend_from_slice(&self.dx.to_le_bytes());
        out.extend_from_slice(&self.com_height.to_le_bytes());
        for name in &self.joint_names {
            u32le(&mut out, name.len());
            out.extend_from_slice(name.as_bytes());
        }
        let arrays: [&[f64]; 11] = [
            &self.x,
            &self.v,
            &self.t,
            &self.px,
            &self.py,
            &self.q,
            &self.base_position,
            &self.base_orientation,
            &self.com,
            &self.leg_points,
            self.footsteps.as_flattened(),
        ];
        for a in arrays {
            for v in a {
                out.extend_from_slice(&v.to_le_bytes());
            }
        }
        let sum = fnv1a(&out);
        out.extend_from_slice(&sum.to_le_bytes());
        out
    }

    /// Parses the version-1 format, checking magic, version, lengths and checksum.
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, PatternFileError> {
        let mut r = Reader { bytes, at: 0 };
        if r.take(8)? != MAGIC {
            return Err(PatternFileError::BadMagic);
        }
        let version = r.u32()?;
        if version != VERSION {
            return Err(PatternFileError::UnsupportedVersion {
                found: version,
                supported: VERSION,
            });
        }
        let nodes = r.u32()? as usize;
        let nj = r.u32()? as usize;
        let nf = r.u32()? as usize;
        let dx = r.f64()?;
        let com_height = r.f64()?;
        let mut joint_names = Vec::with_capacity(nj.min(4096));
        for _ in 0..nj {
            let len = r.u32()? as usize;
            let name = std::str::from_utf8(r.take(len)?)
                .map_err(|_| PatternFileError::Malformed("joint name is not UTF-8".into()))?;
            joint_names.push(name.to_owned());
        }
        let counts = [
            Some(nodes),
            Some(nodes),
            Some(nodes),
            Some(nodes),
            Some(nodes),
            nodes.checked_mul(nj),
            nodes.checked_mul(3),
            nodes.checked_mul(4),
            nodes.checked_mul(3),
            nodes.checked_mul(24),
            nf.checked_mul(3),
        ];
        let total = counts
            .iter()
            .try_fold(0usize, |acc, c| c.and_then(|c| acc.checked_add(c)))
            .and_then(|t| t.checked_mul(8))
            .ok_or_else(|| PatternFileError::Malformed("array sizes overflow".into()))?;
        let needed = r.at.saturating_add(total).saturating_add(8);
        if bytes.len() < needed {
            return Err(PatternFileError::Truncated {
                needed,
                got: bytes.len(),
            });
        }
        if bytes.len() > needed {
            return Err(PatternFileError::Malformed(format!(
                "{} trailing bytes",
                bytes.len() - needed
            )));
        }
        let body = &bytes[..needed - 8];
        let stored = u64::from_le_bytes(bytes[needed - 8..needed].try_into().unwrap_or([0; 8]));
        let computed = fnv1a(body);
        if stored != computed {
            return Err(PatternFileError::Checksum { stored, computed });
        }
        let mut arrays: Vec<Vec<f64>> = Vec::with_capacity(11);
        for c in counts {
            let c = c.unwrap_or(0);
            let mut a = Vec::with_capacity(c);
            for _ in 0..c {
                let v = r.f64()?;
                if !v.is_finite() {
                    return Err(PatternFileError::Malformed("non-finite value".into()));
                }
                a.push(v);
            }
            arrays.push(a);
        }
        let mut it = arrays.into_iter();
        let mut next = || it.next().unwrap_or_default();
        let (x, v, t, px, py, q) = (next(), next(), next(), next(), next(), next());
        let (base_position, base_orientation, com) = (next(), next(), next());
        let (leg_points, feet) = (next(), next());
        if !(dx.is_finite() && dx > 0.0 && com_height.is_finite() && com_height > 0.0) {
            return Err(PatternFileError::Malformed(format!(
                "dx = {dx}, com_height = {com_height} must be positive"
            )));
        }
        Ok(Self {
            dx,
            x,
            v,
            t,
            px,
            py,
            joint_names,
            q,
            base_position,
            base_orientation,
            com,
            leg_points,
            com_height,
            footsteps: feet.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect(),
            ddp: None,
        })
    }

    /// Writes the pattern to a file.
    pub fn save(&self, path: &Path) -> Result<(), PatternFileError> {
        std::fs::write(path, self.to_bytes())?;
        Ok(())
    }

    /// Reads a pattern file.
    pub fn load(path: &Path) -> Result<Self, PatternFileError> {
        Self::from_bytes(&std::fs::read(path)?)
    }

    /// Reads a pattern file and checks that it is for `model` (same joint names, in order).
    pub fn load_for(path: &Path, model: &RobotModel) -> Result<Self, PatternFileError> {
        let p = Self::load(path)?;
        if p.joint_names != model.joint_names() {
            return Err(PatternFileError::Mismatch(format!(
                "file joints [{}] differ from the robot's [{}]",
                p.joint_names.join(", "),
                model.joint_names().join(", ")
            )));
        }
        Ok(p)
    }
}

struct Reader<'b> {
    bytes: &'b [u8],
    at: usize,
}

impl<'b> Reader<'b> {
    fn take(&mut self, n: usize) -> Result<&'b [u8], PatternFileError> {
        let end = self.at.saturating_add(n);
        match self.bytes.get(self.at..end) {
            Some(s) => {
                self.at = end;
                Ok(s)
            }
            None => Err(PatternFileError::Truncated {
                needed: end,
                got: self.bytes.len(),
            }),
        }
    }

    fn u32(&mut self) -> Result<u32, PatternFileError> {
        let b = self.take(4)?;
        Ok(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    }

    fn f64(&mut self) -> Result<f64, PatternFileError> {
        let b = self.take(8)?;
        let mut a = [0u8; 8];
        a.copy_from_slice(b);
        Ok(f64::from_le_bytes(a))
    }
}
