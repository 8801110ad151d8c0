//! Shared helpers.

use std::path::PathBuf;

use sqd_sim::sim::{RobotDescription, SimConfig, Simulator};

pub const G: f64 = 9.81;

/// `../shared/models` relative to the repository root, or `$SQD_SHARED_MODELS`.
pub fn shared_models() -> Option<PathBuf> {
    if let Ok(p) = std::env::var("SQD_SHARED_MODELS") {
        let p = PathBuf::from(p);
        if p.is_dir() {
            return Some(p);
        }
    }
    let repo = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let p = repo.join("../shared/models");
    p.is_dir().then_some(p)
}

pub fn builtin(cfg: SimConfig) -> Simulator {
    Simulator::new(RobotDescription::builtin().expect("built-in URDF"), cfg)
        .expect("the built-in robot loads")
}

pub fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sqd-sim-tests-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}
