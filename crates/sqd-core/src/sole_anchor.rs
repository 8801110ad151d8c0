//! The measured CoM and ZMP re-expressed on the pattern's footprints.
//!
//! The pattern's ZMP `p*` (eq 12) and CoM are planned relative to the
//! footprints of the step plan. A real robot measures its ZMP with the foot
//! force sensors, in the sole frames, and its CoM by kinematics from the
//! soles: it knows both relative to the feet that carry it, not in a world
//! frame. When a foot lands 1 cm short of its footprint (or slips), the robot
//! stands 1 cm behind the pattern, and a world-frame `p_sens − p*` reads a
//! constant −1 cm error that eq 12 then fights for the rest of the walk (it
//! slows the walk down to `eps`, DESIGN.md §3, until the error goes away —
//! which it never does).
//!
//! [`SoleAnchor`] turns world-frame readings into what the robot's own sensors
//! give: the measured CoM and ZMP relative to the loaded soles, placed on the
//! pattern's soles. Per horizontal axis,
//!
//! ```text
//! a = Σᵢ Fᵢ (s*ᵢ − sᵢ) / Σᵢ Fᵢ      over the loaded feet (Fᵢ > F_min)
//! p_sens ← p_meas + a,   c_sens ← c_meas + a
//! ```
//!
//! with `Fᵢ` the vertical force of foot `i` (N), `sᵢ` its measured sole
//! position and `s*ᵢ` the pattern's (m). In single support this is exactly the
//! ZMP and CoM relative to the support sole; in double support the force
//! weights hand the anchor over from the rear foot to the front one as the
//! load moves, so `a` has no jump. With no foot loaded (flight, a fall) the
//! last anchor is held.
//!
//! # Bound on the work per cycle
//! Constant: two feet, two axes.

use crate::sensor_reading::plausible;

/// The anchor `a` of the module docs, persistent between cycles.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SoleAnchor {
    offset: [f64; 2],
}

impl SoleAnchor {
    /// An anchor at zero (the robot on its footprints).
    pub fn new() -> Self {
        Self::default()
    }

    /// The anchor `a` (m, x and y) of the last update.
    pub fn offset(&self) -> [f64; 2] {
        self.offset
    }

    /// Back to zero.
    pub fn reset(&mut self) {
        self.offset = [0.0; 2];
    }

    /// Updates `a` from one cycle's readings and returns it.
    ///
    /// `planned[i]`, `measured[i]`: sole `i`'s (left, right) pattern and
    /// measured horizontal position (m); `force[i]`: its vertical force (N);
    /// `min_force`: the force above which a foot counts as loaded (N). Feet
    /// with non-finite or implausible readings (beyond
    /// [`crate::sensor_reading::PLAUSIBLE_READING`]) are left out; with no foot left, `a` is held.
    pub fn update(
        &mut self,
        planned: &[[f64; 2]; 2],
        measured: &[[f64; 2]; 2],
        force: &[f64; 2],
        min_force: f64,
    ) -> [f64; 2] {
        let mut weighted = [0.0; 2];
        let mut total = 0.0;
        for i in 0..2 {
            let f = force[i];
            let usable = plausible(f)
                && f > min_force
                && planned[i]
                    .iter()
                    .chain(measured[i].iter())
                    .all(|v| plausible(*v));
            if usable {
                for axis in 0..2 {
                    weighted[axis] += f * (planned[i][axis] - measured[i][axis]);
                }
                total += f;
            }
        }
        if total > 0.0 {
            self.offset = [weighted[0] / total, weighted[1] / total];
        }
        self.offset
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn single_support_is_the_offset_of_the_support_sole() {
        let mut a = SoleAnchor::new();
        // Left foot loaded, landed 1 cm short and 2 mm outward; the right foot's
        // (swing) reading must not count.
        let off = a.update(
            &[[0.5, 0.095], [0.0, -0.095]],
            &[[0.49, 0.097], [0.3, -0.2]],
            &[600.0, 0.0],
            30.0,
        );
        assert!((off[0] - 0.01).abs() < 1e-15 && (off[1] + 0.002).abs() < 1e-15);
    }

    #[test]
    fn double_support_weights_by_force() {
        let mut a = SoleAnchor::new();
        // Rear foot on its footprint, front foot 1 cm short: a quarter of the
        // load on the front foot gives a quarter of its offset.
        let off = a.update(
            &[[0.0, 0.095], [0.5, -0.095]],
            &[[0.0, 0.095], [0.49, -0.095]],
            &[450.0, 150.0],
            30.0,
        );
        assert!((off[0] - 0.0025).abs() < 1e-15 && off[1].abs() < 1e-15);
    }

    #[test]
    fn no_load_or_bad_readings_hold_the_last_anchor() {
        let mut a = SoleAnchor::new();
        let planned = [[0.5, 0.1], [0.0, -0.1]];
        let first = a.update(&planned, &[[0.49, 0.1], [0.0, -0.1]], &[600.0, 0.0], 30.0);
        for (measured, force) in [
            ([[0.4, 0.1], [0.1, -0.1]], [10.0, 20.0]),
            ([[f64::NAN, 0.1], [0.0, -0.1]], [600.0, 0.0]),
            ([[0.4, 0.1], [0.0, -0.1]], [f64::INFINITY, 0.0]),
            ([[1e300, 0.1], [0.0, -0.1]], [600.0, 0.0]),
            ([[0.4, 0.1], [0.0, -0.1]], [2e6, -5.0]),
        ] {
            assert_eq!(a.update(&planned, &measured, &force, 30.0), first);
        }
        a.reset();
        assert_eq!(a.offset(), [0.0; 2]);
    }
}
