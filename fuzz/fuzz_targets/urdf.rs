//! Fuzz target: arbitrary text through both URDF loaders of the project, the
//! validated robot model (`RobotModel::from_text` → model or `UrdfError`) and
//! the simulator's description parser (`RobotDescription::from_urdf_str` →
//! description or `LoadError`). Any panic, abort, hang or out-of-memory is a bug.
#![no_main]

use libfuzzer_sys::fuzz_target;
use sqd_sim::robot_model::{LoadOptions, RobotModel};
use sqd_sim::sim::RobotDescription;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(model) = RobotModel::from_text(text, &LoadOptions::default()) {
        // A model that validated has a positive, finite mass and two legs.
        assert!(model.total_mass().is_finite() && model.total_mass() > 0.0);
    }
    let _ = RobotDescription::from_urdf_str(text, &[]);
});
