//! The push, model-error and sensor experiments of the module docs, run
//! one after the other on one [`Experiment`].

use super::bisect::{bisect, Margin};
use super::experiment::Experiment;
use super::model_error::ModelError;
use super::options::RobustnessOptions;
use super::outcome::{survived, Outcome};
use super::push::{Direction, Phase, Push};
use super::report::{ModelMargin, PushMargin, RobustnessReport};
use super::trial::Trial;
use crate::progress::Progress;
use crate::robot_model::RobotModel;
use crate::sim::RobotDescription;
use crate::spatial_pattern::SpatialPattern;
use crate::walk::{WalkError, WalkSettings};

/// [`bisect`] over the trials `trial(magnitude)` of `ex`, keeping the
/// outcome of the run at the smallest failed magnitude.
fn search_margin(
    ex: &Experiment<'_>,
    (target, upper, resolution): (f64, f64, f64),
    trial: impl Fn(f64) -> Trial,
) -> Result<(Margin, Option<Outcome>), WalkError> {
    let mut failed: Vec<(f64, Outcome)> = Vec::new();
    let margin = bisect(target, upper, resolution, |m| {
        let o = ex.run(&trial(m))?;
        let ok = o.survived;
        if !ok {
            failed.push((m, o));
        }
        Ok::<bool, WalkError>(ok)
    })?;
    let at = margin.smallest_failed;
    let run = failed
        .into_iter()
        .find(|(m, _)| Some(*m) == at)
        .map(|(_, o)| o);
    Ok((margin, run))
}

/// Runs every experiment of the module docs on `pattern` with `settings`,
/// reporting each finished search with `progress(line)`; a callback returning
/// `ControlFlow::Break(())` stops the run there ([`crate::progress::Progress`]).
///
/// # Errors
/// The errors of [`Experiment::new`], [`Experiment::run`] and [`bisect`];
/// [`WalkError::Interrupted`] when the callback asked to stop.
pub fn robustness<R: Progress>(
    model: &RobotModel,
    description: RobotDescription,
    pattern: &SpatialPattern,
    settings: &WalkSettings,
    options: &RobustnessOptions,
    mut report: impl FnMut(&str) -> R,
) -> Result<RobustnessReport, WalkError> {
    let mut progress = |line: &str| {
        if report(line).stop() {
            Err(WalkError::Interrupted)
        } else {
            Ok(())
        }
    };
    let ex = Experiment::new(model, description, pattern, settings)?;
    let mut walks = 1usize;
    progress(&format!(
        "unpushed walk: survived {}, distance {:.3} m",
        survived(ex.nominal()),
        ex.nominal().distance_m
    ))?;
    let mut pushes = Vec::new();
    for direction in Direction::ALL {
        for phase in Phase::ALL {
            let (margin, failed) = search_margin(
                &ex,
                (
                    options.push_target,
                    options.push_upper,
                    options.push_resolution,
                ),
                |dv| Trial {
                    push: Some(Push {
                        direction,
                        phase,
                        dv,
                    }),
                    ..Trial::default()
                },
            )?;
            walks += margin.runs;
            progress(&format!(
                "push {} in {}: largest survived {:.3} m/s ({} runs)",
                direction.name(),
                phase.name(),
                margin.largest_survived,
                margin.runs
            ))?;
            pushes.push(PushMargin {
                direction,
                phase,
                margin,
                failed,
            });
        }
    }
    let mut model_margins = Vec::new();
    for search in &options.model {
        for sign in [1.0, -1.0] {
            let (margin, failed) =
                search_margin(&ex, (search.target, search.upper, search.resolution), |m| {
                    Trial {
                        model_error: Some(ModelError {
                            kind: search.kind,
                            value: sign * m,
                        }),
                        ..Trial::default()
                    }
                })?;
            walks += margin.runs;
            progress(&format!(
                "model error {} {}: largest survived {} ({} runs)",
                search.kind.name(),
                if sign > 0.0 { "+" } else { "-" },
                margin.largest_survived,
                margin.runs
            ))?;
            model_margins.push(ModelMargin {
                kind: search.kind,
                sign,
                margin,
                failed,
            });
        }
    }
    let mut sensors = Vec::new();
    for s in &options.sensors {
        let o = ex.run(&Trial {
            sensors: Some(*s),
            ..Trial::default()
        })?;
        walks += 1;
        progress(&format!("sensor error {s:?}: survived {}", o.survived))?;
        sensors.push((*s, o));
    }
    let fall = ex.run(&Trial {
        push: Some(options.fall_push),
        ..Trial::default()
    })?;
    walks += 1;
    progress(&format!(
        "fall push: fell {}, controller fall flag at {:?} s",
        fall.summary.fell, fall.summary.controller_fall_time_s
    ))?;
    Ok(RobustnessReport {
        options: options.clone(),
        mass: ex.mass(),
        instants: Phase::ALL.map(|p| *ex.instant(p)),
        phases: ex.phases().to_vec(),
        nominal: ex.nominal().clone(),
        pushes,
        model: model_margins,
        sensors,
        fall,
        walks,
    })
}
