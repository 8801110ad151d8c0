//! Lumping links joined by fixed joints into one rigid body before simulation.
//!
//! A fixed joint adds a zero-DoF link to the multibody, and rapier's mass-matrix
//! assembly costs O(links × DoF²) per step (notes/rapier.md, measured in the bench):
//! welding such a child C into its parent P is exact for a rigid joint. With `T` the
//! pose of C in P, the lumped body gets
//!
//! - mass `M = Σ m_i`, centre of mass `c = Σ m_i c_i / M` (each `c_i` in P's frame),
//! - inertia about `c`: `I = Σ [R_i I_i R_iᵀ + m_i (|d_i|² E − d_i d_iᵀ)]`, `d_i = c_i − c`
//!   (parallel-axis theorem, `R_i` the rotation of part i's inertial frame in P),
//! - C's collision shapes with origins `T ∘ origin`, and C's child joints re-parented
//!   to P with origins `T ∘ origin`.

use rapier3d_urdf::urdf_rs;
use sqd_core::nalgebra::{Matrix3, Vector3};

use crate::rigid_parts::{self, RigidPart};

type Mat3 = [[f64; 3]; 3];

fn rpy_matrix(rpy: [f64; 3]) -> Mat3 {
    let (sr, cr) = rpy[0].sin_cos();
    let (sp, cp) = rpy[1].sin_cos();
    let (sy, cy) = rpy[2].sin_cos();
    // Rz(yaw) · Ry(pitch) · Rx(roll)
    [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]
}

fn matrix_rpy(r: &Mat3) -> [f64; 3] {
    let pitch = (-r[2][0]).clamp(-1.0, 1.0).asin();
    if r[2][0].abs() < 1.0 - 1e-12 {
        [r[2][1].atan2(r[2][2]), pitch, r[1][0].atan2(r[0][0])]
    } else {
        // Gimbal lock: put the whole rotation about z into yaw.
        [0.0, pitch, (-r[0][1]).atan2(r[1][1])]
    }
}

fn mul(a: &Mat3, b: &Mat3) -> Mat3 {
    let mut c = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            c[i][j] = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    c
}

fn apply(a: &Mat3, v: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|i| a[i][0] * v[0] + a[i][1] * v[1] + a[i][2] * v[2])
}

/// Rotation matrix of a unit quaternion (x, y, z, w).
pub(crate) fn quaternion_matrix(q: [f64; 4]) -> Mat3 {
    let [x, y, z, w] = q;
    [
        [
            1.0 - 2.0 * (y * y + z * z),
            2.0 * (x * y - z * w),
            2.0 * (x * z + y * w),
        ],
        [
            2.0 * (x * y + z * w),
            1.0 - 2.0 * (x * x + z * z),
            2.0 * (y * z - x * w),
        ],
        [
            2.0 * (x * z - y * w),
            2.0 * (y * z + x * w),
            1.0 - 2.0 * (x * x + y * y),
        ],
    ]
}

/// A rigid transform: translation (m) and rotation matrix.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Frame {
    pub t: [f64; 3],
    pub r: Mat3,
}

impl Frame {
    pub(crate) const IDENTITY: Frame = Frame {
        t: [0.0; 3],
        r: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
    };

    fn from_pose(p: &urdf_rs::Pose) -> Self {
        Self {
            t: p.xyz.0,
            r: rpy_matrix(p.rpy.0),
        }
    }

    fn to_pose(self) -> urdf_rs::Pose {
        urdf_rs::Pose {
            xyz: urdf_rs::Vec3(self.t),
            rpy: urdf_rs::Vec3(matrix_rpy(&self.r)),
        }
    }

    /// `self ∘ other`.
    pub(crate) fn compose(&self, other: &Frame) -> Frame {
        let rt = apply(&self.r, other.t);
        Frame {
            t: [0, 1, 2].map(|i| self.t[i] + rt[i]),
            r: mul(&self.r, &other.r),
        }
    }

