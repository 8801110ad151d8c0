//! What [`super::robustness`] searches and runs, with the issue's defaults.

use super::model_error::ModelErrorKind;
use super::push::{Direction, Phase, Push};
use super::trial::SensorError;

/// The search of one model error (both signs are searched).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelSearch {
    /// What differs.
    pub kind: ModelErrorKind,
    /// The issue's magnitude.
    pub target: f64,
    /// Upper bracket of the magnitude.
    pub upper: f64,
    /// Grid step of the magnitude.
    pub resolution: f64,
}

/// Settings of [`robustness`](super::robustness).
#[derive(Debug, Clone, PartialEq)]
pub struct RobustnessOptions {
    /// Target push Δv (m/s). Default 0.15 (the issue's).
    pub push_target: f64,
    /// Upper bracket of the push search (m/s). Default 0.6.
    pub push_upper: f64,
    /// Grid step of the push search (m/s). Default 0.01.
    pub push_resolution: f64,
    /// Model-error searches. Default: mass ±10 % (bracket 90 %, step 1 %),
    /// CoM x and y ±2 cm (bracket 10 cm, step 2 mm), inertia ±20 % (bracket
    /// 90 %, step 2 %).
    pub model: Vec<ModelSearch>,
    /// Sensor errors to run. Default: the issue's (ZMP 5 mm, speed 0.01 m/s,
    /// delay 4 ms) with seeds 0, 1, 2; the noise alone and the delay alone
    /// (seed 0).
    pub sensors: Vec<SensorError>,
    /// The push that must make the robot fall. Default 1.0 m/s to the left
    /// in single support.
    pub fall_push: Push,
}

impl Default for RobustnessOptions {
    fn default() -> Self {
        let issue = SensorError {
            zmp_std: 0.005,
            speed_std: 0.01,
            delay: 0.004,
            seed: 0,
        };
        Self {
            push_target: 0.15,
            push_upper: 0.6,
            push_resolution: 0.01,
            model: vec![
                ModelSearch {
                    kind: ModelErrorKind::Mass,
                    target: 0.10,
                    upper: 0.9,
                    resolution: 0.01,
                },
                ModelSearch {
                    kind: ModelErrorKind::ComX,
                    target: 0.02,
                    upper: 0.10,
                    resolution: 0.002,
                },
                ModelSearch {
                    kind: ModelErrorKind::ComY,
                    target: 0.02,
                    upper: 0.10,
                    resolution: 0.002,
                },
                ModelSearch {
                    kind: ModelErrorKind::Inertia,
                    target: 0.20,
                    upper: 0.9,
                    resolution: 0.02,
                },
            ],
            sensors: vec![
                issue,
                SensorError { seed: 1, ..issue },
                SensorError { seed: 2, ..issue },
                SensorError {
                    delay: 0.0,
                    ..issue
                },
                SensorError {
                    zmp_std: 0.0,
                    speed_std: 0.0,
                    ..issue
                },
            ],
            fall_push: Push {
                direction: Direction::Left,
                phase: Phase::SingleSupport,
                dv: 1.0,
            },
        }
    }
}
