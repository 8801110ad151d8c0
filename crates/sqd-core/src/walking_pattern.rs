//! The kinematic walking pattern of Section II.A (Figs 2, 3; eqs 1, 2): whole-body
//! poses `q*_k = q(x_k)` on the hip grid `x_k = dx·k`, `k = 0..N`, for a straight
//! walk with **fully stretched support knees**, toe-off and heel-strike.
//!
//! # The step plan
//! Footprints (support-foot positions) `f_j = j·L`, `j = 0..n` (`n = n_steps`,
//! `L = step_length`), the left foot on even `j`, the right foot on odd `j`,
//! at `y = ±step_width/2`. The walk starts and ends with both feet side by side
//! (at `f_0 = 0` and at `f_n = D = n·L`), so the middle swings move a foot `2L`
//! (for the paper's three 0.5 m steps: footprints 0, 0.5, 1.0, 1.5 m, D = 1.5 m,
//! dx = 1 mm, 1501 poses). The hip (the base / root-link origin) is at
//! `(x_k, 0, z_k)`, upright; the hip height `z_k` is a result.
//!
//! Support switches at the midpoints `m_j = (j + ½)L` (the switch points of the
//! ZMP staircase of DESIGN.md §3 item 2). With `d = double_support` (hip travel):
//! - `x ∈ [0, d/2]`: both feet flat at 0 (initial double support);
//! - single support on footprint `j` for `x ∈ [m_{j−1} + d/2, m_j − d/2]`
//!   (`[d/2, ·]` for j = 0, `[·, D − d/2]` for j = n): the support foot flat, its
//!   knee **exactly stretched**, and `z` the stretched-leg height over it; the
//!   other foot swings from toe-off at `f_{j−1}` (flat at 0 for j = 0) to
//!   heel-strike at `f_{j+1}` (flat at D for j = n): sole x, z and pitch are cubic
//!   Hermite curves in the swing progress `s` whose end rates continue the
//!   toe-off and heel-strike rotations (so the foot moves C¹ across lift-off and
//!   touchdown), plus a clearance bump `h·16 s²(1−s)²` on z;
//! - double support around `m_j` (progress `s ∈ [0, 1]`): the rear foot rotates
//!   about its toe edge from flat to the toe-off angle (`θ_to s³`), the front
//!   foot about its heel edge from the heel-strike angle to flat (`θ_hs (1−s)³`); `z` is the lower of the two
//!   stretched-leg heights, so one knee is exactly stretched and the other at
//!   most slightly bent;
//! - `x ∈ [D − d/2, D]`: both feet flat at D.
//!
//! The lateral ZMP pattern `p_y*` (Section III) lies under the support foot in
//! single support and moves linearly between the feet in double support
//! (from and to `y = 0` in the initial and final ones).

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

use crate::kinematics::{IkSettings, IkStatus, Leg, KNEE};
use crate::mass_model::MassModel;
use crate::sqd::node_count;
use crate::{Bounds, Error};

/// Sole dimensions used for heel and toe contact, m, in the sole frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SoleGeometry {
    /// Toe edge at `x = +toe` (> 0).
    pub toe: f64,
    /// Heel edge at `x = −heel` (> 0).
    pub heel: f64,
}

/// A biped for the pattern: two legs in the base frame (0 = left, 1 = right) and
/// the sole geometry (same for both feet).
#[derive(Debug, Clone, Copy)]
pub struct Biped<'a> {
    /// Legs, 0 = left, 1 = right.
    pub legs: [Leg; 2],
    /// Sole geometry.
    pub sole: SoleGeometry,
    /// Masses for the whole-body CoM.
    pub masses: MassModel<'a>,
}

