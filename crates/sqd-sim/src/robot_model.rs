//! A validated robot model built from a URDF: the kinematic tree, link masses,
//! the two legs as sqd-core [`Leg`]s, and the point masses for the whole-body CoM.
//!
//! The root link is the floating base. Legs are found automatically: the two
//! lowest leaf links (at the zero pose) whose path from the root has exactly six
//! movable joints, all revolute, the lowest one with y > 0 (left) and with y < 0
//! (right) at the zero pose; among links at the same height a name containing
//! "sole", then "foot", then "ankle" wins. Their names are the model's foot links. Joints outside the legs are held at 0 for the CoM.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use sqd_core::kinematics::{Leg, LegJoint};
use sqd_core::mass_model::{MassFrame, PointMass};
use sqd_core::nalgebra::{Isometry3, Matrix3, Point3, Translation3, Unit, UnitQuaternion, Vector3};
use sqd_core::walking_pattern::SoleGeometry;

use crate::rigid_parts::{self, RigidPart};
use crate::urdf::{UrdfError, UrdfSource};

/// The built-in humanoid (`robots/sqd_humanoid.urdf`, documented in `robots/README.md`).
pub const BUILTIN_URDF: &str = include_str!("../robots/sqd_humanoid.urdf");

/// Options of [`RobotModel::from_file`] and [`RobotModel::from_text`].
#[derive(Debug, Clone, Default)]
pub struct LoadOptions {
    /// Roots for `package://` URIs (empty: the ancestors of the URDF's folder).
    pub package_dirs: Vec<PathBuf>,
    /// Sole links (left, right) instead of the automatic choice.
    pub foot_links: Option<[String; 2]>,
}

/// Kind of a joint of the model.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// Revolute with limits.
    Revolute,
    /// Revolute without limits.
    Continuous,
    /// Prismatic.
    Prismatic,
    /// Fixed.
    Fixed,
}

/// One joint as the model (and the simulator) needs it.
#[derive(Debug, Clone, PartialEq)]
pub struct JointInfo {
    /// Name.
    pub name: String,
    /// Kind.
    pub kind: JointKind,
    /// Parent link index into [`RobotModel::links`].
    pub parent: usize,
    /// Child link index.
    pub child: usize,
    /// Pose of the child frame in the parent frame at zero angle.
    pub origin: Isometry3<f64>,
    /// Unit axis in the child frame.
    pub axis: Unit<Vector3<f64>>,
    /// Position limits (rad or m); ±inf for continuous.
    pub limits: (f64, f64),
    /// Effort limit, N·m or N (0 if not given).
    pub effort: f64,
    /// Velocity limit, rad/s or m/s (0 if not given).
    pub velocity: f64,
    /// Viscous damping, N·m·s/rad (0 if not given).
    pub damping: f64,
}

/// One link's inertial data.
#[derive(Debug, Clone, PartialEq)]
pub struct LinkInfo {
    /// Name.
    pub name: String,
    /// Mass, kg (0 for a massless frame).
    pub mass: f64,
    /// CoM in the link frame, m.
    pub com: Vector3<f64>,
    /// Inertia about the CoM in the link frame, kg·m².
    pub inertia: Matrix3<f64>,
    /// Pose in the root frame at the zero pose.
    pub zero_pose: Isometry3<f64>,
}

/// A validated robot model.
#[derive(Debug, Clone)]
pub struct RobotModel {
    source: UrdfSource,
    links: Vec<LinkInfo>,
    joints: Vec<JointInfo>,
    root: usize,
    movable: Vec<usize>,
    joint_names: Vec<String>,
    foot_links: [String; 2],
    legs: [Leg; 2],
    leg_joints: [[usize; 6]; 2],
    point_masses: Vec<PointMass>,
    total_mass: f64,
    com: Vector3<f64>,
    sole: Result<SoleGeometry, SoleBoxMiss>,
}

/// The sole plane's tolerance for a sole box: its bottom face within 1 mm of
/// the foot link's `z = 0` plane.
pub const SOLE_PLANE_TOLERANCE: f64 = 1e-3;

