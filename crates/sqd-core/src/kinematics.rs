//! Kinematics of a 6-DoF humanoid leg: forward kinematics (base frame → sole
//! pose) and inverse kinematics by damped least-squares Newton iterations.
//!
//! A [`Leg`] is a serial chain of six revolute joints described by their fixed
//! origins and axes, so it serves any joint order and any axes (the built-in
//! robot's hips are yaw-roll-pitch, JVRC-1's are pitch-roll-yaw). The fourth
//! joint (index [`KNEE`]) is the knee: its stretched angle (the lower limit,
//! 0 for both robots of the project) is where the leg reaches furthest and the
//! Jacobian is singular — the configuration of the paper's walk with "fully
//! stretched knees" (Section II.A).
//!
//! Frames: `T(q) = O₀ R(a₀, q₀) O₁ R(a₁, q₁) … O₅ R(a₅, q₅) S`, where `Oᵢ` is the
//! pose of joint i's frame in the previous joint's (rotated) frame — the first
//! one in the base (root link) frame —, `aᵢ` is the unit axis in joint i's frame
//! and `S` is the sole frame in the last joint's frame. Lengths in metres,
//! angles in radians.

use nalgebra::{Isometry3, Matrix6, Unit, UnitQuaternion, Vector3, Vector6};

use crate::Error;

/// Index of the knee among the six leg joints.
pub const KNEE: usize = 3;

/// One revolute joint of a leg.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegJoint {
    /// Pose of the joint frame in the previous joint's frame (for joint 0: in
    /// the base frame), at zero joint angle. Translation in m.
    pub origin: Isometry3<f64>,
    /// Rotation axis in the joint frame (unit vector).
    pub axis: Unit<Vector3<f64>>,
}

/// A 6-DoF leg: six revolute joints, the knee at index [`KNEE`], and a sole frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Leg {
    joints: [LegJoint; 6],
    sole: Isometry3<f64>,
    knee_stretched: f64,
    classic: Option<Classic>,
}

/// The classic humanoid leg (Kajita et al., "Introduction to Humanoid
/// Robotics", §2.5): hip yaw (z), roll (x), pitch (y) through one point, thigh
/// of length `thigh` and shank of length `shank` along −z, ankle pitch (y) and
/// roll (x) through one point, the sole `foot` below the ankle, no origin
/// rotations, knee stretched at 0. Solved in closed form.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Classic {
    hip: Vector3<f64>,
    thigh: f64,
    shank: f64,
    foot: f64,
}

/// Whether `a` is the unit vector `b` (to 1e-12).
fn is_axis(a: &Unit<Vector3<f64>>, b: Vector3<f64>) -> bool {
    (a.into_inner() - b).norm() < 1e-12
}

impl Classic {
    fn detect(joints: &[LegJoint; 6], sole: &Isometry3<f64>, knee_stretched: f64) -> Option<Self> {
        let axes = [
            Vector3::z(),
            Vector3::x(),
            Vector3::y(),
            Vector3::y(),
            Vector3::y(),
            Vector3::x(),
        ];
        let aligned = joints
            .iter()
            .zip(axes.iter())
            .all(|(j, a)| is_axis(&j.axis, *a) && j.origin.rotation.angle() < 1e-12);
        let t = |i: usize| joints[i].origin.translation.vector;
        let along_z = |v: Vector3<f64>| v.x.abs() < 1e-12 && v.y.abs() < 1e-12 && v.z < 0.0;
        let ok = aligned
            && knee_stretched == 0.0
            && t(1).norm() < 1e-12
            && t(2).norm() < 1e-12
            && t(5).norm() < 1e-12
            && along_z(t(3))
            && along_z(t(4))
            && along_z(sole.translation.vector)
            && sole.rotation.angle() < 1e-12;
        ok.then(|| Self {
            hip: t(0),
            thigh: -t(3).z,
            shank: -t(4).z,
            foot: -sole.translation.vector.z,
        })
    }

