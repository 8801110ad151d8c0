//! The walk's controller-input noise hook (`WalkSettings::input_noise`):
//! off by default and with zero deviations (bit-identical runs), seeded
//! (same seed, same run), and it reaches the controller (another seed,
//! another run), for the ZMP, the speed and the trunk tilt; bad deviations
//! are refused by name. Short runs (0.5 s of walk each).

use sqd_sim::robot_model::RobotModel;
use sqd_sim::sim::RobotDescription;
use sqd_sim::spatial_pattern::{plan_walk, WalkOptions};
use sqd_sim::walk::{walk, InputNoise, WalkError, WalkRecord, WalkSettings};

fn record(noise: InputNoise) -> WalkRecord {
    record_for(noise, 0.5)
}

/// The record of a walk of `max_time` seconds with `noise`.
fn record_for(noise: InputNoise, max_time: f64) -> WalkRecord {
    let model = RobotModel::builtin().unwrap();
    let pattern = plan_walk(&model, &WalkOptions::default()).unwrap();
    let settings = WalkSettings {
        max_time,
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
            ..InputNoise::default()
        })
    };
    let a = noisy(1);
    assert_eq!(a.speed, noisy(1).speed, "same seed, different run");
    // The noisy speed feedback of eq 11 moves Algorithm 1's node speed.
    assert_ne!(a.speed, quiet.speed);
    assert_ne!(a.speed, noisy(2).speed);
}

/// Noise on the IMU's trunk pitch and roll reaches the controller (it moves
/// the swing soles through the roll levelling, so the walk runs into the
/// first single support, which starts at about 1.6 s), seeded like the rest.
#[test]
fn trunk_tilt_noise_reaches_the_controller() {
    let quiet = record_for(InputNoise::default(), 2.0);
    let tilted = |seed| {
        record_for(
            InputNoise {
                tilt_std: 0.005,
                seed,
                ..InputNoise::default()
            },
            2.0,
        )
    };
    let a = tilted(1);
    assert!(a == tilted(1), "same seed, different run");
    assert!(a != quiet, "the tilt noise did not reach the controller");
}

/// A negative or non-finite deviation is refused before the walk, naming
/// the field.
#[test]
fn bad_noise_deviations_are_refused_by_name() {
    let model = RobotModel::builtin().unwrap();
    let pattern = plan_walk(&model, &WalkOptions::default()).unwrap();
    let cases = [
        (
            InputNoise {
                zmp_std: -0.001,
                ..InputNoise::default()
            },
            "input_noise.zmp_std",
        ),
        (
            InputNoise {
                speed_std: f64::NAN,
                ..InputNoise::default()
            },
            "input_noise.speed_std",
        ),
        (
            InputNoise {
                tilt_std: f64::INFINITY,
                ..InputNoise::default()
            },
            "input_noise.tilt_std",
        ),
    ];
    for (noise, name) in cases {
        let settings = WalkSettings {
            max_time: 0.1,
            input_noise: noise,
            ..WalkSettings::default()
        };
        let desc = RobotDescription::from_model(&model);
        let err = walk(&model, desc, &pattern, &settings, |_| {}).unwrap_err();
        assert!(
            matches!(err, WalkError::Core(sqd_core::Error::OutOfRange { name: n, .. }) if n == name),
            "{name}: {err}"
        );
    }
}
