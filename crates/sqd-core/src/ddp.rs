//! The global problem of eq 9 solved by control-limited Differential Dynamic
//! Programming (Tassa, Mansard, Todorov, "Control-limited differential dynamic
//! programming", ICRA 2014): the offline spatial walking pattern `{p*_k, v*_k}`
//! (eq 10) of the paper's Fig. 4 ("thin" lines).
//!
//! # The problem (DESIGN.md §3 item 6)
//!
//! ```text
//! minimise over p_0..p_{N-1}
//!     J_G = Σ_{k=0..N} (v_k − v_cmd_k)² + β Σ_{k=0..N-1} (p_k − p_cmd_k)²
//! subject to v_0 = eps,
//!     v_{k+1} = v_k + ω² (x_k − p_k) dx / v_k     (eq 6, no floor),
//!     v_k >= eps for k = 1..N                      (a true constraint).
//! ```
//!
//! # An extension: keeping the ZMP inside the planned support region
//!
//! Eq 9 does not bound `p`: with the paper's staircase command and β = 1, the
//! ZMP it plans for a heel-strike/toe-off walk sits at the foot centres
//! through each heel/toe double support, where only the rear toe and the
//! front heel edges carry the robot ([`crate::support_region`]).
//! [`optimize_pattern_within`] adds, for given bounds `lo_k <= hi_k`,
//!
//! ```text
//! J_S = J_G + w Σ_{k=0..N-1} d(p_k)²,   d(p) = p − hi_k if p > hi_k, lo_k − p if p < lo_k, 0 inside,
//! ```
//!
//! an exterior quadratic penalty: where the eq 9 solution is inside the
//! bounds it is unchanged; elsewhere a large `w` keeps `p` within about
//! `|∂J_G/∂p| / (2w)` of them. `d²` is C¹ with a Hessian that jumps at the
//! bounds, which the Newton steps and the line search below handle as they
//! are (convergence is still to the tolerance: the built-in robot's walk at
//! `w = 1000` m⁻² converges in 66 iterations, against 8 for eq 9). Its derivatives
//! have the form of the β term with `hi_k` or `lo_k` for `p_cmd_k`.
//!
//! # The exact change of variables that turns the state bound into a control box
//!
//! Take the control of stage `k` to be the next speed, `u_k = v_{k+1}`. The
//! dynamics become `v_{k+1} = u_k`, and eq 6 inverted (bijective for `v_k > 0`)
//! recovers the ZMP,
//!
//! ```text
//! p_k = x_k − (u_k − v_k) v_k / (ω² dx),
//! ```
//!
//! so the stage cost is a function `ℓ_k(v_k, u_k) = (v_k − v_cmd_k)² + β (p_k(v_k, u_k) − p_cmd_k)²`,
//! the terminal cost is `(v_N − v_cmd_N)²`, and the state bound `v_{k+1} >= eps`
//! is exactly the control bound `u_k >= eps`. No clamp enters the dynamics:
//! the problem solved is eq 9 itself, and control-limited DDP treats the bound
//! with its box QP. In this scalar case the box QP `min_δ ½ Q̃_uu δ² + Q_u δ,
//! u_k + δ >= eps` has the closed-form solution `δ = max(−Q_u/Q̃_uu, eps − u_k)`;
//! at a clamped stage the feedback gain is zero (Tassa et al.'s rule for the
//! clamped rows), at a free stage it is `−Q_ux / Q̃_uu`. As in Tassa et al.'s
//! projected-Newton box QP, a control already at its bound with the gradient
//! pushing into it (`u_k = eps`, `Q_u >= 0`) is clamped before any curvature
//! is needed, so a negative `Q_uu` there does not force regularisation. Since
//! the new dynamics are linear, DDP and iLQR coincide and each backward pass is
//! a Newton step on the free controls.
//!
//! # Algorithm
//!
//! Backward pass with Levenberg–Marquardt regularisation `Q̃_uu = Q_uu + μ`
//! (the increase/decrease schedule of Tassa, Erez, Todorov 2012: `μ` grows when
//! `Q̃_uu` is not positive or the line search fails — at least past the
//! curvature deficit found — and shrinks after each accepted step), a forward
//! pass that projects the controls onto `u >= eps` (the feasible set of the box
//! QP), and a backtracking line search `α = 1, ½, ¼, …` with the Armijo-type
//! acceptance `J − J(α) >= c·ΔV(α)`, where `ΔV(α) = −(α Σ k Q_u + ½ α² Σ k² Q_uu)`
//! is the reduction predicted by the quadratic model. The iteration count, the
//! line-search trials and the regularisation are all bounded.
//!
//! The solver stops with [`DdpStatus::Converged`] when the predicted reduction
//! of a full step is `<= tol · (1 + J)` with the regularisation at or below
//! `mu_min`; a small prediction under a larger `μ` is confirmed by an
//! unregularised backward pass first (a regularised step underestimates the
//! Newton decrement). That last step is still tried once at `α = 1`. The
//! first-order optimality residual of the result is reported in
//! [`DdpResult::residual`].
//!
//! The default start is the local optimisation (eq 8 with the floored eq 6),
//! whose speeds always satisfy the bound; its ZMP is then recovered by eq 6
//! inverted, so the start is feasible for eq 9 by construction.

