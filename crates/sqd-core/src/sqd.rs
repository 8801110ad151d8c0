//! The Spatially Quantized Dynamics of the linear inverted pendulum (Section II.B)
//! and its local optimisation (Section II.C).
//!
//! The hip moves on the grid `x_k = dx * k` (eq 1). Between two nodes the LIPM
//! `ẍ = ω²(x − p)` (eq 3, `ω² = g / com_height`) is integrated over the variable
//! time step `Δt_k = dx / v_k` (eq 4), giving the SQD update (eq 6)
//!
//! ```text
//! v_{k+1} = v_k + ω² (x_k − p_k) dx / v_k
//! ```
//!
//! evaluated in Algorithm 1's order (`a = ω²(x_k − p_k); Δt = dx / v_k;
//! v_{k+1} = v_k + a Δt`, DESIGN.md §3 item 4) so that offline and real-time
//! results agree bit for bit.
//!
//! # Precondition of the primitives
//!
//! [`Sqd::time_step`], [`Sqd::next_speed`], [`Sqd::local_zmp`] and
//! [`Sqd::local_step`] take the node speed `v_k` (m/s) finite and `> 0`, as
//! eq 4 does, and do not check it (they are the inner loop of every
//! algorithm here). Their callers validate it: Algorithm 1
//! ([`crate::tracker`]) and the local optimisation keep `v_k >= eps`,
//! Algorithm 2 ([`crate::previewed_zmp`]) checks its start speed, and
//! [`Sqd::node_times`] checks its speeds. A violated precondition never
//! panics: `v_k = 0` gives `Δt = inf` and a NaN ZMP and speed, and
//! [`SpeedFloor::Eps`] keeps a NaN speed NaN, so the caller's finiteness
//! check sees it.

use crate::{Bounds, Error};
use core::ops::RangeInclusive;

/// Standard gravity used as the default `g` (m/s²).
pub const DEFAULT_GRAVITY: f64 = 9.81;
/// Default grid size `dx` (m), as in the paper.
pub const DEFAULT_DX: f64 = 0.001;
/// Default lowest speed `eps` (m/s), as in the paper: 0.2 s per 1 mm node.
pub const DEFAULT_EPS: f64 = 0.005;
/// Default ZMP weight `beta` of eqs 7 and 9.
pub const DEFAULT_BETA: f64 = 1.0;

/// Number of grid intervals for a walking distance: `N = floor(D/dx + 1e-9)`
/// (eq 1 with DESIGN.md §3 item 1; the `1e-9` keeps `1.5 / 0.001` at 1500).
///
/// Errors: `distance` not finite or negative, `dx` not finite or not positive.
pub fn node_count(distance: f64, dx: f64) -> Result<usize, Error> {
    whole_steps(("distance", distance), ("dx", dx), "distance / dx")
}

/// Whole steps `floor(span / step + 1e-9)` of `step > 0` in `span >= 0` (the
/// rule of [`node_count`] and [`crate::preview_gains::preview_len`], DESIGN.md
/// §3 items 1 and 8: the `1e-9` keeps exact ratios whole against rounding).
/// Each value comes with its name for the errors; `ratio` names the quotient.
///
/// Errors: `step` not finite or not positive, `span` not finite or negative,
/// or more than `u32::MAX` steps.
pub(crate) fn whole_steps(
    (span_name, span): (&'static str, f64),
    (step_name, step): (&'static str, f64),
    ratio: &'static str,
) -> Result<usize, Error> {
    Error::check_positive(step_name, step)?;
    Error::check_at_least(span_name, span, 0.0)?;
    let n = libm::floor(span / step + 1e-9);
    if n > (u32::MAX as f64) {
        return Err(Error::OutOfRange {
            name: ratio,
            value: n,
            min: 0.0,
            max: u32::MAX as f64,
            bounds: Bounds::Closed,
        });
    }
    Ok(n as usize)
}

/// Whether a speed update is floored at `eps`.
///
/// Algorithm 1 line 15 (and Algorithm 2 line 9) take `v_{k+1} = max(eq 6, eps)`;
/// eq 6 itself has no floor. The offline global problem (eq 9) must use
/// [`SpeedFloor::None`] so that the bound `v >= eps` stays a true constraint.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SpeedFloor {
    /// `v_{k+1} = max(v_k + a Δt, eps)` (Algorithm 1 line 15).
    Eps,
    /// `v_{k+1} = v_k + a Δt` (eq 6 as written).
    None,
}

/// Accepted grid sizes `dx`, m: a micrometre to a metre (the paper: 1 mm).
///
/// The ranges of [`Sqd::new`] are wide enough for any robot and planet, and
/// narrow enough that eqs 4, 6 and 8 can neither overflow nor lose all
/// precision for speeds and positions of walking.
pub const DX_RANGE: RangeInclusive<f64> = 1e-6..=1.0;
/// Accepted CoM heights `z` of eq 3, m.
pub const COM_HEIGHT_RANGE: RangeInclusive<f64> = 1e-3..=1e3;
/// Accepted ZMP weights `beta` of eqs 7 and 9 (the paper: 1).
pub const BETA_RANGE: RangeInclusive<f64> = 0.0..=1e12;
/// Accepted lowest speeds `eps`, m/s.
pub const EPS_RANGE: RangeInclusive<f64> = 1e-6..=1e3;
/// Accepted gravities `g`, m/s².
pub const G_RANGE: RangeInclusive<f64> = 1e-3..=1e3;

/// One SQD transition `k → k+1` computed by [`Sqd::local_step`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NodeStep {
    /// ZMP `p_k` chosen by the local optimisation (eq 8), m.
    pub zmp: f64,
    /// Time step `Δt_k = dx / v_k` (eq 4), s.
    pub dt: f64,
    /// Speed `v_{k+1}` (eq 6, floored according to [`SpeedFloor`]), m/s.
    pub next_speed: f64,
}

