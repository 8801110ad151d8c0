//! # sqd-core
//!
//! The mathematics of Kajita et al., "Biped Gait Control based on Spatially
//! Quantized Dynamics" (SQD), as a `#![no_std]` crate that never allocates:
//! every function writes into buffers the caller owns.
//!
//! Equation numbers (eq 6, eq 8, ...) refer to that paper; the conventions that
//! settle what the paper leaves open are those of the project's `DESIGN.md` §3
//! and are repeated in the docs of the items that follow them.
//!
//! Units are SI throughout: metres, seconds, radians, kilograms, newtons.
#![no_std]
#![forbid(unsafe_code)]
#![deny(missing_docs)]

pub mod cart_table;
pub mod com_bias;
pub mod commands;
pub mod controller;
pub mod dare;
pub mod ddp;
pub mod error;
pub mod foot_force_control;
pub mod kinematics;
pub mod local_optimization;
pub mod mass_model;
pub mod preview;
pub mod preview_gains;
pub mod previewed_zmp;
pub mod sensor_reading;
pub mod sole_anchor;
pub mod sqd;
pub mod stabilizer;
pub mod support_region;
pub mod terminal_ramp;
pub mod tracker;
pub mod walking_pattern;

pub use error::{Bounds, Error};
/// The nalgebra version sqd-core's types use (isometries, vectors).
pub use nalgebra;