/// Why a robot model has no sole geometry ([`RobotModel::sole`]). The
/// search covers the foot link and the links it is welded to (its ancestors
/// up to the first movable joint).
#[derive(Debug, Clone, PartialEq)]
pub enum SoleBoxMiss {
    /// None of those links has a collision box (meshes or other shapes only).
    NoBox,
    /// None of their boxes qualifies. `link` holds the one whose bottom face
    /// is nearest the foot link's `z = 0` plane, at `offset` (m, along the
    /// foot link's z: negative below it); `spans_origin` says whether it
    /// reaches from behind to ahead of the foot link's origin, as a sole must.
    NearestBoxMisses {
        /// The link holding the nearest box.
        link: String,
        /// Its bottom face's height above the plane, m.
        offset: f64,
        /// It extends from `x < 0` to `x > 0` in the foot link's frame.
        spans_origin: bool,
    },
}

impl std::fmt::Display for SoleBoxMiss {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::NoBox => write!(
                f,
                "neither the foot link nor the links it is welded to have a collision box"
            ),
            Self::NearestBoxMisses {
                link,
                offset,
                spans_origin,
            } => {
                write!(
                    f,
                    "the box nearest the foot link's z = 0 plane, on `{link}`, "
                )?;
                if offset.abs() < SOLE_PLANE_TOLERANCE {
                    write!(f, "lies in that plane")?;
                } else {
                    let side = if *offset < 0.0 { "below" } else { "above" };
                    write!(
                        f,
                        "has its bottom face {:.1} mm {side} it ({:.1} mm allowed)",
                        1e3 * offset.abs(),
                        1e3 * SOLE_PLANE_TOLERANCE
                    )?;
                }
                if !spans_origin {
                    let join = if offset.abs() < SOLE_PLANE_TOLERANCE {
                        " but"
                    } else {
                        " and"
                    };
                    write!(
                        f,
                        "{join} does not reach from behind to ahead of the foot link's origin"
                    )?;
                }
                Ok(())
            }
        }
    }
}

fn finite(values: &[f64]) -> bool {
    values.iter().all(|v| v.is_finite())
}

/// Whether the eigenvalues of a symmetric inertia tensor are all positive
/// (relative to the largest, 1e-12).
fn positive_definite(eig: &Vector3<f64>) -> bool {
    eig.min() > 1e-12 * eig.amax().max(f64::MIN_POSITIVE)
}

fn pose(p: &urdf_rs::Pose) -> Isometry3<f64> {
    let [x, y, z] = p.xyz.0;
    let [r, pi, ya] = p.rpy.0;
    Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_euler_angles(r, pi, ya),
    )
}

/// Checks a link's inertial data (mass and inertia are finite; mass > 0 with a
/// positive definite inertia satisfying the triangle inequality, or with a zero
/// inertia tensor for a point mass — a sensor frame carrying a few grams, as in
/// TALOS's URDF —, or mass 0 with zero inertia for a massless frame).
fn link_info(link: &urdf_rs::Link) -> Result<LinkInfo, UrdfError> {
    let i = &link.inertial;
    let element = format!("link `{}`", link.name);
    let bad = |field| UrdfError::NonFinite {
        element: element.clone(),
        field,
    };
    if !i.mass.value.is_finite() {
        return Err(bad("mass"));
    }
    let t = &i.inertia;
    let tensor = [t.ixx, t.ixy, t.ixz, t.iyy, t.iyz, t.izz];
    if !finite(&tensor) {
        return Err(bad("inertia"));
    }
    if !finite(&i.origin.xyz.0) || !finite(&i.origin.rpy.0) {
        return Err(bad("inertial origin"));
    }
    let rot = UnitQuaternion::from_euler_angles(i.origin.rpy[0], i.origin.rpy[1], i.origin.rpy[2]);
    let local = Matrix3::new(
        t.ixx, t.ixy, t.ixz, t.ixy, t.iyy, t.iyz, t.ixz, t.iyz, t.izz,
    );
    let r = rot.to_rotation_matrix();
    let inertia = r.matrix() * local * r.matrix().transpose();
    let mass = i.mass.value;
    let zero_inertia = tensor.iter().all(|v| *v == 0.0);
    if mass < 0.0 || (mass == 0.0 && !zero_inertia) {
        return Err(UrdfError::NonPositiveMass {
            link: link.name.clone(),
            mass,
        });
    }
    if mass > 0.0 && !zero_inertia {
        let eig = local.symmetric_eigenvalues();
        let scale = eig.amax();
        if !positive_definite(&eig) {
            return Err(UrdfError::InertiaNotPositiveDefinite {
                link: link.name.clone(),
            });
        }
        // Principal moments a, b, c: a + b >= c for every ordering (relative slack 1e-9).
        let (a, b, c) = (eig[0], eig[1], eig[2]);
        let slack = 1e-9 * scale;
        if a + b + slack < c || a + c + slack < b || b + c + slack < a {
            return Err(UrdfError::InertiaTriangleInequality {
                link: link.name.clone(),
            });
        }
    }
    Ok(LinkInfo {
        name: link.name.clone(),
        mass,
        com: Vector3::from(i.origin.xyz.0),
        inertia,
        zero_pose: Isometry3::identity(),
    })
}