    /// Unit quaternion (x, y, z, w) of the rotation.
    pub(crate) fn quaternion(&self) -> [f64; 4] {
        crate::log::rpy_to_quaternion(matrix_rpy(&self.r))
    }
}

/// Inertial of `child` (pose `t` in the parent frame) added to `parent`'s, both in the parent frame.
fn combine(parent: &urdf_rs::Inertial, child: &urdf_rs::Inertial, t: &Frame) -> urdf_rs::Inertial {
    let part = |inr: &urdf_rs::Inertial, f: &Frame| {
        let o = f.compose(&Frame::from_pose(&inr.origin));
        let i = &inr.inertia;
        let local = Matrix3::new(
            i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz,
        );
        let r = Matrix3::from_fn(|a, b| o.r[a][b]);
        RigidPart {
            mass: inr.mass.value,
            com: Vector3::from(o.t),
            inertia: r * local * r.transpose(),
        }
    };
    let body = rigid_parts::combine(&[part(parent, &Frame::IDENTITY), part(child, t)]);
    let i = &body.inertia;
    urdf_rs::Inertial {
        origin: urdf_rs::Pose {
            xyz: urdf_rs::Vec3(body.com.into()),
            rpy: urdf_rs::Vec3([0.0; 3]),
        },
        mass: urdf_rs::Mass { value: body.mass },
        inertia: urdf_rs::Inertia {
            ixx: i[(0, 0)],
            ixy: i[(0, 1)],
            ixz: i[(0, 2)],
            iyy: i[(1, 1)],
            iyz: i[(1, 2)],
            izz: i[(2, 2)],
        },
    }
}

/// The robot with every fixed joint welded, and where each original link went.
pub(crate) struct Lumped {
    /// The reduced robot (no fixed joint; a subset of the links, in original order).
    pub robot: urdf_rs::Robot,
    /// For every original link: (index of its body's link in `robot.links`, its pose in that link).
    pub link_to_body: Vec<(usize, Frame)>,
}