use crate::local_optimization::{check_commands, local_optimization};
use crate::sqd::Sqd;
use crate::{Bounds, Error};

/// Settings of the DDP solver. Every field has a unit-free default.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DdpSettings {
    /// Largest number of iterations (backward pass + line search). Default 200.
    pub max_iter: usize,
    /// Convergence tolerance on the predicted relative reduction of a full step:
    /// converged when `ΔV(1) <= tol · (1 + J)`. Default `1e-10`.
    pub tol: f64,
    /// Initial Levenberg–Marquardt regularisation `μ` added to `Q_uu`
    /// (units of the cost per (m/s)²). Default `0` (a pure Newton step first).
    pub mu_init: f64,
    /// Smallest non-zero `μ`; below it `μ` is set to 0. Default `1e-6`.
    pub mu_min: f64,
    /// Largest `μ`: the solver gives up ([`DdpStatus::LineSearchFailed`]) when
    /// no step is accepted below it. Default `1e10`.
    pub mu_max: f64,
    /// Base factor of the `μ` increase/decrease schedule (`> 1`). Default 1.6.
    pub mu_factor: f64,
    /// Armijo-type acceptance ratio `c` of the line search, in `(0, 1)`.
    /// Default `1e-4`.
    pub armijo: f64,
    /// Number of line-search trials `α = 1, ½, …` before `μ` is increased.
    /// Default 12.
    pub max_line_search: usize,
}

impl Default for DdpSettings {
    fn default() -> Self {
        Self {
            max_iter: 200,
            tol: 1e-10,
            mu_init: 0.0,
            mu_min: 1e-6,
            mu_max: 1e10,
            mu_factor: 1.6,
            armijo: 1e-4,
            max_line_search: 12,
        }
    }
}

impl DdpSettings {
    fn validate(&self) -> Result<(), Error> {
        Error::check_positive("tol", self.tol)?;
        Error::check_at_least("mu_init", self.mu_init, 0.0)?;
        Error::check_positive("mu_min", self.mu_min)?;
        Error::check_at_least("mu_max", self.mu_max, self.mu_min)?;
        Error::check_finite("mu_factor", self.mu_factor)?;
        if self.mu_factor <= 1.0 {
            return Err(Error::OutOfRange {
                name: "mu_factor",
                value: self.mu_factor,
                min: 1.0,
                max: f64::INFINITY,
                bounds: Bounds::Open,
            });
        }
        Error::check_finite("armijo", self.armijo)?;
        if self.armijo <= 0.0 || self.armijo >= 1.0 {
            return Err(Error::OutOfRange {
                name: "armijo",
                value: self.armijo,
                min: 0.0,
                max: 1.0,
                bounds: Bounds::Open,
            });
        }
        if self.max_line_search == 0 {
            return Err(Error::OutOfRange {
                name: "max_line_search",
                value: 0.0,
                min: 1.0,
                max: f64::INFINITY,
                bounds: Bounds::Closed,
            });
        }
        Ok(())
    }
}

/// How a DDP run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DdpStatus {
    /// The predicted reduction of a full step fell below `tol · (1 + J)`.
    Converged,
    /// `max_iter` iterations were done without convergence.
    MaxIterations,
    /// No step was accepted even at the largest regularisation `mu_max`.
    LineSearchFailed,
    /// The backward pass produced a non-finite value (overflow); the result is
    /// the last finite iterate.
    NonFinite,
}

