//! One robustness run's perturbations: a push, a model error, a sensor error.

use super::model_error::ModelError;
use super::push::Push;

/// Errors of the sensors the controller reads.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorError {
    /// ZMP noise, standard deviation (m), x and y.
    pub zmp_std: f64,
    /// CoM velocity noise, standard deviation (m/s), x and y.
    pub speed_std: f64,
    /// Sensor delay (s), rounded to whole control cycles.
    pub delay: f64,
    /// Noise seed.
    pub seed: u64,
}

/// One robustness run: the walk with at most one push, model error and sensor error.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Trial {
    /// A push.
    pub push: Option<Push>,
    /// A model error.
    pub model_error: Option<ModelError>,
    /// A sensor error.
    pub sensors: Option<SensorError>,
}