    /// Joint angles for a sole pose in the base frame (closed form). Beyond
    /// reach the knee is exactly 0 and the leg points at the target.
    fn inverse(&self, target: &Isometry3<f64>, stretched: bool) -> [f64; 6] {
        let rf = target.rotation;
        let ankle = target.translation.vector + rf * Vector3::new(0.0, 0.0, self.foot);
        let r = rf.inverse() * (self.hip - ankle);
        let (a, b) = (self.thigh, self.shank);
        let c = ((r.norm_squared() - a * a - b * b) / (2.0 * a * b)).clamp(-1.0, 1.0);
        let knee = if stretched { 0.0 } else { libm::acos(c) };
        let roll = libm::atan2(r.y, r.z);
        let uz = r.y * libm::sin(roll) + r.z * libm::cos(roll);
        let w = libm::atan2(-a * libm::sin(knee), a * libm::cos(knee) + b);
        let pitch = w - libm::atan2(r.x, uz);
        let m = (rf
            * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), -roll)
            * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), -(knee + pitch)))
        .to_rotation_matrix();
        let m = m.matrix();
        let hip_roll = libm::asin(m[(2, 1)].clamp(-1.0, 1.0));
        let hip_yaw = libm::atan2(-m[(0, 1)], m[(1, 1)]);
        let hip_pitch = libm::atan2(-m[(2, 0)], m[(2, 2)]);
        [hip_yaw, hip_roll, hip_pitch, knee, pitch, roll]
    }

    /// Base height at which the stretched leg reaches `target` (sole pose
    /// relative to the base frame at height 0), or None when it cannot.
    fn stretched_height(&self, target: &Isometry3<f64>) -> Option<f64> {
        let ankle = target.translation.vector + target.rotation * Vector3::new(0.0, 0.0, self.foot);
        let d = self.hip - ankle;
        let l = self.thigh + self.shank;
        let h2 = l * l - d.x * d.x - d.y * d.y;
        (h2 >= 0.0).then(|| ankle.z - self.hip.z + libm::sqrt(h2))
    }
}

/// A free-IK guess within this of the stretched knee (rad) is moved to
/// [`KNEE_UNSTICK`] beyond it before iterating.
const KNEE_UNSTICK_BAND: f64 = 1e-3;
/// Largest accepted |coordinate| of an IK target (and of the base-height
/// guess), m. A leg reaches about a metre; the bound keeps every squared
/// distance of the solve (≤ 1e12 m²) far from overflow, which a finite target
/// near `f64::MAX` would otherwise turn into NaN angles.
pub const MAX_TARGET_DISTANCE: f64 = 1e6;
/// Knee bend (rad beyond stretched) a free-IK guess at the singularity starts from.
const KNEE_UNSTICK: f64 = 0.05;

/// Settings of [`Leg::inverse`] and [`Leg::inverse_stretched`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkSettings {
    /// Most Newton iterations of one solve (default 60); the free IK near full
    /// reach runs a second, knee-locked solve, so a call does at most twice this.
    pub max_iterations: usize,
    /// Converged when the position error (m) and the orientation error (rad)
    /// are both below this (default 1e-10: far below mechanical precision, and
    /// Newton's last step usually lands near 1e-15 anyway).
    pub tolerance: f64,
    /// Damping λ of the least-squares step `Δ = Jᵀ(JJᵀ + λ²I)⁻¹e` (default
    /// 1e-7, mixed units m and rad): negligible away from the singularity, it
    /// bounds the step at the stretched knee.
    pub damping: f64,
    /// Largest change of one joint angle in one iteration, rad (default 0.4).
    pub max_step: f64,
}

impl Default for IkSettings {
    fn default() -> Self {
        Self {
            max_iterations: 60,
            tolerance: 1e-10,
            damping: 1e-7,
            max_step: 0.4,
        }
    }
}

/// Largest [`IkSettings::max_iterations`]: Newton converges in well under 100
/// iterations from any warm start; beyond this a count is a mistake, and it
/// bounds the work of a control cycle.
pub const MAX_IK_ITERATIONS: usize = 1000;

