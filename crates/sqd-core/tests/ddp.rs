//! Control-limited DDP on eq 9, checked against quantities it does not compute
//! itself: a direct eq 6 rollout of the ZMP written here, finite differences of
//! J_G with respect to p, and the paper's qualitative claims on Fig. 4.

use proptest::prelude::*;
use sqd_core::commands::StepPlan;
use sqd_core::ddp::{
    optimize_pattern, optimize_pattern_observed, optimize_pattern_within, DdpResult, DdpSettings,
    DdpStatus, DdpWorkspace, ZmpSupport,
};
use sqd_core::local_optimization::local_optimization;
use sqd_core::sqd::Sqd;
use sqd_core::Error;

const G: f64 = 9.81;

struct Case {
    sqd: Sqd,
    com_height: f64,
    p_cmd: Vec<f64>,
    v_cmd: Vec<f64>,
    /// Bounds `lo`, `hi` and weight of the support term, when it is on.
    support: Option<(Vec<f64>, Vec<f64>, f64)>,
}

impl Case {
    fn new(plan: StepPlan, com_height: f64, beta: f64) -> Self {
        let len = plan.node_len().unwrap();
        let (mut x, mut p_cmd, mut v_cmd) = (vec![0.0; len], vec![0.0; len], vec![0.0; len]);
        plan.commands(&mut x, &mut p_cmd, &mut v_cmd).unwrap();
        let sqd = Sqd::new(plan.dx, com_height, beta, plan.eps, G).unwrap();
        Self {
            sqd,
            com_height,
            p_cmd,
            v_cmd,
            support: None,
        }
    }

    fn fig4() -> Self {
        Self::new(StepPlan::default(), 0.8, 1.0)
    }

    fn n(&self) -> usize {
        self.v_cmd.len() - 1
    }

    /// Direct eq 6 rollout from v_0 = eps (no floor), written independently
    /// of sqd-core: Δv = ẍ Δt with ẍ = g/z (x − p) and Δt = dx / v.
    fn rollout(&self, p: &[f64]) -> Vec<f64> {
        let dx = self.sqd.dx();
        let mut v = vec![self.sqd.eps()];
        for (k, &pk) in p.iter().enumerate() {
            let vk = v[k];
            v.push(vk + G / self.com_height * (dx * k as f64 - pk) * dx / vk);
        }
        v
    }

    /// J_G of eq 9 (DESIGN.md §3 item 6) of the ZMP `p` through the rollout.
    fn cost(&self, p: &[f64]) -> f64 {
        let v = self.rollout(p);
        let speed: f64 = v
            .iter()
            .zip(&self.v_cmd)
            .map(|(a, b)| (a - b).powi(2))
            .sum();
        let zmp: f64 = p
            .iter()
            .zip(&self.p_cmd)
            .map(|(a, b)| (a - b).powi(2))
            .sum();
        // The support term: w · (distance of p_k outside [lo_k, hi_k])².
        let outside: f64 = match &self.support {
            Some((lo, hi, w)) => {
                p.iter()
                    .zip(lo.iter().zip(hi))
                    .map(|(&pk, (&l, &h))| (l - pk).max(pk - h).max(0.0).powi(2))
                    .sum::<f64>()
                    * w
            }
            None => 0.0,
        };
        speed + self.sqd.beta() * zmp + outside
    }

    fn solve(&self, settings: &DdpSettings) -> (DdpResult, Vec<f64>, Vec<f64>, Vec<Vec<f64>>) {
        let n = self.n();
        let mut buf = vec![0.0; DdpWorkspace::required_len(n)];
        let mut ws = DdpWorkspace::new(&mut buf, n).unwrap();
        if let Some((lo, hi, weight)) = &self.support {
            let support = ZmpSupport {
                lo,
                hi,
                weight: *weight,
            };
            let r = optimize_pattern_within(
                &self.sqd,
                &self.p_cmd,
                &self.v_cmd,
                support,
                None,
                settings,
                &mut ws,
            )
            .unwrap();
            return (r, ws.v().to_vec(), ws.p().to_vec(), Vec::new());
        }
        let mut trace = Vec::new();
        let r = optimize_pattern_observed(
            &self.sqd,
            &self.p_cmd,
            &self.v_cmd,
            None,
            settings,
            &mut ws,
            |it| {
                if it.accepted {
                    trace.push(it.v.to_vec());
                }
            },
        )
        .unwrap();
        (r, ws.v().to_vec(), ws.p().to_vec(), trace)
    }
}

