//! The planned support region along x: where the kinematic pattern's loaded
//! soles let the sagittal ZMP be, node by node.
//!
//! A sole that the pattern rolls on its heel or toe edge by more than the
//! rolling-edge angle supports the ZMP only on that edge; a flat sole (or one
//! rolled less) over its whole length `[x − heel, x + toe]`. The region of a
//! node is the hull of its loaded soles (both soles when neither is loaded).
//! The controller bounds its ZMP commands by it
//! ([`crate::controller::GaitSettings::rolling_edge_angle`]), and the offline
//! planner can keep the DDP's ZMP inside it ([`crate::ddp::ZmpSupport`]).
//!
//! Why it matters: with the paper's staircase command and β = 1, the DDP
//! ZMP `p*` of the built-in robot's walk is at the rear foot's centre and then
//! at the front foot's centre in each heel/toe double support, up to 16.5 cm
//! outside the rolling edges that carry the robot there, and up to 4.1 mm
//! beyond the heel or toe in 77 single-support nodes: a pattern whose own ZMP
//! leaves its support polygon cannot be tracked inside it.

use crate::walking_pattern::{Contact, PatternNode, SoleGeometry};
use crate::Error;

/// Default rolling-edge angle (rad): a sole rolled by more than 0.01 rad
/// (0.6°, its far edge 2.5 mm up on a 25 cm sole) counts only at its edge.
pub const DEFAULT_ROLLING_EDGE_ANGLE: f64 = 0.01;

/// The x-extent `(x_min, x_max)` (m) over which one loaded sole supports the
/// ZMP: its rolling edge when `contact` is [`Contact::Heel`] or
/// [`Contact::Toe`] and `|pitch| > rolling_edge_angle` (`None`: never), its
/// whole length otherwise. `x` is the sole origin (m), which the roll moves:
/// the edge it rolls on stays at `length · cos(pitch)` from it.
pub fn sole_extent_x(
    x: f64,
    pitch: f64,
    contact: Contact,
    sole: &SoleGeometry,
    rolling_edge_angle: Option<f64>,
) -> (f64, f64) {
    let rolling = rolling_edge_angle.is_some_and(|a| pitch.abs() > a);
    match contact {
        Contact::Heel if rolling => {
            let edge = x - sole.heel * libm::cos(pitch);
            (edge, edge)
        }
        Contact::Toe if rolling => {
            let edge = x + sole.toe * libm::cos(pitch);
            (edge, edge)
        }
        _ => (x - sole.heel, x + sole.toe),
    }
}

/// The support region `(x_min, x_max)` (m) of one pattern node: the hull of
/// [`sole_extent_x`] over its loaded soles (over both when neither is).
pub fn node_support_x(
    node: &PatternNode,
    sole: &SoleGeometry,
    rolling_edge_angle: Option<f64>,
) -> (f64, f64) {
    let any_loaded = node.feet.iter().any(|f| f.contact != Contact::Swing);
    let mut range = (f64::INFINITY, f64::NEG_INFINITY);
    for f in node.feet.iter() {
        if any_loaded && f.contact == Contact::Swing {
            continue;
        }
        let (a, b) = sole_extent_x(f.position.x, f.pitch, f.contact, sole, rolling_edge_angle);
        range = (range.0.min(a), range.1.max(b));
    }
    range
}

