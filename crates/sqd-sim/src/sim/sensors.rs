//! What the robot's sensors report at the end of a control cycle.

use super::contact::FootContact;

/// The sensor readings of one control cycle (SI units, world frame z up, ground at z = 0).
///
/// Joint arrays have length `n_joints` in [`Simulator::joint_names`](crate::sim::Simulator::joint_names)
/// order. Foot arrays are (left, right).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Sensors {
    /// Simulation time at the end of the cycle, s (`cycle * dt`).
    pub t: f64,
    /// Joint positions, rad (m for prismatic joints).
    pub q: Vec<f64>,
    /// Joint velocities, rad/s.
    pub qd: Vec<f64>,
    /// Servo torques `τ = kp (q* − q) + kd (q̇* − q̇)`, N·m (0 for mimic joints), at the end of the cycle.
    pub tau: Vec<f64>,
    /// Whether `|τ|` exceeded the URDF effort limit at some physics step of this cycle.
    pub saturated: Vec<bool>,
    /// Root link origin, m.
    pub base_position: [f64; 3],
    /// Root link orientation, unit quaternion (x, y, z, w).
    pub base_orientation: [f64; 4],
    /// Root link centre-of-mass velocity, m/s.
    pub base_linear_velocity: [f64; 3],
    /// Root link angular velocity (the IMU gyro), rad/s, world frame.
    pub base_angular_velocity: [f64; 3],
    /// Whole-body centre of mass, m.
    pub com: [f64; 3],
    /// Whole-body centre-of-mass velocity, m/s.
    pub com_velocity: [f64; 3],
    /// Centroidal angular momentum (about the whole-body CoM), N·m·s, world axes.
    pub angular_momentum: [f64; 3],
    /// Total ZMP on the ground plane, m (x, y); NaN when no foot carries load.
    pub zmp: [f64; 2],
    /// Per-foot contact wrench and CoP (left, right).
    pub feet: [FootContact; 2],
    /// Per-foot contact state: normal force above `SimConfig::contact_threshold`.
    pub foot_contact: [bool; 2],
    /// Support polygon: convex hull of the loaded contact points, m (x, y), counter-clockwise.
    pub support_polygon: Vec<[f64; 2]>,
}

impl Sensors {
    /// The (left, right) foot wrenches `[fx, fy, fz, tx, ty, tz]` (N, N·m; moment
    /// about the foot link origin, world-aligned axes).
    pub fn foot_wrenches(&self) -> [[f64; 6]; 2] {
        [self.feet[0].wrench, self.feet[1].wrench]
    }

    /// Sum of the vertical contact forces of both feet, N.
    pub fn total_normal_force(&self) -> f64 {
        self.feet[0].wrench[2] + self.feet[1].wrench[2]
    }
}
