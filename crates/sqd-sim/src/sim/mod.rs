//! The simulator: a rapier multibody humanoid loaded from URDF, stiff PD joint
//! servos, contact-force ZMP and CoM sensing, scripted disturbances.
//!
//! See [`Simulator`] for the runner and notes/rapier.md for the measured rapier
//! 0.36 facts this follows.

mod config;
mod contact;
mod description;
mod error;
mod joint_limits;
mod loader;
mod lumping;
mod noise;
mod sensors;
mod simulator;

pub use config::{
    check_servo_gains, Disturbance, SensorNoise, SimConfig, MAX_CONTROL_DT, MAX_STEPS_PER_CYCLE,
};
pub use contact::{convex_hull, zmp, FootContact};
pub use description::{is_movable, validate, RobotDescription};
pub use error::{LoadError, SimError};
pub use loader::LoadReport;
pub(crate) use noise::Gaussian;
pub use rapier3d_urdf::urdf_rs;
pub use sensors::Sensors;
pub use simulator::Simulator;
