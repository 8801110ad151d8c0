//! Sagittal commands of a straight-line step plan: the commanded ZMP staircase
//! `p_cmd` and the trapezoidal commanded speed `v_cmd` on the hip grid, as used
//! by the paper's Fig. 4 example and by the global problem (eq 9).
//!
//! Conventions (DESIGN.md §3 items 1–3):
//!
//! - grid `x_k = dx·k`, `k = 0..N`, `N = floor(D/dx + 1e-9)` with the walking
//!   distance `D = n_steps · step_length` ([`crate::sqd::node_count`]);
//! - the support foot stands at `j · step_length`, `j = 0..n_steps`; `p_cmd`
//!   is that position, switching at the midpoint between consecutive foot
//!   positions, and the node exactly at a switch point already takes the new
//!   value: `p_cmd_k = step_length · min(n_steps, floor(x_k/step_length + 1/2 + 1e-9))`
//!   (for Fig. 4, three 0.5 m steps: `p_cmd_k = 0.5 · floor((k + 250)/500)`);
//! - `v_cmd` is a trapezoid linear in `k`: from `eps` to `v_max` over the first
//!   half step, constant, and back down to `eps` over the last half step,
//!   `v_cmd_k = eps + (v_max − eps) · min(1, x_k / (L/2), (x_N − x_k) / (L/2))`,
//!   so that `v_cmd_0 = v_cmd_N = eps`.

use crate::sqd::node_count;
use crate::Error;

/// Tolerance (in units of one step) of the staircase switch test, so that the
/// node at a switch point takes the new value despite rounding of `dx·k`.
const SWITCH_TOLERANCE: f64 = 1e-9;

/// A straight-line step plan in the sagittal plane: `n_steps` steps of
/// `step_length`, walked with a top speed `v_max` on a grid of size `dx`,
/// starting and ending at the lowest speed `eps`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepPlan {
    /// Number of steps (`>= 1`).
    pub n_steps: usize,
    /// Step length (m, `> 0`).
    pub step_length: f64,
    /// Top commanded speed (m/s, `>= eps`).
    pub v_max: f64,
    /// Grid size `dx` (m, `> 0`).
    pub dx: f64,
    /// Lowest speed `eps` (m/s, `> 0`): the initial and final commanded speed.
    pub eps: f64,
}

impl Default for StepPlan {
    /// The paper's Fig. 4 plan: three 0.5 m steps at 0.5 m/s, `dx = 1 mm`,
    /// `eps = 5 mm/s`.
    fn default() -> Self {
        Self {
            n_steps: 3,
            step_length: 0.5,
            v_max: 0.5,
            dx: crate::sqd::DEFAULT_DX,
            eps: crate::sqd::DEFAULT_EPS,
        }
    }
}

impl StepPlan {
    /// Validates the plan and returns the number of grid nodes `N + 1`, the
    /// length of every buffer of [`StepPlan::commands`].
    ///
    /// Errors: `n_steps == 0` ([`Error::TooFewNodes`]), `step_length`, `dx`
    /// or `eps` not finite and positive, `v_max` not finite or below `eps`,
    /// or a walking distance shorter than one grid interval.
    pub fn node_len(&self) -> Result<usize, Error> {
        if self.n_steps == 0 {
            return Err(Error::TooFewNodes {
                name: "n_steps",
                min: 1,
                got: 0,
            });
        }
        Error::check_positive("step_length", self.step_length)?;
        Error::check_positive("dx", self.dx)?;
        Error::check_positive("eps", self.eps)?;
        Error::check_at_least("v_max", self.v_max, self.eps)?;
        let distance = self.n_steps as f64 * self.step_length;
        let n = node_count(distance, self.dx)?;
        if n < 1 {
            return Err(Error::TooFewNodes {
                name: "grid (n_steps * step_length / dx)",
                min: 2,
                got: n + 1,
            });
        }
        Ok(n + 1)
    }