/// Fills `lo[k]`, `hi[k]` (m) with the support region of `nodes[k]` shrunk by
/// `margin` (m, `>= 0`) at both ends, for `k = 0..lo.len()`; where the region
/// is narrower than `2 · margin` (a rolling edge alone, or a short one) both
/// are its midpoint, so such a node keeps less than `margin` (an edge alone
/// none). Allocation-free.
///
/// Errors: `lo` and `hi` of different lengths or longer than `nodes`, a
/// negative or non-finite `margin`, invalid sole geometry, or a rolling-edge
/// angle outside `[0, 1]` rad (the range of
/// [`crate::controller::GaitSettings::rolling_edge_angle`]).
pub fn shrunk_support_x(
    nodes: &[PatternNode],
    sole: &SoleGeometry,
    rolling_edge_angle: Option<f64>,
    margin: f64,
    lo: &mut [f64],
    hi: &mut [f64],
) -> Result<(), Error> {
    Error::check_len("hi", lo.len(), hi.len())?;
    if lo.len() > nodes.len() {
        Error::check_len("lo", nodes.len(), lo.len())?;
    }
    Error::check_at_least("margin", margin, 0.0)?;
    Error::check_positive("sole.toe", sole.toe)?;
    Error::check_positive("sole.heel", sole.heel)?;
    if let Some(a) = rolling_edge_angle {
        Error::check_range("rolling_edge_angle", a, &(0.0..=1.0))?;
    }
    for ((node, l), h) in nodes.iter().zip(lo.iter_mut()).zip(hi.iter_mut()) {
        let (a, b) = node_support_x(node, sole, rolling_edge_angle);
        (*l, *h) = if b - a > 2.0 * margin {
            (a + margin, b - margin)
        } else {
            let mid = 0.5 * (a + b);
            (mid, mid)
        };
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::walking_pattern::FootPose;
    use nalgebra::Vector3;

    const SOLE: SoleGeometry = SoleGeometry {
        toe: 0.13,
        heel: 0.1,
    };

    fn foot(x: f64, pitch: f64, contact: Contact) -> FootPose {
        FootPose {
            position: Vector3::new(x, 0.1, 0.0),
            pitch,
            contact,
        }
    }

    #[test]
    fn rolling_soles_count_at_their_edge_only_past_the_angle() {
        let a = Some(0.01);
        assert_eq!(
            sole_extent_x(1.0, 0.0, Contact::Flat, &SOLE, a),
            (0.9, 1.13)
        );
        // Rolled less than the angle: the whole sole.
        assert_eq!(
            sole_extent_x(1.0, -0.005, Contact::Heel, &SOLE, a),
            (0.9, 1.13)
        );
        let c = libm::cos(0.2);
        assert_eq!(
            sole_extent_x(1.0, -0.2, Contact::Heel, &SOLE, a),
            (1.0 - 0.1 * c, 1.0 - 0.1 * c)
        );
        assert_eq!(
            sole_extent_x(1.0, 0.3, Contact::Toe, &SOLE, a),
            (1.0 + 0.13 * libm::cos(0.3), 1.0 + 0.13 * libm::cos(0.3))
        );
        // No angle: every loaded sole counts whole.
        assert_eq!(
            sole_extent_x(1.0, 0.3, Contact::Toe, &SOLE, None),
            (0.9, 1.13)
        );
    }

    #[test]
    fn the_region_is_the_hull_of_the_loaded_soles_shrunk_by_the_margin() {
        let node = |feet| PatternNode {
            feet,
            ..PatternNode::default()
        };
        // Rear sole on its toe at 0 (edge 0.13), front on its heel at 0.5 (edge 0.4).
        let heel_toe = node([foot(0.0, 0.3, Contact::Toe), foot(0.5, -0.2, Contact::Heel)]);
        let single = node([
            foot(0.3, 0.5, Contact::Swing),
            foot(0.5, 0.0, Contact::Flat),
        ]);
        let edge_only = node([
            foot(0.3, 0.5, Contact::Swing),
            foot(0.5, -0.2, Contact::Heel),
        ]);
        let nodes = [heel_toe, single, edge_only];
        let (mut lo, mut hi) = ([0.0; 3], [0.0; 3]);
        shrunk_support_x(&nodes, &SOLE, Some(0.01), 0.02, &mut lo, &mut hi).unwrap();
        let rear_toe = 0.13 * libm::cos(0.3);
        let front_heel = 0.5 - 0.1 * libm::cos(0.2);
        assert!((lo[0] - (rear_toe + 0.02)).abs() < 1e-15);
        assert!((hi[0] - (front_heel - 0.02)).abs() < 1e-15);
        // The swinging sole does not count.
        assert!((lo[1] - 0.42).abs() < 1e-15 && (hi[1] - 0.61).abs() < 1e-15);
        // An edge alone is narrower than twice the margin: its midpoint.
        assert_eq!((lo[2], hi[2]), (front_heel, front_heel));
        // Bad input names the parameter.
        let name = |r: Result<(), Error>| match r {
            Err(Error::OutOfRange { name, .. } | Error::LengthMismatch { name, .. }) => name,
            other => panic!("{other:?}"),
        };
        assert_eq!(
            name(shrunk_support_x(
                &nodes, &SOLE, None, -0.01, &mut lo, &mut hi
            )),
            "margin"
        );
        assert_eq!(
            name(shrunk_support_x(
                &nodes,
                &SOLE,
                None,
                0.0,
                &mut lo,
                &mut [0.0; 2]
            )),
            "hi"
        );
        assert_eq!(
            name(shrunk_support_x(
                &nodes[..2],
                &SOLE,
                None,
                0.0,
                &mut lo,
                &mut hi
            )),
            "lo"
        );
    }
}
