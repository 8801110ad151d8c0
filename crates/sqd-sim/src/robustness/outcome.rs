//! What a trial did, and the survival rule of the module docs.

use serde_json::{json, Value};

use crate::walk::WalkSummary;

/// The survival rule of the module docs: no fall and Algorithm 1 finished.
pub fn survived(summary: &WalkSummary) -> bool {
    !summary.fell && summary.finished
}

/// What a [`Trial`](super::Trial) did.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// [`survived`].
    pub survived: bool,
    /// Time of the push (s), if any.
    pub push_time_s: Option<f64>,
    /// Impulse of the push (N·s, world `[x, y, z]`), if any.
    pub impulse: Option<[f64; 3]>,
    /// Algorithm 1's node when the robot fell, if it fell.
    pub fall_node: Option<usize>,
    /// The walk's metrics.
    pub summary: WalkSummary,
}

impl Outcome {
    /// The outcome as JSON: survived, fell, fall_time_s,
    /// controller_fall_time_s, nonfinite_target_cycles, finished,
    /// distance_m, walk_time_s, push_time_s, impulse_ns.
    pub fn to_json(&self) -> Value {
        let (o, s) = (self, &self.summary);
        json!({
        "survived": o.survived,
        "fell": s.fell,
        "fall_time_s": s.fall_time_s,
        "controller_fall_time_s": s.controller_fall_time_s,
        "nonfinite_target_cycles": s.nonfinite_target_cycles,
        "finished": s.finished,
        "distance_m": s.distance_m,
        "walk_time_s": s.walk_time_s,
        "push_time_s": o.push_time_s,
        "fall_node": o.fall_node,
        "impulse_ns": o.impulse,
        })
    }
}
