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

use nalgebra::{Isometry3, Matrix6, Translation3, Unit, UnitQuaternion, Vector3, Vector6};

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
}

/// A free-IK guess within this of the stretched knee (rad) is moved to
/// [`KNEE_UNSTICK`] beyond it before iterating.
const KNEE_UNSTICK_BAND: f64 = 1e-3;
/// Knee bend (rad beyond stretched) a free-IK guess at the singularity starts from.
const KNEE_UNSTICK: f64 = 0.1;

/// Settings of [`Leg::inverse`] and [`Leg::inverse_stretched`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkSettings {
    /// Most Newton iterations (default 60).
    pub max_iterations: usize,
    /// Converged when the position error (m) and the orientation error (rad)
    /// are both below this (default 1e-12).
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
            tolerance: 1e-12,
            damping: 1e-7,
            max_step: 0.4,
        }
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

/// Rotation about a unit axis by `angle` (rad).
fn joint_rotation(axis: &Unit<Vector3<f64>>, angle: f64) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::identity(),
        UnitQuaternion::from_axis_angle(axis, angle),
    )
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
            t = t * joint.origin * joint_rotation(&joint.axis, qi);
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
    /// from 0.1 rad of bend (Newton cannot leave the singular configuration).
    /// The knee is kept at or above its stretched angle, so near
    /// and beyond full reach it ends exactly stretched with the sole as close
    /// as it gets ([`IkStatus::ReachLimited`]). Away from the singularity the
    /// iteration is Newton's and converges quadratically to machine precision.
    /// Never produces NaN from finite input; a non-finite target or guess
    /// returns an error.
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
        mut base_z: Option<&mut f64>,
        settings: &IkSettings,
    ) -> Result<IkReport, Error> {
        Error::check_all_finite("q", q)?;
        Error::check_all_finite("target", target.translation.vector.as_slice())?;
        Error::check_all_finite("target rotation", target.rotation.coords.as_slice())?;
        Error::check_positive("tolerance", settings.tolerance)?;
        Error::check_positive("max_step", settings.max_step)?;
        Error::check_finite("damping", settings.damping)?;
        if let Some(z) = base_z.as_deref() {
            Error::check_finite("z", *z)?;
        }
        if base_z.is_some() {
            q[KNEE] = self.knee_stretched;
        } else if q[KNEE] < self.knee_stretched + KNEE_UNSTICK_BAND {
            // Newton cannot leave the stretched configuration (the Jacobian
            // has no radial column there): start slightly bent instead.
            q[KNEE] = self.knee_stretched + KNEE_UNSTICK;
        }
        let lambda2 = settings.damping * settings.damping;
        let mut iterations = 0;
        loop {
            let (pose, mut jac) = self.jacobian(q);
            let mut local_target = *target;
            if let Some(z) = base_z.as_deref() {
                local_target.translation.vector.z -= *z;
                // The knee column is replaced by the base height. The error is
                // e = (target − z e_z) − FK(q); Newton solves J Δq + e_z Δz = e,
                // so the column of Δz is +e_z.
                jac.set_column(KNEE, &Vector6::new(0.0, 0.0, 1.0, 0.0, 0.0, 0.0));
            }
            let e = pose_error(&local_target, &pose);
            let pos_err = e.fixed_rows::<3>(0).norm();
            let rot_err = e.fixed_rows::<3>(3).norm();
            let stretched = base_z.is_none() && q[KNEE] <= self.knee_stretched;
            if pos_err < settings.tolerance && rot_err < settings.tolerance {
                return Ok(IkReport {
                    status: IkStatus::Converged,
                    iterations,
                    position_error: pos_err,
                    orientation_error: rot_err,
                });
            }
            if iterations >= settings.max_iterations {
                let status = if stretched {
                    IkStatus::ReachLimited
                } else {
                    IkStatus::MaxIterations
                };
                return Ok(IkReport {
                    status,
                    iterations,
                    position_error: pos_err,
                    orientation_error: rot_err,
                });
            }
            iterations += 1;
            let jjt = jac * jac.transpose() + Matrix6::identity() * lambda2;
            let Some(chol) = jjt.cholesky() else {
                // Only reachable with damping 0 at an exact singularity:
                // report the best point found.
                return Ok(IkReport {
                    status: IkStatus::MaxIterations,
                    iterations,
                    position_error: pos_err,
                    orientation_error: rot_err,
                });
            };
            let dq = jac.transpose() * chol.solve(&e);
            let largest = dq.amax();
            let scale = if largest > settings.max_step {
                settings.max_step / largest
            } else {
                1.0
            };
            if !scale.is_finite() || !largest.is_finite() {
                return Ok(IkReport {
                    status: IkStatus::MaxIterations,
                    iterations,
                    position_error: pos_err,
                    orientation_error: rot_err,
                });
            }
            for (qi, d) in q.iter_mut().zip(dq.iter()) {
                *qi += scale * d;
            }
            match base_z.as_deref_mut() {
                Some(z) => {
                    *z += scale * dq[KNEE];
                    q[KNEE] = self.knee_stretched;
                }
                None => {
                    if q[KNEE] < self.knee_stretched {
                        q[KNEE] = self.knee_stretched;
                    }
                }
            }
            // Early exit when held at the stretched knee and no longer improving
            // is left to the iteration bound: the step vanishes there.
            if stretched && scale * largest < settings.tolerance {
                let (pose, _) = self.jacobian(q);
                let e = pose_error(target, &pose);
                return Ok(IkReport {
                    status: IkStatus::ReachLimited,
                    iterations,
                    position_error: e.fixed_rows::<3>(0).norm(),
                    orientation_error: e.fixed_rows::<3>(3).norm(),
                });
            }
        }
    }
}
