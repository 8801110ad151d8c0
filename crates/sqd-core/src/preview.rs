//! The cart-table ZMP preview controller of the lateral CoM (Section III.B,
//! eqs 17–20), in the form of Kajita et al. ICRA 2003 (DESIGN.md §3 item 9).
//!
//! One [`PreviewController::step`] per control cycle `k`, given the previewed
//! ZMP window `p_ref[0..=L]` (`p_ref[j]` is the reference at `t_k + jT`, e.g.
//! the output of Algorithm 2, [`crate::previewed_zmp`]):
//!
//! ```text
//! e_k      = c y_k − p_ref[0]                                   (ZMP error, eq 20)
//! E_k      = E_{k−1} + e_k                                      (E_{−1} = 0)
//! u_k      = −G_I E_k − G_x y_k − Σ_{j=1..L} G_p(j) p_ref[j]     (eq 19)
//! y_{k+1}  = A y_k + b u_k                                      (eq 17)
//! ```
//!
//! The paper writes the error sum with the opposite sign (`e^sum = Σ(p^prev − p)`,
//! `K_s = −G_I`) and `g_j = −G_p(j)`. Its eq 20 also updates the sum after
//! `u_k`, so `e^sum_k` holds the errors of samples `0..k−1`, while `E_k` here
//! includes `e_k` (Katayama's form, as in Kajita et al. 2003, which DESIGN.md
//! follows): the integral action acts one sample earlier; the gains are the same.

use crate::cart_table::CartTable;
use crate::preview_gains::PreviewGains;
use crate::Error;

/// What one control cycle of the preview controller produced.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PreviewStep {
    /// Jerk `u_k` applied over the cycle (m/s³), eq 19.
    pub jerk: f64,
    /// ZMP error `e_k = c y_k − p_ref[0]` at the start of the cycle (m).
    pub zmp_error: f64,
    /// New state `y_{k+1} = [y, ẏ, ÿ]` at `t_k + T` (m, m/s, m/s²), eq 17:
    /// the lateral CoM to command for the next instant.
    pub state: [f64; 3],
    /// ZMP `c y_{k+1}` of the new state (m), eq 18.
    pub zmp: f64,
    /// [`PreviewController::step_within`] changed the jerk of eq 19 to keep
    /// `zmp` inside its range.
    pub zmp_limited: bool,
}

/// The preview controller: gains, state `y_k` and the integrated ZMP error.
///
/// The preview gains `G_p(1..=L)` live in any storage `G: AsRef<[f64]>` the
/// caller chooses: a borrowed `&[f64]` (no allocation, as in a real-time loop),
/// an array, or a `Vec` in allocating front ends.
#[derive(Debug, Clone, PartialEq)]
pub struct PreviewController<G> {
    gains: PreviewGains,
    gp: G,
    y: [f64; 3],
    error_sum: f64,
}

impl<G: AsRef<[f64]>> PreviewController<G> {
    /// A controller at rest at the origin (`y = 0`, `Σe = 0`) with the scalar
    /// gains `gains` and the preview gains `gp` (`G_p(j)` at `gp[j − 1]`,
    /// length `gains.len`), as written by [`crate::preview_gains::preview_gains`].
    ///
    /// Errors: `gp` of the wrong length, or non-finite gains.
    pub fn new(gains: PreviewGains, gp: G) -> Result<Self, Error> {
        Error::check_len("gp", gains.len, gp.as_ref().len())?;
        Error::check_finite("gi", gains.gi)?;
        Error::check_all_finite("gx", &gains.gx)?;
        Error::check_all_finite("gp", gp.as_ref())?;
        Ok(Self {
            gains,
            gp,
            y: [0.0; 3],
            error_sum: 0.0,
        })
    }

    /// One control cycle (module docs): `p_ref` is the previewed ZMP window
    /// (length `L + 1`, m), `p_ref[0]` the reference now. Updates the state
    /// and the error sum and returns what was applied.
    ///
    /// Errors (the controller is left unchanged): [`Error::LengthMismatch`] for
    /// `p_ref`, [`Error::NonFinite`] naming the first non-finite `p_ref` entry
    /// (or `jerk` if finite inputs overflowed: the jerk, or the new state it
    /// gives). A returned step is finite.
    ///
    /// Work: one dot product of length `L` and a few flops; no allocation.
    pub fn step(&mut self, p_ref: &[f64]) -> Result<PreviewStep, Error> {
        self.step_within(p_ref, None)
    }

