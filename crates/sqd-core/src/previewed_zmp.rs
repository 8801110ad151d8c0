//! Algorithm 2 of the paper: the previewed lateral ZMP for the next `T_prev`
//! seconds, predicted from the current SQD state (Section III.A), with the
//! conventions of DESIGN.md §3 item 8.
//!
//! From Algorithm 1's state after the cycle (`k`, `t_k`, `v_k`, `t_now`), the
//! SQD dynamics are run forward on the pattern commands without feedback:
//!
//! ```text
//! s = k
//! while t_s < t_now + T_prev and s < N:            (the paper's "t_k" is t_s)
//!     p_s     = eq 8 with v_cmd = v*_s, p_cmd = p*_x,s   (Algorithm 2 lines 3–6)
//!     v_{s+1} = max(eq 6, eps);  t_{s+1} = t_s + dx / v_s (lines 7–10)
//!     s = s + 1
//! p_prev[j] = Interpolate(t_{k:s}, p*_y,k:s) at t_now + jT,  j = 0..L
//! ```
//!
//! With a terminal speed ramp ([`PreviewedZmp::with_terminal_ramp`],
//! [`crate::terminal_ramp`]) the last nodes use the ramped ZMP weight, as
//! Algorithm 1 does with the same ramp.
//!
//! Interpolate() is linear in time between consecutive nodes and holds the
//! first value before `t_k` and the last value after `t_s`.
//! `L = floor(T_prev / T + 1e-9)` ([`crate::preview_gains::preview_len`]).
//!
//! Work per call, bounded whatever the inputs: the node loop runs at most
//! `min(N − k, n_h)` times, where `n_h` is the number of nodes inside the
//! horizon (`≈ T_prev v / dx`: 8 at the lowest speed `eps` = 5 mm/s, where a
//! node lasts 0.2 s; 1120 at 0.7 m/s), each iteration a handful of flops and
//! two divisions (`SpeedMap`, eq 4); the samples are emitted while
//! streaming through the nodes (each sample once, `L + 1` in total), so no
//! node times are stored. Total: `O(min(N − k, n_h) + L)`.

use crate::preview_gains::preview_len;
use crate::sqd::Sqd;
use crate::terminal_ramp;
use crate::Error;
use core::ops::RangeInclusive;

/// Accepted times `t_k`, `t_now`, s: ±31 years of walking. The bound keeps
/// every time difference of the interpolation finite.
pub const TIME_RANGE: RangeInclusive<f64> = -1e9..=1e9;

/// Algorithm 1's state after the current cycle, the input of Algorithm 2.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PreviewStart {
    /// Current node `k` (`0 <= k <= N`).
    pub k: usize,
    /// Node time `t_k` (s).
    pub t_k: f64,
    /// Node speed `v_k` (m/s, `>= eps` of the model: Algorithm 1 floors every
    /// node speed at `eps`, and the bound keeps `t_{k+1} = t_k + dx / v_k`
    /// finite).
    pub v_k: f64,
    /// Current time `t_now = nT` (s).
    pub t_now: f64,
}

/// The spatial walking pattern Algorithm 2 reads, borrowed: node speeds and
/// ZMPs `k = 0..=N`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PatternView<'a> {
    v_star: &'a [f64],
    px_star: &'a [f64],
    py_star: &'a [f64],
}

impl<'a> PatternView<'a> {
    /// Checks the lengths (O(1); the values are checked as Algorithm 2 reads them):
    /// `v_star` (`v*`, m/s) and `py_star` (`p*_y`, m) have `N + 1 >= 2`
    /// entries, `px_star` (`p*_x`, m) has `N + 1` or `N` (`p*_x,N` is never
    /// read).
    ///
    /// Errors: [`Error::LengthMismatch`] naming the array that is off. When
    /// `v_star` and `py_star` differ, `py_star` is named (expected: the
    /// length of `v_star`, the sagittal pattern the lateral one must match,
    /// as in a tracker), unless `px_star` fits `py_star`'s length and not
    /// `v_star`'s, which names `v_star`. Then `px_star` against `v_star`, and
    /// [`Error::TooFewNodes`] (`py_star`) for `N + 1 < 2`.
    pub fn new(v_star: &'a [f64], px_star: &'a [f64], py_star: &'a [f64]) -> Result<Self, Error> {
        if py_star.len() != v_star.len() {
            let fits = |len: usize| px_star.len() == len || px_star.len() + 1 == len;
            return Err(if fits(py_star.len()) && !fits(v_star.len()) {
                Error::LengthMismatch {
                    name: "v_star",
                    expected: py_star.len(),
                    got: v_star.len(),
                }
            } else {
                Error::LengthMismatch {
                    name: "py_star",
                    expected: v_star.len(),
                    got: py_star.len(),
                }
            });
        }
        if px_star.len() + 1 != v_star.len() {
            Error::check_len("px_star", v_star.len(), px_star.len())?;
        }
        if py_star.len() < 2 {
            return Err(Error::TooFewNodes {
                name: "py_star",
                min: 2,
                got: py_star.len(),
            });
        }
        Ok(Self {
            v_star,
            px_star,
            py_star,
        })
    }