/// The outcome of a DDP run. The pattern itself is in the [`DdpWorkspace`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DdpResult {
    /// How the run ended.
    pub status: DdpStatus,
    /// `J_G` of eq 9 at the result (plus the support term of
    /// [`optimize_pattern_within`], when given).
    pub cost: f64,
    /// Number of iterations done (backward passes followed by a line search).
    pub iterations: usize,
    /// First-order optimality residual: the infinity norm of the gradient of
    /// the Lagrangian of eq 9 with respect to the decision variables `p`,
    /// `‖∇_p J_G − Σ_k ν_k ∇_p v_k‖_∞`, with multipliers `ν_k = max(∂J/∂v_k, 0)`
    /// at the active bounds `v_k = eps` and `ν_k = 0` elsewhere (so a wrong-sign
    /// multiplier counts as a violation). Units: cost per metre.
    ///
    /// Here `∂J/∂v_k` is the gradient of `J_G` in the speed variables, which
    /// is the bound's multiplier. The gradient in `p` carries the eq 6
    /// sensitivity `∂v/∂p`, a product of the factors `2 − v_{k+1}/v_k` along
    /// the grid: on plans that brake hard at low speed it can be huge (even
    /// `+inf`) at a point whose speed-space gradient is tiny. On the Fig. 4
    /// problem it is about `1e-10`.
    pub residual: f64,
    /// Number of nodes `k = 1..N` where the bound `v_k >= eps` is active.
    pub active_bounds: usize,
}

/// What the observer of [`optimize_pattern_observed`] sees after each iteration.
#[derive(Debug, Clone, Copy)]
pub struct DdpIteration<'a> {
    /// Iteration number, from 1.
    pub iteration: usize,
    /// `J_G` of the current (accepted) iterate.
    pub cost: f64,
    /// Whether the line search accepted a step in this iteration.
    pub accepted: bool,
    /// Step size `α` of the accepted step (0 when none was accepted).
    pub step: f64,
    /// Regularisation `μ` used by the backward pass of this iteration.
    pub mu: f64,
    /// Reduction predicted by the quadratic model for a full step, `ΔV(1)`.
    pub expected_reduction: f64,
    /// Speeds `v_0..v_N` of the current iterate (m/s), length `N + 1`.
    pub v: &'a [f64],
}

/// Caller-owned memory of the DDP solver, carved out of one `f64` buffer of
/// length [`DdpWorkspace::required_len`]`(N)`. After a solve it holds the
/// pattern: [`DdpWorkspace::v`] (`N + 1` speeds) and [`DdpWorkspace::p`]
/// (`N` ZMP positions).
#[derive(Debug)]
pub struct DdpWorkspace<'a> {
    v: &'a mut [f64],
    v_trial: &'a mut [f64],
    p: &'a mut [f64],
    k_ff: &'a mut [f64],
    k_fb: &'a mut [f64],
}

impl<'a> DdpWorkspace<'a> {
    /// Length of the buffer for `n` grid intervals (`N + 1` nodes):
    /// `5 N + 2` (`v` and a trial `v` of `N + 1`, `p`, feed-forward and
    /// feedback gains of `N` each).
    pub const fn required_len(n: usize) -> usize {
        n.saturating_mul(5).saturating_add(2)
    }

    /// Splits `buffer` (length exactly [`DdpWorkspace::required_len`]`(n)`)
    /// into the workspace of a problem with `n >= 1` intervals.
    pub fn new(buffer: &'a mut [f64], n: usize) -> Result<Self, Error> {
        if n < 1 {
            return Err(Error::TooFewNodes {
                name: "workspace",
                min: 2,
                got: n + 1,
            });
        }
        Error::check_len("workspace", Self::required_len(n), buffer.len())?;
        let (v, rest) = buffer.split_at_mut(n + 1);
        let (v_trial, rest) = rest.split_at_mut(n + 1);
        let (p, rest) = rest.split_at_mut(n);
        let (k_ff, k_fb) = rest.split_at_mut(n);
        Ok(Self {
            v,
            v_trial,
            p,
            k_ff,
            k_fb,
        })
    }

    /// Number of grid intervals `N` this workspace is sized for.
    pub fn intervals(&self) -> usize {
        self.p.len()
    }

    /// Speeds `v_0..v_N` of the last solve (m/s), length `N + 1`.
    pub fn v(&self) -> &[f64] {
        self.v
    }

    /// ZMP `p_0..p_{N-1}` of the last solve (m), length `N`.
    pub fn p(&self) -> &[f64] {
        self.p
    }
}

/// The support-region term of [`optimize_pattern_within`]: bounds
/// `lo_k <= hi_k` (m) on the ZMP `p_k`, `k = 0..N-1` (length `N` each), and
/// the weight `w` (per m², in `(0, 1e12]`, the range of β) of the squared
/// excursion (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ZmpSupport<'a> {
    /// Lower bounds `lo_k` (m), length `N`.
    pub lo: &'a [f64],
    /// Upper bounds `hi_k` (m), length `N`, `>= lo_k`.
    pub hi: &'a [f64],
    /// Weight `w` of the squared excursion (per m², in `(0, 1e12]`).
    pub weight: f64,
}

