//! CoM bias calibration: the constant offset between where the robot's CoM is
//! and where the pattern puts it, measured while the robot stands still at
//! the start of the walk, then taken out of the feedback (sagittal) and out
//! of the posture (lateral).
//!
//! A robot's CoM is never exactly where its model says: a battery moved, a
//! cable harness, a link mass off by a few hundred grams. The pattern is
//! planned for the model's CoM, and the feedback then reads the offset as a
//! tracking error that never goes away: a CoM 1.4 cm behind the model's made
//! the built-in robot's walk stall and fall backwards over its last stance
//! foot, and one 2.4 cm to the right made it fall in its second step
//! (`sqd robustness`, model errors `com_x`, `com_y`). Real humanoids calibrate
//! such offsets while they stand; this does the same at the start of every
//! walk.
//!
//! For the first `n` cycles ([`GaitSettings::com_bias_calibration`] seconds;
//! the pattern's initial double support, when the robot barely moves) the
//! estimator averages the horizontal CoM error `e = c_sens − c_ref` (m, the
//! CoM on the pattern's soles, [`crate::sole_anchor`], minus the reference
//! of the same cycle):
//!
//! ```text
//! b = clamp(mean(e), ±MAX_COM_BIAS)
//! ```
//!
//! Over the next `n` cycles `b` is faded in (a smoothstep, `b_f`, so nothing
//! jumps) and then held. The controller uses it per axis
//! ([`crate::controller`]):
//!
//! - **x (sagittal): as a sensor offset.** `b_f,x` is subtracted from the
//!   measured CoM and ZMP before Algorithm 1 and the stabilizer. A CoM off by
//!   a constant `b` gives a ZMP off by the same `b` (eq 3 at the same motion),
//!   so the robot walks the pattern with its CoM `b` off the planned one, and
//!   eq 12 no longer fights it. The pelvis cannot take the offset instead:
//!   with both knees stretched the double-support geometry leaves no room to
//!   move the pelvis along x relative to the feet (measured: shifting it made
//!   a 1.4 cm offset fall at 4.6 s instead of 9.1 s).
//! - **y (lateral): by shifting the pelvis.** `−b_f,y` is added to the pelvis
//!   shift of the IK merge (as the stabilizer's CoM offset), the soles stay
//!   put, and the robot's CoM comes back onto the lateral pattern, whose
//!   margins (the step width) are what keeps it up (measured: ±3 cm walk this
//!   way, while as a sensor offset ±3 cm fall).
//!
//! Non-finite errors (sensor faults, or no sole positions: the controller
//! then passes NaN) are not averaged. With `com_share > 0` the stabilizer's
//! CoM shift already corrects part of the offset during the window, and the
//! estimate comes out low (the default `com_share` is 0).
//!
//! # Bound on the work per cycle
//! Constant: two axes, no loops over data.
//!
//! [`GaitSettings::com_bias_calibration`]: crate::controller::GaitSettings::com_bias_calibration

/// Largest CoM bias (m, per axis) the calibration removes. A larger estimate
/// is clamped to it: an offset that large is a wrong model, not a
/// calibration. What is left over beyond it is carried by the walk's own
/// margin (`sqd robustness` reports the sum).
pub const MAX_COM_BIAS: f64 = 0.05;

/// The estimator of the module docs, persistent between cycles.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ComBias {
    /// Calibration window `n`, cycles.
    window: usize,
    /// Cycles seen so far (counts up to `2n`, then stops).
    cycle: usize,
    /// Sum of the finite errors of the window (m, x and y).
    sum: [f64; 2],
    /// Number of finite errors summed.
    count: usize,
    /// The estimate `b` (m, x and y), zero before the window ends.
    bias: [f64; 2],
}

impl ComBias {
    /// An estimator that averages over the first `window` cycles (`window = 0`:
    /// no calibration, the shift stays zero).
    pub fn new(window: usize) -> Self {
        Self {
            window,
            cycle: 0,
            sum: [0.0; 2],
            count: 0,
            bias: [0.0; 2],
        }
    }

    /// Back to the state of [`Self::new`] (same window).
    pub fn reset(&mut self) {
        *self = Self::new(self.window);
    }

    /// Length of the calibration window, cycles.
    pub fn window(&self) -> usize {
        self.window
    }

    /// The estimated bias `b` (m, x and y); zero until the calibration ends.
    pub fn bias(&self) -> [f64; 2] {
        self.bias
    }

    /// One cycle with the CoM error `error = c_sens − c_ref` (m, x and y;
    /// used during the calibration only). Returns the faded-in bias `b_f`
    /// (m, x and y): zero during the calibration, then `b` times the fade.
    pub fn update(&mut self, error: [f64; 2]) -> [f64; 2] {
        let n = self.window;
        if n == 0 {
            return [0.0; 2];
        }
        if self.cycle < n {
            if error.iter().all(|e| e.is_finite()) {
                for (s, e) in self.sum.iter_mut().zip(error) {
                    *s += e;
                }
                self.count += 1;
            }
            self.cycle += 1;
            if self.cycle == n && self.count > 0 {
                let count = self.count as f64;
                self.bias = self
                    .sum
                    .map(|s| (s / count).clamp(-MAX_COM_BIAS, MAX_COM_BIAS));
            }
            return [0.0; 2];
        }
        // `cycle >= n` here; `cycle - n < n` cannot overflow.
        let ramp = if self.cycle - n < n {
            self.cycle += 1;
            let r = (self.cycle - n) as f64 / n as f64;
            r * r * (3.0 - 2.0 * r)
        } else {
            1.0
        };
        self.bias.map(|b| b * ramp)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn averages_the_window_then_fades_the_bias_in() {
        let mut c = ComBias::new(4);
        let errors = [
            [-0.012, 0.004],
            [-0.014, 0.006],
            [f64::NAN, 1.0],
            [-0.016, 0.005],
        ];
        for e in errors {
            assert_eq!(c.update(e), [0.0; 2]);
        }
        // The NaN reading is not averaged: mean of the three finite ones.
        let b = c.bias();
        assert!((b[0] + 0.014).abs() < 1e-15 && (b[1] - 0.005).abs() < 1e-15);
        // Smoothstep over 4 cycles: 5/32, 1/2, 27/32, 1; then held.
        for f in [5.0 / 32.0, 0.5, 27.0 / 32.0, 1.0, 1.0, 1.0] {
            let s = c.update([1.0, 1.0]);
            assert!((s[0] + 0.014 * f).abs() < 1e-15 && (s[1] - 0.005 * f).abs() < 1e-15);
        }
    }

    #[test]
    fn clamps_large_estimates_and_keeps_zero_without_a_window() {
        let mut c = ComBias::new(2);
        c.update([0.3, -0.2]);
        c.update([0.3, -0.2]);
        assert_eq!(c.bias(), [MAX_COM_BIAS, -MAX_COM_BIAS]);
        let mut off = ComBias::new(0);
        for _ in 0..3 {
            assert_eq!(off.update([0.01, 0.01]), [0.0; 2]);
        }
        let mut faulty = ComBias::new(2);
        faulty.update([f64::NAN; 2]);
        faulty.update([f64::INFINITY, 0.0]);
        assert_eq!(faulty.bias(), [0.0; 2]);
        assert_eq!(faulty.update([0.0; 2]), [0.0; 2]);
    }
}