    /// Number of grid intervals `N`.
    pub fn intervals(&self) -> usize {
        self.py_star.len() - 1
    }
}

/// What one call of [`PreviewedZmp::compute`] did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PreviewedZmpInfo {
    /// Nodes integrated (`s − k`).
    pub nodes: usize,
    /// Last node reached `s` (`<= N`).
    pub end_node: usize,
    /// Its predicted time `t_s` (s).
    pub end_time: f64,
}

/// Algorithm 2 with its fixed parameters: the SQD model, the control period
/// `T` and the horizon `T_prev`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PreviewedZmp {
    sqd: Sqd,
    dt: f64,
    horizon: f64,
    len: usize,
    terminal_ramp_nodes: usize,
}

impl PreviewedZmp {
    /// Algorithm 2 on model `sqd` with control period `dt` (`T`, s, `> 0`)
    /// and horizon `horizon` (`T_prev`, s, `>= 0`).
    pub fn new(sqd: Sqd, dt: f64, horizon: f64) -> Result<Self, Error> {
        let len = preview_len(dt, horizon)?;
        Ok(Self {
            sqd,
            dt,
            horizon,
            len,
            terminal_ramp_nodes: 0,
        })
    }

    /// The same algorithm with the terminal speed ramp of `nodes` nodes
    /// ([`crate::terminal_ramp`]; 0, the default of [`Self::new`], is none):
    /// the prediction then follows an [`crate::tracker::SqdTracker`] with the
    /// same [`crate::tracker::TrackerSettings::terminal_ramp_nodes`].
    pub fn with_terminal_ramp(self, nodes: usize) -> Self {
        Self {
            terminal_ramp_nodes: nodes,
            ..self
        }
    }