fn joint_info(j: &urdf_rs::Joint, index: &HashMap<&str, usize>) -> Result<JointInfo, UrdfError> {
    let element = format!("joint `{}`", j.name);
    let bad = |field| UrdfError::NonFinite {
        element: element.clone(),
        field,
    };
    let kind = match j.joint_type {
        urdf_rs::JointType::Revolute => JointKind::Revolute,
        urdf_rs::JointType::Continuous => JointKind::Continuous,
        urdf_rs::JointType::Prismatic => JointKind::Prismatic,
        urdf_rs::JointType::Fixed => JointKind::Fixed,
        ref other => {
            return Err(UrdfError::UnsupportedJoint {
                joint: j.name.clone(),
                kind: format!("{other:?}").to_lowercase(),
            })
        }
    };
    let link = |name: &str| {
        index
            .get(name)
            .copied()
            .ok_or_else(|| UrdfError::MissingLink {
                joint: j.name.clone(),
                link: name.to_owned(),
            })
    };
    let parent = link(&j.parent.link)?;
    let child = link(&j.child.link)?;
    if !finite(&j.origin.xyz.0) {
        return Err(bad("origin xyz"));
    }
    if !finite(&j.origin.rpy.0) {
        return Err(bad("origin rpy"));
    }
    if !finite(&j.axis.xyz.0) {
        return Err(bad("axis"));
    }
    let axis = Vector3::from(j.axis.xyz.0);
    let axis = match Unit::try_new(axis, 1e-12) {
        Some(a) => a,
        None if kind == JointKind::Fixed => Vector3::x_axis(),
        None => {
            return Err(UrdfError::ZeroAxis {
                joint: j.name.clone(),
            })
        }
    };
    let l = &j.limit;
    for (v, field) in [
        (l.lower, "limit lower"),
        (l.upper, "limit upper"),
        (l.effort, "limit effort"),
        (l.velocity, "limit velocity"),
    ] {
        if !v.is_finite() {
            return Err(bad(field));
        }
    }
    let limits = match kind {
        JointKind::Continuous => (f64::NEG_INFINITY, f64::INFINITY),
        _ => (l.lower, l.upper),
    };
    if matches!(kind, JointKind::Revolute | JointKind::Prismatic) && l.lower > l.upper {
        return Err(UrdfError::InvalidLimits {
            joint: j.name.clone(),
            lower: l.lower,
            upper: l.upper,
        });
    }
    let damping = j.dynamics.as_ref().map_or(0.0, |d| d.damping);
    if !damping.is_finite() {
        return Err(bad("dynamics damping"));
    }
    Ok(JointInfo {
        name: j.name.clone(),
        kind,
        parent,
        child,
        origin: pose(&j.origin),
        axis,
        limits,
        effort: l.effort,
        velocity: l.velocity,
        damping,
    })
}