/// Largest [`ZmpSupport::weight`]: the upper bound of β
/// ([`crate::sqd::BETA_RANGE`]), so that no plausible excursion overflows the
/// cost (which would be reported as an infeasible start).
pub const MAX_SUPPORT_WEIGHT: f64 = *crate::sqd::BETA_RANGE.end();

impl ZmpSupport<'_> {
    fn validate(&self, n: usize) -> Result<(), Error> {
        Error::check_len("support.lo", n, self.lo.len())?;
        Error::check_len("support.hi", n, self.hi.len())?;
        Error::check_all_finite("support.lo", self.lo)?;
        Error::check_all_finite("support.hi", self.hi)?;
        Error::check_positive("support.weight", self.weight)?;
        if self.weight > MAX_SUPPORT_WEIGHT {
            return Err(Error::OutOfRange {
                name: "support.weight",
                value: self.weight,
                min: 0.0,
                max: MAX_SUPPORT_WEIGHT,
                bounds: Bounds::OpenClosed,
            });
        }
        for (&lo, &hi) in self.lo.iter().zip(self.hi) {
            Error::check_at_least("support.hi", hi, lo)?;
        }
        Ok(())
    }
}

/// Stage `k` of eq 9 in the variables `(v_k, u_k = v_{k+1})`.
#[derive(Debug, Clone, Copy)]
struct Stage {
    /// `1 / (ω² dx)` (s²/m).
    inv_c: f64,
    beta: f64,
    x: f64,
    p_cmd: f64,
    v_cmd: f64,
    /// `(lo_k, hi_k, w)` of the support penalty, if any.
    support: Option<(f64, f64, f64)>,
}

/// The stage cost and its first and second derivatives.
#[derive(Debug, Clone, Copy)]
struct StageDerivatives {
    l_v: f64,
    l_u: f64,
    l_vv: f64,
    l_uu: f64,
    l_uv: f64,
}

impl Stage {
    /// ZMP of eq 6 inverted: `p = x − (u − v) v / (ω² dx)`.
    fn zmp(&self, v: f64, u: f64) -> f64 {
        self.x - (u - v) * v * self.inv_c
    }

    /// The excursion of `p` out of `[lo, hi]` (0 inside) and the weight.
    fn excursion(&self, p: f64) -> (f64, f64) {
        match self.support {
            Some((lo, _, w)) if p < lo => (p - lo, w),
            Some((_, hi, w)) if p > hi => (p - hi, w),
            _ => (0.0, 0.0),
        }
    }

    fn cost(&self, v: f64, u: f64) -> f64 {
        let dv = v - self.v_cmd;
        let p = self.zmp(v, u);
        let e = p - self.p_cmd;
        let (s, w) = self.excursion(p);
        dv * dv + self.beta * e * e + w * s * s
    }

    fn derivatives(&self, v: f64, u: f64) -> StageDerivatives {
        let p = self.zmp(v, u);
        let p_v = (2.0 * v - u) * self.inv_c;
        let p_u = -v * self.inv_c;
        let mut d = StageDerivatives {
            l_v: 2.0 * (v - self.v_cmd),
            l_u: 0.0,
            l_vv: 2.0,
            l_uu: 0.0,
            l_uv: 0.0,
        };
        let (s, w) = self.excursion(p);
        for (weight, e) in [(self.beta, p - self.p_cmd), (w, s)] {
            // A term weight · e² with e = p − const: p_vv = 2/c, p_uv = −1/c, p_uu = 0.
            let b2 = 2.0 * weight;
            d.l_v += b2 * e * p_v;
            d.l_u += b2 * e * p_u;
            d.l_vv += b2 * (p_v * p_v + 2.0 * e * self.inv_c);
            d.l_uu += b2 * p_u * p_u;
            d.l_uv += b2 * (p_u * p_v - e * self.inv_c);
        }
        d
    }
}

/// The data of eq 9: the model and the commands on the grid.
struct Problem<'a> {
    sqd: Sqd,
    c: f64,
    inv_c: f64,
    p_cmd: &'a [f64],
    v_cmd: &'a [f64],
    support: Option<ZmpSupport<'a>>,
}

impl Problem<'_> {
    fn n(&self) -> usize {
        self.p_cmd.len() - 1
    }

    fn stage(&self, k: usize) -> Stage {
        Stage {
            inv_c: self.inv_c,
            beta: self.sqd.beta(),
            x: self.sqd.position(k),
            p_cmd: self.p_cmd[k],
            v_cmd: self.v_cmd[k],
            support: self.support.map(|s| (s.lo[k], s.hi[k], s.weight)),
        }
    }

    fn terminal_v_cmd(&self) -> f64 {
        self.v_cmd[self.n()]
    }

    /// `J_G` of speeds `v` (length `N + 1`).
    fn cost(&self, v: &[f64]) -> f64 {
        let mut total = 0.0;
        for (k, w) in v.windows(2).enumerate() {
            total += self.stage(k).cost(w[0], w[1]);
        }
        let dv = v[self.n()] - self.terminal_v_cmd();
        total + dv * dv
    }
}

