//! Simulator settings: timing, servo gains, contact, sensor noise, disturbances.

use std::collections::BTreeMap;

/// A scripted push on the robot's root link (applied at its centre of mass).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Disturbance {
    /// An impulse `impulse` (N·s, world frame) delivered as a constant force
    /// `impulse / physics_dt` during the first physics step at or after `time` (s).
    Impulse {
        /// Simulation time of the push, s.
        time: f64,
        /// Impulse, N·s, world frame (x, y, z).
        impulse: [f64; 3],
    },
    /// A constant force `force` (N, world frame) during the physics steps that
    /// start in `[start, start + duration)` (s).
    Force {
        /// Start time, s.
        start: f64,
        /// Duration, s.
        duration: f64,
        /// Force, N, world frame (x, y, z).
        force: [f64; 3],
    },
}

/// Checks servo gains `(kp N·m/rad, kd N·m·s/rad)`: both finite and `>= 0`;
/// the error names `name`.
pub fn check_servo_gains(name: &'static str, (kp, kd): (f64, f64)) -> Result<(), super::SimError> {
    if kp.is_finite() && kp >= 0.0 && kd.is_finite() && kd >= 0.0 {
        Ok(())
    } else {
        Err(super::SimError::InvalidInput {
            name,
            reason: format!("gains must be finite and >= 0, got ({kp}, {kd})"),
        })
    }
}

/// Optional seeded sensor noise (zero-mean Gaussian, standard deviations) and delay.
///
/// Noise and delay apply to what [`Simulator::sensors`](crate::sim::Simulator::sensors)
/// returns, never to the physical state.
#[derive(Clone, Debug, PartialEq)]
pub struct SensorNoise {
    /// Joint encoder noise, rad (default 0).
    pub q_std: f64,
    /// Joint velocity noise, rad/s (default 0).
    pub qd_std: f64,
    /// Foot force noise per component, N (default 0): on the force part of
    /// each foot wrench only; the ZMP, CoPs and contact flags are those of
    /// the true forces.
    pub force_std: f64,
    /// Gyro (base angular velocity) noise, rad/s (default 0).
    pub gyro_std: f64,
    /// Sensor delay in control cycles (default 0: the state at the end of this cycle).
    pub delay_cycles: usize,
}

impl Default for SensorNoise {
    fn default() -> Self {
        Self {
            q_std: 0.0,
            qd_std: 0.0,
            force_std: 0.0,
            gyro_std: 0.0,
            delay_cycles: 0,
        }
    }
}

/// Simulator settings. Every field is logged as MCAP metadata.
#[derive(Clone, Debug, PartialEq)]
pub struct SimConfig {
    /// Control cycle T, s (default 0.002): targets are held and sensors read once per cycle.
    pub dt: f64,
    /// Physics step, s (default 0.001). `dt` must be an integer multiple of it.
    pub physics_dt: f64,
    /// Solver substeps per physics step (rapier `num_solver_iterations`, default 1;
    /// the tangential contact forces are exact for 1 substep, and only then does
    /// the simulator skip rapier's inert joint-limit rows, `sim::joint_limits`).
    pub substeps: usize,
    /// Gravity, m/s² along −Z (default 9.81).
    pub gravity: f64,
    /// Default servo stiffness kp, N·m/rad (default 1e4: a stiff position servo as on
    /// HRP-2; the implicit spring is stable from 1e3 to 1e6, see notes/rapier.md).
    pub kp: f64,
    /// Default servo damping kd, N·m·s/rad (default 100).
    pub kd: f64,
    /// Per-joint gain overrides: joint name → (kp, kd).
    pub joint_gains: BTreeMap<String, (f64, f64)>,
    /// Coulomb friction coefficient of every collider and the ground (default 1.0).
    pub friction: f64,
    /// A foot is in contact when its normal force exceeds this, N (default 10).
    pub contact_threshold: f64,
    /// Seed of the sensor noise generator (default 0).
    pub seed: u64,
    /// Sensor noise and delay (default: none).
    pub noise: SensorNoise,
    /// Scripted pushes on the root link.
    pub disturbances: Vec<Disturbance>,
}

impl Default for SimConfig {
    fn default() -> Self {
        Self {
            dt: 0.002,
            physics_dt: 0.001,
            substeps: 1,
            gravity: 9.81,
            kp: 1.0e4,
            kd: 100.0,
            joint_gains: BTreeMap::new(),
            friction: 1.0,
            contact_threshold: 10.0,
            seed: 0,
            noise: SensorNoise::default(),
            disturbances: Vec::new(),
        }
    }
}

/// Largest control cycle `dt` (s): a humanoid control loop runs at 100 Hz or
/// faster; a larger value is a unit mistake.
pub const MAX_CONTROL_DT: f64 = 1.0;

/// Largest number of physics steps per control cycle, `dt / physics_dt`: at
/// the default 1 ms physics a 1 s cycle. Beyond it one `step` would run for
/// minutes with no chance to interrupt it.
pub const MAX_STEPS_PER_CYCLE: usize = 1000;

