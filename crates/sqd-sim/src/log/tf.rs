//! Link frames for `/tf`: world → root link from the simulator, parent → child for
//! every URDF joint from its origin and joint value (frame ids = URDF link names).

use foxglove::schemas::{FrameTransform, FrameTransforms, Quaternion, Timestamp, Vector3};
use rapier3d_urdf::urdf_rs;

/// Unit quaternion (x, y, z, w) of the URDF fixed-axis roll-pitch-yaw angles (rad):
/// `Rz(yaw) · Ry(pitch) · Rx(roll)`.
pub fn rpy_to_quaternion(rpy: [f64; 3]) -> [f64; 4] {
    let (sr, cr) = (0.5 * rpy[0]).sin_cos();
    let (sp, cp) = (0.5 * rpy[1]).sin_cos();
    let (sy, cy) = (0.5 * rpy[2]).sin_cos();
    [
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
        cr * cp * cy + sr * sp * sy,
    ]
}

/// Hamilton product `a · b` of quaternions (x, y, z, w).
pub fn quaternion_mul(a: [f64; 4], b: [f64; 4]) -> [f64; 4] {
    [
        a[3] * b[0] + a[0] * b[3] + a[1] * b[2] - a[2] * b[1],
        a[3] * b[1] - a[0] * b[2] + a[1] * b[3] + a[2] * b[0],
        a[3] * b[2] + a[0] * b[1] - a[1] * b[0] + a[2] * b[3],
        a[3] * b[3] - a[0] * b[0] - a[1] * b[1] - a[2] * b[2],
    ]
}

/// Rotates vector `v` by unit quaternion `q` (x, y, z, w).
pub fn rotate(q: [f64; 4], v: [f64; 3]) -> [f64; 3] {
    let p = quaternion_mul(
        quaternion_mul(q, [v[0], v[1], v[2], 0.0]),
        [-q[0], -q[1], -q[2], q[3]],
    );
    [p[0], p[1], p[2]]
}

/// The pose (translation m, quaternion x y z w) of a joint's child link in its
/// parent link frame at joint value `q` (rad or m): origin, then the joint motion
/// about / along the (normalised) axis.
pub fn joint_transform(joint: &urdf_rs::Joint, q: f64) -> ([f64; 3], [f64; 4]) {
    let t = joint.origin.xyz.0;
    let r = rpy_to_quaternion(joint.origin.rpy.0);
    let a = joint.axis.xyz.0;
    let n = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
    if n == 0.0 {
        return (t, r);
    }
    let a = a.map(|x| x / n);
    match joint.joint_type {
        urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => {
            let (s, c) = (0.5 * q).sin_cos();
            (t, quaternion_mul(r, [a[0] * s, a[1] * s, a[2] * s, c]))
        }
        urdf_rs::JointType::Prismatic => {
            let d = rotate(r, a.map(|x| x * q));
            ([t[0] + d[0], t[1] + d[1], t[2] + d[2]], r)
        }
        _ => (t, r),
    }
}

fn frame(stamp: Timestamp, parent: &str, child: &str, t: [f64; 3], r: [f64; 4]) -> FrameTransform {
    FrameTransform {
        timestamp: Some(stamp),
        parent_frame_id: parent.to_owned(),
        child_frame_id: child.to_owned(),
        translation: Some(Vector3 {
            x: t[0],
            y: t[1],
            z: t[2],
        }),
        rotation: Some(Quaternion {
            x: r[0],
            y: r[1],
            z: r[2],
            w: r[3],
        }),
    }
}

/// All frames of the robot at one instant.
///
/// - `joint_values`: value of every URDF joint in URDF joint order (0 for fixed joints).
/// - `base`: root link pose in `world` (translation m, quaternion x y z w).
pub fn robot_frames(
    robot: &urdf_rs::Robot,
    root_link: &str,
    joint_values: &[f64],
    base: ([f64; 3], [f64; 4]),
    stamp: Timestamp,
) -> FrameTransforms {
    let mut transforms = Vec::with_capacity(robot.joints.len() + 1);
    transforms.push(frame(stamp, "world", root_link, base.0, base.1));
    for (j, &q) in robot.joints.iter().zip(joint_values) {
        let (t, r) = joint_transform(j, q);
        transforms.push(frame(stamp, &j.parent.link, &j.child.link, t, r));
    }
    FrameTransforms { transforms }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rpy_matches_composed_axis_rotations() {
        let rpy = [0.3, -0.7, 1.1];
        let axis = |i: usize, a: f64| {
            let mut q = [0.0, 0.0, 0.0, (0.5 * a).cos()];
            q[i] = (0.5 * a).sin();
            q
        };
        let expect = quaternion_mul(
            axis(2, rpy[2]),
            quaternion_mul(axis(1, rpy[1]), axis(0, rpy[0])),
        );
        let got = rpy_to_quaternion(rpy);
        for k in 0..4 {
            assert!((got[k] - expect[k]).abs() < 1e-14);
        }
        // A rotation of pi/2 about z maps x onto y.
        let v = rotate(axis(2, std::f64::consts::FRAC_PI_2), [1.0, 0.0, 0.0]);
        assert!((v[0]).abs() < 1e-15 && (v[1] - 1.0).abs() < 1e-15);
    }
}