impl RobotModel {
    /// The built-in humanoid.
    pub fn builtin() -> Result<Self, UrdfError> {
        Self::from_text(BUILTIN_URDF, &LoadOptions::default())
    }

    /// Loads a URDF file.
    pub fn from_file(path: &Path, options: &LoadOptions) -> Result<Self, UrdfError> {
        let source = UrdfSource::from_file(path, &options.package_dirs)?;
        Self::from_source(source, options.foot_links.as_ref())
    }

    /// Loads URDF text.
    pub fn from_text(text: &str, options: &LoadOptions) -> Result<Self, UrdfError> {
        let source = UrdfSource::from_text(text, &options.package_dirs)?;
        Self::from_source(source, options.foot_links.as_ref())
    }

    /// Builds and validates the model of a parsed URDF.
    pub fn from_source(
        source: UrdfSource,
        foot_links: Option<&[String; 2]>,
    ) -> Result<Self, UrdfError> {
        let robot = &source.robot;
        if robot.links.is_empty() {
            return Err(UrdfError::Empty);
        }
        let mut index = HashMap::new();
        for (i, l) in robot.links.iter().enumerate() {
            if index.insert(l.name.as_str(), i).is_some() {
                return Err(UrdfError::DuplicateName {
                    kind: "link",
                    name: l.name.clone(),
                });
            }
        }
        let mut joint_names_seen = HashMap::new();
        for j in &robot.joints {
            if joint_names_seen.insert(j.name.as_str(), ()).is_some() {
                return Err(UrdfError::DuplicateName {
                    kind: "joint",
                    name: j.name.clone(),
                });
            }
        }
        let mut links = robot
            .links
            .iter()
            .map(link_info)
            .collect::<Result<Vec<_>, _>>()?;
        let joints = robot
            .joints
            .iter()
            .map(|j| joint_info(j, &index))
            .collect::<Result<Vec<_>, _>>()?;
        // Tree: one parent joint per link, one root, no cycle.
        let mut parent_joint: Vec<Option<usize>> = vec![None; links.len()];
        for (ji, j) in joints.iter().enumerate() {
            if let Some(first) = parent_joint[j.child] {
                return Err(UrdfError::MultipleParents {
                    link: links[j.child].name.clone(),
                    first: joints[first].name.clone(),
                    second: j.name.clone(),
                });
            }
            parent_joint[j.child] = Some(ji);
        }
        let roots: Vec<usize> = (0..links.len())
            .filter(|&l| parent_joint[l].is_none())
            .collect();
        let root = match roots.as_slice() {
            [r] => *r,
            [] => {
                return Err(UrdfError::Cycle {
                    link: links[0].name.clone(),
                })
            }
            many => {
                return Err(UrdfError::MultipleRoots {
                    roots: many.iter().map(|&l| links[l].name.clone()).collect(),
                })
            }
        };
        let mut children: Vec<Vec<usize>> = vec![Vec::new(); links.len()];
        for (ji, j) in joints.iter().enumerate() {
            children[j.parent].push(ji);
        }
        // Zero-pose transforms, breadth first from the root; unreached links lie on a cycle.
        let mut reached = vec![false; links.len()];
        reached[root] = true;
        let mut queue = vec![root];
        let mut order = Vec::with_capacity(links.len());
        while let Some(l) = queue.pop() {
            order.push(l);
            for &ji in &children[l] {
                let c = joints[ji].child;
                if !reached[c] {
                    reached[c] = true;
                    links[c].zero_pose = links[l].zero_pose * joints[ji].origin;
                    queue.push(c);
                }
            }
        }
        if let Some(l) = reached.iter().position(|r| !r) {
            return Err(UrdfError::Cycle {
                link: links[l].name.clone(),
            });
        }
        // Every moving body (the root, or a movable joint's child, with the links
        // welded to it) must have mass, and a positive definite inertia about its
        // CoM: point masses alone have none to turn it with (a physics engine
        // cannot integrate that body).
        let body = |start: usize| {
            // Its links, as parts in the root frame at the zero pose.
            let mut parts = Vec::new();
            let mut stack = vec![start];
            while let Some(l) = stack.pop() {
                let r = links[l].zero_pose.rotation.to_rotation_matrix();
                parts.push(RigidPart {
                    mass: links[l].mass,
                    com: (links[l].zero_pose * Point3::from(links[l].com)).coords,
                    inertia: r.matrix() * links[l].inertia * r.matrix().transpose(),
                });
                for &ji in &children[l] {
                    if joints[ji].kind == JointKind::Fixed {
                        stack.push(joints[ji].child);
                    }
                }
            }
            rigid_parts::combine(&parts)
        };
        let mut bodies = vec![root];
        bodies.extend(
            joints
                .iter()
                .filter(|j| j.kind != JointKind::Fixed)
                .map(|j| j.child),
        );
        for b in bodies {
            let body = body(b);
            if body.mass <= 0.0 {
                return Err(UrdfError::MissingInertia {
                    link: links[b].name.clone(),
                });
            }
            if !positive_definite(&body.inertia.symmetric_eigenvalues()) {
                return Err(UrdfError::NoRotationalInertia {
                    link: links[b].name.clone(),
                });
            }
        }
        let movable: Vec<usize> = (0..joints.len())
            .filter(|&j| joints[j].kind != JointKind::Fixed)
            .collect();
        let joint_names = movable.iter().map(|&j| joints[j].name.clone()).collect();
        // Path of joints from the root to a link.
        let path = |mut l: usize| {
            let mut p = Vec::new();
            while let Some(j) = parent_joint[l] {
                p.push(j);
                l = joints[j].parent;
            }
            p.reverse();
            p
        };
        let feet: [usize; 2] = match foot_links {
            Some(names) => {
                let mut out = [0; 2];
                for (o, n) in out.iter_mut().zip(names.iter()) {
                    *o = *index.get(n.as_str()).ok_or_else(|| UrdfError::Legs {
                        message: format!("foot link `{n}` does not exist"),
                    })?;
                }
                out
            }
            None => {
                let mut candidates: Vec<usize> = (0..links.len())
                    .filter(|&l| children[l].is_empty())
                    .filter(|&l| {
                        path(l)
                            .iter()
                            .filter(|&&j| joints[j].kind != JointKind::Fixed)
                            .count()
                            == 6
                    })
                    .collect();
                // Lowest first; among links at the same height (1 mm) prefer a name
                // with "sole", then "foot", then "ankle", then the first in name order.
                let rank = |l: usize| {
                    let n = links[l].name.to_lowercase();
                    ["sole", "foot", "ankle"]
                        .iter()
                        .position(|w| n.contains(w))
                        .unwrap_or(3)
                };
                let z = |l: usize| (links[l].zero_pose.translation.z * 1e3).round();
                candidates.sort_by(|&a, &b| {
                    z(a).total_cmp(&z(b))
                        .then(rank(a).cmp(&rank(b)))
                        .then(links[a].name.cmp(&links[b].name))
                });
                let y = |l: usize| links[l].zero_pose.translation.y;
                let left = candidates.iter().copied().find(|&l| y(l) > 0.0);
                let right = candidates.iter().copied().find(|&l| y(l) < 0.0);
                match (left, right) {
                    (Some(l), Some(r)) => [l, r],
                    _ => {
                        return Err(UrdfError::Legs {
                            message: format!(
                                "need a leaf link with six movable joints from the root on each side (y > 0 and y < 0); found {}",
                                candidates.len()
                            ),
                        })
                    }
                }
            }
        };
        // The legs as sqd-core chains: fixed joints folded into the next origin.
        let mut legs = Vec::with_capacity(2);
        let mut leg_joints = [[0usize; 6]; 2];
        for (side, &foot) in feet.iter().enumerate() {
            let mut chain = Vec::with_capacity(6);
            let mut acc = Isometry3::identity();
            for j in path(foot) {
                let joint = &joints[j];
                match joint.kind {
                    JointKind::Fixed => acc *= joint.origin,
                    JointKind::Revolute | JointKind::Continuous => {
                        chain.push((
                            j,
                            LegJoint {
                                origin: acc * joint.origin,
                                axis: joint.axis,
                            },
                        ));
                        acc = Isometry3::identity();
                    }
                    JointKind::Prismatic => {
                        return Err(UrdfError::UnsupportedJoint {
                            joint: joint.name.clone(),
                            kind: "prismatic (in a leg)".to_owned(),
                        })
                    }
                }
            }
            let [j0, j1, j2, j3, j4, j5] = chain.as_slice() else {
                return Err(UrdfError::Legs {
                    message: format!(
                        "foot link `{}` has {} revolute joints from the root, need 6",
                        links[foot].name,
                        chain.len()
                    ),
                });
            };
            let knee = &joints[j3.0];
            let knee_stretched = if knee.kind == JointKind::Continuous {
                0.0
            } else {
                knee.limits.0
            };
            let leg = Leg::new([j0.1, j1.1, j2.1, j3.1, j4.1, j5.1], acc, knee_stretched).map_err(
                |e| UrdfError::Legs {
                    message: e.to_string(),
                },
            )?;
            for (slot, (j, _)) in leg_joints[side].iter_mut().zip(chain.iter()) {
                *slot = movable.iter().position(|m| m == j).unwrap_or(0);
            }
            legs.push(leg);
        }
        let legs: [Leg; 2] = [legs[0], legs[1]];
        // Point masses: each massive link in the frame of its nearest movable ancestor
        // joint when that joint is a leg joint, otherwise in the base frame at the zero pose.
        let mut point_masses = Vec::new();
        let mut total_mass = 0.0;
        let mut com_sum = Vector3::zeros();
        for (l, link) in links.iter().enumerate() {
            if link.mass <= 0.0 {
                continue;
            }
            total_mass += link.mass;
            com_sum += (link.zero_pose * Point3::from(link.com)).coords * link.mass;
            let mut acc = Isometry3::identity();
            let mut cur = l;
            let mut frame = MassFrame::Base;
            let mut at_zero = false;
            while let Some(j) = parent_joint[cur] {
                let joint = &joints[j];
                if joint.kind != JointKind::Fixed {
                    let m = movable.iter().position(|&m| m == j);
                    let leg = leg_joints.iter().enumerate().find_map(|(side, lj)| {
                        lj.iter().position(|&x| Some(x) == m).map(|i| (side, i))
                    });
                    match leg {
                        Some((leg, joint)) => frame = MassFrame::Leg { leg, joint },
                        None => at_zero = true,
                    }
                    break;
                }
                acc = joint.origin * acc;
                cur = joint.parent;
            }
            let local = if at_zero || frame == MassFrame::Base {
                link.zero_pose * Point3::from(link.com)
            } else {
                acc * Point3::from(link.com)
            };
            point_masses.push(PointMass {
                frame,
                mass: link.mass,
                com: local.coords,
            });
        }
        let com = com_sum / total_mass;
        let sole = sole_geometry(robot, &links, &joints, &parent_joint, feet[0]);
        let foot_links = [links[feet[0]].name.clone(), links[feet[1]].name.clone()];
        Ok(Self {
            source,
            links,
            joints,
            root,
            movable,
            joint_names,
            foot_links,
            legs,
            leg_joints,
            point_masses,
            total_mass,
            com,
            sole,
        })
    }

