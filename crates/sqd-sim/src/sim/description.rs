//! The robot handed to the simulator: a parsed URDF plus where its meshes live.
//!
//! Integration point with the robot-model work (`crate::robot*`, one loader, not
//! two): that model parses and validates the URDF with urdf-rs 0.9.1; it converts
//! into a [`RobotDescription`] (the parsed `urdf_rs::Robot`, its text, the
//! package roots, the foot links) and the simulator never parses twice. Until it
//! lands, [`RobotDescription::from_urdf_file`] / [`RobotDescription::from_urdf_str`]
//! parse here, and [`validate`] checks what the simulator needs (tree structure,
//! inertias, mimic targets, joint types).

use std::collections::{HashMap, HashSet};
use std::path::{Path, PathBuf};

use rapier3d_urdf::urdf_rs;

use super::error::LoadError;

/// A robot ready to be simulated: the parsed URDF, its text, and mesh roots.
#[derive(Clone, Debug)]
pub struct RobotDescription {
    /// The parsed URDF (urdf-rs 0.9, re-exported by rapier3d-urdf).
    pub urdf: urdf_rs::Robot,
    /// The URDF text, logged as `/robot_description`.
    pub urdf_text: String,
    /// Folder of the URDF file: relative mesh paths are resolved against it.
    pub base_dir: Option<PathBuf>,
    /// Roots searched for `package://NAME/...` URIs (each root holds a folder NAME).
    pub package_dirs: Vec<PathBuf>,
    /// Names of the left and right foot links (the links whose contacts with the
    /// ground are the foot wrenches; their descendants count too). `None`:
    /// detected as the lowest colliding link on each side (y > 0 left), reported.
    pub foot_links: Option<[String; 2]>,
}

impl RobotDescription {
    /// Reads and parses a URDF file.
    ///
    /// # Errors
    /// [`LoadError::Io`] if the file cannot be read, [`LoadError::Parse`] if it is
    /// not valid URDF, and the errors of [`validate`].
    pub fn from_urdf_file(path: &Path, package_dirs: &[PathBuf]) -> Result<Self, LoadError> {
        let text = std::fs::read_to_string(path).map_err(|source| LoadError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_urdf_str(&text, path.parent(), package_dirs)
    }

    /// Parses URDF text; relative mesh paths resolve against `base_dir`.
    ///
    /// # Errors
    /// [`LoadError::Parse`] if it is not valid URDF, and the errors of [`validate`].
    pub fn from_urdf_str(
        text: &str,
        base_dir: Option<&Path>,
        package_dirs: &[PathBuf],
    ) -> Result<Self, LoadError> {
        let urdf = urdf_rs::read_from_string(text).map_err(|e| LoadError::Parse(e.to_string()))?;
        validate(&urdf)?;
        Ok(Self {
            urdf,
            urdf_text: text.to_owned(),
            base_dir: base_dir.map(Path::to_path_buf),
            package_dirs: package_dirs.to_vec(),
            foot_links: None,
        })
    }

    /// The built-in humanoid (`robots/sqd_humanoid.urdf`, shipped in the crate; see
    /// its README): 62.4 kg, 12 leg joints, feet `L_SOLE` / `R_SOLE` (sole centres).
    pub fn builtin() -> Self {
        let text = include_str!("../../robots/sqd_humanoid.urdf");
        // The shipped file is checked by the crate's tests; parsing it cannot fail.
        let urdf = urdf_rs::read_from_string(text)
            .unwrap_or_else(|e| unreachable!("the built-in URDF parses: {e}"));
        Self {
            urdf,
            urdf_text: text.to_owned(),
            base_dir: None,
            package_dirs: Vec::new(),
            foot_links: Some(["L_SOLE".to_owned(), "R_SOLE".to_owned()]),
        }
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

/// Checks what the simulator relies on: one kinematic tree, usable inertias,
/// supported joint types, mimic joints naming movable joints, at least one joint.
///
/// # Errors
/// [`LoadError::NotATree`], [`LoadError::InvalidInertia`],
/// [`LoadError::UnsupportedJoint`], [`LoadError::BadMimic`], [`LoadError::NoJoints`],
/// [`LoadError::NoMass`].
pub fn validate(robot: &urdf_rs::Robot) -> Result<(), LoadError> {
    let names: HashSet<&str> = robot.links.iter().map(|l| l.name.as_str()).collect();
    if names.len() != robot.links.len() {
        return Err(LoadError::NotATree("duplicate link names".into()));
    }
    let mut parent_of: HashMap<&str, &str> = HashMap::new();
    for j in &robot.joints {
        for end in [&j.parent.link, &j.child.link] {
            if !names.contains(end.as_str()) {
                return Err(LoadError::NotATree(format!(
                    "joint '{}' names unknown link '{end}'",
                    j.name
                )));
            }
        }
        if parent_of.insert(&j.child.link, &j.parent.link).is_some() {
            return Err(LoadError::NotATree(format!(
                "link '{}' has two parent joints",
                j.child.link
            )));
        }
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
    let roots: Vec<&str> = robot
        .links
        .iter()
        .map(|l| l.name.as_str())
        .filter(|n| !parent_of.contains_key(n))
        .collect();
    if roots.len() != 1 {
        return Err(LoadError::NotATree(format!(
            "expected exactly one root link, found {roots:?}"
        )));
    }
    // Every link must reach the root in at most links.len() hops (no cycle).
    for link in &robot.links {
        let mut cur = link.name.as_str();
        let mut hops = 0;
        while let Some(p) = parent_of.get(cur) {
            cur = p;
            hops += 1;
            if hops > robot.links.len() {
                return Err(LoadError::NotATree(format!(
                    "cycle through link '{}'",
                    link.name
                )));
            }
        }
    }
    for link in &robot.links {
        let m = link.inertial.mass.value;
        let i = &link.inertial.inertia;
        let vals = [m, i.ixx, i.ixy, i.ixz, i.iyy, i.iyz, i.izz];
        if vals.iter().any(|v| !v.is_finite()) || m < 0.0 {
            return Err(LoadError::InvalidInertia {
                link: link.name.clone(),
                reason: format!("mass {m} kg or inertia not finite / negative"),
            });
        }
        if m > 0.0 {
            // Positive definite by Sylvester's criterion on the leading minors.
            let d1 = i.ixx;
            let d2 = i.ixx * i.iyy - i.ixy * i.ixy;
            let d3 = i.ixx * (i.iyy * i.izz - i.iyz * i.iyz)
                - i.ixy * (i.ixy * i.izz - i.iyz * i.ixz)
                + i.ixz * (i.ixy * i.iyz - i.iyy * i.ixz);
            if d1 <= 0.0 || d2 <= 0.0 || d3 <= 0.0 {
                return Err(LoadError::InvalidInertia {
                    link: link.name.clone(),
                    reason: "inertia tensor is not positive definite".into(),
                });
            }
        }
    }
    let movable: HashSet<&str> = robot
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
            if !movable.contains(mimic.joint.as_str()) || !is_movable(j) {
                return Err(LoadError::BadMimic {
                    joint: j.name.clone(),
                    leader: mimic.joint.clone(),
                });
            }
        }
    }
    if robot
        .links
        .iter()
        .map(|l| l.inertial.mass.value)
        .sum::<f64>()
        <= 0.0
    {
        return Err(LoadError::NoMass);
    }
    Ok(())
}
