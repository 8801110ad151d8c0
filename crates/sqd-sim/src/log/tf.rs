//! Link frames for `/tf`: world → root link from the simulator, parent → child for
//! every URDF joint from its origin and joint value (frame ids = URDF link names).

use foxglove::schemas::{FrameTransform, FrameTransforms, Quaternion, Timestamp, Vector3};
use rapier3d_urdf::urdf_rs;

use crate::sim::is_movable;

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
    JointMotion::new(joint).at(q)
}

/// A joint's parent → child pose as a function of its value, with the parts that do
/// not depend on the value (origin quaternion, unit axis) evaluated once: `/tf` needs
/// the pose of every joint every control cycle.
#[derive(Clone, Copy, Debug)]
enum JointMotion {
    /// The pose does not change (fixed joints, joint types `/tf` does not move, zero axis).
    Constant([f64; 3], [f64; 4]),
    /// Rotation about the unit axis (third field) after the origin.
    Revolute([f64; 3], [f64; 4], [f64; 3]),
    /// Translation along the unit axis (third field, in the parent frame after the
    /// origin rotation) after the origin.
    Prismatic([f64; 3], [f64; 4], [f64; 3]),
}

impl JointMotion {
    fn new(joint: &urdf_rs::Joint) -> Self {
        let t = joint.origin.xyz.0;
        let r = rpy_to_quaternion(joint.origin.rpy.0);
        let a = joint.axis.xyz.0;
        let n = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
        if n == 0.0 {
            return Self::Constant(t, r);
        }
        let a = a.map(|x| x / n);
        match joint.joint_type {
            urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => {
                Self::Revolute(t, r, a)
            }
            urdf_rs::JointType::Prismatic => Self::Prismatic(t, r, a),
            _ => Self::Constant(t, r),
        }
    }

    /// The pose at joint value `q` (rad or m).
    fn at(self, q: f64) -> ([f64; 3], [f64; 4]) {
        match self {
            Self::Constant(t, r) => (t, r),
            Self::Revolute(t, r, a) => {
                let (s, c) = (0.5 * q).sin_cos();
                (t, quaternion_mul(r, [a[0] * s, a[1] * s, a[2] * s, c]))
            }
            Self::Prismatic(t, r, a) => {
                let d = rotate(r, a.map(|x| x * q));
                ([t[0] + d[0], t[1] + d[1], t[2] + d[2]], r)
            }
        }
    }
}

/// Sets the pose (translation m, quaternion x y z w) of `frame`; the stamp is
/// set for all frames at once by [`RobotFrames::update`].
fn set_pose(frame: &mut FrameTransform, (t, r): ([f64; 3], [f64; 4])) {
    frame.translation = Some(Vector3 {
        x: t[0],
        y: t[1],
        z: t[2],
    });
    frame.rotation = Some(Quaternion {
        x: r[0],
        y: r[1],
        z: r[2],
        w: r[3],
    });
}

/// The robot's `/tf` message, kept from cycle to cycle: the frame ids and the poses
/// of constant joints are set once, each cycle only overwrites the numbers that
/// change, so writing a cycle allocates nothing.
///
/// Frames: `world` → root link (the base pose), then parent → child for every URDF
/// joint in URDF joint order.
#[derive(Clone, Debug)]
pub struct RobotFrames {
    message: FrameTransforms,
    /// For every movable joint: its frame's index in `message.transforms`, and its motion.
    movable: Vec<(usize, JointMotion)>,
}

