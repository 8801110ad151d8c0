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
//! clamped rows), at a free stage it is `−Q_ux / Q̃_uu`. Since the new dynamics
//! are linear, DDP and iLQR coincide and each backward pass is a Newton step on
//! the free controls.
//!
//! # Algorithm
//!
//! Backward pass with Levenberg–Marquardt regularisation `Q̃_uu = Q_uu + μ`
//! (the increase/decrease schedule of Tassa, Erez, Todorov 2012), a forward
//! pass that projects the controls onto `u >= eps` (the feasible set of the box
//! QP), and a backtracking line search `α = 1, ½, ¼, …` with the Armijo-type
//! acceptance `J − J(α) >= c·ΔV(α)`, where `ΔV(α) = −(α Σ k Q_u + ½ α² Σ k² Q_uu)`
//! is the reduction predicted by the quadratic model. The iteration count, the
//! line-search trials and the regularisation are all bounded.
//!
//! The solver stops with [`DdpStatus::Converged`] when the predicted reduction
//! of a full step is `<= tol · (1 + J)` with the regularisation at or below
//! `mu_min` (that last step is still line-searched and taken), and reports the first-order optimality residual of the result in
//! [`DdpResult::residual`].

use crate::local_optimization::local_optimization;
use crate::sqd::Sqd;
use crate::Error;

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
        Error::check_finite("mu_init", self.mu_init)?;
        if self.mu_init < 0.0 {
            return Err(Error::OutOfRange {
                name: "mu_init",
                value: self.mu_init,
                min: 0.0,
                max: f64::INFINITY,
                strict: false,
            });
        }
        Error::check_positive("mu_min", self.mu_min)?;
        Error::check_finite("mu_max", self.mu_max)?;
        if self.mu_max < self.mu_min {
            return Err(Error::OutOfRange {
                name: "mu_max",
                value: self.mu_max,
                min: self.mu_min,
                max: f64::INFINITY,
                strict: false,
            });
        }
        Error::check_finite("mu_factor", self.mu_factor)?;
        if self.mu_factor <= 1.0 {
            return Err(Error::OutOfRange {
                name: "mu_factor",
                value: self.mu_factor,
                min: 1.0,
                max: f64::INFINITY,
                strict: true,
            });
        }
        Error::check_finite("armijo", self.armijo)?;
        if self.armijo <= 0.0 || self.armijo >= 1.0 {
            return Err(Error::OutOfRange {
                name: "armijo",
                value: self.armijo,
                min: 0.0,
                max: 1.0,
                strict: true,
            });
        }
        if self.max_line_search == 0 {
            return Err(Error::OutOfRange {
                name: "max_line_search",
                value: 0.0,
                min: 1.0,
                max: f64::INFINITY,
                strict: false,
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
    /// `J_G` of eq 9 at the result.
    pub cost: f64,
    /// Number of iterations done (backward passes followed by a line search).
    pub iterations: usize,
    /// First-order optimality residual: the infinity norm of the gradient of
    /// the Lagrangian of eq 9 with respect to the decision variables `p`,
    /// `‖∇_p J_G − Σ_k ν_k ∇_p v_k‖_∞`, with multipliers `ν_k = max(∂J/∂v_k, 0)`
    /// at the active bounds `v_k = eps` and `ν_k = 0` elsewhere (so a wrong-sign
    /// multiplier counts as a violation). Units: cost per metre.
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

/// Stage `k` of eq 9 in the variables `(v_k, u_k = v_{k+1})`.
#[derive(Debug, Clone, Copy)]
struct Stage {
    /// `1 / (ω² dx)` (s²/m²).
    inv_c: f64,
    beta: f64,
    x: f64,
    p_cmd: f64,
    v_cmd: f64,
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

    fn cost(&self, v: f64, u: f64) -> f64 {
        let dv = v - self.v_cmd;
        let e = self.zmp(v, u) - self.p_cmd;
        dv * dv + self.beta * e * e
    }

    fn derivatives(&self, v: f64, u: f64) -> StageDerivatives {
        let e = self.zmp(v, u) - self.p_cmd;
        let p_v = (2.0 * v - u) * self.inv_c;
        let p_u = -v * self.inv_c;
        // p_vv = 2/c, p_uv = −1/c, p_uu = 0.
        let b2 = 2.0 * self.beta;
        StageDerivatives {
            l_v: 2.0 * (v - self.v_cmd) + b2 * e * p_v,
            l_u: b2 * e * p_u,
            l_vv: 2.0 + b2 * (p_v * p_v + 2.0 * e * self.inv_c),
            l_uu: b2 * p_u * p_u,
            l_uv: b2 * (p_u * p_v - e * self.inv_c),
        }
    }
}

/// The data of eq 9: the model and the commands on the grid.
struct Problem<'a> {
    sqd: Sqd,
    c: f64,
    inv_c: f64,
    p_cmd: &'a [f64],
    v_cmd: &'a [f64],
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

/// Outcome of a backward pass.
enum Backward {
    /// The predicted reduction terms `(Σ k Q_u, ½ Σ k² Q_uu)`.
    Done(f64, f64),
    /// `Q̃_uu <= 0` somewhere: increase `μ`.
    NotConvex,
    /// A non-finite value appeared.
    NonFinite,
}

fn backward_pass(problem: &Problem<'_>, ws: &mut DdpWorkspace<'_>, mu: f64) -> Backward {
    let n = problem.n();
    let eps = problem.sqd.eps();
    let v = &*ws.v;
    let mut v_x = 2.0 * (v[n] - problem.terminal_v_cmd());
    let mut v_xx = 2.0;
    let mut d1 = 0.0;
    let mut d2 = 0.0;
    for k in (0..n).rev() {
        let (vk, uk) = (v[k], v[k + 1]);
        let d = problem.stage(k).derivatives(vk, uk);
        let q_u = d.l_u + v_x;
        let q_uu = d.l_uu + v_xx;
        let q_uu_reg = q_uu + mu;
        if q_uu_reg.is_nan() {
            return Backward::NonFinite;
        }
        if q_uu_reg <= 0.0 {
            return Backward::NotConvex;
        }
        // Closed-form box QP: δ = max(−Q_u/Q̃_uu, eps − u); zero gain when clamped.
        let free = -q_u / q_uu_reg;
        let (kff, kfb) = if uk + free < eps {
            (eps - uk, 0.0)
        } else {
            (free, -d.l_uv / q_uu_reg)
        };
        ws.k_ff[k] = kff;
        ws.k_fb[k] = kfb;
        d1 += kff * q_u;
        d2 += 0.5 * kff * kff * q_uu;
        v_x = d.l_v + kfb * q_uu * kff + kfb * q_u + d.l_uv * kff;
        v_xx = d.l_vv + kfb * q_uu * kfb + 2.0 * kfb * d.l_uv;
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
    let n = problem.n();
    ws.v_trial[0] = ws.v[0];
    let mut total = 0.0;
    for k in 0..n {
        let vt = ws.v_trial[k];
        let u = ws.v[k + 1] + alpha * ws.k_ff[k] + ws.k_fb[k] * (vt - ws.v[k]);
        // Projection onto the control box u >= eps of the box QP.
        let u = libm::fmax(u, eps);
        ws.v_trial[k + 1] = u;
        total += problem.stage(k).cost(vt, u);
    }
    let dv = ws.v_trial[n] - problem.terminal_v_cmd();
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
            libm::fmin(g, 0.0)
        } else {
            g
        };
        s = r + a_next * s;
        norm = libm::fmax(norm, libm::fabs(-problem.c / vk * s));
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
    mut observer: F,
) -> Result<DdpResult, Error> {
    let len = v_cmd.len();
    if len < 2 {
        return Err(Error::TooFewNodes {
            name: "v_cmd",
            min: 2,
            got: len,
        });
    }
    Error::check_len("p_cmd", len, p_cmd.len())?;
    Error::check_len("workspace intervals", len - 1, ws.intervals())?;
    Error::check_all_finite("p_cmd", p_cmd)?;
    Error::check_all_finite("v_cmd", v_cmd)?;
    settings.validate()?;
    let c = sqd.omega2() * sqd.dx();
    let problem = Problem {
        sqd: *sqd,
        c,
        inv_c: 1.0 / c,
        p_cmd,
        v_cmd,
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
        // Backward pass, increasing μ until Q̃_uu > 0 everywhere.
        let (d1, d2) = loop {
            match backward_pass(&problem, ws, mu) {
                Backward::Done(d1, d2) => break (d1, d2),
                Backward::NonFinite => {
                    status = DdpStatus::NonFinite;
                    break 'outer;
                }
                Backward::NotConvex => {
                    mu_step = libm::fmax(mu_step * factor, factor);
                    mu = libm::fmax(mu * mu_step, settings.mu_min);
                    if mu > settings.mu_max {
                        status = DdpStatus::LineSearchFailed;
                        break 'outer;
                    }
                }
            }
        };
        let predicted = -(d1 + d2);
        // Converged: this last (tiny) Newton step is still taken, then the run stops.
        let converged = predicted <= settings.tol * (1.0 + cost) && mu <= settings.mu_min;
        // Backtracking line search with the Armijo-type acceptance.
        let mut alpha = 1.0;
        let mut accepted = false;
        for _ in 0..settings.max_line_search {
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
        if accepted {
            mu_step = libm::fmin(mu_step / factor, 1.0 / factor);
            mu *= mu_step;
            if mu < settings.mu_min {
                mu = 0.0;
            }
        } else {
            mu_step = libm::fmax(mu_step * factor, factor);
            mu = libm::fmax(mu * mu_step, settings.mu_min);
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
