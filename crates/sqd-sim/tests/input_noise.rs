//! The walk's controller-input noise hook (`WalkSettings::input_noise`):
//! off by default and with zero deviations (bit-identical runs), seeded
//! (same seed, same run), and it reaches the controller (another seed,
//! another run). Short runs (0.5 s of walk each).

use sqd_sim::robot_model::RobotModel;
use sqd_sim::sim::RobotDescription;
use sqd_sim::spatial_pattern::{plan_walk, WalkOptions};
use sqd_sim::walk::{walk, InputNoise, WalkRecord, WalkSettings};

fn record(noise: InputNoise) -> WalkRecord {
    let model = RobotModel::builtin().unwrap();
    let pattern = plan_walk(&model, &WalkOptions::default()).unwrap();
    let settings = WalkSettings {
        max_time: 0.5,
        input_noise: noise,
        ..WalkSettings::default()
    };
    let desc = RobotDescription::from_model(&model);
    let mut r = walk(&model, desc, &pattern, &settings, |_| {})
        .unwrap()
        .record;
    // Wall-clock times differ between runs.
    r.cycle_time.clear();
    r
}

#[test]
fn input_noise_is_off_by_default_seeded_and_reaches_the_controller() {
    let quiet = record(InputNoise::default());
    // Zero deviations draw nothing, whatever the seed.
    let zero = record(InputNoise {
        seed: 7,
        ..InputNoise::default()
    });
    assert_eq!(quiet, zero);
    let noisy = |seed| {
        record(InputNoise {
            zmp_std: 0.005,
            speed_std: 0.01,
            seed,
        })
    };
    let a = noisy(1);
    assert_eq!(a.speed, noisy(1).speed, "same seed, different run");
    // The noisy speed feedback of eq 11 moves Algorithm 1's node speed.
    assert_ne!(a.speed, quiet.speed);
    assert_ne!(a.speed, noisy(2).speed);
}
