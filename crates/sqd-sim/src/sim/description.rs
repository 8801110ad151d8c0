//! The robot handed to the simulator: a parsed URDF with its meshes resolved.
//!
//! One loader, not two: parsing, `package://` resolution (a missing mesh or
//! package is an error, never dropped) and the validation of the kinematic tree
//! and inertias are those of [`crate::urdf::UrdfSource`] and
//! [`crate::robot_model::RobotModel`]. A [`RobotDescription`] is made from a
//! validated [`RobotModel`] ([`RobotDescription::from_model`], what `sqd.Robot`
//! gives), or from a URDF file / text, which goes through the same `RobotModel`
//! validation ([`RobotDescription::from_urdf_file`]). Only what the simulator
//! adds is checked here ([`validate`]: mimic joints, joint types it simulates).

use std::path::{Path, PathBuf};

use rapier3d_urdf::urdf_rs;

use super::error::LoadError;
use crate::robot_model::RobotModel;
use crate::urdf::{UrdfError, UrdfSource};

/// A robot ready to be simulated: the parsed URDF (mesh paths absolute), its text, feet.
#[derive(Clone, Debug)]
pub struct RobotDescription {
    /// The parsed URDF (urdf-rs 0.9), every mesh URI resolved to an existing absolute path.
    pub urdf: urdf_rs::Robot,
    /// The URDF text as given, logged as `/robot_description`.
    pub urdf_text: String,
    /// Names of the left and right foot links (the links whose contacts with the
    /// ground are the foot wrenches; the body carrying each and its descendants
    /// count). `None`: the lowest colliding link on each side (y > 0 left), reported.
    pub foot_links: Option<[String; 2]>,
    /// Loader notes to add to the [`LoadReport`](crate::sim::LoadReport).
    pub notes: Vec<String>,
}

impl RobotDescription {
    /// The description of a validated robot model (its URDF, resolved meshes and sole links).
    pub fn from_model(model: &RobotModel) -> Self {
        Self {
            urdf: model.source().robot.clone(),
            urdf_text: model.urdf_text().to_owned(),
            foot_links: Some(model.foot_links().clone()),
            notes: Vec::new(),
        }
    }

    /// The built-in humanoid (`robots/sqd_humanoid.urdf`, see its README): 62.4 kg,
    /// 12 leg joints, feet `L_SOLE` / `R_SOLE` (sole centres).
    ///
    /// # Errors
    /// [`LoadError::Urdf`] only if the shipped file were broken (the crate's tests load it).
    pub fn builtin() -> Result<Self, LoadError> {
        Ok(Self::from_model(&RobotModel::builtin()?))
    }

    /// Reads a URDF file; `package_dirs` are the roots for `package://` URIs (empty:
    /// the ancestors of the file's folder).
    ///
    /// # Errors
    /// [`LoadError::Urdf`] (unreadable, malformed, missing mesh or package, invalid
    /// tree or inertia), and the errors of [`validate`].
    pub fn from_urdf_file(path: &Path, package_dirs: &[PathBuf]) -> Result<Self, LoadError> {
        Self::from_source(UrdfSource::from_file(path, package_dirs)?)
    }

    /// Parses URDF text (relative mesh paths cannot be resolved: use absolute or `package://`).
    ///
    /// # Errors
    /// As [`Self::from_urdf_file`].
    pub fn from_urdf_str(text: &str, package_dirs: &[PathBuf]) -> Result<Self, LoadError> {
        Self::from_source(UrdfSource::from_text(text, package_dirs)?)
    }

    /// Validates a parsed source with [`RobotModel::from_source`]. A robot that is valid
    /// but is not a biped with two 6-joint legs (the walking model's requirement,
    /// e.g. Unitree H1's 5-joint legs) is still simulated: the model's leg error is
    /// reported in the notes and the feet are detected by the simulator.
    fn from_source(source: UrdfSource) -> Result<Self, LoadError> {
        let (foot_links, notes) = match RobotModel::from_source(source.clone(), None) {
            Ok(model) => (Some(model.foot_links().clone()), Vec::new()),
            Err(UrdfError::Legs { message }) => (
                None,
                vec![format!(
                    "not a walking-model biped ({message}); simulated with feet detected from the collision shapes"
                )],
            ),
            Err(e) => return Err(e.into()),
        };
        let desc = Self {
            urdf: source.robot,
            urdf_text: source.text,
            foot_links,
            notes,
        };
        validate(&desc.urdf)?;
        Ok(desc)
    }

    /// The same description with explicit (left, right) foot link names.
    pub fn with_foot_links(mut self, left: &str, right: &str) -> Self {
        self.foot_links = Some([left.to_owned(), right.to_owned()]);
        self
    }

    /// Total mass of the URDF links, kg.
    pub fn mass(&self) -> f64 {
        self.urdf.links.iter().map(|l| l.inertial.mass.value).sum()
    }
}

/// Whether a URDF joint has a degree of freedom the simulator actuates.
pub fn is_movable(joint: &urdf_rs::Joint) -> bool {
    matches!(
        joint.joint_type,
        urdf_rs::JointType::Revolute
            | urdf_rs::JointType::Continuous
            | urdf_rs::JointType::Prismatic
    )
}

/// What the simulator needs beyond the robot model's validation: at least one movable
/// joint, only joint types it simulates (no floating/planar/spherical joint below the
/// root), and `<mimic>` joints that are movable and name a movable joint.
///
/// # Errors
/// [`LoadError::NoJoints`], [`LoadError::UnsupportedJoint`], [`LoadError::BadMimic`].
pub fn validate(robot: &urdf_rs::Robot) -> Result<(), LoadError> {
    for j in &robot.joints {
        if matches!(
            j.joint_type,
            urdf_rs::JointType::Floating
                | urdf_rs::JointType::Planar
                | urdf_rs::JointType::Spherical
        ) {
            return Err(LoadError::UnsupportedJoint {
                joint: j.name.clone(),
                kind: format!("{:?}", j.joint_type),
            });
        }
    }
    let movable: Vec<&str> = robot
        .joints
        .iter()
        .filter(|j| is_movable(j))
        .map(|j| j.name.as_str())
        .collect();
    if movable.is_empty() {
        return Err(LoadError::NoJoints);
    }
    for j in &robot.joints {
        if let Some(mimic) = &j.mimic {
            if !movable.contains(&mimic.joint.as_str()) || !is_movable(j) {
                return Err(LoadError::BadMimic {
                    joint: j.name.clone(),
                    leader: mimic.joint.clone(),
                });
            }
        }
    }
    Ok(())
}