/// After a failed backward pass `μ` is raised at least to this multiple of the
/// curvature deficit `−Q_uu` found, rather than only by the schedule.
const DEFICIT_MARGIN: f64 = 1.5;

/// Outcome of a backward pass.
enum Backward {
    /// The predicted-reduction terms `(Σ k Q_u, ½ Σ k² Q_uu)` of the true
    /// quadratic model under the new policy.
    Done(f64, f64),
    /// `Q_uu + μ <= 0` at some stage: `μ` must exceed the given `−Q_uu` there.
    NotConvex(f64),
    /// A non-finite value appeared.
    NonFinite,
}

/// The backward pass with pivot `Q̃_uu = Q_uu + μ`; the value recursion uses
/// Tassa et al.'s form with the true `Q_uu`, valid for any gains.
fn backward_pass(problem: &Problem<'_>, ws: &mut DdpWorkspace<'_>, mu: f64) -> Backward {
    let n = problem.n();
    let eps = problem.sqd.eps();
    let v = &*ws.v;
    let mut v_x = 2.0 * (v[n] - problem.terminal_v_cmd());
    let mut v_xx = 2.0;
    let mut d1 = 0.0;
    let mut d2 = 0.0;
    let stages = v
        .windows(2)
        .zip(ws.k_ff.iter_mut().zip(ws.k_fb.iter_mut()))
        .enumerate()
        .rev();
    for (k, (w, (k_ff, k_fb))) in stages {
        let (vk, uk) = (w[0], w[1]);
        let d = problem.stage(k).derivatives(vk, uk);
        let q_u = d.l_u + v_x;
        let q_uu = d.l_uu + v_xx;
        // Gains and the value recursion `V_x = Q_x + K Q_uu k + K Q_u + Q_ux k`,
        // `V_xx = Q_xx + K Q_uu K + 2 K Q_ux`, in closed form per case.
        let (kff, kfb) = if uk <= eps && q_u >= 0.0 {
            // At the bound with the gradient pushing into it: clamped whatever
            // the curvature (the projected-Newton active set of the box QP).
            v_x = d.l_v;
            v_xx = d.l_vv;
            (0.0, 0.0)
        } else {
            let pivot = q_uu + mu;
            if pivot.is_nan() {
                return Backward::NonFinite;
            }
            if pivot <= 0.0 {
                return Backward::NotConvex(-q_uu);
            }
            let inv = 1.0 / pivot;
            // Closed-form box QP: δ = max(−Q_u/Q̃_uu, eps − u); zero gain when clamped.
            let free = -q_u * inv;
            if uk + free < eps {
                let kff = eps - uk;
                v_x = d.l_v + d.l_uv * kff;
                v_xx = d.l_vv;
                (kff, 0.0)
            } else {
                // With k = −Q_u/Q̃_uu, K = −Q_ux/Q̃_uu and Q̃_uu = Q_uu + μ:
                // K Q_uu K + 2 K Q_ux = −Q_ux² r, K Q_uu k + K Q_u + Q_ux k = −Q_ux Q_u r,
                // r = (Q̃_uu + μ)/Q̃_uu² (so r = 1/Q_uu without regularisation).
                let r = inv * (1.0 + mu * inv);
                v_x = d.l_v - d.l_uv * q_u * r;
                v_xx = d.l_vv - d.l_uv * d.l_uv * r;
                (free, -d.l_uv * inv)
            }
        };
        *k_ff = kff;
        *k_fb = kfb;
        d1 += kff * q_u;
        d2 += 0.5 * kff * kff * q_uu;
    }
    if d1.is_finite() && d2.is_finite() && v_x.is_finite() && v_xx.is_finite() {
        Backward::Done(d1, d2)
    } else {
        Backward::NonFinite
    }
}