    /// [`step`](Self::step) with the new state's ZMP `c y_{k+1}` held inside
    /// `zmp_range = [lo, hi]` (m; the support polygon, say): when eq 19's
    /// jerk would put it outside, the jerk is the one that puts it on the
    /// nearer bound (`c y_{k+1}` is affine in `u_k`, with slope
    /// `c b = T³/6 − z T / g`, [`CartTable::zmp_jerk_gain`], which
    /// [`CartTable::new`] keeps away from 0), and [`PreviewStep::zmp_limited`]
    /// is set.
    /// The cart-table CoM then never demands a ZMP the feet cannot give; the
    /// error sum keeps integrating the true error, so the servo catches up
    /// once the bound lets it. `None` is eq 19 unchanged.
    ///
    /// Errors as [`step`](Self::step), and a `zmp_range` that is not finite
    /// or has `lo > hi` (the controller is left unchanged).
    pub fn step_within(
        &mut self,
        p_ref: &[f64],
        zmp_range: Option<[f64; 2]>,
    ) -> Result<PreviewStep, Error> {
        if let Some([lo, hi]) = zmp_range {
            Error::check_finite("zmp_range.lo", lo)?;
            Error::check_finite("zmp_range.hi", hi)?;
            Error::check_at_least("zmp_range.hi", hi, lo)?;
        }
        let gp = self.gp.as_ref();
        Error::check_len("p_ref", gp.len() + 1, p_ref.len())?;
        let Some((now, future)) = p_ref.split_first() else {
            return Err(Error::LengthMismatch {
                name: "p_ref",
                expected: gp.len() + 1,
                got: 0,
            });
        };
        let cart = &self.gains.cart;
        let zmp_error = cart.zmp(&self.y) - *now;
        let error_sum = self.error_sum + zmp_error;
        let gx = &self.gains.gx;
        let feedback = gx[0] * self.y[0] + gx[1] * self.y[1] + gx[2] * self.y[2];
        let eq19 = -self.gains.gi * error_sum - feedback - dot(gp, future);
        let mut zmp_limited = false;
        let jerk = match zmp_range {
            Some([lo, hi]) => {
                let free = cart.zmp(&cart.next_state(&self.y, 0.0));
                let slope = cart.zmp_jerk_gain();
                let next = free + slope * eq19;
                if next < lo || next > hi {
                    zmp_limited = true;
                    (next.clamp(lo, hi) - free) / slope
                } else {
                    eq19
                }
            }
            None => eq19,
        };
        let y = cart.next_state(&self.y, jerk);
        let zmp = cart.zmp(&y);
        // eq19 is checked itself, as clamping can turn an infinite jerk
        // finite; `zmp` and `y[1]` are finite only if the new state, and so
        // the jerk applied, are.
        if !(eq19.is_finite() && zmp.is_finite() && y[1].is_finite()) {
            // One scan, only on the error path: finite inputs cannot give a
            // non-finite value unless they overflow.
            return Err(match p_ref.iter().position(|v| !v.is_finite()) {
                Some(index) => Error::NonFinite {
                    name: "p_ref",
                    index,
                },
                None => Error::NonFinite {
                    name: "jerk",
                    index: 0,
                },
            });
        }
        self.y = y;
        self.error_sum = error_sum;
        Ok(PreviewStep {
            jerk,
            zmp_error,
            state: y,
            zmp,
            zmp_limited,
        })
    }

    /// Puts the controller at state `y` (`[m, m/s, m/s²]`) with a zero error
    /// sum. Errors: non-finite `y`.
    pub fn reset(&mut self, y: [f64; 3]) -> Result<(), Error> {
        Error::check_all_finite("y", &y)?;
        self.y = y;
        self.error_sum = 0.0;
        Ok(())
    }

    /// State `y_k = [y, ẏ, ÿ]` (m, m/s, m/s²), eq 15.
    pub fn state(&self) -> [f64; 3] {
        self.y
    }

    /// ZMP `c y_k` of the current state (m), eq 18.
    pub fn zmp(&self) -> f64 {
        self.gains.cart.zmp(&self.y)
    }

    /// Integrated ZMP error `Σ_{i<k} (c y_i − p_ref,i)` (m·samples), eq 20
    /// with Kajita 2003 sign (the paper's `e^sum` is its negative).
    pub fn error_sum(&self) -> f64 {
        self.error_sum
    }