impl IkSettings {
    /// Checks every field: `max_iterations` in `1..=`[`MAX_IK_ITERATIONS`],
    /// `tolerance` and `max_step` finite and `> 0`, `damping` finite. The
    /// errors name the field as `ik.<field>` (the [`crate::controller::GaitSettings`]
    /// field that holds these settings).
    pub fn validate(&self) -> Result<(), Error> {
        Error::check_index(
            "ik.max_iterations",
            self.max_iterations,
            1..=MAX_IK_ITERATIONS,
        )?;
        Error::check_positive("ik.tolerance", self.tolerance)?;
        Error::check_positive("ik.max_step", self.max_step)?;
        Error::check_finite("ik.damping", self.damping)
    }
}

/// Outcome of an inverse-kinematics solve (a status, not an error).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum IkStatus {
    /// The sole reaches the target within the tolerance.
    Converged,
    /// The target is at or beyond full reach: the knee is held exactly at its
    /// stretched angle and the sole is as close as the leg gets.
    ReachLimited,
    /// The iteration limit was hit before convergence (angles are finite and
    /// the best found).
    MaxIterations,
}

/// Report of an inverse-kinematics solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkReport {
    /// What happened.
    pub status: IkStatus,
    /// Newton iterations executed.
    pub iterations: usize,
    /// Remaining position error, m.
    pub position_error: f64,
    /// Remaining orientation error (rotation angle), rad.
    pub orientation_error: f64,
}

/// Pose error `[p* − p; θ u]` (m, rad) between a target and the current pose,
/// both in the base frame; `θ u` is the rotation vector of `R* Rᵀ`.
fn pose_error(target: &Isometry3<f64>, current: &Isometry3<f64>) -> Vector6<f64> {
    let dp = target.translation.vector - current.translation.vector;
    let dr = (target.rotation * current.rotation.inverse()).scaled_axis();
    Vector6::new(dp.x, dp.y, dp.z, dr.x, dr.y, dr.z)
}

impl Leg {
    /// A leg from its six joints (knee at index [`KNEE`]), the sole frame in the
    /// last joint's frame, and the knee's stretched angle (its lower limit, rad).
    ///
    /// Errors: a non-finite origin, axis, sole or stretched angle (`NonFinite`).
    pub fn new(
        joints: [LegJoint; 6],
        sole: Isometry3<f64>,
        knee_stretched: f64,
    ) -> Result<Self, Error> {
        for (i, j) in joints.iter().enumerate() {
            let finite = j.origin.translation.vector.iter().all(|v| v.is_finite())
                && j.origin.rotation.coords.iter().all(|v| v.is_finite())
                && j.axis.iter().all(|v| v.is_finite());
            if !finite {
                return Err(Error::NonFinite {
                    name: "leg joint",
                    index: i,
                });
            }
        }
        let sole_finite = sole.translation.vector.iter().all(|v| v.is_finite())
            && sole.rotation.coords.iter().all(|v| v.is_finite());
        if !sole_finite {
            return Err(Error::NonFinite {
                name: "sole",
                index: 0,
            });
        }
        Error::check_finite("knee_stretched", knee_stretched)?;
        Ok(Self {
            joints,
            sole,
            knee_stretched,
            classic: Classic::detect(&joints, &sole, knee_stretched),
        })
    }

    /// The six joints.
    pub fn joints(&self) -> &[LegJoint; 6] {
        &self.joints
    }

    /// The sole frame in the last joint's frame.
    pub fn sole(&self) -> &Isometry3<f64> {
        &self.sole
    }

    /// The knee's stretched angle (rad).
    pub fn knee_stretched(&self) -> f64 {
        self.knee_stretched
    }

    /// Frames of the six joint links in the base frame for angles `q` (rad):
    /// `frames[i]` is joint i's frame after its rotation (the frame of the
    /// link the joint moves); `frames[6]` is the sole frame.
    pub fn link_frames(&self, q: &[f64; 6], frames: &mut [Isometry3<f64>; 7]) {
        let mut t = Isometry3::identity();
        for ((joint, &qi), frame) in self.joints.iter().zip(q.iter()).zip(frames.iter_mut()) {
            // t · O · R(a, q) with the joint rotation's zero translation skipped.
            t.translation.vector += t.rotation * joint.origin.translation.vector;
            t.rotation = t.rotation
                * joint.origin.rotation
                * UnitQuaternion::from_axis_angle(&joint.axis, qi);
            *frame = t;
        }
        frames[6] = t * self.sole;
    }