    /// Writes the grid and the commands, each of length `N + 1` ([`StepPlan::node_len`]):
    ///
    /// - `x`: hip positions `x_k = dx·k` (m);
    /// - `p_cmd`: the commanded sagittal ZMP staircase (m);
    /// - `v_cmd`: the commanded trapezoidal speed (m/s).
    ///
    /// Errors: those of [`StepPlan::node_len`], and [`Error::LengthMismatch`]
    /// for a buffer of the wrong length.
    pub fn commands(
        &self,
        x: &mut [f64],
        p_cmd: &mut [f64],
        v_cmd: &mut [f64],
    ) -> Result<(), Error> {
        let len = self.node_len()?;
        Error::check_len("x", len, x.len())?;
        Error::check_len("p_cmd", len, p_cmd.len())?;
        Error::check_len("v_cmd", len, v_cmd.len())?;
        let n = len - 1;
        let l = self.step_length;
        let half = 0.5 * l;
        let rise = self.v_max - self.eps;
        let steps = self.n_steps as f64;
        for (k, ((xk, pk), vk)) in x
            .iter_mut()
            .zip(p_cmd.iter_mut())
            .zip(v_cmd.iter_mut())
            .enumerate()
        {
            let pos = self.dx * k as f64;
            *xk = pos;
            let foot = libm::floor(pos / l + 0.5 + SWITCH_TOLERANCE);
            *pk = l * foot.min(steps);
            let up = pos / half;
            let down = self.dx * (n - k) as f64 / half;
            *vk = self.eps + rise * up.min(down).min(1.0);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fig4_staircase_is_the_design_formula() {
        let plan = StepPlan::default();
        assert_eq!(plan.node_len(), Ok(1501));
        let (mut x, mut p, mut v) = ([0.0; 1501], [0.0; 1501], [0.0; 1501]);
        plan.commands(&mut x, &mut p, &mut v).unwrap();
        for k in 0..1501 {
            // DESIGN.md §3 item 2, evaluated in exact integer arithmetic.
            assert_eq!(p[k], 0.5 * ((k + 250) / 500) as f64, "p_cmd_{k}");
            assert_eq!(x[k], 0.001 * k as f64);
        }
    }

    #[test]
    fn fig4_speed_is_a_trapezoid_linear_in_k() {
        let plan = StepPlan::default();
        let (mut x, mut p, mut v) = ([0.0; 1501], [0.0; 1501], [0.0; 1501]);
        plan.commands(&mut x, &mut p, &mut v).unwrap();
        assert_eq!(v[0], 0.005);
        assert_eq!(v[1500], 0.005);
        // Independent closed form: ramps of 250 nodes, slope (0.5 - 0.005)/250.
        for (k, &vk) in v.iter().enumerate() {
            let ramp = (k.min(1500 - k) as f64 / 250.0).min(1.0);
            let expected = 0.005 + 0.495 * ramp;
            // dx·k/(L/2) and k/250 differ by rounding only (a few ulp).
            assert!((vk - expected).abs() < 1e-14, "v_cmd_{k}");
        }
        assert!((v[250] - 0.5).abs() < 1e-15 && (v[1250] - 0.5).abs() < 1e-15);
    }

    #[test]
    fn bad_plans_are_rejected() {
        let ok = StepPlan::default();
        let bad = |p: StepPlan| p.node_len().unwrap_err();
        assert!(matches!(
            bad(StepPlan { n_steps: 0, ..ok }),
            Error::TooFewNodes { .. }
        ));
        assert!(matches!(
            bad(StepPlan { dx: 0.0, ..ok }),
            Error::OutOfRange { name: "dx", .. }
        ));
        assert!(matches!(
            bad(StepPlan { eps: -1.0, ..ok }),
            Error::OutOfRange { name: "eps", .. }
        ));
        assert!(matches!(
            bad(StepPlan { v_max: 0.001, ..ok }),
            Error::OutOfRange { name: "v_max", .. }
        ));
        assert!(matches!(
            bad(StepPlan {
                step_length: f64::NAN,
                ..ok
            }),
            Error::NonFinite { .. }
        ));
        assert!(matches!(
            bad(StepPlan { dx: 10.0, ..ok }),
            Error::TooFewNodes { .. }
        ));
        let (mut x, mut p, mut v) = ([0.0; 1501], [0.0; 1500], [0.0; 1501]);
        assert!(matches!(
            ok.commands(&mut x, &mut p, &mut v),
            Err(Error::LengthMismatch {
                name: "p_cmd",
                expected: 1501,
                got: 1500
            })
        ));
    }
}
