//! Typed errors of robot loading and simulation.

use std::path::PathBuf;

/// Why a URDF could not be turned into a simulated multibody.
///
/// Every problem found while loading is either one of these errors or an
/// explicit entry of the [`LoadReport`](crate::sim::LoadReport); nothing is
/// dropped in silence.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum LoadError {
    /// The URDF is unusable (unreadable, malformed, a missing mesh or package, an
    /// invalid tree or inertia): the robot model's loader error.
    #[error(transparent)]
    Urdf(#[from] crate::urdf::UrdfError),
    /// A mesh has a format the loader cannot read (supported: `.stl`, `.dae`, `.obj`).
    #[error("mesh '{path}' of link '{link}' has an unsupported format")]
    UnsupportedMesh {
        /// The link owning the collision element.
        link: String,
        /// The resolved mesh path.
        path: PathBuf,
    },
    /// A mesh file exists but yielded no collision shape.
    #[error("mesh '{path}' of link '{link}' could not be loaded (no shape produced)")]
    MeshLoad {
        /// The link owning the collision element.
        link: String,
        /// The resolved mesh path.
        path: PathBuf,
    },
    /// A joint type the simulator does not support (floating, planar, spherical below the root).
    #[error("joint '{joint}' has unsupported type {kind}")]
    UnsupportedJoint {
        /// The joint.
        joint: String,
        /// Its URDF type.
        kind: String,
    },
    /// A `<mimic>` element names a joint that does not exist or is itself not movable.
    #[error("joint '{joint}' mimics unknown or non-movable joint '{leader}'")]
    BadMimic {
        /// The mimicking joint.
        joint: String,
        /// The joint it names.
        leader: String,
    },
    /// A foot link named in the configuration does not exist or has no collider.
    #[error("foot link '{0}' does not exist or has no collision shape")]
    BadFootLink(String),
    /// The robot has no movable joint.
    #[error("the robot has no movable joint")]
    NoJoints,
    /// rapier did not build the expected single multibody (an internal inconsistency).
    #[error("multibody construction failed: {0}")]
    Multibody(String),
}

/// Why a simulator could not be created or stepped.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SimError {
    /// Loading the robot failed.
    #[error(transparent)]
    Load(#[from] LoadError),
    /// An argument or configuration value is out of range (with a reason).
    #[error("invalid {name}: {reason}")]
    InvalidInput {
        /// The argument or configuration field.
        name: &'static str,
        /// What is wrong with it.
        reason: String,
    },
    /// A slice has the wrong length.
    #[error("{name} has length {got}, expected {expected}")]
    LengthMismatch {
        /// The argument.
        name: &'static str,
        /// The expected length.
        expected: usize,
        /// The given length.
        got: usize,
    },
    /// The physical state became non-finite (the simulation diverged).
    #[error("simulation diverged at t = {t} s (non-finite state)")]
    Diverged {
        /// Simulation time, s.
        t: f64,
    },
    /// Writing the log failed.
    #[error(transparent)]
    Log(#[from] crate::log::LogError),
}
