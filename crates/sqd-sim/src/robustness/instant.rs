//! When the pushes are applied: the pattern's support phases and the
//! cycles of the unpushed walk chosen in them (module docs).

use sqd_core::walking_pattern::Contact;

use super::push::Phase;
use crate::robot_model::RobotModel;
use crate::spatial_pattern::SpatialPattern;
use crate::walk::{pattern_nodes, WalkError, WalkRecord};

/// When a push of a phase is applied (measured on the unpushed walk).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PushInstant {
    /// The phase.
    pub phase: Phase,
    /// Algorithm 1's node at the push.
    pub node: usize,
    /// First node of the pattern's phase.
    pub first_node: usize,
    /// Last node of the pattern's phase.
    pub last_node: usize,
    /// Index (1-based) of the phase among the pattern's phases of its kind.
    pub occurrence: usize,
    /// Number of phases of its kind in the pattern.
    pub of: usize,
    /// Simulation time of the push (s): the start of a control cycle of the
    /// unpushed walk: in single support the first in which Algorithm 1 is at
    /// or past the phase's middle node, in double support the one of the
    /// phase with the largest smaller foot force.
    pub time_s: f64,
    /// Measured vertical foot forces left, right at that cycle of the
    /// unpushed walk (N).
    pub foot_force: [f64; 2],
}

/// The pattern's support phases and the two of them the pushes go in: the
/// middle single-support phase and the double-support phase after it.
pub(super) struct PushPhases {
    /// The pattern's support phases `(phase, first node, last node)`, in order.
    pub(super) phases: Vec<(Phase, usize, usize)>,
    /// Indices in `phases` of the single-support phases.
    single: Vec<usize>,
    /// Indices in `phases` of the double-support phases.
    double: Vec<usize>,
    /// Index in `phases` of the single-support phase pushed.
    ss: usize,
    /// Index in `phases` of the double-support phase pushed.
    ds: usize,
}

impl PushPhases {
    /// The support phases of `pattern` walked by `model`.
    ///
    /// # Errors
    /// The errors of [`pattern_nodes`]; [`WalkError::Mismatch`] if the
    /// pattern has no single-support phase followed by a double-support phase.
    pub(super) fn new(model: &RobotModel, pattern: &SpatialPattern) -> Result<Self, WalkError> {
        let ph = phases(model, pattern)?;
        let single: Vec<usize> = (0..ph.len())
            .filter(|&i| ph[i].0 == Phase::SingleSupport)
            .collect();
        let double: Vec<usize> = (0..ph.len())
            .filter(|&i| ph[i].0 == Phase::DoubleSupport)
            .collect();
        let missing = || {
            WalkError::Mismatch(
                "the pattern has no single support followed by a double support".into(),
            )
        };
        let ss = *single.get(single.len() / 2).ok_or_else(missing)?;
        let ds = *double.iter().find(|&&i| i > ss).ok_or_else(missing)?;
        Ok(Self {
            phases: ph,
            single,
            double,
            ss,
            ds,
        })
    }

    /// The push instants (single, double support) in `rec`, the record of the
    /// unpushed walk with control period `dt` (s).
    ///
    /// # Errors
    /// [`WalkError::Mismatch`] if the walk never reaches a pushed phase.
    pub(super) fn instants(
        &self,
        rec: &WalkRecord,
        dt: f64,
    ) -> Result<[PushInstant; 2], WalkError> {
        let ph = &self.phases;
        let instant = |i: usize, list: &[usize]| -> Result<PushInstant, WalkError> {
            let (phase, a, b) = ph[i];
            let never =
                || WalkError::Mismatch(format!("the unpushed walk never reached nodes {a}..={b}"));
            let cycle = match phase {
                Phase::SingleSupport => rec.k.iter().position(|&k| k >= (a + b) / 2),
                // The pattern's double support lasts a few cycles of the
                // closed loop, with the heel impact in them: take the most
                // evenly loaded one.
                Phase::DoubleSupport => (0..rec.k.len())
                    .filter(|&c| (a..=b).contains(&rec.k[c]))
                    .max_by(|&c, &d| {
                        let m = |c: usize| rec.foot_force[c][0].min(rec.foot_force[c][1]);
                        m(c).total_cmp(&m(d))
                    }),
            }
            .ok_or_else(never)?;
            Ok(PushInstant {
                phase,
                node: rec.k[cycle],
                first_node: a,
                last_node: b,
                occurrence: list.iter().position(|&j| j == i).map_or(0, |p| p + 1),
                of: list.len(),
                time_s: cycle as f64 * dt,
                foot_force: rec.foot_force[cycle],
            })
        };
        Ok([
            instant(self.ss, &self.single)?,
            instant(self.ds, &self.double)?,
        ])
    }
}

/// Phases of the pattern: `(phase, first node, last node)`, in order.
fn phases(
    model: &RobotModel,
    pattern: &SpatialPattern,
) -> Result<Vec<(Phase, usize, usize)>, WalkError> {
    let nodes = pattern_nodes(model, pattern)?;
    let mut out: Vec<(Phase, usize, usize)> = Vec::new();
    for (k, n) in nodes.iter().enumerate() {
        let swing = n
            .feet
            .iter()
            .filter(|f| f.contact == Contact::Swing)
            .count();
        let phase = match swing {
            0 => Phase::DoubleSupport,
            1 => Phase::SingleSupport,
            _ => continue,
        };
        match out.last_mut() {
            Some((p, _, last)) if *p == phase && *last + 1 == k => *last = k,
            _ => out.push((phase, k, k)),
        }
    }
    Ok(out)
}
