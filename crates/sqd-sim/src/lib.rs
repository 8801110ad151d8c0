//! # sqd-sim
//!
//! The std side of sqd: the rapier multibody humanoid simulator ([`sim`]) that
//! plays the robot of Kajita et al.'s experiments (joint targets in every 2 ms
//! control cycle, foot force/torque, ZMP, CoM, IMU and encoders out), and the
//! MCAP logs it writes and reads back ([`log`]), which open in Foxglove.
#![forbid(unsafe_code)]
#![deny(missing_docs)]

pub mod log;
pub mod sim;

pub use sqd_core;
