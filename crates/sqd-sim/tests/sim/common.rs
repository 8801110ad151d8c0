//! Shared helpers.

use std::path::PathBuf;

use sqd_sim::sim::{RobotDescription, SimConfig, Simulator};

pub const G: f64 = 9.81;

pub use crate::shared::shared_models;

pub fn builtin(cfg: SimConfig) -> Simulator {
    Simulator::new(RobotDescription::builtin().expect("built-in URDF"), cfg)
        .expect("the built-in robot loads")
}

pub fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sqd-sim-tests-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}