    /// Preview length `L`; the output has `L + 1` samples.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether `L = 0` (the output is the single sample at `t_now`).
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Runs Algorithm 2 from `start` on `pattern` and writes the previewed
    /// lateral ZMP at `t_now + jT`, `j = 0..=L`, to `out[j]` (length `L + 1`, m).
    ///
    /// Errors (nothing useful is in `out` then): [`Error::LengthMismatch`] for
    /// `out`; [`Error::OutOfRange`] for `k > N` or `v_k < eps`;
    /// `t_k` or `t_now` outside [`TIME_RANGE`];
    /// [`Error::NonFinite`] for `t_k`, `t_now`, `v_k`, or the first non-finite
    /// pattern value read (`v_star`, `px_star`, `py_star` with its node index).
    pub fn compute(
        &self,
        pattern: &PatternView<'_>,
        start: &PreviewStart,
        out: &mut [f64],
    ) -> Result<PreviewedZmpInfo, Error> {
        Error::check_len("out", self.len + 1, out.len())?;
        let n = pattern.intervals();
        Error::check_index("k", start.k, 0..=n)?;
        Error::check_range("t_k", start.t_k, &TIME_RANGE)?;
        Error::check_range("t_now", start.t_now, &TIME_RANGE)?;
        // v_k >= eps >= 1e-6 m/s (EPS_RANGE): dx / v_k <= 1e6 s, so every
        // node time, end_time included, stays finite.
        Error::check_at_least("v_k", start.v_k, self.sqd.eps())?;
        let (py, vs, px) = (pattern.py_star, pattern.v_star, pattern.px_star);

        let limit = start.t_now + self.horizon;
        let eps = self.sqd.eps();
        let inv_dx = 1.0 / self.sqd.dx();
        let map = SpeedMap::new(&self.sqd);
        // Nodes from here on have a ramped ZMP weight (none without a ramp).
        let ramp_start = n.saturating_sub(self.terminal_ramp_nodes);
        let mut s = start.k;
        let mut t_s = start.t_k;
        let mut v_s = start.v_k;
        let mut p_s = py[s];
        if !p_s.is_finite() {
            return Err(Error::NonFinite {
                name: "py_star",
                index: s,
            });
        }
        // Samples are emitted in order; `j` is the next one, at t_now + jT.
        let mut j = 0;
        let sample_time = |j: usize| start.t_now + j as f64 * self.dt;
        // Before t_k (only for inconsistent inputs t_now < t_k): hold p_k.
        while j < out.len() && sample_time(j) < t_s {
            out[j] = p_s;
            j += 1;
        }
        while t_s < limit && s < n {
            // Lines 3–10: eq 8 then eq 6, floored at eps (see `SpeedMap`).
            let map_s = if s < ramp_start {
                map
            } else {
                SpeedMap::new(&terminal_ramp::model_at(
                    &self.sqd,
                    s,
                    n,
                    self.terminal_ramp_nodes,
                ))
            };
            let raw = map_s.next_speed(self.sqd.position(s), v_s, vs[s], px[s]);
            let t_next = t_s + self.sqd.time_step(v_s);
            let p_next = py[s + 1];
            if !(raw.is_finite() && p_next.is_finite()) {
                return Err(non_finite_at(pattern, s));
            }
            // `raw` is finite here, so this is max(raw, eps) (one `maxsd`).
            let next_speed = if raw > eps { raw } else { eps };
            // Samples in [t_s, t_next): linear in time (Interpolate()), with
            // 1 / (t_next − t_s) = v_s / dx. The first candidate is written
            // without a branch and kept only if it lies in the interval (a
            // sample written too early is overwritten later): at speeds above
            // dx / T every node has at most one sample, and an unpredictable
            // branch here would flush the speculated next nodes.
            let rate = v_s * inv_dx;
            let dp = p_next - p_s;
            if let Some(o) = out.get_mut(j) {
                let tau = sample_time(j);
                *o = p_s + dp * ((tau - t_s) * rate);
                j += usize::from(tau < t_next);
                while let Some(o) = out.get_mut(j) {
                    let tau = sample_time(j);
                    if tau >= t_next {
                        break;
                    }
                    *o = p_s + dp * ((tau - t_s) * rate);
                    j += 1;
                }
            }
            s += 1;
            t_s = t_next;
            v_s = next_speed;
            p_s = p_next;
        }
        // After t_s: hold the last value.
        for o in out.iter_mut().skip(j) {
            *o = p_s;
        }
        Ok(PreviewedZmpInfo {
            nodes: s - start.k,
            end_node: s,
            end_time: t_s,
        })
    }
}

/// `v_{s+1}` of Algorithm 2 lines 3–9 before the `eps` floor: eq 6 applied
/// to the ZMP of eq 8, `v + ω²(x_s − p_s) dx / v`, in closed form. With
/// `κ = ω² dx`, `A = −κ / v` and `B = κ x_s / v + v`, substituting
/// `p_s = (β p* − A(B − v*)) / (β + A²)` (eq 8) into `A p_s + B` (eq 6) and
/// multiplying numerator and denominator by `v²` gives, for every `β >= 0`,
///
/// ```text
/// v_{s+1} = v + ((κ β (x_s − p*) − κ²) v + κ² v*) / (β v² + κ²)
/// ```
///
/// (at `β = 0` this is `v*`: eq 8 then reaches the command exactly). The
/// denominator is at least `κ² >= 1e-24` m²/s⁴ over the ranges of
/// [`Sqd::new`], so no `β` it accepts, tiny and subnormal ones included,
/// divides by zero or overflows (the earlier form, `c = κ² / β` in place of
/// `β` and `κ²`, overflowed to `inf` when `β < κ² / f64::MAX`, e.g. `β = 1e-320`
/// with the paper's `κ² = 1.5e-4` m²/s⁴).
///
/// Mathematically identical to [`Sqd::local_step`]`(.., SpeedFloor::None)`'s
/// `next_speed`, it puts one division and four flops on the node-to-node
/// dependency chain (`v²`, `β v²`, `+ κ²`, the division, `+ v`) instead of two
/// divisions and eight (everything else depends on the node only), and that
/// chain is what bounds this loop (1120 sequential nodes at 0.7 m/s). The
/// prediction therefore agrees with Algorithm 1's arithmetic to a few ulps,
/// not bit for bit.
#[derive(Debug, Clone, Copy)]
struct SpeedMap {
    /// `κ β = ω² dx β` (m/s⁴).
    kappa_beta: f64,
    /// `κ² = (ω² dx)²` (m²/s⁴).
    kappa2: f64,
    /// `β` of eqs 7 and 9 (1/s²: it weighs a squared ZMP error, m², against a
    /// squared speed error, m²/s²).
    beta: f64,
}