    /// Forward kinematics: the sole pose in the base frame for angles `q` (rad).
    pub fn forward(&self, q: &[f64; 6]) -> Isometry3<f64> {
        let mut frames = [Isometry3::identity(); 7];
        self.link_frames(q, &mut frames);
        frames[6]
    }

    /// Geometric Jacobian of the sole pose in the base frame: column i is
    /// `[aᵢ × (p_sole − pᵢ); aᵢ]` (m/rad, 1), with `aᵢ`, `pᵢ` joint i's world
    /// axis and origin. Returns the sole pose too.
    pub fn jacobian(&self, q: &[f64; 6]) -> (Isometry3<f64>, Matrix6<f64>) {
        let mut frames = [Isometry3::identity(); 7];
        self.link_frames(q, &mut frames);
        let p = frames[6].translation.vector;
        let mut j = Matrix6::zeros();
        for (i, joint) in self.joints.iter().enumerate() {
            let a = frames[i].rotation * joint.axis.into_inner();
            let v = a.cross(&(p - frames[i].translation.vector));
            j.fixed_view_mut::<3, 1>(0, i).copy_from(&v);
            j.fixed_view_mut::<3, 1>(3, i).copy_from(&a);
        }
        (frames[6], j)
    }

    /// Inverse kinematics: joint angles `q` (rad, in: initial guess, out:
    /// solution) that put the sole at `target` (base frame).
    ///
    /// Damped least-squares Newton (`Δq = Jᵀ(JJᵀ + λ²I)⁻¹ e`, each component
    /// limited to `max_step`), at most `max_iterations` iterations, no
    /// allocation. A guess whose knee is within 1e-3 rad of stretched starts
    /// from 0.05 rad of bend (Newton cannot leave the singular configuration).
    /// The knee is kept at or above its stretched angle, so near
    /// and beyond full reach it ends exactly stretched with the sole as close
    /// as it gets ([`IkStatus::ReachLimited`]). Away from the singularity the
    /// iteration is Newton's and converges quadratically to machine precision.
    /// Never produces NaN from finite input; a non-finite target or guess, or a
    /// target coordinate beyond [`MAX_TARGET_DISTANCE`], returns an error.
    /// Near full reach a second, knee-locked solve follows the free one, so a
    /// call does at most `2 × max_iterations` iterations (reported).
    pub fn inverse(
        &self,
        target: &Isometry3<f64>,
        q: &mut [f64; 6],
        settings: &IkSettings,
    ) -> Result<IkReport, Error> {
        self.solve(target, q, None, settings)
    }

    /// Stretched-leg inverse kinematics: with the knee held at its stretched
    /// angle, find the base height `z` (m) and the other five angles such that
    /// the sole is at `target`, where `target` is the sole pose relative to the
    /// base frame moved down to height 0 (i.e. the sole pose in the base frame
    /// is `target` translated by `(0, 0, −z)`).
    ///
    /// This is the hip height "given by the stretched-leg geometry" of the
    /// paper's pattern (Section II.A). `z` is the initial guess on input.
    /// Same iteration and guarantees as [`Leg::inverse`]; `ReachLimited`
    /// here means the five joints cannot orient the sole (never expected for
    /// humanoid legs).
    pub fn inverse_stretched(
        &self,
        target: &Isometry3<f64>,
        q: &mut [f64; 6],
        z: &mut f64,
        settings: &IkSettings,
    ) -> Result<IkReport, Error> {
        self.solve(target, q, Some(z), settings)
    }