/// The validated parameters of the SQD model: grid size, `ω²`, ZMP weight and
/// lowest speed. Immutable; cheap to copy.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sqd {
    dx: f64,
    omega2: f64,
    beta: f64,
    eps: f64,
}

impl Sqd {
    /// Validates and builds the model. Each parameter must be finite and lie in
    /// its physical range ([`DX_RANGE`], [`COM_HEIGHT_RANGE`], [`BETA_RANGE`],
    /// [`EPS_RANGE`], [`G_RANGE`]), else [`Error::NonFinite`] or
    /// [`Error::OutOfRange`] naming it:
    ///
    /// - `dx`: grid size (m);
    /// - `com_height`: the constant CoM height `z` of eq 3 (m);
    /// - `beta`: ZMP weight of eqs 7 and 9;
    /// - `eps`: lowest speed (m/s);
    /// - `g`: gravity (m/s²).
    pub fn new(dx: f64, com_height: f64, beta: f64, eps: f64, g: f64) -> Result<Self, Error> {
        Error::check_range("dx", dx, &DX_RANGE)?;
        Error::check_range("com_height", com_height, &COM_HEIGHT_RANGE)?;
        Error::check_range("beta", beta, &BETA_RANGE)?;
        Error::check_range("eps", eps, &EPS_RANGE)?;
        Error::check_range("g", g, &G_RANGE)?;
        Ok(Self {
            dx,
            omega2: g / com_height,
            beta,
            eps,
        })
    }

    /// Grid size `dx` (m).
    pub fn dx(&self) -> f64 {
        self.dx
    }

    /// `ω² = g / com_height` of eq 3 (1/s²).
    pub fn omega2(&self) -> f64 {
        self.omega2
    }

    /// ZMP weight `beta` of eqs 7 and 9.
    pub fn beta(&self) -> f64 {
        self.beta
    }

    /// Lowest speed `eps` (m/s).
    pub fn eps(&self) -> f64 {
        self.eps
    }

    /// The same model with the ZMP weight `β · factor`; `factor` in `[0, 1]`
    /// keeps `β` inside [`BETA_RANGE`] (the terminal ramp, `terminal_ramp.rs`).
    pub(crate) fn with_beta_factor(&self, factor: f64) -> Self {
        Self {
            beta: self.beta * factor,
            ..*self
        }
    }

    /// Hip position of node `k`: `x_k = dx * k` (eq 1), m.
    pub fn position(&self, k: usize) -> f64 {
        self.dx * k as f64
    }

    /// Time step `Δt_k = dx / v_k` (eq 4), s, for `speed` `v_k` (m/s, finite
    /// and `> 0`: the module's precondition; `0` gives `inf`).
    pub fn time_step(&self, speed: f64) -> f64 {
        self.dx / speed
    }