fn small_case() -> Case {
    // Two 0.2 m steps on a 1 cm grid: N = 40, small enough for a dense FD Jacobian.
    let plan = StepPlan {
        n_steps: 2,
        step_length: 0.2,
        v_max: 0.3,
        dx: 0.01,
        eps: 0.005,
    };
    Case::new(plan, 0.8, 1.0)
}

/// Checks the KKT conditions of eq 9 at the DDP result by finite differences:
/// g = ∇_p J_G and the Jacobian D = ∂(v_1..v_N)/∂p (lower triangular) from
/// central differences of the direct rollout; the multipliers solve D^T ν = g.
/// They must vanish where v_k > eps and be >= 0 where v_k = eps.
fn check_kkt(case: &Case, p: &[f64], v: &[f64], h: f64, tol: f64) -> usize {
    let n = case.n();
    let eps = case.sqd.eps();
    let mut grad = vec![0.0; n];
    let mut jac = vec![vec![0.0; n]; n]; // jac[k][j] = ∂v_{k+1}/∂p_j
    for j in 0..n {
        let (mut plus, mut minus) = (p.to_vec(), p.to_vec());
        plus[j] += h;
        minus[j] -= h;
        grad[j] = (case.cost(&plus) - case.cost(&minus)) / (2.0 * h);
        let (vp, vm) = (case.rollout(&plus), case.rollout(&minus));
        for k in 0..n {
            jac[k][j] = (vp[k + 1] - vm[k + 1]) / (2.0 * h);
        }
    }
    let mut nu = vec![0.0; n];
    for j in (0..n).rev() {
        let rest: f64 = (j + 1..n).map(|k| jac[k][j] * nu[k]).sum();
        nu[j] = (grad[j] - rest) / jac[j][j];
    }
    let scale = grad.iter().fold(1.0_f64, |m, g| m.max(g.abs()));
    let mut active = 0;
    for k in 0..n {
        if v[k + 1] <= eps {
            active += 1;
            assert!(
                nu[k] >= -tol * scale,
                "wrong-sign multiplier {} at v_{}",
                nu[k],
                k + 1
            );
        } else {
            assert!(
                nu[k].abs() <= tol * scale,
                "multiplier {} at free v_{} = {}",
                nu[k],
                k + 1,
                v[k + 1]
            );
        }
    }
    active
}

#[test]
fn the_fd_gradient_vanishes_except_at_active_bounds_small_grid() {
    let case = small_case();
    let (r, v, p, _) = case.solve(&DdpSettings::default());
    assert_eq!(r.status, DdpStatus::Converged);
    // h = 1e-6: the central-difference error (h² J''' ~ 1e-12, rounding
    // 1e-16 J / h ~ 1e-10) stays far below the 1e-6 relative tolerance.
    let active = check_kkt(&case, &p, &v, 1e-6, 1e-6);
    assert!(active >= 1, "the terminal bound should be active");
    assert_eq!(active, r.active_bounds);
    // The reported residual measures the same thing (cost per metre).
    assert!(r.residual < 1e-7, "residual {}", r.residual);
}

#[test]
fn the_fd_gradient_vanishes_except_at_active_bounds_fig4() {
    let case = Case::fig4();
    let (r, v, p, _) = case.solve(&DdpSettings::default());
    assert_eq!(r.status, DdpStatus::Converged);
    let active = check_kkt(&case, &p, &v, 1e-6, 1e-5);
    assert!(active >= 1);
}

/// The support term with bounds 2 cm either side of the staircase command,
/// which the eq 9 solution of `case` leaves by several cm.
fn with_support(mut case: Case, weight: f64) -> Case {
    let n = case.n();
    let lo = case.p_cmd[..n].iter().map(|p| p - 0.02).collect();
    let hi = case.p_cmd[..n].iter().map(|p| p + 0.02).collect();
    case.support = Some((lo, hi, weight));
    case
}