/// The straight-line step plan. Defaults reproduce the paper's example.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FootstepPlan {
    /// Number of steps n (≥ 1; default 3): footprints at `j·step_length`, j = 0..n.
    pub n_steps: usize,
    /// Step length L, m (default 0.5).
    pub step_length: f64,
    /// Lateral distance between the sole centres, m (default 0.19).
    pub step_width: f64,
    /// Swing clearance h (height of the bump added to the swing sole), m (default 0.05).
    pub swing_height: f64,
    /// Heel-strike foot angle (toe up), rad (default 0.2).
    pub heel_strike_angle: f64,
    /// Toe-off foot angle (heel up) at lift-off, rad (default 0.3; the paper
    /// gives none). Why 0.3 (measured on the built-in robot, closed loop,
    /// three 0.5 m steps, `crates/sqd-sim/tests/walk.rs`): with 0.2 the
    /// trailing foot leaves the ground before the leading heel lands, the
    /// collision of the stretched leg leaves the CoM behind the new stance
    /// heel, the stance sole rocks onto its heel edge and the robot yaws
    /// about it and falls; the longer toe roll pushes off through the heel
    /// strike and the walk stays up (0.25–0.4 all walk).
    pub toe_off_angle: f64,
    /// Double-support extent d in hip travel, m (default 0.08; `0 ≤ d < L/2`).
    pub double_support: f64,
    /// Grid size dx, m (default 0.001).
    pub dx: f64,
}

impl Default for FootstepPlan {
    fn default() -> Self {
        Self {
            n_steps: 3,
            step_length: 0.5,
            step_width: 0.19,
            swing_height: 0.05,
            heel_strike_angle: 0.2,
            toe_off_angle: 0.3,
            double_support: 0.08,
            dx: 0.001,
        }
    }
}

/// Contact state of a foot at a node.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Contact {
    /// Sole flat on the ground.
    Flat,
    /// Rotating about its heel edge (toe up).
    Heel,
    /// Rotating about its toe edge (heel up).
    Toe,
    /// In the air.
    Swing,
}

/// Planned pose of one sole (world frame): sole-frame origin (m), pitch about y
/// (rad, > 0 = toe down), and contact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FootPose {
    /// Sole origin, m.
    pub position: Vector3<f64>,
    /// Pitch about y, rad (> 0 toe down).
    pub pitch: f64,
    /// Contact state.
    pub contact: Contact,
}

impl FootPose {
    /// The sole pose as an isometry (world frame).
    pub fn isometry(&self) -> Isometry3<f64> {
        Isometry3::from_parts(
            Translation3::from(self.position),
            UnitQuaternion::from_axis_angle(&Vector3::y_axis(), self.pitch),
        )
    }
}

/// One node of the kinematic pattern.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PatternNode {
    /// Hip (base) x position `x_k = dx·k`, m (eq 1).
    pub x: f64,
    /// Base (hip) height, m.
    pub base_z: f64,
    /// Leg joint angles, rad: `q[0]` left, `q[1]` right, each in the leg's joint order.
    pub q: [[f64; 6]; 2],
    /// Planned sole poses, 0 = left, 1 = right.
    pub feet: [FootPose; 2],
    /// Whole-body CoM, m (world frame).
    pub com: Vector3<f64>,
    /// Lateral ZMP pattern `p_y*`, m.
    pub zmp_y: f64,
    /// IK status of each leg at this node.
    pub ik: [IkStatus; 2],
}

impl Default for PatternNode {
    fn default() -> Self {
        let foot = FootPose {
            position: Vector3::zeros(),
            pitch: 0.0,
            contact: Contact::Flat,
        };
        Self {
            x: 0.0,
            base_z: 0.0,
            q: [[0.0; 6]; 2],
            feet: [foot; 2],
            com: Vector3::zeros(),
            zmp_y: 0.0,
            ik: [IkStatus::Converged; 2],
        }
    }
}

/// Summary of a generated pattern (a status, not an error).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PatternSummary {
    /// Number of nodes N + 1.
    pub nodes: usize,
    /// Average CoM height over the nodes, m: the `z` of eq 3.
    pub com_height: f64,
    /// Lowest and highest hip height, m.
    pub base_z_range: (f64, f64),
    /// Nodes where a leg that must reach its planned sole pose could not
    /// (reach-limited or not converged): 0 for a feasible plan.
    pub unreachable_nodes: usize,
    /// First such node, if any.
    pub first_unreachable: Option<usize>,
    /// Newton iterations of all the IK solves.
    pub ik_iterations: usize,
}