    /// Node times of eq 4: `t_0 = 0`, `t_{k+1} = t_k + dx / v_k` (DESIGN.md §3
    /// item 4).
    ///
    /// - `v`: speeds `v_0..v_N`, length `N + 1` (m/s), finite and `> 0`;
    /// - `t`: output node times `t_0..t_N`, length `N + 1` (s).
    ///
    /// Errors: a length mismatch, an empty `v`, or a speed that is not finite
    /// and positive, named `v`: [`Error::NonFinite`] with the node index of
    /// the first non-finite speed, else [`Error::OutOfRange`] with the first
    /// speed `<= 0` as its value (that error has no index field).
    pub fn node_times(&self, v: &[f64], t: &mut [f64]) -> Result<(), Error> {
        if v.is_empty() {
            return Err(Error::TooFewNodes {
                name: "v",
                min: 1,
                got: 0,
            });
        }
        Error::check_len("t", v.len(), t.len())?;
        Error::check_all_finite("v", v)?;
        if let Some(&bad) = v.iter().find(|&&s| s <= 0.0) {
            return Err(Error::OutOfRange {
                name: "v",
                value: bad,
                min: 0.0,
                max: f64::INFINITY,
                bounds: Bounds::Open,
            });
        }
        let mut time = 0.0;
        for (tk, &vk) in t.iter_mut().zip(v.iter()) {
            *tk = time;
            time += self.time_step(vk);
        }
        Ok(())
    }

    /// The SQD update, eq 6, in Algorithm 1's order: `v_k + ω²(x_k − p_k) dx / v_k`
    /// (m/s), at hip position `x` (`x_k`, m) with ZMP `zmp` (`p_k`, m) and
    /// speed `speed` (`v_k`, m/s, finite and `> 0`: the module's precondition).
    pub fn next_speed(&self, x: f64, zmp: f64, speed: f64) -> f64 {
        let a = self.omega2 * (x - zmp);
        speed + a * self.time_step(speed)
    }

    /// The local optimisation, eq 8: the ZMP `p_k` minimising eq 7,
    /// `(v_{k+1} − v_cmd)² + β (p_k − p_cmd)²`, with `v_{k+1}` from eq 6:
    ///
    /// ```text
    /// p_k = (β p_cmd − A (B − v_cmd)) / (β + A²),
    /// A = −(dx / v_k) ω²,   B = (dx / v_k) ω² x_k + v_k.
    /// ```
    ///
    /// `x` is `x_k` (m), `speed` is `v_k` (m/s, finite and `> 0`: the
    /// module's precondition; `0` gives NaN), `v_cmd` m/s, `p_cmd` m; the
    /// result is in m.
    pub fn local_zmp(&self, x: f64, speed: f64, v_cmd: f64, p_cmd: f64) -> f64 {
        let c = self.dx / speed * self.omega2;
        let a = -c;
        let b = c * x + speed;
        (self.beta * p_cmd - a * (b - v_cmd)) / (self.beta + a * a)
    }

