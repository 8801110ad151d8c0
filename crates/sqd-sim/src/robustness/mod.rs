//! How robust the closed-loop walk of [`crate::walk`] is (issue 7): pushes on
//! the base, errors of the controller's model, sensor noise and delay, and a
//! push that must make the robot fall.
//!
//! Every experiment is a [`walk`](crate::walk::walk) of the same pattern
//! with the caller's [`WalkSettings`](crate::walk::WalkSettings) (the walk's
//! defaults in `sqd robustness`) and one change:
//!
//! - **push**: an impulse `J = Δv · M` (N·s; `M` the simulated robot's total
//!   mass, so `Δv` is the whole-body velocity change) on the root link, forward
//!   (+x), backward, left (+y) or right, delivered in one physics step at a
//!   [`PushInstant`] of the unpushed walk: in single support the cycle at
//!   which Algorithm 1 reaches the middle node of the pattern's middle
//!   single-support phase; in double support, among the cycles in which
//!   Algorithm 1 is in the pattern's double-support phase that follows it,
//!   the one with both feet most loaded (largest smaller vertical force).
//!   The runs are deterministic, so a pushed run is the unpushed one up to
//!   that cycle;
//! - **model error** ([`ModelError`]): the simulated robot differs from the
//!   robot model the pattern and the controller use (all link masses and
//!   inertias scaled; the whole-body CoM moved horizontally by moving the root
//!   link's CoM; all link inertias scaled);
//! - **sensor error** ([`SensorError`]): Gaussian noise on the ZMP and the CoM
//!   velocity the controller reads ([`InputNoise`](crate::walk::InputNoise))
//!   and a sensor delay ([`crate::sim::SensorNoise::delay_cycles`]).
//!
//! A run **survives** ([`survived`]) when the walk's own fall criterion never
//! fires (base height within 10 cm of the pattern's, trunk tilt below 10°,
//! checked every cycle until the end of the settle time) and Algorithm 1
//! reaches the last node within `max_time`. The walked distance is reported,
//! not required (a push may shorten or lengthen the steps' landing).
//!
//! Largest survived values are found by [`bisect()`] on a grid of the stated
//! resolution, assuming survival is monotone in the magnitude (not checked:
//! a value below the reported one could still fail).

mod bisect;
mod experiment;
mod instant;
mod model_error;
mod options;
mod outcome;
mod push;
mod report;
mod search;
mod trial;

pub use bisect::{bisect, Margin};
pub use experiment::Experiment;
pub use instant::PushInstant;
pub use model_error::{ModelError, ModelErrorKind};
pub use options::{ModelSearch, RobustnessOptions};
pub use outcome::{survived, Outcome};
pub use push::{Direction, Phase, Push, MAX_PUSH_DV};
pub use report::{ModelMargin, PushMargin, RobustnessReport};
pub use search::robustness;
pub use trial::{SensorError, Trial};