    /// The scalar gains.
    pub fn gains(&self) -> &PreviewGains {
        &self.gains
    }

    /// The preview gains `G_p(1..=L)`.
    pub fn preview_gains(&self) -> &[f64] {
        self.gp.as_ref()
    }

    /// The cart-table model.
    pub fn cart(&self) -> &CartTable {
        &self.gains.cart
    }

    /// Length `L + 1` of the window [`step`](Self::step) takes.
    pub fn window_len(&self) -> usize {
        self.gains.len + 1
    }
}

/// `Σ a_i b_i` over the common length, with eight independent partial sums so
/// the compiler can keep the multiply-adds in flight (and vectorise them).
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0; 8];
    let (ca, cb) = (a.chunks_exact(8), b.chunks_exact(8));
    let tail: f64 = ca
        .remainder()
        .iter()
        .zip(cb.remainder())
        .map(|(x, y)| x * y)
        .sum();
    for (x, y) in ca.zip(cb) {
        for i in 0..8 {
            acc[i] += x[i] * y[i];
        }
    }
    acc.iter().sum::<f64>() + tail
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::preview_gains::{preview_gains, PreviewParams};

    const T: f64 = 0.002;
    const L: usize = 800;
    const ZC: f64 = 0.8;
    const G: f64 = 9.81;
    /// First step of the reference: after one preview horizon.
    const T0: f64 = 1.6;
    /// Duration of each ±0.1 m step.
    const TAU: f64 = 0.8;
    const STEPS: usize = 8;
    /// Hold of the last value at the end.
    const HOLD: f64 = 4.0;

    /// The reference: 0 until T0, then +0.1, −0.1, ... for STEPS steps of TAU,
    /// then the last value (−0.1) held.
    fn p_ref(t: f64) -> f64 {
        if t < T0 {
            return 0.0;
        }
        let i = libm::floor((t - T0) / TAU + 1e-9) as usize;
        let i = i.min(STEPS - 1);
        if i % 2 == 0 {
            0.1
        } else {
            -0.1
        }
    }

    /// The one CoM trajectory of the LIPM `ÿ = ω²(y − p)` that stays bounded
    /// for all time (no preview truncation, ZMP tracked exactly):
    /// `y(t) = (ω/2) ∫ exp(−ω|t − s|) p(s) ds`, in closed form for the
    /// piecewise-constant `p_ref`.
    fn ideal_com(t: f64) -> f64 {
        let w = libm::sqrt(G / ZC);
        let e = |x: f64| libm::exp(-w * x);
        // ∫_a^b (ω/2) exp(−ω|t − s|) ds, b may be infinite.
        let weight = |a: f64, b: f64| {
            if t < a {
                0.5 * (e(a - t) - e(b - t))
            } else if t > b {
                0.5 * (e(t - b) - e(t - a))
            } else {
                1.0 - 0.5 * e(t - a) - 0.5 * e(b - t)
            }
        };
        (0..STEPS)
            .map(|i| {
                let a = T0 + TAU * i as f64;
                let b = if i + 1 == STEPS {
                    f64::INFINITY
                } else {
                    a + TAU
                };
                p_ref(a) * weight(a, b)
            })
            .sum()
    }

    fn controller(gp: &[f64]) -> PreviewController<&[f64]> {
        let params = PreviewParams {
            dt: T,
            ..PreviewParams::new(ZC)
        };
        let mut buf = [0.0; L];
        let gains = preview_gains(&params, &mut buf).unwrap();
        assert_eq!(gp, &buf[..], "the caller passes the gains just computed");
        PreviewController::new(gains, gp).unwrap()
    }

    #[test]
    fn alternating_steps_are_tracked_and_the_final_error_vanishes() {
        let params = PreviewParams::new(ZC);
        let mut gp = [0.0; L];
        preview_gains(&params, &mut gp).unwrap();
        let mut ctl = controller(&gp);
        let n = libm::round((T0 + TAU * STEPS as f64 + HOLD) / T) as usize;
        let mut window = [0.0; L + 1];
        let (mut worst_zmp, mut worst_com) = (0.0f64, 0.0f64);
        let jumps = |t: f64| {
            (0..STEPS)
                .map(|i| libm::fabs(t - (T0 + TAU * i as f64)))
                .fold(f64::INFINITY, f64::min)
        };
        let mut last = None;
        for k in 0..n {
            for (j, w) in window.iter_mut().enumerate() {
                *w = p_ref((k + j) as f64 * T);
            }
            let t = k as f64 * T;
            let zmp_before = ctl.zmp();
            let y_before = ctl.state()[0];
            let step = ctl.step(&window).unwrap();
            assert_eq!(step.zmp_error, zmp_before - window[0]);
            if jumps(t) > 0.1 {
                worst_zmp = worst_zmp.max(libm::fabs(step.zmp_error));
            }
            worst_com = worst_com.max(libm::fabs(y_before - ideal_com(t)));
            last = Some(step);
        }
        // Away from the jumps (> 0.1 s) the ZMP follows the reference to 1.5 mm
        // (1.5 % of the step): a jerk-driven cart has a continuous ZMP, so the
        // error is concentrated at the jumps; the worst point is the early
        // counter-motion before the first step (t ≈ 0.8 s). A numpy replica of
        // this loop gives 1.46 mm.
        assert!(worst_zmp < 2e-3, "ZMP error away from jumps {worst_zmp}");
        // The CoM stays within 0.5 mm of the exact bounded LIPM solution
        // for the same ZMP (mid-step it is 0.1(1 − 1/cosh(ωτ/2)) = 53.5 mm).
        assert!(worst_com < 1e-3, "CoM off the ideal by {worst_com}");
        // After 4 s of constant reference the integral action has removed the
        // error: the slowest closed-loop pole (ρ = 0.993 per 2 ms cycle) alone
        // bounds it by 0.993^2000 ≈ 1e-6 of the initial error, and the modes the
        // last jump excites are faster still (this loop and its numpy replica
        // both end at 2.7e-13 m); 1e-9 m leaves room for rounding.
        let last = last.unwrap();
        assert!(
            libm::fabs(last.zmp_error) < 1e-9,
            "final error {}",
            last.zmp_error
        );
        assert!(
            libm::fabs(last.state[0] + 0.1) < 1e-7,
            "final CoM {:?}",
            last.state
        );
        assert!(libm::fabs(last.state[1]) < 1e-6);
    }

    #[test]
    fn bad_windows_leave_the_state_untouched() {
        let mut gp = [0.0; L];
        preview_gains(&PreviewParams::new(ZC), &mut gp).unwrap();
        let mut ctl = controller(&gp);
        let mut window = [0.05; L + 1];
        ctl.step(&window).unwrap();
        let before = ctl.clone();
        window[17] = f64::NAN;
        assert_eq!(
            ctl.step(&window),
            Err(Error::NonFinite {
                name: "p_ref",
                index: 17
            })
        );
        assert_eq!(
            ctl.step(&window[..L]),
            Err(Error::LengthMismatch {
                name: "p_ref",
                expected: L + 1,
                got: L
            })
        );
        assert_eq!(ctl, before);
        assert!(ctl.reset([f64::INFINITY, 0.0, 0.0]).is_err());
        ctl.reset([0.1, 0.0, 0.0]).unwrap();
        assert_eq!(ctl.state(), [0.1, 0.0, 0.0]);
        assert_eq!(ctl.error_sum(), 0.0);
        let gains = *ctl.gains();
        assert!(matches!(
            PreviewController::new(gains, &gp[..10]),
            Err(Error::LengthMismatch { name: "gp", .. })
        ));
    }

    #[test]
    fn the_law_is_eq19_written_out() {
        // One step compared with the law evaluated by hand.
        let mut gp = [0.0; L];
        let gains = preview_gains(&PreviewParams::new(ZC), &mut gp).unwrap();
        let mut ctl = PreviewController::new(gains, &gp[..]).unwrap();
        ctl.reset([0.01, 0.02, -0.3]).unwrap();
        let window: [f64; L + 1] = core::array::from_fn(|j| 0.1 * libm::sin(j as f64 * 0.01));
        let y = ctl.state();
        let e = y[0] - ZC / G * y[2] - window[0];
        let mut u = -gains.gi * e - gains.gx[0] * y[0] - gains.gx[1] * y[1] - gains.gx[2] * y[2];
        for j in 1..=L {
            u -= gp[j - 1] * window[j];
        }
        let step = ctl.step(&window).unwrap();
        assert!(
            libm::fabs(step.jerk - u) <= 1e-12 * libm::fabs(u),
            "{} vs {u}",
            step.jerk
        );
        assert_eq!(step.state, gains.cart.next_state(&y, step.jerk));
    }

    #[test]
    fn no_step_is_returned_with_a_non_finite_jerk_or_zmp() {
        // The period at which c b = T³/6 − z T / g = 0 (T² = 6 z / g): the
        // ZMP limit would divide by zero. The gains are refused, naming dt.
        let singular = PreviewParams {
            com_height: 1.0,
            dt: 1.0,
            horizon: 5.0,
            qe: 1.0,
            r: 1e-6,
            g: 6.0,
        };
        assert!(matches!(
            preview_gains(&singular, &mut [0.0; 5]),
            Err(Error::Singular { name: "dt", .. })
        ));
        // Finite but huge states: eq 19's jerk is finite (tiny gains with
        // R = 1e20), the jerk that puts the ZMP on the bound, or the state it
        // gives, overflows. An error, and the controller is unchanged.
        let params = PreviewParams {
            dt: 1e-6,
            horizon: 0.0,
            r: 1e20,
            ..PreviewParams::new(ZC)
        };
        let gains = preview_gains(&params, &mut []).unwrap();
        let mut ctl = PreviewController::new(gains, &[][..]).unwrap();
        for y0 in [1e299, 1e305] {
            ctl.reset([y0, 0.0, 0.0]).unwrap();
            let before = ctl.clone();
            for range in [Some([-1.0, 1.0]), None] {
                let r = ctl.step_within(&[0.0], range);
                assert!(
                    r.map_or(true, |s| s.jerk.is_finite()
                        && s.zmp.is_finite()
                        && s.state.iter().all(|v| v.is_finite())),
                    "y0 = {y0}, range {range:?}: {r:?}"
                );
                if r.is_err() {
                    assert_eq!(
                        r,
                        Err(Error::NonFinite {
                            name: "jerk",
                            index: 0
                        })
                    );
                    assert_eq!(ctl, before);
                }
            }
        }
        // The limited case of y0 = 1e305 does overflow (it did return
        // inf/NaN before): it is an error now.
        ctl.reset([1e305, 0.0, 0.0]).unwrap();
        assert!(ctl.step_within(&[0.0], Some([-1.0, 1.0])).is_err());
    }

    /// `step_within` against closed forms: inside the range it is `step`
    /// exactly; when eq 19's next ZMP would leave the range the new ZMP is on
    /// the bound (the cart-table ZMP is affine in the jerk), and the state is
    /// the cart-table's for the jerk reported. A bad range is an error that
    /// leaves the controller unchanged.
    #[test]
    fn step_within_holds_the_zmp_in_its_range() {
        let mut gp = [0.0; L];
        let gains = preview_gains(&PreviewParams::new(ZC), &mut gp).unwrap();
        // A 0.1 m ZMP step 0.8 s ahead, coming closer every cycle.
        let window_at = |i: usize| -> [f64; L + 1] {
            core::array::from_fn(|j| if i + j < 400 { 0.0 } else { 0.1 })
        };
        let mut free = PreviewController::new(gains, &gp[..]).unwrap();
        let mut wide = free.clone();
        let mut narrow = free.clone();
        let mut limited = 0;
        for i in 0..800 {
            let window = window_at(i);
            let a = free.step(&window).unwrap();
            let b = wide.step_within(&window, Some([-10.0, 10.0])).unwrap();
            assert_eq!(a, b);
            let y = narrow.state();
            let c = narrow.step_within(&window, Some([-0.01, 0.01])).unwrap();
            assert!((-0.01 - 1e-15..=0.01 + 1e-15).contains(&c.zmp), "{}", c.zmp);
            assert_eq!(c.state, gains.cart.next_state(&y, c.jerk));
            if c.zmp_limited {
                limited += 1;
                assert!(libm::fabs(libm::fabs(c.zmp) - 0.01) < 1e-15);
            }
        }
        // The previewed 0.1 m step makes eq 19 move the ZMP beyond 1 cm.
        assert!(free.zmp() > 0.05 && limited > 0);
        let before = narrow.clone();
        let window = window_at(0);
        for range in [[0.02, 0.01], [f64::NAN, 0.1], [0.0, f64::INFINITY]] {
            assert!(narrow.step_within(&window, Some(range)).is_err());
        }
        assert_eq!(narrow, before);
    }
}
