//! # sqd-sim
//!
//! The std side of sqd: allocating convenience APIs over the in-place core, and
//! (as it lands) the rapier multibody humanoid simulator, sensors and MCAP logs.
#![forbid(unsafe_code)]
#![deny(missing_docs)]

pub mod offline;

pub use sqd_core;