    /// The parsed URDF (resolved URIs) — feed this to rapier3d-urdf.
    pub fn source(&self) -> &UrdfSource {
        &self.source
    }

    /// The URDF text as given.
    pub fn urdf_text(&self) -> &str {
        &self.source.text
    }

    /// Robot name.
    pub fn name(&self) -> &str {
        &self.source.robot.name
    }

    /// All links (URDF order).
    pub fn links(&self) -> &[LinkInfo] {
        &self.links
    }

    /// All joints (URDF order).
    pub fn joints(&self) -> &[JointInfo] {
        &self.joints
    }

    /// Name of the root (floating-base) link.
    pub fn root_link(&self) -> &str {
        &self.links[self.root].name
    }

    /// Names of the movable joints, URDF order: the columns of joint vectors `q`.
    pub fn joint_names(&self) -> &[String] {
        &self.joint_names
    }

    /// The movable joints, in the order of [`RobotModel::joint_names`].
    pub fn movable_joints(&self) -> impl Iterator<Item = &JointInfo> {
        self.movable.iter().map(|&j| &self.joints[j])
    }

    /// Sole links (left, right).
    pub fn foot_links(&self) -> &[String; 2] {
        &self.foot_links
    }

    /// The legs (left, right) in the root frame.
    pub fn legs(&self) -> &[Leg; 2] {
        &self.legs
    }