/// Rolls the policy out with step `alpha` into `ws.v_trial`; returns its cost.
fn forward_pass(problem: &Problem<'_>, ws: &mut DdpWorkspace<'_>, alpha: f64) -> f64 {
    let eps = problem.sqd.eps();
    let mut vt = ws.v[0];
    ws.v_trial[0] = vt;
    let mut total = 0.0;
    let stages =
        ws.v.windows(2)
            .zip(ws.k_ff.iter().zip(ws.k_fb.iter()))
            .zip(ws.v_trial[1..].iter_mut())
            .enumerate();
    for (k, ((w, (&kff, &kfb)), next)) in stages {
        let u = w[1] + alpha * kff + kfb * (vt - w[0]);
        // Projection onto the control box u >= eps of the box QP (NaN stays NaN
        // and makes the trial's cost NaN, so it is rejected).
        let u = if u < eps { eps } else { u };
        *next = u;
        total += problem.stage(k).cost(vt, u);
        vt = u;
    }
    let dv = vt - problem.terminal_v_cmd();
    total + dv * dv
}

/// The first-order residual of [`DdpResult::residual`] and the number of active bounds.
fn optimality_residual(problem: &Problem<'_>, v: &[f64]) -> (f64, usize) {
    let n = problem.n();
    let eps = problem.sqd.eps();
    let mut norm: f64 = 0.0;
    let mut active = 0;
    // Adjoint sweep: s_k = r_k + a_{k+1} s_{k+1}, ∂L/∂p_k = b_k s_k, with
    // r_k the projected gradient of J wrt u_k = v_{k+1}, a_k = ∂v_{k+1}/∂v_k
    // = 2 − v_{k+1}/v_k and b_k = ∂v_{k+1}/∂p_k = −ω² dx / v_k.
    let mut s = 0.0;
    let mut a_next = 0.0;
    let mut l_v_next = 2.0 * (v[n] - problem.terminal_v_cmd());
    for k in (0..n).rev() {
        let (vk, uk) = (v[k], v[k + 1]);
        let d = problem.stage(k).derivatives(vk, uk);
        let g = d.l_u + l_v_next;
        let r = if uk <= eps {
            active += 1;
            g.min(0.0)
        } else {
            g
        };
        s = r + a_next * s;
        norm = norm.max((problem.c / vk * s).abs());
        a_next = 2.0 - uk / vk;
        l_v_next = d.l_v;
    }
    (norm, active)
}

/// Rolls eq 6 (no floor) out from `v_0 = eps` with the ZMP `p_init` into `v`.
fn rollout(problem: &Problem<'_>, p_init: &[f64], v: &mut [f64]) -> Result<(), Error> {
    let sqd = &problem.sqd;
    let eps = sqd.eps();
    v[0] = eps;
    for k in 0..problem.n() {
        let next = sqd.next_speed(sqd.position(k), p_init[k], v[k]);
        if next.is_nan() || next < eps || next.is_infinite() {
            return Err(Error::InfeasibleStart {
                name: "p_init",
                node: k + 1,
                speed: next,
                eps,
            });
        }
        v[k + 1] = next;
    }
    Ok(())
}

/// Solves eq 9 by control-limited DDP; see [`optimize_pattern_observed`].
pub fn optimize_pattern(
    sqd: &Sqd,
    p_cmd: &[f64],
    v_cmd: &[f64],
    p_init: Option<&[f64]>,
    settings: &DdpSettings,
    ws: &mut DdpWorkspace<'_>,
) -> Result<DdpResult, Error> {
    optimize_pattern_observed(sqd, p_cmd, v_cmd, p_init, settings, ws, |_| {})
}

/// Solves eq 9 by control-limited DDP, calling `observer` after every iteration.
///
/// - `sqd`: the model (`dx`, `ω²`, `β`, `eps`);
/// - `p_cmd`: commanded ZMP, length `N + 1` (m); `p_cmd_N` is not used by eq 9;
/// - `v_cmd`: commanded speed, length `N + 1` (m/s);
/// - `p_init`: initial ZMP guess, length `N` (m), whose eq 6 rollout from
///   `v_0 = eps` must keep `v >= eps`; `None` starts from the local
///   optimisation ([`local_optimization`], always feasible);
/// - `ws`: the workspace of `N` intervals; on return it holds the pattern
///   ([`DdpWorkspace::v`], [`DdpWorkspace::p`]) — the last accepted iterate
///   whatever the status. `p` is eq 6 inverted, so an eq 6 rollout of `p`
///   reproduces `v` to rounding.
///
/// Errors (bad input only; how the run ended is [`DdpResult::status`]): fewer
/// than 2 nodes, length mismatches (also against the workspace), non-finite
/// commands or guess, invalid settings, and [`Error::InfeasibleStart`] for a
/// `p_init` whose rollout violates `v >= eps` or overflows.
pub fn optimize_pattern_observed<F: FnMut(&DdpIteration<'_>)>(
    sqd: &Sqd,
    p_cmd: &[f64],
    v_cmd: &[f64],
    p_init: Option<&[f64]>,
    settings: &DdpSettings,
    ws: &mut DdpWorkspace<'_>,
    observer: F,
) -> Result<DdpResult, Error> {
    solve(sqd, p_cmd, v_cmd, None, p_init, settings, ws, observer)
}

