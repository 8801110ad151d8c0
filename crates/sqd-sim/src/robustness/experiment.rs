//! One pattern on one robot: the unpushed walk, its push instants, and the
//! trials run against it.

use super::instant::{PushInstant, PushPhases};
use super::outcome::{survived, Outcome};
use super::push::{Phase, MAX_PUSH_DV};
use super::trial::Trial;
use crate::robot_model::RobotModel;
use crate::sim::{Disturbance, RobotDescription};
use crate::spatial_pattern::SpatialPattern;
use crate::walk::{check_within, walk, InputNoise, WalkError, WalkSettings, WalkSummary};

/// The walk of one pattern on one robot, with its unpushed run and push instants.
#[derive(Debug)]
pub struct Experiment<'a> {
    model: &'a RobotModel,
    description: RobotDescription,
    pattern: &'a SpatialPattern,
    settings: WalkSettings,
    mass: f64,
    instants: [PushInstant; 2],
    phases: Vec<(Phase, usize, usize)>,
    nominal: WalkSummary,
}

impl<'a> Experiment<'a> {
    /// Runs the unpushed walk and finds the push instants (module docs).
    /// `settings.log` is ignored (no run writes a log).
    ///
    /// # Errors
    /// The errors of [`walk`]; [`WalkError::Mismatch`] if the pattern has no
    /// single-support phase followed by a double-support phase, or the
    /// unpushed walk never reaches it; [`WalkError::NominalFailed`] if the
    /// unpushed walk does not survive.
    pub fn new(
        model: &'a RobotModel,
        description: RobotDescription,
        pattern: &'a SpatialPattern,
        settings: &WalkSettings,
    ) -> Result<Self, WalkError> {
        let settings = WalkSettings {
            log: None,
            ..settings.clone()
        };
        let push_phases = PushPhases::new(model, pattern)?;
        let run = walk(model, description.clone(), pattern, &settings, |_| {})?;
        if !super::outcome::survived(&run.summary) {
            return Err(WalkError::NominalFailed {
                fell: run.summary.fell,
                finished: run.summary.finished,
            });
        }
        let instants = push_phases.instants(&run.record, settings.sim.dt)?;
        Ok(Self {
            model,
            mass: description.mass(),
            description,
            pattern,
            settings,
            instants,
            phases: push_phases.phases,
            nominal: run.summary,
        })
    }

    /// The push instant of `phase`.
    pub fn instant(&self, phase: Phase) -> &PushInstant {
        match phase {
            Phase::SingleSupport => &self.instants[0],
            Phase::DoubleSupport => &self.instants[1],
        }
    }

    /// The pattern's support phases `(phase, first node, last node)`, in order.
    pub fn phases(&self) -> &[(Phase, usize, usize)] {
        &self.phases
    }

    /// The unpushed walk's metrics.
    pub fn nominal(&self) -> &WalkSummary {
        &self.nominal
    }

    /// Total mass of the simulated robot without model error (kg).
    pub fn mass(&self) -> f64 {
        self.mass
    }

    /// The walk settings every trial starts from.
    pub fn settings(&self) -> &WalkSettings {
        &self.settings
    }

    /// Runs `trial`.
    ///
    /// # Errors
    /// The errors of [`walk`] and [`ModelError::apply`](super::ModelError::apply); `OutOfRange` for a
    /// push `dv` outside `[0, MAX_PUSH_DV]` or not finite, a negative or non-finite noise or delay.
    pub fn run(&self, trial: &Trial) -> Result<Outcome, WalkError> {
        let mut settings = self.settings.clone();
        let mut push_time = None;
        let mut impulse = None;
        if let Some(p) = trial.push {
            check_within("dv", p.dv, MAX_PUSH_DV)?;
            let t = self.instant(p.phase).time_s;
            let u = p.direction.unit();
            let j = [u[0] * p.dv * self.mass, u[1] * p.dv * self.mass, 0.0];
            settings.sim.disturbances.push(Disturbance::Impulse {
                time: t,
                impulse: j,
            });
            push_time = Some(t);
            impulse = Some(j);
        }
        if let Some(s) = trial.sensors {
            check_within("zmp_std", s.zmp_std, f64::INFINITY)?;
            check_within("speed_std", s.speed_std, f64::INFINITY)?;
            check_within("delay", s.delay, f64::INFINITY)?;
            settings.input_noise = InputNoise {
                zmp_std: s.zmp_std,
                speed_std: s.speed_std,
                seed: s.seed,
                ..InputNoise::default()
            };
            settings.sim.noise.delay_cycles = (s.delay / settings.sim.dt).round() as usize;
        }
        let description = match trial.model_error {
            Some(e) => e.apply(&self.description, self.model.root_link())?,
            None => self.description.clone(),
        };
        let run = walk(self.model, description, self.pattern, &settings, |_| {})?;
        let rec = &run.record;
        let fall_node = run
            .summary
            .fall_time_s
            .and_then(|tf| rec.t.iter().position(|&t| t >= tf))
            .map(|i| rec.k[i]);
        Ok(Outcome {
            survived: survived(&run.summary),
            push_time_s: push_time,
            impulse,
            fall_node,
            summary: run.summary,
        })
    }
}
