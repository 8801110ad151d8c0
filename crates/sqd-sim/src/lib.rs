//! # sqd-sim
//!
//! The std side of sqd: allocating convenience APIs over the in-place core, and
//! (as it lands) the rapier multibody humanoid simulator, sensors and MCAP logs.
#![forbid(unsafe_code)]
#![deny(missing_docs)]

pub use sqd_core;
/// urdf-rs 0.9.1, the version rapier3d-urdf 0.36.1 uses: the parsed robot of
/// [`urdf::UrdfSource`] type-checks against rapier3d-urdf.
pub use urdf_rs;

pub mod robot_model;
pub mod spatial_pattern;
pub mod urdf;