/// Cubic Hermite basis `(h00, h10, h01, h11)` at `s ∈ [0, 1]`.
fn hermite(s: f64) -> (f64, f64, f64, f64) {
    let s = s.clamp(0.0, 1.0);
    let s2 = s * s;
    let s3 = s2 * s;
    (
        2.0 * s3 - 3.0 * s2 + 1.0,
        s3 - 2.0 * s2 + s,
        -2.0 * s3 + 3.0 * s2,
        s3 - s2,
    )
}

/// Support foot of footprint j: 0 = left (even j), 1 = right.
fn side_of(j: usize) -> usize {
    j % 2
}

impl FootstepPlan {
    /// Validates the plan (all finite; `n_steps ≥ 1`; `step_length`, `dx`,
    /// `step_width` > 0; `swing_height`, angles ≥ 0; `0 ≤ double_support <
    /// step_length/2`) and returns N (nodes − 1) by DESIGN.md §3 item 1.
    pub fn validate(&self) -> Result<usize, Error> {
        if self.n_steps == 0 {
            return Err(Error::OutOfRange {
                name: "n_steps",
                value: 0.0,
                min: 1.0,
                max: f64::INFINITY,
                bounds: Bounds::Closed,
            });
        }
        Error::check_positive("step_length", self.step_length)?;
        Error::check_positive("step_width", self.step_width)?;
        Error::check_positive("dx", self.dx)?;
        for (name, v, max) in [
            ("swing_height", self.swing_height, 1.0),
            ("heel_strike_angle", self.heel_strike_angle, 1.0),
            ("toe_off_angle", self.toe_off_angle, 1.0),
        ] {
            Error::check_finite(name, v)?;
            if !(0.0..=max).contains(&v) {
                return Err(Error::OutOfRange {
                    name,
                    value: v,
                    min: 0.0,
                    max,
                    bounds: Bounds::Closed,
                });
            }
        }
        Error::check_finite("double_support", self.double_support)?;
        if self.double_support < 0.0 || self.double_support >= 0.5 * self.step_length {
            return Err(Error::OutOfRange {
                name: "double_support",
                value: self.double_support,
                min: 0.0,
                max: 0.5 * self.step_length,
                bounds: Bounds::ClosedOpen,
            });
        }
        node_count(self.distance(), self.dx)
    }

    /// Walking distance D = n_steps · step_length, m.
    pub fn distance(&self) -> f64 {
        self.n_steps as f64 * self.step_length
    }

    /// Footprint j (support-foot position) in the world: `(j·L, ±w/2, 0)`, + for
    /// the left foot (even j). `j = 0..=n_steps`.
    pub fn footprint(&self, j: usize) -> Vector3<f64> {
        let y = if side_of(j) == 0 { 0.5 } else { -0.5 } * self.step_width;
        Vector3::new(j as f64 * self.step_length, y, 0.0)
    }

    /// Writes the footprints (m, rows `[x, y, z]`) into `out` (length
    /// `n_steps + 1`). These are the steps of the sagittal ZMP staircase
    /// (DESIGN.md §3 item 2).
    pub fn footprints(&self, out: &mut [[f64; 3]]) -> Result<(), Error> {
        Error::check_len("footprints", self.n_steps + 1, out.len())?;
        for (j, o) in out.iter_mut().enumerate() {
            let f = self.footprint(j);
            *o = [f.x, f.y, f.z];
        }
        Ok(())
    }
}

/// What the feet do at hip position x.
enum Phase {
    /// Both flat at footprint `j` (0 or n).
    Standing { j: usize, s: f64 },
    /// Single support on footprint j; swing progress s ∈ [0, 1].
    Single { j: usize, s: f64 },
    /// Double support between footprints j (rear) and j + 1 (front), progress s.
    Double { j: usize, s: f64 },
}

