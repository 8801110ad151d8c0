//! # sqd-sim
//!
//! The std side of sqd: the rapier multibody humanoid simulator ([`sim`]) that
//! plays the robot of Kajita et al.'s experiments (joint targets in every 2 ms
//! control cycle, foot force/torque, ZMP, CoM, IMU and encoders out), and the
//! MCAP logs it writes and reads back ([`log`]), which open in Foxglove.
#![forbid(unsafe_code)]
#![deny(missing_docs)]

pub mod log;
pub mod offline;
pub mod progress;
mod rigid_parts;
pub mod robot_model;
pub mod robustness;
pub mod sim;
pub mod spatial_pattern;
pub mod urdf;
pub mod walk;

pub use sqd_core;
/// urdf-rs 0.9.1, the version rapier3d-urdf 0.36.1 uses: the parsed robot of
/// [`urdf::UrdfSource`] type-checks against rapier3d-urdf.
pub use urdf_rs;