impl SimConfig {
    /// Number of physics steps per control cycle, `dt / physics_dt`.
    ///
    /// # Errors
    /// [`SimError::InvalidInput`](crate::sim::SimError::InvalidInput) if a time step is
    /// not positive and finite, `dt` exceeds [`MAX_CONTROL_DT`], is not an
    /// integer multiple of `physics_dt` (within 1e-9 relative) or more than
    /// [`MAX_STEPS_PER_CYCLE`] of them, a gain or threshold is negative,
    /// `substeps` is 0, or a disturbance has a negative or non-finite time, a
    /// non-positive or non-finite duration, or a non-finite impulse or force.
    pub fn steps_per_cycle(&self) -> Result<usize, super::SimError> {
        let bad = |name, reason: &str| super::SimError::InvalidInput {
            name,
            reason: reason.to_owned(),
        };
        if !(self.dt.is_finite() && self.dt > 0.0 && self.dt <= MAX_CONTROL_DT) {
            return Err(super::SimError::InvalidInput {
                name: "dt",
                reason: format!("must be in (0, {MAX_CONTROL_DT}] s, got {:e}", self.dt),
            });
        }
        if !(self.physics_dt.is_finite() && self.physics_dt > 0.0) {
            return Err(bad("physics_dt", "must be positive and finite"));
        }
        let ratio = self.dt / self.physics_dt;
        let n = ratio.round();
        if n < 1.0 || (ratio - n).abs() > 1e-9 * ratio {
            return Err(bad("dt", "must be an integer multiple of physics_dt"));
        }
        if n > MAX_STEPS_PER_CYCLE as f64 {
            return Err(super::SimError::InvalidInput {
                name: "physics_dt",
                reason: format!(
                    "{:e} s gives {n} physics steps per control cycle, more than {MAX_STEPS_PER_CYCLE}",
                    self.physics_dt
                ),
            });
        }
        if self.substeps == 0 {
            return Err(bad("substeps", "must be at least 1"));
        }
        let gains = std::iter::once((self.kp, self.kd)).chain(self.joint_gains.values().copied());
        for gains in gains {
            check_servo_gains("kp/kd", gains)?;
        }
        if !(self.friction.is_finite() && self.friction >= 0.0) {
            return Err(bad("friction", "must be finite and >= 0"));
        }
        if !(self.contact_threshold.is_finite() && self.contact_threshold >= 0.0) {
            return Err(bad("contact_threshold", "must be finite and >= 0"));
        }
        if !(self.gravity.is_finite() && self.gravity >= 0.0) {
            return Err(bad("gravity", "must be finite and >= 0"));
        }
        let n_std = &self.noise;
        if [n_std.q_std, n_std.qd_std, n_std.force_std, n_std.gyro_std]
            .iter()
            .any(|s| !(s.is_finite() && *s >= 0.0))
        {
            return Err(bad("noise", "standard deviations must be finite and >= 0"));
        }
        for d in &self.disturbances {
            let finite = |v: &[f64; 3]| v.iter().all(|x| x.is_finite());
            let ok = match d {
                Disturbance::Impulse { time, impulse } => {
                    time.is_finite() && *time >= 0.0 && finite(impulse)
                }
                Disturbance::Force {
                    start,
                    duration,
                    force,
                } => {
                    start.is_finite()
                        && *start >= 0.0
                        && duration.is_finite()
                        && *duration > 0.0
                        && finite(force)
                }
            };
            if !ok {
                return Err(super::SimError::InvalidInput {
                    name: "disturbances",
                    reason: format!(
                        "{d:?}: times must be finite and >= 0, a duration > 0, impulse and force finite"
                    ),
                });
            }
        }
        Ok(n as usize)
    }

    /// Every parameter as text, for the log metadata.
    pub fn to_metadata(&self) -> BTreeMap<String, String> {
        let mut m = BTreeMap::new();
        m.insert("dt".into(), self.dt.to_string());
        m.insert("physics_dt".into(), self.physics_dt.to_string());
        m.insert("substeps".into(), self.substeps.to_string());
        m.insert("gravity".into(), self.gravity.to_string());
        m.insert("kp".into(), self.kp.to_string());
        m.insert("kd".into(), self.kd.to_string());
        for (name, (kp, kd)) in &self.joint_gains {
            m.insert(format!("joint_gains.{name}"), format!("{kp},{kd}"));
        }
        m.insert("friction".into(), self.friction.to_string());
        m.insert(
            "contact_threshold".into(),
            self.contact_threshold.to_string(),
        );
        m.insert("seed".into(), self.seed.to_string());
        m.insert("noise.q_std".into(), self.noise.q_std.to_string());
        m.insert("noise.qd_std".into(), self.noise.qd_std.to_string());
        m.insert("noise.force_std".into(), self.noise.force_std.to_string());
        m.insert("noise.gyro_std".into(), self.noise.gyro_std.to_string());
        m.insert(
            "noise.delay_cycles".into(),
            self.noise.delay_cycles.to_string(),
        );
        for (i, d) in self.disturbances.iter().enumerate() {
            m.insert(format!("disturbance.{i}"), format!("{d:?}"));
        }
        m
    }
}