/// Largest distance of `p` outside the support bounds of `case` (m).
fn excursion(case: &Case, p: &[f64]) -> f64 {
    let (lo, hi, _) = case.support.as_ref().unwrap();
    p.iter()
        .zip(lo.iter().zip(hi))
        .map(|(&pk, (&l, &h))| (l - pk).max(pk - h))
        .fold(0.0, f64::max)
}

#[test]
fn the_support_term_is_optimal_by_finite_differences_and_bounds_the_zmp() {
    let free = small_case();
    let (_, _, p_free, _) = free.solve(&DdpSettings::default());
    let mut last = f64::INFINITY;
    for weight in [1e2, 1e3, 1e4] {
        let case = with_support(small_case(), weight);
        assert!(
            excursion(&case, &p_free) > 0.03,
            "eq 9 alone must leave the bounds"
        );
        let (r, v, p, _) = case.solve(&DdpSettings::default());
        assert_eq!(r.status, DdpStatus::Converged, "weight {weight}");
        // The KKT conditions of the extended cost, by finite differences of
        // the cost written in this file. The penalty is C¹ with a jump of its
        // second derivative at a bound, so the differences hold where no p_k
        // is within 10 h of a bound (h = 1e-7: rounding 1e-16 J / h ~ 1e-9,
        // far below the 1e-5 tolerance). At 10⁴ the solution comes within
        // 4e-7 m of a bound, so there only the reported residual is checked.
        let (lo, hi, _) = case.support.as_ref().unwrap();
        let nearest = p
            .iter()
            .zip(lo.iter().zip(hi))
            .map(|(&pk, (&l, &u))| (pk - l).abs().min((pk - u).abs()))
            .fold(f64::INFINITY, f64::min);
        let h = 1e-7;
        if weight <= 1e3 {
            assert!(
                nearest > 10.0 * h,
                "weight {weight}: p within {nearest} of a bound"
            );
            let active = check_kkt(&case, &p, &v, h, 1e-5);
            assert_eq!(active, r.active_bounds);
        }
        assert!(r.residual < 1e-7, "residual {}", r.residual);
        // An exterior penalty: the excursion e balances the gradient of the
        // rest of the cost, 2 w e ≈ |∂J_G/∂p| (0.26 per m here), so it falls
        // as 1/w — 1.2 mm, 0.13 mm, 0.013 mm.
        let e = excursion(&case, &p);
        if last.is_finite() {
            let ratio = (e * weight) / (last * weight / 10.0);
            assert!(
                (0.9..1.1).contains(&ratio),
                "weight {weight}: e = {e}, w e ratio {ratio}"
            );
        }
        last = e;
    }
    assert!(last < 2e-5, "excursion {last}");
}

#[test]
fn bounds_the_solution_never_reaches_leave_eq9_unchanged_bit_for_bit() {
    let free = Case::fig4();
    let (r0, v0, p0, _) = free.solve(&DdpSettings::default());
    let mut wide = Case::fig4();
    let n = wide.n();
    wide.support = Some((vec![-10.0; n], vec![10.0; n], 1e3));
    let (r1, v1, p1, _) = wide.solve(&DdpSettings::default());
    assert_eq!((r0, v0, p0), (r1, v1, p1));
}

#[test]
fn bad_support_input_is_a_typed_error_naming_it() {
    let case = small_case();
    let n = case.n();
    let mut buf = vec![0.0; DdpWorkspace::required_len(n)];
    let (lo, hi) = (vec![0.0; n], vec![1.0; n]);
    let short = vec![0.0; n - 1];
    let mut nan = lo.clone();
    nan[3] = f64::NAN;
    let mut crossed = hi.clone();
    crossed[5] = -1.0;
    for (support, name) in [
        (
            ZmpSupport {
                lo: &short,
                hi: &hi,
                weight: 1.0,
            },
            "support.lo",
        ),
        (
            ZmpSupport {
                lo: &lo,
                hi: &short,
                weight: 1.0,
            },
            "support.hi",
        ),
        (
            ZmpSupport {
                lo: &nan,
                hi: &hi,
                weight: 1.0,
            },
            "support.lo",
        ),
        (
            ZmpSupport {
                lo: &lo,
                hi: &crossed,
                weight: 1.0,
            },
            "support.hi",
        ),
        (
            ZmpSupport {
                lo: &lo,
                hi: &hi,
                weight: 0.0,
            },
            "support.weight",
        ),
        (
            ZmpSupport {
                lo: &lo,
                hi: &hi,
                weight: f64::INFINITY,
            },
            "support.weight",
        ),
    ] {
        let mut ws = DdpWorkspace::new(&mut buf, n).unwrap();
        let err = optimize_pattern_within(
            &case.sqd,
            &case.p_cmd,
            &case.v_cmd,
            support,
            None,
            &DdpSettings::default(),
            &mut ws,
        )
        .unwrap_err();
        let got = match err {
            Error::LengthMismatch { name, .. }
            | Error::NonFinite { name, .. }
            | Error::OutOfRange { name, .. } => name,
            other => panic!("{other:?}"),
        };
        assert_eq!(got, name, "{support:?}");
    }
}

