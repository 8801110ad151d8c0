//! Integration tests of the simulator and its logs (run in release mode: `cargo test --release`).

#[path = "common/mod.rs"]
mod shared;

mod sim {
    pub mod common;
    mod errors;
    mod kinematics;
    mod logs;
    mod models;
    mod squat;
    mod standing;
}