/// Welds every fixed-joint child into its parent (see the module documentation).
/// The input is assumed validated (one tree). Visuals are dropped (unused by the simulator).
pub(crate) fn lump_fixed_links(robot: &urdf_rs::Robot) -> Lumped {
    let n = robot.links.len();
    let index = |name: &str| robot.links.iter().position(|l| l.name == name);
    let mut links: Vec<urdf_rs::Link> = robot.links.clone();
    for l in &mut links {
        l.visual.clear();
    }
    let mut joints: Vec<urdf_rs::Joint> = robot.joints.clone();
    // owner[i] = (original link that carries link i, pose of i in it)
    let mut owner: Vec<(usize, Frame)> = (0..n).map(|i| (i, Frame::IDENTITY)).collect();
    // Bounded: each pass removes one fixed joint.
    while let Some(j) = joints
        .iter()
        .position(|j| matches!(j.joint_type, urdf_rs::JointType::Fixed))
    {
        let joint = joints.remove(j);
        let (Some(p), Some(c)) = (index(&joint.parent.link), index(&joint.child.link)) else {
            continue;
        };
        let t = Frame::from_pose(&joint.origin);
        let name = links[c].name.clone();
        let child = std::mem::replace(
            &mut links[c],
            urdf_rs::Link {
                name,
                inertial: urdf_rs::Inertial::default(),
                visual: Vec::new(),
                collision: Vec::new(),
            },
        );
        links[p].inertial = combine(&links[p].inertial, &child.inertial, &t);
        for mut col in child.collision {
            col.origin = t.compose(&Frame::from_pose(&col.origin)).to_pose();
            links[p].collision.push(col);
        }
        for k in joints
            .iter_mut()
            .filter(|k| k.parent.link == joint.child.link)
        {
            k.parent.link = joint.parent.link.clone();
            k.origin = t.compose(&Frame::from_pose(&k.origin)).to_pose();
        }
        for o in owner.iter_mut().filter(|o| o.0 == c) {
            *o = (p, t.compose(&o.1));
        }
    }
    // rapier3d-urdf reads only the translation of `<inertial><origin>`: express every
    // inertia in its link's axes (rpy = 0) so a rotated inertial frame is honoured.
    for l in &mut links {
        if l.inertial.origin.rpy.0 != [0.0; 3] {
            l.inertial = combine(&urdf_rs::Inertial::default(), &l.inertial, &Frame::IDENTITY);
        }
    }
    let kept: Vec<usize> = (0..n).filter(|&i| owner[i].0 == i).collect();
    let reduced_index = |orig: usize| kept.iter().position(|&k| k == orig).unwrap_or(0);
    let link_to_body = owner.iter().map(|&(o, f)| (reduced_index(o), f)).collect();
    let reduced = urdf_rs::Robot {
        name: robot.name.clone(),
        links: kept.iter().map(|&i| links[i].clone()).collect(),
        joints,
        materials: robot.materials.clone(),
    };
    Lumped {
        robot: reduced,
        link_to_body,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rpy_round_trip() {
        for rpy in [[0.3, -0.7, 1.1], [0.0, 0.0, 0.0], [-2.0, 1.2, -3.0]] {
            let back = matrix_rpy(&rpy_matrix(rpy));
            let (a, b) = (rpy_matrix(rpy), rpy_matrix(back));
            for i in 0..3 {
                for j in 0..3 {
                    assert!((a[i][j] - b[i][j]).abs() < 1e-12);
                }
            }
        }
    }

    fn inertial(m: f64, c: [f64; 3], rpy: [f64; 3], d: [f64; 3]) -> urdf_rs::Inertial {
        urdf_rs::Inertial {
            origin: urdf_rs::Pose {
                xyz: urdf_rs::Vec3(c),
                rpy: urdf_rs::Vec3(rpy),
            },
            mass: urdf_rs::Mass { value: m },
            inertia: urdf_rs::Inertia {
                ixx: d[0],
                ixy: 0.0,
                ixz: 0.0,
                iyy: d[1],
                iyz: 0.0,
                izz: d[2],
            },
        }
    }

    #[test]
    fn two_point_masses_combine_by_the_parallel_axis_theorem() {
        // Two 1 kg point masses 1 m apart along x: CoM midway, Iyy = Izz = 2·1·0.5² = 0.5, Ixx = 0.
        let a = inertial(1.0, [0.0; 3], [0.0; 3], [0.0; 3]);
        let b = inertial(1.0, [0.0; 3], [0.0; 3], [0.0; 3]);
        let t = Frame {
            t: [1.0, 0.0, 0.0],
            r: rpy_matrix([0.0, 0.0, 0.7]),
        };
        let c = combine(&a, &b, &t);
        assert_eq!(c.mass.value, 2.0);
        assert!((c.origin.xyz.0[0] - 0.5).abs() < 1e-15);
        assert!(c.inertia.ixx.abs() < 1e-15);
        assert!((c.inertia.iyy - 0.5).abs() < 1e-15 && (c.inertia.izz - 0.5).abs() < 1e-15);
    }

    #[test]
    fn rotated_inertia_keeps_its_trace_and_rotates() {
        // A body with diag(1, 2, 3) rotated 90° about z in the child frame: becomes diag(2, 1, 3).
        let a = inertial(0.0, [0.0; 3], [0.0; 3], [0.0; 3]);
        let b = inertial(
            1.0,
            [0.0; 3],
            [0.0, 0.0, std::f64::consts::FRAC_PI_2],
            [1.0, 2.0, 3.0],
        );
        let c = combine(&a, &b, &Frame::IDENTITY);
        assert!((c.inertia.ixx - 2.0).abs() < 1e-12);
        assert!((c.inertia.iyy - 1.0).abs() < 1e-12);
        assert!((c.inertia.izz - 3.0).abs() < 1e-12);
        assert!(c.inertia.ixy.abs() < 1e-12);
    }
}
