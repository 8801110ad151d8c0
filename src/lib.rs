//! # sqd — biped gait control based on Spatially Quantized Dynamics
//!
//! Umbrella crate: re-exports the real-time core ([`core`], `no_std`, no allocation)
//! and the simulator ([`sim`], rapier multibody humanoid, MCAP logs).
//!
//! The specification is Kajita et al., "Biped Gait Control based on Spatially
//! Quantized Dynamics" (AIST); equation numbers in the docs refer to that paper.
#![forbid(unsafe_code)]
#![deny(missing_docs)]

pub use sqd_core as core;
pub use sqd_sim as sim;