    fn solve(
        &self,
        target: &Isometry3<f64>,
        q: &mut [f64; 6],
        base_z: Option<&mut f64>,
        settings: &IkSettings,
    ) -> Result<IkReport, Error> {
        Error::check_all_finite("q", q)?;
        Error::check_all_finite("target", target.translation.vector.as_slice())?;
        Error::check_all_finite("target rotation", target.rotation.coords.as_slice())?;
        Error::check_all_in(
            "target",
            target.translation.vector.as_slice(),
            &(-MAX_TARGET_DISTANCE..=MAX_TARGET_DISTANCE),
        )?;
        settings.validate()?;
        if let Some(z) = base_z.as_deref() {
            Error::check_range("z", *z, &(-MAX_TARGET_DISTANCE..=MAX_TARGET_DISTANCE))?;
        }
        if let Some(classic) = &self.classic {
            return Ok(self.solve_classic(classic, target, q, base_z, settings));
        }
        if base_z.is_some() {
            q[KNEE] = self.knee_stretched;
        } else if q[KNEE] < self.knee_stretched + KNEE_UNSTICK_BAND {
            // Newton cannot leave the stretched configuration (the Jacobian
            // has no radial column there): start slightly bent instead.
            q[KNEE] = self.knee_stretched + KNEE_UNSTICK;
        }
        let mut z = base_z.as_deref().copied().unwrap_or(0.0);
        let stretched_mode = base_z.is_some();
        let mut e = self.iterate(target, q, &mut z, stretched_mode, false, settings);
        let mut iterations = e.1;
        if !stretched_mode
            && !self.converged(&e.0, settings)
            && q[KNEE] < self.knee_stretched + 1e-2
        {
            // Near or beyond full reach Newton creeps towards the singularity:
            // try the leg exactly stretched and keep it if it is at least as close.
            let mut q_locked = *q;
            q_locked[KNEE] = self.knee_stretched;
            let locked = self.iterate(target, &mut q_locked, &mut z, false, true, settings);
            iterations += locked.1;
            if locked.0.norm_squared() <= e.0.norm_squared() {
                *q = q_locked;
                e = locked;
            }
        }
        if let Some(bz) = base_z {
            *bz = z;
        }
        let e = e.0;
        let status = if self.converged(&e, settings) {
            IkStatus::Converged
        } else if !stretched_mode && q[KNEE] <= self.knee_stretched {
            IkStatus::ReachLimited
        } else {
            IkStatus::MaxIterations
        };
        Ok(IkReport {
            status,
            iterations,
            position_error: e.fixed_rows::<3>(0).norm(),
            orientation_error: e.fixed_rows::<3>(3).norm(),
        })
    }

    /// The closed-form solve of a classic leg, reported like the iterative one
    /// (0 iterations; the errors are those of FK at the result).
    fn solve_classic(
        &self,
        classic: &Classic,
        target: &Isometry3<f64>,
        q: &mut [f64; 6],
        base_z: Option<&mut f64>,
        settings: &IkSettings,
    ) -> IkReport {
        let mut local = *target;
        let mut reachable = true;
        let base_z_given = base_z.is_some();
        if let Some(z) = base_z {
            match classic.stretched_height(target) {
                Some(h) => *z = h,
                None => reachable = false,
            }
            local.translation.vector.z -= *z;
        }
        let stretched = base_z_given && reachable;
        *q = classic.inverse(&local, stretched);
        let e = pose_error(&local, &self.forward(q));
        let status = if self.converged(&e, settings) {
            IkStatus::Converged
        } else if q[KNEE] <= self.knee_stretched {
            IkStatus::ReachLimited
        } else {
            IkStatus::MaxIterations
        };
        IkReport {
            status,
            iterations: 0,
            position_error: e.fixed_rows::<3>(0).norm(),
            orientation_error: e.fixed_rows::<3>(3).norm(),
        }
    }

    /// Whether the leg has the classic structure solved in closed form.
    pub fn is_classic(&self) -> bool {
        self.classic.is_some()
    }

    fn converged(&self, e: &Vector6<f64>, settings: &IkSettings) -> bool {
        e.fixed_rows::<3>(0).norm() < settings.tolerance
            && e.fixed_rows::<3>(3).norm() < settings.tolerance
    }