struct Geometry<'p> {
    plan: &'p FootstepPlan,
    sole: SoleGeometry,
    n: usize,
}

impl Geometry<'_> {
    fn phase(&self, x: f64) -> Phase {
        let l = self.plan.step_length;
        let half = 0.5 * self.plan.double_support;
        let d = self.plan.distance();
        if x <= half {
            let s = if half > 0.0 { x / half } else { 1.0 };
            return Phase::Standing { j: 0, s };
        }
        if x >= d - half {
            let s = if half > 0.0 {
                (x - (d - half)) / half
            } else {
                0.0
            };
            return Phase::Standing { j: self.n, s };
        }
        // Footprint whose single-support interval or following double support contains x.
        let j = libm::floor(x / l + 0.5).clamp(0.0, self.n as f64) as usize;
        let (start, end) = self.single_interval(j);
        if x < start {
            // In the double support before j.
            let j0 = j.saturating_sub(1);
            let s0 = (j0 as f64 + 0.5) * l - half;
            return Phase::Double {
                j: j0,
                s: (x - s0) / (2.0 * half),
            };
        }
        if x > end {
            return Phase::Double {
                j,
                s: (x - end) / (2.0 * half),
            };
        }
        let s = if end > start {
            (x - start) / (end - start)
        } else {
            1.0
        };
        Phase::Single { j, s }
    }

    /// Hip travel of the single support on footprint j, m.
    fn single_span(&self, j: usize) -> f64 {
        let (start, end) = self.single_interval(j);
        end - start
    }

    /// Hip positions `(start, end)` (m) of the single support on footprint
    /// `j`: from `m_{j−1} + d/2` to `m_j − d/2` between the midpoints `m` of
    /// consecutive footprints, `d/2` and `D − d/2` at the ends of the walk.
    fn single_interval(&self, j: usize) -> (f64, f64) {
        let l = self.plan.step_length;
        let half = 0.5 * self.plan.double_support;
        let start = if j == 0 {
            half
        } else {
            (j as f64 - 0.5) * l + half
        };
        let end = if j == self.n {
            self.plan.distance() - half
        } else {
            (j as f64 + 0.5) * l - half
        };
        (start, end)
    }

    /// Rate (d x, d z, d pitch per metre of hip travel) of the rear sole at
    /// toe-off: the angle `θ_to s³` of the double support ends at rate
    /// `3 θ_to / d` about the toe edge.
    fn toe_rate(&self) -> [f64; 3] {
        let a = self.plan.toe_off_angle;
        let w = if self.plan.double_support > 0.0 {
            3.0 * a / self.plan.double_support
        } else {
            0.0
        };
        let t = self.sole.toe;
        [t * libm::sin(a) * w, t * libm::cos(a) * w, w]
    }

    /// Rate of the front sole at heel strike: the angle `θ_hs (1 − s)³` starts
    /// at rate `−3 θ_hs / d` about the heel edge.
    fn heel_rate(&self) -> [f64; 3] {
        let a = self.plan.heel_strike_angle;
        let w = if self.plan.double_support > 0.0 {
            -3.0 * a / self.plan.double_support
        } else {
            0.0
        };
        let h = self.sole.heel;
        [-h * libm::sin(a) * w, h * libm::cos(a) * w, -w]
    }

    fn flat(&self, j: usize) -> FootPose {
        FootPose {
            position: self.plan.footprint(j),
            pitch: 0.0,
            contact: Contact::Flat,
        }
    }

    /// Foot on footprint j rotated about its toe edge by `angle` (heel up).
    fn on_toe(&self, j: usize, angle: f64) -> FootPose {
        let f = self.plan.footprint(j);
        let t = self.sole.toe;
        FootPose {
            position: Vector3::new(f.x + t - t * libm::cos(angle), f.y, t * libm::sin(angle)),
            pitch: angle,
            contact: Contact::Toe,
        }
    }

    /// Foot on footprint j rotated about its heel edge by `angle` (toe up).
    fn on_heel(&self, j: usize, angle: f64) -> FootPose {
        let f = self.plan.footprint(j);
        let h = self.sole.heel;
        FootPose {
            position: Vector3::new(f.x - h + h * libm::cos(angle), f.y, h * libm::sin(angle)),
            pitch: -angle,
            contact: Contact::Heel,
        }
    }

    /// Planned sole poses (left, right) and the lateral ZMP at hip position x.
    fn feet(&self, x: f64) -> ([FootPose; 2], f64) {
        let p = self.plan;
        let mut feet = [self.flat(0); 2];
        let zmp_y;
        match self.phase(x) {
            Phase::Standing { j, s } => {
                let f = self.flat(j);
                let y = 0.5 * p.step_width;
                feet = [f; 2];
                feet[0].position.y = y;
                feet[1].position.y = -y;
                // From midway to the first support foot, or from the last one back.
                zmp_y = if j == 0 {
                    s * p.footprint(0).y
                } else {
                    (1.0 - s) * p.footprint(j).y
                };
            }
            Phase::Single { j, s } => {
                let support = side_of(j);
                let swing = 1 - support;
                feet[support] = self.flat(j);
                // End poses and their rates per metre of hip travel (toe-off and
                // heel-strike rotations continue into and out of the swing).
                let (start, v0) = if j == 0 {
                    let mut f = self.flat(0);
                    f.position.y = -p.footprint(0).y;
                    (f, [0.0; 3])
                } else {
                    (self.on_toe(j - 1, p.toe_off_angle), self.toe_rate())
                };
                let (end, v1) = if j == self.n {
                    let mut f = self.flat(self.n);
                    f.position.y = -p.footprint(self.n).y;
                    (f, [0.0; 3])
                } else {
                    (self.on_heel(j + 1, p.heel_strike_angle), self.heel_rate())
                };
                let span = self.single_span(j);
                let (h00, h10, h01, h11) = hermite(s);
                let mix = |a: f64, va: f64, b: f64, vb: f64| {
                    h00 * a + h10 * span * va + h01 * b + h11 * span * vb
                };
                let bump = 16.0 * s * s * (1.0 - s) * (1.0 - s) * p.swing_height;
                let pos = Vector3::new(
                    mix(start.position.x, v0[0], end.position.x, v1[0]),
                    start.position.y,
                    mix(start.position.z, v0[1], end.position.z, v1[1]) + bump,
                );
                let contact = if s <= 0.0 {
                    start.contact
                } else if s >= 1.0 {
                    end.contact
                } else {
                    Contact::Swing
                };
                feet[swing] = FootPose {
                    position: pos,
                    pitch: mix(start.pitch, v0[2], end.pitch, v1[2]),
                    contact,
                };
                zmp_y = p.footprint(j).y;
            }
            Phase::Double { j, s } => {
                let s = s.clamp(0.0, 1.0);
                feet[side_of(j)] = self.on_toe(j, p.toe_off_angle * s * s * s);
                let r = 1.0 - s;
                feet[side_of(j + 1)] = self.on_heel(j + 1, p.heel_strike_angle * r * r * r);
                let s = s.clamp(0.0, 1.0);
                zmp_y = p.footprint(j).y * (1.0 - s) + p.footprint(j + 1).y * s;
            }
        }
        (feet, zmp_y)
    }
}