    /// For each leg (left, right), the indices of its six joints in [`RobotModel::joint_names`].
    pub fn leg_joint_indices(&self) -> &[[usize; 6]; 2] {
        &self.leg_joints
    }

    /// Point masses for the sqd-core mass model.
    pub fn point_masses(&self) -> &[PointMass] {
        &self.point_masses
    }

    /// Total mass, kg (sum of the URDF link masses).
    pub fn total_mass(&self) -> f64 {
        self.total_mass
    }

    /// CoM at the zero pose in the root frame, m.
    pub fn com_zero_pose(&self) -> Vector3<f64> {
        self.com
    }

    /// Sole geometry from the left foot's sole collision box: a box on the
    /// foot link or a link it is welded to whose bottom face lies in the foot
    /// link's `z = 0` plane (within [`SOLE_PLANE_TOLERANCE`]) and reaches from
    /// behind to ahead of its origin; otherwise why there is none.
    pub fn sole(&self) -> Result<SoleGeometry, &SoleBoxMiss> {
        self.sole.as_ref().copied()
    }
}

/// Heel/toe extent of the sole box ([`RobotModel::sole`]), or what the
/// nearest box misses.
fn sole_geometry(
    robot: &urdf_rs::Robot,
    links: &[LinkInfo],
    joints: &[JointInfo],
    parent_joint: &[Option<usize>],
    foot: usize,
) -> Result<SoleGeometry, SoleBoxMiss> {
    let sole_inv = links[foot].zero_pose.inverse();
    let mut candidates = vec![foot];
    let mut cur = foot;
    while let Some(j) = parent_joint[cur] {
        if joints[j].kind != JointKind::Fixed {
            break;
        }
        cur = joints[j].parent;
        candidates.push(cur);
    }
    let mut miss = SoleBoxMiss::NoBox;
    for l in candidates {
        for c in &robot.links[l].collision {
            if let urdf_rs::Geometry::Box { size } = &c.geometry {
                let to_sole = sole_inv * links[l].zero_pose * pose(&c.origin);
                let (mut xmin, mut xmax, mut zmin) =
                    (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY);
                for corner in 0..8 {
                    let sign = |bit: u32| if corner & (1 << bit) == 0 { -0.5 } else { 0.5 };
                    let p = to_sole
                        * Point3::new(sign(0) * size[0], sign(1) * size[1], sign(2) * size[2]);
                    xmin = xmin.min(p.x);
                    xmax = xmax.max(p.x);
                    zmin = zmin.min(p.z);
                }
                let spans_origin = xmax > 0.0 && xmin < 0.0;
                if zmin.abs() < SOLE_PLANE_TOLERANCE && spans_origin {
                    return Ok(SoleGeometry {
                        toe: xmax,
                        heel: -xmin,
                    });
                }
                let nearer = match &miss {
                    SoleBoxMiss::NoBox => true,
                    SoleBoxMiss::NearestBoxMisses { offset, .. } => zmin.abs() < offset.abs(),
                };
                if nearer {
                    miss = SoleBoxMiss::NearestBoxMisses {
                        link: links[l].name.clone(),
                        offset: zmin,
                        spans_origin,
                    };
                }
            }
        }
    }
    Err(miss)
}