    /// At most `max_iterations` damped Newton steps with a Levenberg–Marquardt
    /// schedule (λ² shrinks after a step that lowers |e|², grows and the step
    /// is rejected otherwise; never below the settings' damping). Modes: free
    /// (knee ≥ stretched), stretched (knee column = base height `z`), locked
    /// (knee held, its column zero). Returns the final error and the
    /// iterations executed.
    fn iterate(
        &self,
        target: &Isometry3<f64>,
        q: &mut [f64; 6],
        z: &mut f64,
        stretched_mode: bool,
        locked: bool,
        settings: &IkSettings,
    ) -> (Vector6<f64>, usize) {
        let lambda_min = settings.damping * settings.damping;
        let mut lambda2 = lambda_min;
        let zs = |z: f64| stretched_mode.then_some(z);
        let (mut jac, mut e) = self.residual(target, q, zs(*z), locked);
        let mut iterations = 0;
        while !self.converged(&e, settings) && iterations < settings.max_iterations {
            iterations += 1;
            let jjt = jac * jac.transpose() + Matrix6::identity() * lambda2;
            let dq = match jjt.cholesky() {
                Some(chol) => jac.transpose() * chol.solve(&e),
                None => Vector6::zeros(),
            };
            let largest = dq.amax();
            if !largest.is_finite() {
                break;
            }
            let scale = if largest > settings.max_step {
                settings.max_step / largest
            } else {
                1.0
            };
            let mut q_new = *q;
            for (qi, d) in q_new.iter_mut().zip(dq.iter()) {
                *qi += scale * d;
            }
            let mut z_new = *z;
            if stretched_mode {
                z_new += scale * dq[KNEE];
                q_new[KNEE] = self.knee_stretched;
            } else if locked || q_new[KNEE] < self.knee_stretched {
                q_new[KNEE] = if locked { q[KNEE] } else { self.knee_stretched };
            }
            let (jac_new, e_new) = self.residual(target, &q_new, zs(z_new), locked);
            if e_new.norm_squared() < e.norm_squared() {
                *q = q_new;
                *z = z_new;
                jac = jac_new;
                e = e_new;
                lambda2 = (lambda2 * 0.01).max(lambda_min);
            } else {
                lambda2 = (lambda2 * 100.0).max(1e-12);
                if lambda2 > 1e8 {
                    // No step lowers the error: the best point is reached.
                    break;
                }
            }
        }
        (e, iterations)
    }