#[test]
fn fig4_ddp_stops_at_eps_and_is_smooth_while_local_optimisation_does_not_stop() {
    let case = Case::fig4();
    let n = case.n();
    let (r, v, p, _) = case.solve(&DdpSettings::default());
    assert_eq!(r.status, DdpStatus::Converged);
    assert!(r.iterations < 50);
    let eps = 0.005;
    assert!(v.iter().all(|&s| s >= eps && s.is_finite()));
    // DDP stops: v at x = 1.5 m is eps (the bound is active there).
    assert!(v[n] - eps < 1e-12, "v_N = {}", v[n]);

    let (mut v_loc, mut p_loc) = (vec![0.0; n + 1], vec![0.0; n]);
    local_optimization(&case.sqd, &case.p_cmd, &case.v_cmd, &mut v_loc, &mut p_loc).unwrap();
    // The local optimisation does not stop (paper: about 0.2 m/s, i.e. 40 eps).
    assert!(v_loc[n] > 20.0 * eps, "local v_N = {}", v_loc[n]);
    // ...and its cost is higher than the DDP optimum's.
    assert!(case.cost(&p_loc) > r.cost);

    // Smooth and calm: the speed waves far less than the local optimisation's
    // (total variation, and the swing over the constant-command middle part
    // x in [0.25, 1.25] m).
    let variation = |s: &[f64]| s.windows(2).map(|w| (w[1] - w[0]).abs()).sum::<f64>();
    let swing = |s: &[f64]| {
        let mid = &s[250..=1250];
        mid.iter().cloned().fold(f64::MIN, f64::max) - mid.iter().cloned().fold(f64::MAX, f64::min)
    };
    assert!(
        variation(&v) < 0.7 * variation(&v_loc),
        "{} vs {}",
        variation(&v),
        variation(&v_loc)
    );
    assert!(
        swing(&v) < 0.5 * swing(&v_loc),
        "{} vs {}",
        swing(&v),
        swing(&v_loc)
    );
    // It comes to rest: the speed decreases monotonically over the last 10 cm.
    assert!(v[n - 100..].windows(2).all(|w| w[1] < w[0]));

    // The pattern is consistent: an eq 6 rollout of p reproduces v, and the
    // reported cost is J_G of p.
    let rolled = case.rollout(&p);
    for k in 0..=n {
        // Relative error grows at most like v_max/eps ~ 100 times rounding.
        assert!(
            (rolled[k] - v[k]).abs() <= 1e-12 * v[k].max(1.0),
            "node {k}"
        );
    }
    assert!((case.cost(&p) - r.cost).abs() <= 1e-12 * r.cost);
}

