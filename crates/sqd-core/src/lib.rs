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

pub mod commands;
pub mod ddp;
pub mod error;
pub mod local_optimization;
pub mod sqd;
pub mod stabilizer;
pub mod tracker;

pub use error::Error;
