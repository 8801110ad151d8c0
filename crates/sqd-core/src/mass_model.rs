//! A point-mass model of a biped for the whole-body centre of mass (CoM) of
//! the kinematic walking pattern (Section II.A, Fig. 3; its average height is
//! the `z` of eq 3).
//!
//! Each link is a mass at its CoM, attached either to the base (root link)
//! frame — the trunk and everything welded to it — or to the frame of one leg
//! link (the link a leg joint moves, see [`crate::kinematics::Leg::link_frames`]).

use nalgebra::{Isometry3, Point3, Vector3};

use crate::kinematics::Leg;
use crate::Error;

/// The frame a [`PointMass`] is attached to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MassFrame {
    /// The base (root link) frame.
    Base,
    /// Leg `leg` (0 = left, 1 = right), the link moved by joint `joint` (0..6).
    Leg {
        /// 0 = left, 1 = right.
        leg: usize,
        /// Joint index 0..6 in the leg.
        joint: usize,
    },
}

/// One link's mass (kg) and CoM (m, in its frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointMass {
    /// The frame the CoM is expressed in.
    pub frame: MassFrame,
    /// Mass, kg (> 0).
    pub mass: f64,
    /// CoM in `frame`, m.
    pub com: Vector3<f64>,
}

/// A validated set of point masses, borrowed from the caller.
#[derive(Debug, Clone, Copy)]
pub struct MassModel<'a> {
    masses: &'a [PointMass],
    total: f64,
}

impl<'a> MassModel<'a> {
    /// Validates the masses: each finite and > 0, CoMs finite, leg indices
    /// `leg < 2`, `joint < 6`; at least one mass.
    pub fn new(masses: &'a [PointMass]) -> Result<Self, Error> {
        if masses.is_empty() {
            return Err(Error::TooFewNodes {
                name: "masses",
                min: 1,
                got: 0,
            });
        }
        let mut total = 0.0;
        for (i, m) in masses.iter().enumerate() {
            if !m.mass.is_finite() || !m.com.iter().all(|c| c.is_finite()) {
                return Err(Error::NonFinite {
                    name: "masses",
                    index: i,
                });
            }
            Error::check_positive("mass", m.mass)?;
            if let MassFrame::Leg { leg, joint } = m.frame {
                Error::check_index("mass frame leg", leg, 0..=1)?;
                Error::check_index("mass frame joint", joint, 0..=5)?;
            }
            total += m.mass;
        }
        Ok(Self { masses, total })
    }

    /// Total mass, kg.
    pub fn total(&self) -> f64 {
        self.total
    }

    /// The point masses.
    pub fn masses(&self) -> &'a [PointMass] {
        self.masses
    }

    /// Whole-body CoM in the world frame (m): `Σ mᵢ (Tᵢ cᵢ) / Σ mᵢ`, with the
    /// base at pose `base` and the legs at angles `q` (rad; `q[0]` left,
    /// `q[1]` right).
    pub fn com(&self, base: &Isometry3<f64>, legs: &[Leg; 2], q: &[[f64; 6]; 2]) -> Vector3<f64> {
        let mut frames = [[Isometry3::identity(); 7]; 2];
        for ((leg, qi), f) in legs.iter().zip(q.iter()).zip(frames.iter_mut()) {
            leg.link_frames(qi, f);
        }
        let mut sum = Vector3::zeros();
        for m in self.masses {
            let local = match m.frame {
                MassFrame::Base => Point3::from(m.com),
                MassFrame::Leg { leg, joint } => match frames.get(leg).and_then(|f| f.get(joint)) {
                    Some(f) => f * Point3::from(m.com),
                    // Unreachable after `new`'s validation; contributes at the base.
                    None => Point3::from(m.com),
                },
            };
            sum += (base * local).coords * m.mass;
        }
        sum / self.total
    }
}