    /// Jacobian and pose error at `q` (and base height `z` in stretched mode,
    /// where the knee column is replaced by the base height's).
    fn residual(
        &self,
        target: &Isometry3<f64>,
        q: &[f64; 6],
        z: Option<f64>,
        locked: bool,
    ) -> (Matrix6<f64>, Vector6<f64>) {
        let (pose, mut jac) = self.jacobian(q);
        if locked {
            jac.set_column(KNEE, &Vector6::zeros());
        }
        let mut local_target = *target;
        if let Some(z) = z {
            local_target.translation.vector.z -= z;
            // The error is e = (target − z e_z) − FK(q); Newton solves
            // J Δq + e_z Δz = e, so the column of Δz is +e_z.
            jac.set_column(KNEE, &Vector6::new(0.0, 0.0, 1.0, 0.0, 0.0, 0.0));
        }
        (jac, pose_error(&local_target, &pose))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const THIGH: f64 = 0.39;
    const SHANK: f64 = 0.36;
    const FOOT: f64 = 0.108;

    fn joint(xyz: [f64; 3], axis: Vector3<f64>) -> LegJoint {
        LegJoint {
            origin: Isometry3::translation(xyz[0], xyz[1], xyz[2]),
            axis: Unit::new_normalize(axis),
        }
    }

    /// A yaw-roll-pitch / knee / pitch-roll leg with the built-in robot's lengths.
    fn classic() -> Leg {
        Leg::new(
            [
                joint([0.0, 0.095, 0.0], Vector3::z()),
                joint([0.0; 3], Vector3::x()),
                joint([0.0; 3], Vector3::y()),
                joint([0.0, 0.0, -THIGH], Vector3::y()),
                joint([0.0, 0.0, -SHANK], Vector3::y()),
                joint([0.0; 3], Vector3::x()),
            ],
            Isometry3::translation(0.0, 0.0, -FOOT),
            0.0,
        )
        .unwrap()
    }

    /// The same leg with the hip axes in JVRC-1's order (pitch, roll, yaw) and
    /// the ankle's (roll, pitch): not classic, solved by Newton.
    fn reordered() -> Leg {
        Leg::new(
            [
                joint([0.0, 0.095, 0.0], Vector3::y()),
                joint([0.0; 3], Vector3::x()),
                joint([0.0; 3], Vector3::z()),
                joint([0.0, 0.0, -THIGH], Vector3::y()),
                joint([0.0, 0.0, -SHANK], Vector3::x()),
                joint([0.0; 3], Vector3::y()),
            ],
            Isometry3::translation(0.0, 0.0, -FOOT),
            0.0,
        )
        .unwrap()
    }

    /// JVRC-1-like offsets (knee 2 cm behind the hip, ankle 4 cm ahead) and a
    /// tilted knee axis: a general leg.
    fn general() -> Leg {
        Leg::new(
            [
                joint([0.0, 0.096, 0.0], Vector3::y()),
                joint([0.0; 3], Vector3::x()),
                joint([0.0; 3], Vector3::z()),
                joint([-0.02, 0.0, -THIGH], Vector3::new(0.0, 1.0, 0.05)),
                joint([0.04, 0.0, -SHANK], Vector3::x()),
                joint([0.0; 3], Vector3::y()),
            ],
            Isometry3::translation(0.01, 0.0, -FOOT),
            0.0,
        )
        .unwrap()
    }

    #[test]
    fn structure_detection() {
        assert!(classic().is_classic());
        assert!(!reordered().is_classic());
        assert!(!general().is_classic());
    }

    /// A deterministic generator on [0, 1).
    struct Lcg(u64);
    impl Lcg {
        fn next(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
        fn range(&mut self, lo: f64, hi: f64) -> f64 {
            lo + (hi - lo) * self.next()
        }
    }

    #[test]
    fn forward_matches_the_planar_closed_form() {
        // Sagittal angles only: ankle at −l1 (sin a, cos a) − l2 (sin(a+b), cos(a+b)),
        // sole 0.108 below the ankle along the foot, pitch a + b + c.
        let leg = classic();
        let (a, b, c) = (-0.4, 0.9, -0.3);
        let t = leg.forward(&[0.0, 0.0, a, b, c, 0.0]);
        let th = a + b + c;
        let x = -THIGH * libm::sin(a) - SHANK * libm::sin(a + b) - FOOT * libm::sin(th);
        let z = -THIGH * libm::cos(a) - SHANK * libm::cos(a + b) - FOOT * libm::cos(th);
        let expected = Vector3::new(x, 0.095, z);
        assert!((t.translation.vector - expected).norm() < 1e-15);
        let (axis, angle) = t.rotation.axis_angle().unwrap();
        assert!((axis.into_inner() * angle - Vector3::y() * th).norm() < 1e-15);
    }

    #[test]
    fn jacobian_matches_finite_differences() {
        // Every leg kind: the classic one, reordered axes, and the general
        // one (offset knee and ankle, tilted knee axis) whose IK is Newton's.
        for (name, leg) in [
            ("classic", classic()),
            ("reordered", reordered()),
            ("general", general()),
        ] {
            let q = [0.1, -0.2, -0.5, 0.8, -0.3, 0.15];
            let (pose, j) = leg.jacobian(&q);
            let h = 1e-6;
            for i in 0..6 {
                let mut qp = q;
                qp[i] += h;
                let mut qm = q;
                qm[i] -= h;
                // Central difference of the pose error: O(h²) ≈ 1e-12
                // truncation, ~1e-10 rounding (1e-16 / h): 1e-8 is far above both.
                let d = (pose_error(&leg.forward(&qp), &pose)
                    - pose_error(&leg.forward(&qm), &pose))
                    / (2.0 * h);
                assert!(
                    (d - j.column(i)).norm() < 1e-8,
                    "{name} column {i}: {d} vs {}",
                    j.column(i)
                );
            }
        }
    }

    #[test]
    fn inverse_round_trips_forward_away_from_the_singularity() {
        for leg in [classic(), reordered(), general()] {
            round_trip(&leg);
        }
    }

    fn round_trip(leg: &Leg) {
        let mut rng = Lcg(7);
        for _ in 0..500 {
            let q_true = [
                rng.range(-0.4, 0.4),
                rng.range(-0.3, 0.3),
                rng.range(-1.0, 0.4),
                rng.range(0.2, 1.8),
                rng.range(-0.6, 0.6),
                rng.range(-0.3, 0.3),
            ];
            let target = leg.forward(&q_true);
            let mut q = [0.0, 0.0, -0.3, 0.6, -0.3, 0.0];
            let rep = leg
                .inverse(&target, &mut q, &IkSettings::default())
                .unwrap();
            assert_eq!(rep.status, IkStatus::Converged, "{q_true:?}: {rep:?}");
            let e = pose_error(&target, &leg.forward(&q));
            assert!(e.norm() < 1e-9, "{q_true:?}: {e}");
            // The knee-bent-backward branch is unique for these ranges.
            for (a, b) in q.iter().zip(q_true.iter()) {
                assert!((a - b).abs() < 1e-7, "{q:?} vs {q_true:?}");
            }
        }
    }

    #[test]
    fn beyond_reach_the_knee_is_exactly_stretched_and_finite() {
        for leg in [classic(), reordered()] {
            beyond_reach(&leg);
        }
    }

    fn beyond_reach(leg: &Leg) {
        let full = THIGH + SHANK + FOOT;
        for extra in [0.0, 1e-6, 0.05, 1.0] {
            let target = Isometry3::translation(0.0, 0.095, -(full + extra));
            let mut q = [0.0, 0.0, -0.2, 0.5, -0.3, 0.0];
            let rep = leg
                .inverse(&target, &mut q, &IkSettings::default())
                .unwrap();
            assert!(q.iter().all(|v| v.is_finite()));
            assert!(q[KNEE] >= 0.0);
            if extra > 0.0 {
                assert_eq!(rep.status, IkStatus::ReachLimited, "{extra}: {rep:?}");
                assert_eq!(q[KNEE], 0.0);
                // Pointing at the target: the residual is the excess length.
                assert!(
                    (rep.position_error - extra).abs() < 1e-6,
                    "{extra}: {rep:?}"
                );
            } else {
                assert!(rep.position_error < 1e-6, "{rep:?}");
            }
        }
    }

    #[test]
    fn stretched_height_matches_the_closed_form() {
        // Flat sole at horizontal offset s from the hip: z = FOOT + sqrt(L² − s²).
        for leg in [classic(), reordered()] {
            stretched_height(&leg);
        }
    }

    fn stretched_height(leg: &Leg) {
        for s in [-0.3, -0.1, 0.0, 0.2, 0.35] {
            let target = Isometry3::translation(s, 0.095, 0.0);
            let mut q = [0.0; 6];
            let mut z = 0.8;
            let rep = leg
                .inverse_stretched(&target, &mut q, &mut z, &IkSettings::default())
                .unwrap();
            assert_eq!(rep.status, IkStatus::Converged);
            let l = THIGH + SHANK;
            let expected = FOOT + libm::sqrt(l * l - s * s);
            assert!((z - expected).abs() < 1e-12, "{s}: {z} vs {expected}");
            assert_eq!(q[KNEE], 0.0);
        }
    }

    #[test]
    fn non_finite_input_is_an_error() {
        let leg = classic();
        let mut q = [0.0; 6];
        let target = Isometry3::translation(f64::NAN, 0.0, -0.8);
        assert!(leg
            .inverse(&target, &mut q, &IkSettings::default())
            .is_err());
    }
}