impl SpeedMap {
    fn new(sqd: &Sqd) -> Self {
        let kappa = sqd.omega2() * sqd.dx();
        Self {
            kappa_beta: kappa * sqd.beta(),
            kappa2: kappa * kappa,
            beta: sqd.beta(),
        }
    }

    /// `v_{s+1}` (m/s) from `v = v_s` (m/s) at `x = x_s` (m) with commands
    /// `v_cmd = v*_s` (m/s), `p_cmd = p*_x,s` (m).
    fn next_speed(&self, x: f64, v: f64, v_cmd: f64, p_cmd: f64) -> f64 {
        let slope = self.kappa_beta * (x - p_cmd) - self.kappa2;
        (slope * v + self.kappa2 * v_cmd) / (self.beta * (v * v) + self.kappa2) + v
    }
}

/// The error for a non-finite value met at node `s` (which input it came
/// from, or the predicted speed if the inputs are finite but overflowed).
fn non_finite_at(pattern: &PatternView<'_>, s: usize) -> Error {
    let (name, index) = if !pattern.v_star[s].is_finite() {
        ("v_star", s)
    } else if !pattern.px_star[s].is_finite() {
        ("px_star", s)
    } else if !pattern.py_star[s + 1].is_finite() {
        ("py_star", s + 1)
    } else {
        ("predicted speed", s + 1)
    };
    Error::NonFinite { name, index }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;

    const DX: f64 = 0.001;
    const N: usize = 1500;
    const T: f64 = 0.002;
    const L: usize = 800;

    fn sqd() -> Sqd {
        Sqd::new(DX, 0.8, 1.0, 0.005, 9.81).unwrap()
    }

    /// A triangle wave in x with its kinks on nodes (every 250 mm), so that
    /// linear interpolation between nodes is exact.
    fn py_of_x(x: f64) -> f64 {
        let u = x / 0.25;
        let f = u - libm::floor(u);
        let tri = if (libm::floor(u) as i64) % 2 == 0 {
            f
        } else {
            1.0 - f
        };
        0.1 * (2.0 * tri - 1.0)
    }

    /// Constant-speed pattern: v* = v and p*_x = x_k, so eq 8 picks p_k = x_k
    /// and eq 6 keeps the speed (no acceleration).
    fn constant_speed(v: f64) -> ([f64; N + 1], [f64; N + 1], [f64; N + 1]) {
        let vs = [v; N + 1];
        let px = core::array::from_fn(|k| DX * k as f64);
        let py = core::array::from_fn(|k| py_of_x(DX * k as f64));
        (vs, px, py)
    }

    fn check_time_shift(v: f64, k: usize, t_k: f64, t_now: f64) -> PreviewedZmpInfo {
        let (vs, px, py) = constant_speed(v);
        let pattern = PatternView::new(&vs, &px, &py).unwrap();
        let alg = PreviewedZmp::new(sqd(), T, 1.6).unwrap();
        assert_eq!(alg.len(), L);
        let mut out = [f64::NAN; L + 1];
        let start = PreviewStart {
            k,
            t_k,
            v_k: v,
            t_now,
        };
        let info = alg.compute(&pattern, &start, &mut out).unwrap();
        let x_end = DX * N as f64;
        for (j, &p) in out.iter().enumerate() {
            // The analytic time shift p*_y(x(t)), x(t) = x_k + v (t − t_k),
            // held at x_N once the walk ends.
            let t = t_now + j as f64 * T;
            let x = libm::fmin(DX * k as f64 + v * (t - t_k), x_end);
            // Node times are sums of up to 1500 steps dx/v (1e-13 s of
            // rounding) and the slope of p*_y is 0.8 m/m: 1e-10 m is ample.
            assert!(
                libm::fabs(p - py_of_x(x)) < 1e-10,
                "v={v} j={j}: {p} vs {}",
                py_of_x(x)
            );
        }
        info
    }

    /// With the terminal ramp, Algorithm 2 still predicts Algorithm 1
    /// without feedback: from a mid-walk state it predicts the time of the
    /// last node that the tracker reaches, and a prediction without the ramp
    /// misses it (the ramp makes the speed follow the braking v*).
    #[test]
    fn the_terminal_ramp_is_predicted_like_algorithm_1() {
        use crate::tracker::{SqdTracker, TrackerSettings};
        const RAMP: usize = 300;
        // 0.3 m/s, then v* braking linearly to eps over the last RAMP nodes;
        // p*_x = x_k, so at full weight eq 8 keeps the speed.
        let vs: [f64; N + 1] = core::array::from_fn(|k| {
            if k + RAMP < N {
                0.3
            } else {
                0.005 + 0.295 * (N - k) as f64 / RAMP as f64
            }
        });
        let px: [f64; N + 1] = core::array::from_fn(|k| DX * k as f64);
        let py = [0.0; N + 1];
        let settings = TrackerSettings {
            terminal_ramp_nodes: RAMP,
            ..TrackerSettings::default()
        };
        let mut tracker = SqdTracker::new(sqd(), settings, &vs, &px).unwrap();
        let mut start = None;
        // Bounded: the walk takes about 9 s (4500 cycles).
        for _ in 0..100_000 {
            let st = tracker.step(&vs, &px, 0.0, 0.0).unwrap();
            let s = tracker.state();
            if start.is_none() && s.k >= 1000 {
                start = Some(PreviewStart {
                    k: s.k,
                    t_k: s.node_time,
                    v_k: s.speed,
                    t_now: st.t,
                });
            }
            if st.finished {
                break;
            }
        }
        assert!(tracker.state().finished);
        let t_end = tracker.state().node_time;
        let start = start.unwrap();
        let pattern = PatternView::new(&vs, &px, &py).unwrap();
        let end_time = |ramp: usize| {
            let alg = PreviewedZmp::new(sqd(), T, 10.0)
                .unwrap()
                .with_terminal_ramp(ramp);
            let mut out = std::vec![0.0; alg.len() + 1];
            let info = alg.compute(&pattern, &start, &mut out).unwrap();
            assert_eq!(info.end_node, N);
            info.end_time
        };
        // 1e-9 s: the closed-form speed map agrees with Algorithm 1's eq 8
        // to a few ulps per node, over 500 nodes.
        assert!(
            libm::fabs(end_time(RAMP) - t_end) < 1e-9,
            "{} vs {t_end}",
            end_time(RAMP)
        );
        // Without the ramp the speed stays near 0.3 m/s: seconds early.
        assert!(t_end - end_time(0) > 1.0, "{} vs {t_end}", end_time(0));
    }

    #[test]
    fn constant_speed_reproduces_the_analytic_time_shift() {
        // Mid-walk at 0.5 m/s: 800 nodes ahead, none reaching N.
        let info = check_time_shift(0.5, 300, 0.61, 0.6113);
        assert_eq!(info.end_node, 300 + 800 + 1);
        // Near the end: the loop stops at s = N and the last value is held.
        let info = check_time_shift(0.5, 1200, 2.4, 2.4015);
        assert_eq!(info.end_node, N);
        // At 0.7 m/s (the benchmark's speed): ~1120 nodes.
        let info = check_time_shift(0.7, 10, 0.02, 0.021);
        assert!(info.nodes >= 1120 && info.nodes <= 1122, "{}", info.nodes);
    }

    #[test]
    fn the_closed_form_speed_is_eq8_then_eq6() {
        use crate::sqd::SpeedFloor;
        // Sweep of states and commands, including beta = 0 and speeds far from
        // the command: the one-division form equals local_step to rounding.
        // A subnormal beta (accepted by Sqd::new) must give Algorithm 1's
        // speed too, not the NaN of an overflowing kappa² / beta.
        for &beta in &[0.0, 1e-320, 1e-12, 0.3, 1.0, 10.0, 1e12] {
            let m = Sqd::new(DX, 0.8, beta, 0.005, 9.81).unwrap();
            for s in (0..=N).step_by(97) {
                for &v in &[0.005, 0.05, 0.3, 0.7, 1.5] {
                    for &(dv, dp) in &[(0.0, 0.0), (0.1, -0.05), (-0.3, 0.2), (0.002, 0.5)] {
                        let (v_cmd, p_cmd) = (v + dv, m.position(s) + dp);
                        let reference = m.local_step(s, v, v_cmd, p_cmd, SpeedFloor::None);
                        let fast = SpeedMap::new(&m).next_speed(m.position(s), v, v_cmd, p_cmd);
                        // Both are O(1 m/s) sums of O(1) terms: a few ulps apart.
                        assert!(
                            libm::fabs(fast - reference.next_speed) < 1e-13,
                            "beta={beta} s={s} v={v}: {fast} vs {}",
                            reference.next_speed
                        );
                    }
                }
            }
        }
    }

    /// The form with `c = κ² / β` that [`SpeedMap`] used before it was
    /// multiplied through by `β` (kept here as the reference).
    fn speed_with_kappa2_over_beta(m: &Sqd, x: f64, v: f64, v_cmd: f64, p_cmd: f64) -> f64 {
        let kappa = m.omega2() * m.dx();
        let c = kappa * kappa / m.beta();
        let slope = kappa * (x - p_cmd) - c;
        (slope * v + c * v_cmd) / (v * v + c) + v
    }

    #[test]
    fn the_one_division_form_equals_the_kappa2_over_beta_form() {
        let mut worst: f64 = 0.0;
        for &(dx, z) in &[(DX, 0.8), (0.01, 0.3), (1e-4, 2.0)] {
            for &beta in &[1e-8, 1e-4, 0.01, 0.3, 1.0, 3.0, 10.0, 1e3, 1e6, 1e9, 1e12] {
                let m = Sqd::new(dx, z, beta, 0.005, 9.81).unwrap();
                let map = SpeedMap::new(&m);
                for s in (0..=N).step_by(61) {
                    let x = m.position(s);
                    for &v in &[0.005, 0.02, 0.1, 0.3, 0.7, 1.5, 5.0] {
                        for &(dv, dp) in &[(0.0, 0.0), (0.1, -0.05), (-0.3, 0.2), (0.002, 0.5)] {
                            let (v_cmd, p_cmd) = (libm::fabs(v + dv), x + dp);
                            let old = speed_with_kappa2_over_beta(&m, x, v, v_cmd, p_cmd);
                            let new = map.next_speed(x, v, v_cmd, p_cmd);
                            // Both are v plus a quotient: rounding is relative
                            // to the larger of the two summands.
                            let scale = libm::fmax(libm::fabs(v), libm::fabs(old - v));
                            let rel = libm::fabs(new - old) / scale;
                            assert!(
                                rel < 1e-12,
                                "dx={dx} beta={beta} s={s} v={v}: {new} vs {old} ({rel:e})"
                            );
                            worst = libm::fmax(worst, rel);
                        }
                    }
                }
            }
        }
        std::eprintln!("largest relative difference {worst:e}");
    }

    #[test]
    fn a_subnormal_beta_predicts_like_beta_zero() {
        // beta = 1e-320 is inside BETA_RANGE; kappa² / beta would be inf.
        let tiny = Sqd::new(DX, 0.8, 1e-320, 0.005, 9.81).unwrap();
        let zero = Sqd::new(DX, 0.8, 0.0, 0.005, 9.81).unwrap();
        let vs = [0.3; 101];
        let px: [f64; 101] = core::array::from_fn(|k| DX * k as f64 + 0.01);
        let py: [f64; 101] = core::array::from_fn(|k| 0.001 * k as f64);
        let pattern = PatternView::new(&vs, &px, &py).unwrap();
        let start = PreviewStart {
            k: 10,
            t_k: 0.0,
            v_k: 0.3,
            t_now: 0.0,
        };
        let (mut a, mut b) = ([0.0; L + 1], [0.0; L + 1]);
        let alg = |m| PreviewedZmp::new(m, T, 1.6).unwrap();
        let info = alg(tiny).compute(&pattern, &start, &mut a).unwrap();
        alg(zero).compute(&pattern, &start, &mut b).unwrap();
        assert_eq!(info.end_node, 100);
        // beta v² / kappa² ~ 1e-316: the same prediction as beta = 0, to
        // the rounding of the 90 summed node times.
        for (j, (&p, &q)) in a.iter().zip(b.iter()).enumerate() {
            assert!(libm::fabs(p - q) < 1e-12, "j={j}: {p} vs {q}");
        }
    }

    #[test]
    fn the_slowest_case_integrates_eight_nodes() {
        // At eps = 5 mm/s each node lasts 0.2 s: 1.6 s of preview is 8 nodes
        // (+1 when t_now lies inside node k).
        let info = check_time_shift(0.005, 500, 10.0, 10.05);
        assert_eq!(info.nodes, 9);
        assert!(info.end_time >= 10.05 + 1.6);
    }

    #[test]
    fn the_fastest_case_runs_to_the_end_and_holds() {
        // 1000 m/s: 1 µs per node, the whole walk (1.5 ms) fits inside one cycle.
        let (vs, px, py) = constant_speed(1000.0);
        let pattern = PatternView::new(&vs, &px, &py).unwrap();
        let alg = PreviewedZmp::new(sqd(), T, 1.6).unwrap();
        let mut out = [0.0; L + 1];
        let start = PreviewStart {
            k: 0,
            t_k: 0.0,
            v_k: 1000.0,
            t_now: 0.0,
        };
        let info = alg.compute(&pattern, &start, &mut out).unwrap();
        assert_eq!(info.nodes, N);
        assert!(out[1..].iter().all(|&p| p == py[N]));
        // A stale state (t_now far after t_k) also stops at N.
        let start = PreviewStart {
            t_now: 1e9,
            v_k: 0.005,
            ..start
        };
        let info = alg.compute(&pattern, &start, &mut out).unwrap();
        assert_eq!(info.end_node, N);
        // At the end of the walk (k = N) nothing is integrated.
        let start = PreviewStart { k: N, ..start };
        assert_eq!(alg.compute(&pattern, &start, &mut out).unwrap().nodes, 0);
        assert!(out.iter().all(|&p| p == py[N]));
    }

    #[test]
    fn bad_inputs_are_named() {
        let (vs, px, mut py) = constant_speed(0.5);
        let alg = PreviewedZmp::new(sqd(), T, 1.6).unwrap();
        let mut out = [0.0; L + 1];
        let start = PreviewStart {
            k: 100,
            t_k: 0.2,
            v_k: 0.5,
            t_now: 0.2,
        };
        let pattern = PatternView::new(&vs, &px, &py).unwrap();
        assert_eq!(
            alg.compute(&pattern, &start, &mut out[..L]),
            Err(Error::LengthMismatch {
                name: "out",
                expected: L + 1,
                got: L
            })
        );
        let bad = |s: PreviewStart| alg.compute(&pattern, &s, &mut [0.0; L + 1]);
        assert!(matches!(
            bad(PreviewStart { k: N + 1, ..start }),
            Err(Error::OutOfRange { name: "k", .. })
        ));
        assert!(matches!(
            bad(PreviewStart { v_k: 0.0, ..start }),
            Err(Error::OutOfRange { name: "v_k", .. })
        ));
        // Positive but below eps (Algorithm 1's floor): dx / v_k would make
        // t_{k+1} and end_time infinite for v_k = 1e-320.
        for v_k in [1e-320, 0.005 * (1.0 - 1e-12)] {
            assert_eq!(
                bad(PreviewStart { v_k, ..start }),
                Err(Error::OutOfRange {
                    name: "v_k",
                    value: v_k,
                    min: 0.005,
                    max: f64::INFINITY,
                    bounds: crate::Bounds::Closed
                })
            );
        }
        let at_eps = bad(PreviewStart {
            v_k: 0.005,
            ..start
        })
        .unwrap();
        assert!(at_eps.end_time.is_finite() && at_eps.end_time >= start.t_now + 1.6);
        assert!(matches!(
            bad(PreviewStart {
                t_now: f64::NAN,
                ..start
            }),
            Err(Error::NonFinite { name: "t_now", .. })
        ));
        // A NaN inside the horizon is found; one beyond it is never read.
        py[700] = f64::NAN;
        let pattern = PatternView::new(&vs, &px, &py).unwrap();
        assert_eq!(
            alg.compute(&pattern, &start, &mut out),
            Err(Error::NonFinite {
                name: "py_star",
                index: 700
            })
        );
        py[700] = 0.0;
        py[1400] = f64::NAN;
        let pattern = PatternView::new(&vs, &px, &py).unwrap();
        assert!(alg.compute(&pattern, &start, &mut out).is_ok());
        let mut vs2 = vs;
        vs2[150] = f64::INFINITY;
        let pattern = PatternView::new(&vs2, &px, &py).unwrap();
        assert_eq!(
            alg.compute(&pattern, &start, &mut out),
            Err(Error::NonFinite {
                name: "v_star",
                index: 150
            })
        );
        assert!(matches!(
            PatternView::new(&vs[..N], &px, &py),
            Err(Error::LengthMismatch { name: "v_star", .. })
        ));
        assert!(PatternView::new(&vs, &px[..N], &py).is_ok());
        assert!(matches!(
            PatternView::new(&vs[..1], &px[..1], &py[..1]),
            Err(Error::TooFewNodes { .. })
        ));
    }

    #[test]
    fn a_lateral_pattern_of_the_wrong_length_is_named() {
        let (vs, px, py) = constant_speed(0.5);
        let mismatch = |name, expected, got| {
            Err(Error::LengthMismatch {
                name,
                expected,
                got,
            })
        };
        // The review's case: a 5-node sagittal pattern, an 11-node py_star.
        assert_eq!(
            PatternView::new(&vs[..5], &px[..5], &py[..11]),
            mismatch("py_star", 5, 11)
        );
        // A tracker's pattern (v*, p*_x of N + 1 nodes) with py_star one short
        // or one long; also with p*_x of N nodes.
        for px_len in [N + 1, N] {
            assert_eq!(
                PatternView::new(&vs, &px[..px_len], &py[..N]),
                mismatch("py_star", N + 1, N)
            );
        }
        let long = [0.0; N + 2];
        assert_eq!(
            PatternView::new(&vs, &px, &long),
            mismatch("py_star", N + 1, N + 2)
        );
        // v_star off while p*_x and p*_y agree: v_star is named.
        assert_eq!(
            PatternView::new(&vs[..N], &px, &py),
            mismatch("v_star", N + 1, N)
        );
        assert_eq!(
            PatternView::new(&vs[..10], &px[..N], &py),
            mismatch("v_star", N + 1, 10)
        );
        // p*_x off with the other two agreeing.
        assert_eq!(
            PatternView::new(&vs, &px[..N - 1], &py),
            mismatch("px_star", N + 1, N - 1)
        );
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(200))]
        /// Wild but finite inputs: never a panic, at most N − k nodes, and a
        /// finite output whenever the call succeeds.
        #[test]
        fn work_is_bounded_for_wild_inputs(
            k in 0usize..=200,
            v_k in 1e-6f64..1e3,
            t_k in -1e3f64..1e3,
            lead in -10.0f64..1e6,
            seed in proptest::collection::vec(-1e3f64..1e3, 3 * 201),
        ) {
            let (vs, rest) = seed.split_at(201);
            let (px, py) = rest.split_at(201);
            let pattern = PatternView::new(vs, px, py).unwrap();
            let alg = PreviewedZmp::new(sqd(), T, 1.6).unwrap();
            let mut out = [0.0; L + 1];
            let start = PreviewStart { k, t_k, v_k, t_now: t_k + lead };
            if let Ok(info) = alg.compute(&pattern, &start, &mut out) {
                proptest::prop_assert!(info.nodes <= 200 - k);
                proptest::prop_assert!(out.iter().all(|p| p.is_finite()));
                proptest::prop_assert!(info.end_time.is_finite());
            }
        }
    }
}