/// Solves eq 9 with the support-region term (module docs) by control-limited
/// DDP: the arguments and the outcome as for [`optimize_pattern`], plus
/// `support` (validated: lengths `N`, finite, `lo <= hi`, weight `> 0`). The
/// reported cost and residual are those of the extended problem.
pub fn optimize_pattern_within(
    sqd: &Sqd,
    p_cmd: &[f64],
    v_cmd: &[f64],
    support: ZmpSupport<'_>,
    p_init: Option<&[f64]>,
    settings: &DdpSettings,
    ws: &mut DdpWorkspace<'_>,
) -> Result<DdpResult, Error> {
    solve(
        sqd,
        p_cmd,
        v_cmd,
        Some(support),
        p_init,
        settings,
        ws,
        |_| {},
    )
}

/// The solver behind the public entry points; `support: None` is eq 9.
#[allow(clippy::too_many_arguments)]
fn solve<F: FnMut(&DdpIteration<'_>)>(
    sqd: &Sqd,
    p_cmd: &[f64],
    v_cmd: &[f64],
    support: Option<ZmpSupport<'_>>,
    p_init: Option<&[f64]>,
    settings: &DdpSettings,
    ws: &mut DdpWorkspace<'_>,
    mut observer: F,
) -> Result<DdpResult, Error> {
    let len = check_commands(p_cmd, v_cmd)?;
    Error::check_len("workspace intervals", len - 1, ws.intervals())?;
    if let Some(s) = &support {
        s.validate(len - 1)?;
    }
    settings.validate()?;
    let c = sqd.omega2() * sqd.dx();
    let problem = Problem {
        sqd: *sqd,
        c,
        inv_c: 1.0 / c,
        p_cmd,
        v_cmd,
        support,
    };
    let n = problem.n();
    match p_init {
        Some(p0) => {
            Error::check_len("p_init", n, p0.len())?;
            Error::check_all_finite("p_init", p0)?;
            rollout(&problem, p0, ws.v)?;
        }
        None => local_optimization(sqd, p_cmd, v_cmd, ws.v, ws.p)?,
    }
    let mut cost = problem.cost(ws.v);
    if !cost.is_finite() {
        return Err(Error::InfeasibleStart {
            name: if p_init.is_some() {
                "p_init"
            } else {
                "local optimisation"
            },
            node: n,
            speed: ws.v[n],
            eps: sqd.eps(),
        });
    }

    let mut mu = settings.mu_init;
    let mut mu_step: f64 = 1.0;
    let factor = settings.mu_factor;
    let mut status = DdpStatus::MaxIterations;
    let mut iterations = 0;
    'outer: while iterations < settings.max_iter {
        iterations += 1;
        // Backward pass, increasing μ until Q_uu + μ > 0 at every stage: by the
        // schedule, and at least past the deficit found (a bounded loop: μ
        // grows geometrically up to mu_max).
        let (d1, d2) = loop {
            match backward_pass(&problem, ws, mu) {
                Backward::Done(d1, d2) => break (d1, d2),
                Backward::NonFinite => {
                    status = DdpStatus::NonFinite;
                    break 'outer;
                }
                Backward::NotConvex(deficit) => {
                    mu_step = (mu_step * factor).max(factor);
                    mu = (mu * mu_step)
                        .max(settings.mu_min)
                        .max(DEFICIT_MARGIN * deficit);
                    if mu > settings.mu_max {
                        status = DdpStatus::LineSearchFailed;
                        break 'outer;
                    }
                }
            }
        };
        let mut predicted = -(d1 + d2);
        let (mut d1, mut d2) = (d1, d2);
        let threshold = settings.tol * (1.0 + cost);
        if predicted <= threshold && mu > settings.mu_min {
            // A regularised step underestimates the Newton decrement: confirm
            // with the unregularised model, keeping it if it is convex.
            match backward_pass(&problem, ws, 0.0) {
                Backward::Done(e1, e2) => {
                    (d1, d2, mu, mu_step) = (e1, e2, 0.0, 1.0);
                    predicted = -(d1 + d2);
                }
                _ => {
                    // Restore the gains of the regularised pass.
                    if let Backward::Done(e1, e2) = backward_pass(&problem, ws, mu) {
                        (d1, d2) = (e1, e2);
                    }
                }
            }
        }
        // Converged: this last (tiny) Newton step is still tried once, then the
        // run stops.
        let converged = predicted <= threshold && mu <= settings.mu_min;
        let trials = if converged {
            1
        } else {
            settings.max_line_search
        };
        // Backtracking line search with the Armijo-type acceptance.
        let mut alpha = 1.0;
        let mut accepted = false;
        for _ in 0..trials {
            let trial = forward_pass(&problem, ws, alpha);
            let expected = -(alpha * d1 + alpha * alpha * d2);
            if trial.is_finite() && cost - trial >= settings.armijo * expected {
                core::mem::swap(&mut ws.v, &mut ws.v_trial);
                cost = trial;
                accepted = true;
                break;
            }
            alpha *= 0.5;
        }
        observer(&DdpIteration {
            iteration: iterations,
            cost,
            accepted,
            step: if accepted { alpha } else { 0.0 },
            mu,
            expected_reduction: predicted,
            v: ws.v,
        });
        if converged {
            status = DdpStatus::Converged;
            break;
        }
        // Levenberg–Marquardt schedule (Tassa, Erez, Todorov 2012).
        if accepted {
            mu_step = (mu_step / factor).min(1.0 / factor);
            mu *= mu_step;
            if mu < settings.mu_min {
                mu = 0.0;
            }
        } else {
            mu_step = (mu_step * factor).max(factor);
            mu = (mu * mu_step).max(settings.mu_min);
            if mu > settings.mu_max {
                status = DdpStatus::LineSearchFailed;
                break;
            }
        }
    }

    for (k, pk) in ws.p.iter_mut().enumerate() {
        *pk = problem.stage(k).zmp(ws.v[k], ws.v[k + 1]);
    }
    let (residual, active_bounds) = optimality_residual(&problem, ws.v);
    Ok(DdpResult {
        status,
        cost,
        iterations,
        residual,
        active_bounds,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stage_derivatives_match_finite_differences() {
        let base = Stage {
            inv_c: 1.0 / (9.81 / 0.8 * 0.001),
            beta: 1.7,
            x: 0.3,
            p_cmd: 0.5,
            v_cmd: 0.4,
            support: None,
        };
        // Central differences with h = 1e-5: the truncation error (h² times a
        // third derivative) and rounding (1e-16 l / h²) stay far below the
        // 1e-5 relative tolerance.
        let h = 1e-5;
        for &(v, u) in &[(0.3, 0.31), (0.05, 0.04), (0.6, 0.58)] {
            // The support term inactive, and active on either side: bounds 1 cm
            // from p, beyond the 2.5e-4 m that a step h moves p (|p_v| h), so
            // no difference straddles the jump of the Hessian at a bound.
            let p = base.zmp(v, u);
            for support in [
                None,
                Some((p - 0.01, p + 0.01, 300.0)),
                Some((p + 0.01, p + 0.02, 300.0)),
                Some((p - 0.02, p - 0.01, 300.0)),
            ] {
                let st = Stage { support, ..base };
                let l = |v: f64, u: f64| st.cost(v, u);
                let d = st.derivatives(v, u);
                let fd_v = (l(v + h, u) - l(v - h, u)) / (2.0 * h);
                let fd_u = (l(v, u + h) - l(v, u - h)) / (2.0 * h);
                let fd_vv = (l(v + h, u) - 2.0 * l(v, u) + l(v - h, u)) / (h * h);
                let fd_uu = (l(v, u + h) - 2.0 * l(v, u) + l(v, u - h)) / (h * h);
                let fd_uv = (l(v + h, u + h) - l(v + h, u - h) - l(v - h, u + h) + l(v - h, u - h))
                    / (4.0 * h * h);
                for (name, exact, fd) in [
                    ("l_v", d.l_v, fd_v),
                    ("l_u", d.l_u, fd_u),
                    ("l_vv", d.l_vv, fd_vv),
                    ("l_uu", d.l_uu, fd_uu),
                    ("l_uv", d.l_uv, fd_uv),
                ] {
                    let scale = exact.abs().max(1.0);
                    assert!(
                        (exact - fd).abs() < 1e-5 * scale,
                        "{name}: {exact} vs {fd} at ({v}, {u}), support {support:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn the_inverted_zmp_reproduces_eq6() {
        let sqd = Sqd::new(0.001, 0.8, 1.0, 0.005, 9.81).unwrap();
        let st = Stage {
            inv_c: 1.0 / (sqd.omega2() * sqd.dx()),
            beta: 1.0,
            x: sqd.position(250),
            p_cmd: 0.5,
            v_cmd: 0.5,
            support: None,
        };
        let (v, u) = (0.45, 0.452);
        let p = st.zmp(v, u);
        assert!((sqd.next_speed(st.x, p, v) - u).abs() < 1e-15);
    }
}