    /// One transition of node `k` with speed `speed` (`v_k`, m/s, finite and
    /// `> 0`: the module's precondition) and commands `v_cmd` (m/s), `p_cmd`
    /// (m): the ZMP of eq 8, `Δt_k` of eq 4 and `v_{k+1}` of eq 6 (Algorithm 1
    /// lines 7–16), floored as `floor` says. The floor keeps a NaN speed NaN
    /// (unlike `f64::max`), so a violated precondition shows in `next_speed`.
    pub fn local_step(
        &self,
        k: usize,
        speed: f64,
        v_cmd: f64,
        p_cmd: f64,
        floor: SpeedFloor,
    ) -> NodeStep {
        let x = self.position(k);
        let zmp = self.local_zmp(x, speed, v_cmd, p_cmd);
        let dt = self.time_step(speed);
        let raw = self.next_speed(x, zmp, speed);
        let next_speed = match floor {
            // max(raw, eps) for every finite or infinite `raw`; a NaN `raw`
            // fails the comparison and stays NaN (`f64::max` would give eps).
            SpeedFloor::Eps => {
                if raw < self.eps {
                    self.eps
                } else {
                    raw
                }
            }
            SpeedFloor::None => raw,
        };
        NodeStep {
            zmp,
            dt,
            next_speed,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn model() -> Sqd {
        Sqd::new(0.001, 0.8, 1.0, 0.005, 9.81).unwrap()
    }

    #[test]
    fn node_count_follows_the_design_rounding() {
        assert_eq!(node_count(1.5, 0.001), Ok(1500));
        assert_eq!(node_count(0.3, 0.1), Ok(3)); // 0.3/0.1 = 2.9999999999999996
        assert!(matches!(
            node_count(1.0, 0.0),
            Err(Error::OutOfRange { name: "dx", .. })
        ));
        assert!(matches!(
            node_count(f64::NAN, 0.001),
            Err(Error::NonFinite {
                name: "distance",
                ..
            })
        ));
    }

    #[test]
    fn eq6_matches_the_lipm_acceleration_times_the_spatial_step() {
        let m = model();
        // Independent evaluation: Δv = ẍ Δt with ẍ = g/z (x − p), Δt = dx / v.
        let (x, p, v) = (0.3, 0.25, 0.4);
        let expected = v + 9.81 / 0.8 * (x - p) * (0.001 / v);
        assert!((m.next_speed(x, p, v) - expected).abs() < 1e-15);
    }

    #[test]
    fn eq8_is_the_minimiser_of_eq7() {
        let m = model();
        let cost = |x: f64, v: f64, vc: f64, pc: f64, p: f64| {
            let vn = m.next_speed(x, p, v);
            (vn - vc).powi(2) + m.beta() * (p - pc).powi(2)
        };
        for &(x, v, vc, pc) in &[
            (0.0, 0.005, 0.01, 0.0),
            (0.25, 0.5, 0.45, 0.5),
            (1.2, 0.3, 0.2, 1.0),
        ] {
            let p = m.local_zmp(x, v, vc, pc);
            let j0 = cost(x, v, vc, pc, p);
            for h in [1e-3, 1e-4, -1e-3, -1e-4] {
                assert!(cost(x, v, vc, pc, p + h) > j0, "p + {h} is not worse");
            }
        }
    }

    #[test]
    fn the_eps_floor_is_applied_only_when_asked() {
        let m = model();
        // Far behind the ZMP at low speed: eq 6 goes negative.
        let s = m.local_step(0, 0.005, 0.005, 0.5, SpeedFloor::None);
        assert!(s.next_speed < 0.005);
        let s = m.local_step(0, 0.005, 0.005, 0.5, SpeedFloor::Eps);
        assert_eq!(s.next_speed, 0.005);
    }

    #[test]
    fn a_speed_outside_the_precondition_stays_visible_through_the_floor() {
        let m = model();
        // v_k = 0: Δt = dx / 0 = inf and eq 8 divides inf by inf.
        for floor in [SpeedFloor::Eps, SpeedFloor::None] {
            for speed in [0.0, f64::NAN] {
                let s = m.local_step(5, speed, 0.3, 0.1, floor);
                assert!(s.zmp.is_nan(), "{speed} {floor:?}: {s:?}");
                assert!(s.next_speed.is_nan(), "{speed} {floor:?}: {s:?}");
            }
        }
        assert_eq!(m.time_step(0.0), f64::INFINITY);
        assert!(m.local_zmp(0.1, 0.0, 0.3, 0.1).is_nan());
        assert!(m.next_speed(0.1, 0.1, 0.0).is_nan());
        // The floor is still max(raw, eps) for every other raw speed.
        let s = m.local_step(0, 0.005, 0.005, 0.5, SpeedFloor::Eps);
        assert_eq!(s.next_speed, m.eps());
        let s = m.local_step(300, 0.4, 0.45, 0.3, SpeedFloor::Eps);
        let raw = m
            .local_step(300, 0.4, 0.45, 0.3, SpeedFloor::None)
            .next_speed;
        assert_eq!(s.next_speed, raw.max(m.eps()));
    }

    #[test]
    fn node_times_accumulate_eq4() {
        let m = model();
        let mut t = [0.0; 3];
        m.node_times(&[0.005, 0.01, 0.5], &mut t).unwrap();
        // dx / v: 0.2 s then 0.1 s; the last speed only starts the next interval.
        assert_eq!(t[0], 0.0);
        assert!((t[1] - 0.2).abs() < 1e-15 && (t[2] - 0.3).abs() < 1e-15);
        assert_eq!(
            m.node_times(&[0.005, -0.25, 0.5], &mut t),
            Err(Error::OutOfRange {
                name: "v",
                value: -0.25,
                min: 0.0,
                max: f64::INFINITY,
                bounds: Bounds::Open
            })
        );
        assert_eq!(
            m.node_times(&[0.005, 0.1, f64::NAN], &mut t),
            Err(Error::NonFinite {
                name: "v",
                index: 2
            })
        );
        assert!(matches!(
            m.node_times(&[0.005, 0.5], &mut t),
            Err(Error::LengthMismatch { name: "t", .. })
        ));
    }

    #[test]
    fn bad_parameters_are_named() {
        assert!(matches!(
            Sqd::new(0.001, 0.0, 1.0, 0.005, 9.81),
            Err(Error::OutOfRange {
                name: "com_height",
                ..
            })
        ));
        assert!(matches!(
            Sqd::new(0.001, 0.8, 1.0, -1.0, 9.81),
            Err(Error::OutOfRange { name: "eps", .. })
        ));
        assert!(matches!(
            Sqd::new(f64::INFINITY, 0.8, 1.0, 0.005, 9.81),
            Err(Error::NonFinite { name: "dx", .. })
        ));
    }
}