#[test]
fn a_solution_as_start_converges_at_once_and_bad_starts_are_errors() {
    let case = small_case();
    let n = case.n();
    let (r, _, p, _) = case.solve(&DdpSettings::default());
    let mut buf = vec![0.0; DdpWorkspace::required_len(n)];
    let mut ws = DdpWorkspace::new(&mut buf, n).unwrap();
    let s = DdpSettings::default();
    // Rounding in p may put v_N a hair below eps; lift the final ZMP by 1e-9 m
    // (which raises v_N) to make the start feasible.
    let mut start = p.clone();
    start[n - 1] -= 1e-9;
    let again = optimize_pattern(
        &case.sqd,
        &case.p_cmd,
        &case.v_cmd,
        Some(&start),
        &s,
        &mut ws,
    )
    .unwrap();
    assert_eq!(again.status, DdpStatus::Converged);
    assert!(again.iterations <= 3);
    assert!((again.cost - r.cost).abs() <= 1e-10 * r.cost);

    // A ZMP far ahead of the hip at v_0 = eps: v_1 < eps.
    let ahead = vec![1.0; n];
    let e = optimize_pattern(
        &case.sqd,
        &case.p_cmd,
        &case.v_cmd,
        Some(&ahead),
        &s,
        &mut ws,
    )
    .unwrap_err();
    assert!(
        matches!(
            e,
            Error::InfeasibleStart {
                name: "p_init",
                node: 1,
                ..
            }
        ),
        "{e:?}"
    );
    // A ZMP far behind: the rollout overflows.
    let behind = vec![-1e300; n];
    let e = optimize_pattern(
        &case.sqd,
        &case.p_cmd,
        &case.v_cmd,
        Some(&behind),
        &s,
        &mut ws,
    )
    .unwrap_err();
    assert!(matches!(e, Error::InfeasibleStart { .. }), "{e:?}");
}

#[test]
fn bad_input_is_a_typed_error() {
    let case = small_case();
    let n = case.n();
    let mut buf = vec![0.0; DdpWorkspace::required_len(n)];
    let s = DdpSettings::default();
    assert!(matches!(
        DdpWorkspace::new(&mut buf[1..], n),
        Err(Error::LengthMismatch { .. })
    ));
    assert!(matches!(
        DdpWorkspace::new(&mut buf[..2], 0),
        Err(Error::TooFewNodes { .. })
    ));
    let mut ws = DdpWorkspace::new(&mut buf, n).unwrap();
    let (pc, vc) = (&case.p_cmd, &case.v_cmd);
    let solve =
        |pc: &[f64], vc: &[f64], p0: Option<&[f64]>, s: &DdpSettings, ws: &mut DdpWorkspace| {
            optimize_pattern(&case.sqd, pc, vc, p0, s, ws).unwrap_err()
        };
    assert!(matches!(
        solve(&pc[..1], &vc[..1], None, &s, &mut ws),
        Error::TooFewNodes { .. }
    ));
    assert!(matches!(
        solve(&pc[..n], vc, None, &s, &mut ws),
        Error::LengthMismatch { name: "p_cmd", .. }
    ));
    assert!(matches!(
        solve(&pc[..n], &vc[..n], None, &s, &mut ws),
        Error::LengthMismatch {
            name: "workspace intervals",
            ..
        }
    ));
    let mut bad = vc.clone();
    bad[3] = f64::NAN;
    assert!(matches!(
        solve(pc, &bad, None, &s, &mut ws),
        Error::NonFinite {
            name: "v_cmd",
            index: 3
        }
    ));
    assert!(matches!(
        solve(pc, vc, Some(&vec![0.0; n - 1]), &s, &mut ws),
        Error::LengthMismatch { name: "p_init", .. }
    ));
    let bad_settings = DdpSettings { tol: 0.0, ..s };
    assert!(matches!(
        solve(pc, vc, None, &bad_settings, &mut ws),
        Error::OutOfRange { name: "tol", .. }
    ));
    for (dx, z, eps, name) in [
        (0.0, 0.8, 0.005, "dx"),
        (0.01, -0.8, 0.005, "com_height"),
        (0.01, 0.8, 0.0, "eps"),
    ] {
        let e = Sqd::new(dx, z, 1.0, eps, G).unwrap_err();
        assert!(
            matches!(e, Error::OutOfRange { name: n, .. } if n == name),
            "{e:?}"
        );
    }
}