impl RobotFrames {
    /// The frames of `robot` with root link `root_link`, every joint at value 0.
    pub fn new(robot: &urdf_rs::Robot, root_link: &str) -> Self {
        let frame = |parent: &str, child: &str| FrameTransform {
            parent_frame_id: parent.to_owned(),
            child_frame_id: child.to_owned(),
            ..FrameTransform::default()
        };
        let mut transforms = Vec::with_capacity(robot.joints.len() + 1);
        transforms.push(frame("world", root_link));
        let mut movable = Vec::new();
        for j in &robot.joints {
            let motion = JointMotion::new(j);
            let mut f = frame(&j.parent.link, &j.child.link);
            set_pose(&mut f, motion.at(0.0));
            if is_movable(j) {
                movable.push((transforms.len(), motion));
            }
            transforms.push(f);
        }
        Self {
            message: FrameTransforms { transforms },
            movable,
        }
    }

    /// All frames at one instant.
    ///
    /// - `q`: values of the movable joints (rad or m), in URDF joint order (missing: 0).
    /// - `base`: root link pose in `world` (translation m, quaternion x y z w).
    pub fn update(
        &mut self,
        q: &[f64],
        base: ([f64; 3], [f64; 4]),
        stamp: Timestamp,
    ) -> &FrameTransforms {
        let frames = &mut self.message.transforms;
        for f in frames.iter_mut() {
            f.timestamp = Some(stamp);
        }
        if let Some(root) = frames.first_mut() {
            set_pose(root, base);
        }
        for (k, &(i, motion)) in self.movable.iter().enumerate() {
            if let Some(f) = frames.get_mut(i) {
                set_pose(f, motion.at(q.get(k).copied().unwrap_or(0.0)));
            }
        }
        &self.message
    }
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

    /// The frames kept between cycles are those built afresh from the URDF: the
    /// movable joints take their value from `q` in URDF order (0 when `q` is short),
    /// the fixed joint keeps its origin, every frame carries the new stamp.
    #[test]
    fn updated_frames_match_fresh_joint_transforms() {
        let robot = urdf_rs::read_from_string(
            r#"<robot name="r">
              <link name="a"/><link name="b"/><link name="c"/><link name="d"/>
              <joint name="ab" type="revolute"><parent link="a"/><child link="b"/>
                <origin xyz="0.1 0 0.2" rpy="0.1 0.2 0.3"/><axis xyz="0 2 0"/>
                <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
              <joint name="bc" type="fixed"><parent link="b"/><child link="c"/>
                <origin xyz="0 0.3 0" rpy="0 0 1"/></joint>
              <joint name="cd" type="prismatic"><parent link="c"/><child link="d"/>
                <origin xyz="0 0 0.1" rpy="0.5 0 0"/><axis xyz="1 0 0"/>
                <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
            </robot>"#,
        )
        .unwrap();
        let mut frames = RobotFrames::new(&robot, "a");
        let base = ([1.0, 2.0, 3.0], [0.0, 0.0, 0.6, 0.8]);
        for (q, values) in [
            (&[0.4, -0.2][..], [0.4, 0.0, -0.2]),
            (&[-0.7][..], [-0.7, 0.0, 0.0]),
        ] {
            let stamp = Timestamp::new(3, 500);
            let msg = frames.update(q, base, stamp).clone();
            assert_eq!(msg.transforms.len(), 4);
            let root = &msg.transforms[0];
            assert_eq!(
                (&*root.parent_frame_id, &*root.child_frame_id),
                ("world", "a")
            );
            assert_eq!(root.translation.unwrap().z, 3.0);
            assert_eq!(root.rotation.unwrap().z, 0.6);
            for ((f, j), v) in msg.transforms[1..].iter().zip(&robot.joints).zip(values) {
                let (t, r) = joint_transform(j, v);
                assert_eq!(f.parent_frame_id, j.parent.link);
                assert_eq!(f.child_frame_id, j.child.link);
                assert_eq!(
                    f.translation,
                    Some(Vector3 {
                        x: t[0],
                        y: t[1],
                        z: t[2]
                    })
                );
                let (x, y, z, w) = (r[0], r[1], r[2], r[3]);
                assert_eq!(f.rotation, Some(Quaternion { x, y, z, w }));
            }
            assert!(msg.transforms.iter().all(|f| f.timestamp == Some(stamp)));
        }
    }
}