/// Generates the kinematic walking pattern into `nodes` (length N + 1, N from
/// [`FootstepPlan::validate`]).
///
/// Each node: the planned sole poses, the hip height from the stretched-leg
/// geometry (module docs), the leg angles by inverse kinematics (warm-started
/// from the previous node, so the knee stays on the bent-backward branch), the
/// whole-body CoM from `biped.masses`, and `p_y*`. Allocation-free; bounded by
/// `(N + 1) · 3 · ik.max_iterations` Newton iterations.
///
/// Errors: an invalid plan, a wrong `nodes` length, invalid sole geometry or
/// IK settings. An infeasible plan (a foot that cannot reach its planned pose)
/// is reported in [`PatternSummary::unreachable_nodes`].
pub fn generate(
    biped: &Biped<'_>,
    plan: &FootstepPlan,
    ik: &IkSettings,
    nodes: &mut [PatternNode],
) -> Result<PatternSummary, Error> {
    let n_grid = plan.validate()?;
    Error::check_len("nodes", n_grid + 1, nodes.len())?;
    Error::check_positive("sole.toe", biped.sole.toe)?;
    Error::check_positive("sole.heel", biped.sole.heel)?;
    let geo = Geometry {
        plan,
        sole: biped.sole,
        n: plan.n_steps,
    };
    // Initial guesses: zero pose, base at the stretched-leg height. Later guesses
    // extrapolate linearly from the two previous nodes (error O(dx²), so Newton
    // needs about one step).
    let mut q0 = [[0.0; 6]; 2];
    for (qp, leg) in q0.iter_mut().zip(biped.legs.iter()) {
        qp[KNEE] = leg.knee_stretched();
    }
    let z0 = -biped.legs[0].forward(&q0[0]).translation.vector.z;
    // History (previous, before previous) of the solution and of each leg's
    // stretched solve; `None` before two nodes exist or where a leg was in the air.
    let mut q_hist = [q0, q0];
    let mut z_hist = [z0, z0];
    let mut qs_hist = [q0, q0];
    let mut zs_hist = [[Some(z0); 2]; 2];
    let extrapolate = |a: f64, b: f64, k: usize| if k >= 2 { 2.0 * a - b } else { a };
    let mut com_sum = 0.0;
    let mut z_min = f64::INFINITY;
    let mut z_max = f64::NEG_INFINITY;
    let mut unreachable = 0;
    let mut first_unreachable = None;
    let mut ik_iterations = 0;
    for (k, node) in nodes.iter_mut().enumerate() {
        let x = plan.dx * k as f64;
        let (feet, zmp_y) = geo.feet(x);
        // Stretched-leg height of every leg whose foot is on the ground.
        let mut z_leg = [f64::INFINITY; 2];
        let mut q_str = [[0.0; 6]; 2];
        let mut zs_now = [None; 2];
        for i in 0..2 {
            if feet[i].contact == Contact::Swing {
                continue;
            }
            let (a, b) = (qs_hist[0][i], qs_hist[1][i]);
            for j in 0..6 {
                q_str[i][j] = extrapolate(a[j], b[j], k);
            }
            let mut target = feet[i].isometry();
            target.translation.vector.x -= x;
            let mut z = match (zs_hist[0][i], zs_hist[1][i]) {
                (Some(a), Some(b)) => extrapolate(a, b, k),
                (Some(a), None) => a,
                _ => z_hist[0],
            };
            let rep = biped.legs[i].inverse_stretched(&target, &mut q_str[i], &mut z, ik)?;
            ik_iterations += rep.iterations;
            if rep.status == IkStatus::Converged {
                z_leg[i] = z;
                zs_now[i] = Some(z);
            }
        }
        let (stretched, z) = if z_leg[0] <= z_leg[1] {
            (0, z_leg[0])
        } else {
            (1, z_leg[1])
        };
        let mut status = [IkStatus::Converged; 2];
        let mut q = [[0.0; 6]; 2];
        for i in 0..2 {
            for j in 0..6 {
                q[i][j] = extrapolate(q_hist[0][i][j], q_hist[1][i][j], k);
            }
        }
        let mut solved = [false; 2];
        let z = if z.is_finite() {
            // Both legs whose stretched height is this one (to 1 nm) stand stretched.
            for i in 0..2 {
                if z_leg[i] - z < 1e-9 {
                    q[i] = q_str[i];
                    solved[i] = true;
                }
            }
            z
        } else {
            status[stretched] = IkStatus::MaxIterations;
            z_hist[0]
        };
        let base = Isometry3::translation(x, 0.0, z);
        for i in 0..2 {
            if solved[i] {
                continue;
            }
            let target = base.inverse() * feet[i].isometry();
            let rep = biped.legs[i].inverse(&target, &mut q[i], ik)?;
            ik_iterations += rep.iterations;
            status[i] = rep.status;
            let err_ok = rep.position_error < 1e-7 && rep.orientation_error < 1e-7;
            if !err_ok {
                status[i] = match rep.status {
                    IkStatus::Converged => IkStatus::MaxIterations,
                    s => s,
                };
            } else {
                status[i] = IkStatus::Converged;
            }
        }
        if status.iter().any(|s| *s != IkStatus::Converged) {
            unreachable += 1;
            if first_unreachable.is_none() {
                first_unreachable = Some(k);
            }
        }
        let com = biped.masses.com(&base, &biped.legs, &q);
        *node = PatternNode {
            x,
            base_z: z,
            q,
            feet,
            com,
            zmp_y,
            ik: status,
        };
        com_sum += com.z;
        z_min = z_min.min(z);
        z_max = z_max.max(z);
        q_hist = [q, q_hist[0]];
        z_hist = [z, z_hist[0]];
        for i in 0..2 {
            if zs_now[i].is_some() {
                qs_hist[1][i] = if zs_hist[0][i].is_some() {
                    qs_hist[0][i]
                } else {
                    q_str[i]
                };
                qs_hist[0][i] = q_str[i];
            }
        }
        zs_hist = [zs_now, zs_hist[0]];
    }
    Ok(PatternSummary {
        nodes: nodes.len(),
        com_height: com_sum / nodes.len() as f64,
        base_z_range: (z_min, z_max),
        unreachable_nodes: unreachable,
        first_unreachable,
        ik_iterations,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plan_validation_and_footprints() {
        let plan = FootstepPlan::default();
        assert_eq!(plan.validate(), Ok(1500));
        let mut f = [[0.0; 3]; 4];
        plan.footprints(&mut f).unwrap();
        assert_eq!(
            f,
            [
                [0.0, 0.095, 0.0],
                [0.5, -0.095, 0.0],
                [1.0, 0.095, 0.0],
                [1.5, -0.095, 0.0]
            ]
        );
        assert!(plan.footprints(&mut [[0.0; 3]; 3]).is_err());
        let bad = |p: FootstepPlan| p.validate().is_err();
        assert!(bad(FootstepPlan { n_steps: 0, ..plan }));
        assert!(bad(FootstepPlan {
            double_support: 0.25,
            ..plan
        }));
        assert!(bad(FootstepPlan {
            step_length: f64::NAN,
            ..plan
        }));
        assert!(bad(FootstepPlan {
            toe_off_angle: -0.1,
            ..plan
        }));
    }

    #[test]
    fn phases_partition_the_walk() {
        // Single support on j spans [m_{j-1} + d/2, m_j - d/2] (ends: d/2, D - d/2);
        // the double supports are d long around the midpoints.
        let plan = FootstepPlan::default();
        let geo = Geometry {
            plan: &plan,
            sole: SoleGeometry {
                toe: 0.125,
                heel: 0.125,
            },
            n: plan.n_steps,
        };
        let (mut single, mut double, mut standing) = (0, 0, 0);
        for k in 0..=1500 {
            match geo.phase(0.001 * k as f64) {
                Phase::Single { s, .. } => {
                    assert!((0.0..=1.0).contains(&s));
                    single += 1;
                }
                Phase::Double { s, .. } => {
                    assert!((0.0..=1.0).contains(&s));
                    double += 1;
                }
                Phase::Standing { .. } => standing += 1,
            }
        }
        // Standing 2 × 40 mm, double support 3 × 80 mm (open intervals), the rest single.
        assert_eq!(standing, 41 + 41);
        assert_eq!(double, 3 * 79);
        assert_eq!(single, 1501 - standing - double);
        assert!((geo.single_span(0) - 0.17).abs() < 1e-12);
        assert!((geo.single_span(1) - 0.42).abs() < 1e-12);
    }
}