#[test]
fn max_iterations_is_a_status_not_an_error() {
    let case = Case::fig4();
    let (r, v, _, _) = case.solve(&DdpSettings {
        max_iter: 2,
        ..DdpSettings::default()
    });
    assert_eq!(r.status, DdpStatus::MaxIterations);
    assert_eq!(r.iterations, 2);
    assert!(v.iter().all(|&s| s >= 0.005));
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 40, ..ProptestConfig::default() })]

    #[test]
    fn random_plans_stay_feasible_finite_and_monotone(
        n_steps in 1usize..5,
        step_length in 0.1f64..0.6,
        v_ratio in 0.0f64..1.0,
        com_height in 0.4f64..1.2,
        beta in 0.05f64..5.0,
        dx_index in 0usize..3,
    ) {
        let dx = [0.001, 0.002, 0.005][dx_index];
        let eps = 0.005;
        let plan = StepPlan { n_steps, step_length, v_max: eps + v_ratio * 0.8, dx, eps };
        let case = Case::new(plan, com_height, beta);
        let n = case.n();
        let (mut v_loc, mut p_loc) = (vec![0.0; n + 1], vec![0.0; n]);
        local_optimization(&case.sqd, &case.p_cmd, &case.v_cmd, &mut v_loc, &mut p_loc).unwrap();
        let (r, v, p, trace) = case.solve(&DdpSettings::default());
        let cost_of_speeds = |s: &[f64]| {
            let speed: f64 = s.iter().zip(&case.v_cmd).map(|(a, b)| (a - b).powi(2)).sum();
            speed + beta * local_zmp_cost(&case, s)
        };
        prop_assert!(r.status != DdpStatus::NonFinite);
        prop_assert!(v.iter().all(|&s| s >= eps && s.is_finite()));
        prop_assert!(p.iter().all(|z| z.is_finite()));
        prop_assert_eq!(v_loc[0], v[0]);
        // The residual may overflow to +inf on badly conditioned plans (it is a
        // gradient in p, amplified by the eq 6 sensitivity), but is never NaN.
        prop_assert!(r.cost.is_finite() && !r.residual.is_nan());
        // Accepted iterations never increase the cost, recomputed here from the
        // iterates' speeds, starting from the start point (the local
        // optimisation, which the observer does not report).
        let costs: Vec<f64> = std::iter::once(&v_loc)
            .chain(trace.iter())
            .map(|s| cost_of_speeds(s))
            .collect();
        for w in costs.windows(2) {
            prop_assert!(w[1] <= w[0] * (1.0 + 1e-14), "cost rose from {} to {}", w[0], w[1]);
        }
        prop_assert!((cost_of_speeds(&v) - r.cost).abs() <= 1e-12 * r.cost.max(1.0));
        // DDP starts from the (floored) local optimisation and only improves it.
        prop_assert!(r.cost <= cost_of_speeds(&v_loc));
    }
}

/// β-free ZMP part of J_G for the speeds `v`, with p from eq 6 inverted.
fn local_zmp_cost(case: &Case, v: &[f64]) -> f64 {
    let dx = case.sqd.dx();
    let w2 = G / case.com_height;
    (0..case.n())
        .map(|k| {
            let p = dx * k as f64 - (v[k + 1] - v[k]) * v[k] / (w2 * dx);
            (p - case.p_cmd[k]).powi(2)
        })
        .sum()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

    /// Arbitrary finite commands (not from a step plan) and parameters: the
    /// solver returns a typed error or a feasible, finite pattern — never a
    /// panic, a NaN or a hang.
    #[test]
    fn arbitrary_commands_give_an_error_or_a_feasible_pattern(
        p_cmd in proptest::collection::vec(-1e3f64..1e3, 2..40),
        v_seed in proptest::collection::vec(0.0f64..3.0, 40),
        dx in 1e-4f64..0.1,
        com_height in 0.05f64..5.0,
        beta in 0.0f64..100.0,
        eps in 1e-4f64..0.1,
    ) {
        let len = p_cmd.len();
        let v_cmd: Vec<f64> = v_seed[..len].to_vec();
        let sqd = Sqd::new(dx, com_height, beta, eps, G).unwrap();
        let n = len - 1;
        let mut buf = vec![0.0; DdpWorkspace::required_len(n)];
        let mut ws = DdpWorkspace::new(&mut buf, n).unwrap();
        let settings = DdpSettings { max_iter: 50, ..DdpSettings::default() };
        match optimize_pattern(&sqd, &p_cmd, &v_cmd, None, &settings, &mut ws) {
            Ok(r) => {
                prop_assert!(r.iterations <= 50);
                prop_assert!(!r.cost.is_nan() && !r.residual.is_nan());
                prop_assert!(ws.v().iter().all(|&s| s >= eps && s.is_finite()));
                prop_assert!(ws.p().iter().all(|z| !z.is_nan()));
            }
            Err(e) => prop_assert!(matches!(e, Error::NonFinite { .. } | Error::InfeasibleStart { .. }), "{e:?}"),
        }
    }
}
