//! Property-based robustness tests of the public Rust APIs: arbitrary inputs,
//! including NaN, ±inf, huge, tiny, zero and negative values, give either `Ok`
//! with finite outputs that satisfy the API's documented invariants, or a typed
//! `sqd_core::Error` — never a panic (proptest fails a case that panics), and
//! never unbounded work (every loop reports its iteration count, checked
//! against its documented bound; grids are kept small so each case is cheap).
//!
//! Case counts are modest (64 per property) to keep CI fast; run with
//! `PROPTEST_CASES=5000 cargo test --release --test properties` for a deeper search.

use proptest::prelude::*;
use sqd_core::commands::StepPlan;
use sqd_core::ddp::{optimize_pattern, DdpSettings, DdpStatus, DdpWorkspace};
use sqd_core::kinematics::{IkSettings, Leg, MAX_IK_ITERATIONS, MAX_TARGET_DISTANCE};
use sqd_core::local_optimization::local_optimization;
use sqd_core::nalgebra::{Isometry3, Translation3, UnitQuaternion};
use sqd_core::preview::PreviewController;
use sqd_core::preview_gains::{preview_gains, preview_len, PreviewParams};
use sqd_core::previewed_zmp::{PatternView, PreviewStart, PreviewedZmp};
use sqd_core::sensor_reading::plausible;
use sqd_core::sqd::{Sqd, BETA_RANGE, COM_HEIGHT_RANGE, DX_RANGE, EPS_RANGE, G_RANGE};
use sqd_core::stabilizer::{Stabilizer, StabilizerInput, StabilizerOutput, StabilizerSettings};
use sqd_core::tracker::{SqdTracker, TrackerSettings};
use sqd_core::Error;

/// Largest buffer a property allocates for a valid input (values): keeps one
/// case well under a millisecond while still covering multi-step grids.
const MAX_LEN: usize = 4000;

/// Any f64 a caller could pass, weighted towards the values that break code:
/// non-finite, zero, signed zero, subnormal, extreme magnitudes, and ordinary
/// values of both signs.
fn wild() -> impl Strategy<Value = f64> {
    prop_oneof![
        3 => Just(f64::NAN),
        2 => Just(f64::INFINITY),
        2 => Just(f64::NEG_INFINITY),
        2 => Just(0.0),
        1 => Just(-0.0),
        1 => Just(f64::MIN_POSITIVE),
        1 => Just(5e-324),
        1 => Just(f64::MAX),
        1 => Just(f64::MIN),
        1 => Just(1e300),
        1 => Just(-1e300),
        1 => Just(1e-300),
        8 => -10.0..10.0f64,
        4 => 1e-6..1.0f64,
        2 => proptest::num::f64::ANY,
    ]
}

/// A value that is usually a plausible parameter (positive, moderate) and
/// sometimes wild: most cases then get past validation and exercise the math.
fn param(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    prop_oneof![4 => lo..hi, 1 => wild()]
}

/// A vector of `len` values, mostly from `lo..hi` with occasional wild ones.
fn values(len: usize, lo: f64, hi: f64) -> impl Strategy<Value = Vec<f64>> {
    proptest::collection::vec(prop_oneof![20 => lo..hi, 1 => wild()], len)
}

/// Usually all of `len` values from `lo..hi`, sometimes [`values`] (with
/// occasional wild ones): an API that needs every entry valid then runs its
/// full path in most cases, and its validation in the others.
fn mostly_clean(len: usize, lo: f64, hi: f64) -> impl Strategy<Value = Vec<f64>> {
    prop_oneof![
        3 => proptest::collection::vec(lo..hi, len),
        1 => values(len, lo, hi),
    ]
}

/// A model that is usually valid (plain ranges) and sometimes [`sqd_model`].
fn mostly_valid_model() -> impl Strategy<Value = Result<Sqd, Error>> {
    prop_oneof![
        3 => (1e-3..0.05f64, 0.3..1.2f64, 0.0..10.0f64, 1e-3..0.05f64)
            .prop_map(|(dx, z, beta, eps)| Sqd::new(dx, z, beta, eps, 9.81)),
        1 => sqd_model(),
    ]
}

fn all_finite(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_finite())
}

fn sqd_model() -> impl Strategy<Value = Result<Sqd, Error>> {
    (
        param(1e-3, 0.05),
        param(0.3, 1.2),
        param(0.0, 10.0),
        param(1e-3, 0.05),
        param(1.0, 20.0),
    )
        .prop_map(|(dx, z, beta, eps, g)| Sqd::new(dx, z, beta, eps, g))
}

/// An `Sqd` model that passed validation, and a command pair on its grid.
fn problem() -> impl Strategy<Value = (Sqd, Vec<f64>, Vec<f64>)> {
    (
        (1e-3..0.05f64, 0.3..1.2f64, 0.0..10.0f64, 1e-3..0.05f64),
        2usize..60,
    )
        .prop_flat_map(|((dx, z, beta, eps), len)| {
            let sqd = Sqd::new(dx, z, beta, eps, 9.81).expect("valid by construction");
            (Just(sqd), values(len, -1.0, 2.0), values(len, 0.0, 1.0))
        })
}

/// 64 cases per property unless `PROPTEST_CASES` asks for more (a deep local
/// run: `PROPTEST_CASES=20000 cargo test --release --test properties`).
fn config() -> ProptestConfig {
    let cases = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|c| c.parse().ok())
        .unwrap_or(64);
    ProptestConfig {
        cases,
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

proptest! {
    #![proptest_config(config())]

    /// `Sqd::new` accepts exactly its documented ranges, and then ω² is finite
    /// and positive.
    #[test]
    fn sqd_new_validates(dx in wild(), z in wild(), beta in wild(), eps in wild(), g in wild()) {
        let valid = DX_RANGE.contains(&dx) && COM_HEIGHT_RANGE.contains(&z)
            && BETA_RANGE.contains(&beta) && EPS_RANGE.contains(&eps) && G_RANGE.contains(&g);
        let r = Sqd::new(dx, z, beta, eps, g);
        prop_assert_eq!(r.is_ok(), valid, "{:?}", (dx, z, beta, eps, g, r));
        if let Ok(s) = r {
            prop_assert!(s.omega2().is_finite() && s.omega2() > 0.0);
        }
    }

    /// Sagittal commands: Ok gives the staircase/trapezoid invariants of
    /// DESIGN.md §3 items 2-3 on a grid of `node_len` nodes; else a typed error.
    #[test]
    fn sagittal_commands(n_steps in prop_oneof![0usize..6, Just(usize::MAX)],
                         step_length in param(0.05, 0.6), v_max in param(0.01, 1.0),
                         dx in param(1e-3, 0.05), eps in param(1e-3, 0.05)) {
        let plan = StepPlan { n_steps, step_length, v_max, dx, eps };
        let Ok(len) = plan.node_len() else { return Ok(()); };
        prop_assert!(len >= 2);
        if len > MAX_LEN {
            return Ok(());
        }
        let (mut x, mut p, mut v) = (vec![0.0; len], vec![0.0; len], vec![0.0; len]);
        plan.commands(&mut x, &mut p, &mut v).unwrap();
        prop_assert!(all_finite(&x) && all_finite(&p) && all_finite(&v));
        let end = n_steps as f64 * step_length;
        // 1e-9 relative: the staircase and grid are built from dx*k and j*L.
        let tol = 1e-9 * (1.0 + end);
        prop_assert!(p.iter().all(|&pk| (-tol..=end + tol).contains(&pk)));
        prop_assert!(v.iter().all(|&vk| vk >= eps * (1.0 - 1e-12) && vk <= v_max * (1.0 + 1e-12)));
        prop_assert!(x.windows(2).all(|w| w[1] > w[0]));
        // A wrong buffer is a typed LengthMismatch, not a panic.
        let mut short = vec![0.0; len - 1];
        let r = plan.commands(&mut short, &mut p, &mut v);
        let typed = matches!(r, Err(Error::LengthMismatch { name: "x", .. }));
        prop_assert!(typed, "{:?}", r);
    }

    /// Local optimisation (eq 8 over the grid): Ok gives finite v >= eps, finite p.
    #[test]
    fn local_optimization_total(model in mostly_valid_model(), p_cmd in mostly_clean(30, -1.0, 2.0),
                                v_cmd in mostly_clean(30, 0.0, 1.0),
                                lens in prop_oneof![3 => Just((30usize, 29usize)), 1 => (0usize..32, 0usize..32)]) {
        let Ok(sqd) = model else { return Ok(()); };
        let (v_len, p_len) = lens;
        let (mut v, mut p) = (vec![0.0; v_len], vec![0.0; p_len]);
        // The documented preconditions: N + 1 = 30 speeds, N ZMPs, finite
        // commands. Huge finite commands may overflow (a documented error);
        // commands of ordinary size must not.
        let shaped = v_len == 30 && p_len == 29;
        let must_fail = !shaped || !all_finite(&p_cmd) || !all_finite(&v_cmd);
        let ordinary = |c: &[f64]| c.iter().all(|x| x.abs() <= 10.0);
        let must_pass = shaped && ordinary(&p_cmd) && ordinary(&v_cmd);
        match local_optimization(&sqd, &p_cmd, &v_cmd, &mut v, &mut p) {
            Ok(()) => {
                prop_assert!(!must_fail, "accepted {:?}", (v_len, p_len));
                prop_assert!(all_finite(&v) && all_finite(&p));
                prop_assert!(v.iter().all(|&vk| vk >= sqd.eps()));
            }
            Err(e) => {
                prop_assert!(!must_pass, "rejected valid input: {e}");
                prop_assert!(!e.to_string().is_empty());
            }
        }
    }

    /// Control-limited DDP on eq 9: Ok gives at most `max_iter` iterations and
    /// a last accepted iterate that is finite and feasible (v >= eps); bad
    /// commands, guesses or settings are typed errors.
    #[test]
    fn ddp_total((sqd, p_cmd, v_cmd) in problem(), guess in prop::option::of(values(60, -1.0, 2.0)),
                 max_iter in 0usize..25, tol in param(1e-12, 1e-3), mu_init in param(0.0, 1.0),
                 armijo in param(1e-6, 0.5), max_line_search in 0usize..6) {
        let n = v_cmd.len() - 1;
        let mut buffer = vec![0.0; DdpWorkspace::required_len(n)];
        let mut ws = DdpWorkspace::new(&mut buffer, n).unwrap();
        let settings = DdpSettings { max_iter, tol, mu_init, armijo, max_line_search, ..DdpSettings::default() };
        let p_init = guess.as_ref().map(|g| &g[..n.min(g.len())]);
        match optimize_pattern(&sqd, &p_cmd, &v_cmd, p_init, &settings, &mut ws) {
            Ok(r) => {
                prop_assert!(r.iterations <= max_iter, "{} > {}", r.iterations, max_iter);
                prop_assert!(all_finite(ws.v()) && all_finite(ws.p()));
                // The constraint is met up to the rounding of the eq 6 inversion.
                prop_assert!(ws.v().iter().all(|&v| v >= sqd.eps() * (1.0 - 1e-9)));
                if r.status != DdpStatus::NonFinite {
                    prop_assert!(r.cost.is_finite() && r.cost >= 0.0);
                }
            }
            Err(e) => prop_assert!(!e.to_string().is_empty()),
        }
    }

    /// The DDP workspace rejects any size/buffer mismatch, including sizes
    /// whose required length does not fit in usize.
    #[test]
    fn ddp_workspace_sizes(n in prop_oneof![0usize..10, Just(usize::MAX / 5), Just(usize::MAX)], len in 0usize..60) {
        let mut buffer = vec![0.0; len];
        match DdpWorkspace::new(&mut buffer, n) {
            Ok(ws) => prop_assert_eq!(ws.intervals(), n),
            Err(e) => {
                let typed = matches!(e, Error::TooFewNodes { .. } | Error::LengthMismatch { .. });
                prop_assert!(typed, "{:?}", e);
            }
        }
    }

    /// Kajita 2003 preview gains: Ok gives finite gains and a finite, symmetric
    /// P; everything else is a typed error (bad parameters, or the DARE).
    #[test]
    fn preview_gains_total(z in param(0.2, 1.5), dt in param(1e-3, 0.02), horizon in param(0.0, 2.0),
                           qe in param(1e-3, 10.0), r in param(1e-9, 1e-3), g in param(1.0, 20.0)) {
        let params = PreviewParams { com_height: z, dt, horizon, qe, r, g };
        let Ok(len) = preview_len(dt, horizon) else {
            prop_assert!(preview_gains(&params, &mut []).is_err());
            return Ok(());
        };
        if len > MAX_LEN {
            return Ok(());
        }
        let mut gp = vec![0.0; len];
        match preview_gains(&params, &mut gp) {
            Ok(gains) => {
                prop_assert!(gains.gi.is_finite() && all_finite(&gains.gx) && all_finite(&gp));
                prop_assert!(gains.p.iter().all(|v| v.is_finite()));
                // DARE solution symmetric to rounding (relative 1e-9 of its norm).
                prop_assert!((gains.p - gains.p.transpose()).norm() <= 1e-9 * gains.p.norm());
                // The controller built from them steps on arbitrary references.
                let mut ctl = PreviewController::new(gains, &gp[..]).unwrap();
                let window = vec![0.05; len + 1];
                let step = ctl.step(&window).unwrap();
                prop_assert!(step.jerk.is_finite() && all_finite(&step.state));
            }
            Err(e) => prop_assert!(!e.to_string().is_empty()),
        }
        let mut wrong = vec![0.0; len + 1];
        let r = preview_gains(&params, &mut wrong);
        let typed = matches!(r, Err(Error::LengthMismatch { .. } | Error::NonFinite { .. } | Error::OutOfRange { .. }));
        prop_assert!(typed, "{:?}", r);
    }

    /// The preview controller: a wild reference window is Ok with a finite
    /// state, or NonFinite/LengthMismatch leaving the controller unchanged.
    #[test]
    fn preview_controller_step(window in values(9, -0.2, 0.2), extra in 0usize..2, steps in 1usize..20) {
        let params = PreviewParams { horizon: 0.016, ..PreviewParams::new(0.8) };
        let mut gp = vec![0.0; preview_len(params.dt, params.horizon).unwrap()];
        let gains = preview_gains(&params, &mut gp).unwrap();
        let mut ctl = PreviewController::new(gains, &gp[..]).unwrap();
        let window = &window[..(gp.len() + extra).min(window.len())];
        for _ in 0..steps {
            let before = ctl.state();
            match ctl.step(window) {
                Ok(s) => prop_assert!(all_finite(&s.state) && s.jerk.is_finite()),
                Err(_) => prop_assert_eq!(ctl.state(), before),
            }
        }
    }

    /// Algorithm 1: a valid pattern steps through any sensor readings with a
    /// finite state, 0 <= h <= 1, and at most N - k + 1 loop passes per cycle
    /// (and at most the cap); an invalid pattern or setting is a typed error.
    #[test]
    fn tracker_total(model in mostly_valid_model(), v_star in mostly_clean(40, 0.01, 1.0), p_star in mostly_clean(40, -0.5, 2.0),
                     dt in param(1e-4, 0.05), kv in param(-1.0, 1.0), kzmp in param(-3.0, 1.0),
                     cap in prop_oneof![Just(usize::MAX), 0usize..5], ramp in 0usize..60,
                     sensors in proptest::collection::vec((wild(), wild()), 1..120)) {
        let Ok(sqd) = model else { return Ok(()); };
        let settings = TrackerSettings { dt, kv, kzmp, max_iterations: cap, terminal_ramp_nodes: ramp, ..TrackerSettings::default() };
        let tracker = SqdTracker::new(sqd, settings, &v_star, &p_star);
        let Ok(mut tracker) = tracker else { return Ok(()); };
        let n = tracker.intervals();
        let mut q = [0.0; 2];
        let table: Vec<f64> = (0..2 * (n + 1)).map(|i| i as f64 * 0.01).collect();
        for (v_sens, p_sens) in sensors {
            let k = tracker.state().k;
            // Every accepted model, setting and pattern is in the documented
            // ranges, which keep eqs 4, 6 and 8 finite: the full contract holds.
            let s = tracker.step(&v_star, &p_star, v_sens, p_sens);
            prop_assert!(s.is_ok(), "step failed on an accepted pattern: {s:?}");
            let Ok(s) = s else { return Ok(()); };
            prop_assert!(s.iterations <= (n - k + 1).min(cap), "{} passes from k = {k}", s.iterations);
            prop_assert!((0.0..=1.0).contains(&s.h), "h = {}", s.h);
            prop_assert!(s.speed.is_finite() && s.speed > 0.0 && s.zmp.is_finite());
            prop_assert!(s.node_time.is_finite() && s.t.is_finite());
            tracker.interpolate("q", &table, 2, &mut q).unwrap();
            prop_assert!(all_finite(&q));
        }
    }

    /// Algorithm 2 (previewed lateral ZMP): any start state is Ok with L + 1
    /// finite samples and at most N nodes integrated, or a typed error.
    #[test]
    fn previewed_zmp_total(model in mostly_valid_model(), v_star in mostly_clean(30, 0.01, 1.0), px in mostly_clean(30, -0.5, 2.0),
                           py in mostly_clean(30, -0.1, 0.1), dt in param(1e-3, 0.05), horizon in param(0.0, 2.0),
                           k in 0usize..35, t_k in param(0.0, 10.0), v_k in param(0.01, 1.0), t_now in param(0.0, 10.0),
                           ramp in 0usize..60) {
        let Ok(sqd) = model else { return Ok(()); };
        let Ok(alg2) = PreviewedZmp::new(sqd, dt, horizon) else { return Ok(()); };
        let alg2 = alg2.with_terminal_ramp(ramp);
        if alg2.len() > MAX_LEN {
            return Ok(());
        }
        let view = PatternView::new(&v_star, &px, &py).unwrap();
        let mut out = vec![0.0; alg2.len() + 1];
        let start = PreviewStart { k, t_k, v_k, t_now };
        match alg2.compute(&view, &start, &mut out) {
            Ok(info) => {
                prop_assert!(all_finite(&out));
                prop_assert!(info.end_node <= view.intervals() && info.nodes <= view.intervals());
            }
            Err(e) => prop_assert!(!e.to_string().is_empty()),
        }
    }

    /// Leg IK on the built-in robot's legs: any target and guess give finite
    /// angles within `max_iterations` iterations, or a typed error.
    #[test]
    fn leg_ik_total(side in 0usize..2, xyz in (wild(), wild(), wild()), rpy in (param(-3.2, 3.2), param(-3.2, 3.2), param(-3.2, 3.2)),
                    guess in values(6, -1.5, 1.5), stretched in any::<bool>(), z0 in param(0.3, 1.0),
                    max_iterations in 0usize..80, tolerance in param(1e-12, 1e-3), damping in param(0.0, 1e-3),
                    max_step in param(0.01, 1.0)) {
        let leg: Leg = builtin_legs()[side];
        let target = Isometry3::from_parts(
            Translation3::new(xyz.0, xyz.1, xyz.2),
            UnitQuaternion::from_euler_angles(rpy.0, rpy.1, rpy.2),
        );
        let mut q = [guess[0], guess[1], guess[2], guess[3], guess[4], guess[5]];
        let settings = IkSettings { max_iterations, tolerance, damping, max_step };
        let mut z = z0;
        let r = if stretched {
            leg.inverse_stretched(&target, &mut q, &mut z, &settings)
        } else {
            leg.inverse(&target, &mut q, &settings)
        };
        // The documented validation, restated: finite guess and rotation,
        // every target coordinate (and the height guess) within
        // MAX_TARGET_DISTANCE, positive tolerance and max_step, finite damping,
        // 1..=MAX_IK_ITERATIONS iterations.
        let positive = |v: f64| v.is_finite() && v > 0.0;
        let valid = (1..=MAX_IK_ITERATIONS).contains(&max_iterations)
            && [xyz.0, xyz.1, xyz.2].iter().all(|c| c.abs() <= MAX_TARGET_DISTANCE)
            && (!stretched || z0.abs() <= MAX_TARGET_DISTANCE)
            && all_finite(&guess)
            && all_finite(target.rotation.coords.as_slice())
            && positive(tolerance)
            && positive(max_step)
            && damping.is_finite();
        prop_assert_eq!(r.is_ok(), valid, "{:?}", r);
        if let Ok(report) = r {
            // The free IK may add a knee-locked solve near full reach (documented).
            let bound = if stretched { max_iterations } else { 2 * max_iterations };
            prop_assert!(report.iterations <= bound, "{} > {bound}", report.iterations);
            prop_assert!(all_finite(&q), "q = {q:?}");
            prop_assert!(!stretched || z.is_finite(), "z = {z}");
            prop_assert!(report.position_error.is_finite());
            prop_assert!(report.orientation_error.is_finite());
        }
    }

    /// The stabilizer accepts any measurement ("any input is accepted"): its
    /// corrections stay finite after every cycle, and exactly the cycles with
    /// an implausible reading or reference (`sensor_reading::plausible`) or a
    /// reversed support box are reported.
    #[test]
    fn stabilizer_total(inputs in proptest::collection::vec(
        prop_oneof![1 => proptest::collection::vec(-1.0..1.0f64, 18), 1 => proptest::collection::vec(wild(), 18)],
        1..40)) {
        let mut stab = Stabilizer::new(StabilizerSettings::default()).unwrap();
        let mut out = StabilizerOutput::default();
        for v in inputs {
            let input = StabilizerInput {
                com_ref: [v[0], v[1]], com_velocity_ref: [v[2], v[3]], zmp_ref: [v[4], v[5]],
                com: [v[6], v[7]], com_velocity: [v[8], v[9]], zmp: [v[10], v[11]],
                foot_force: [v[12], v[13]], support: [v[14], v[15], v[16], v[17]],
            };
            stab.step(&input, &mut out);
            let finite = all_finite(&out.zmp_offset) && all_finite(&out.com_offset)
                && all_finite(&out.ankle_left) && all_finite(&out.ankle_right);
            prop_assert!(finite, "{out:?} from {input:?}");
            let usable = v.iter().all(|x| plausible(*x)) && v[14] <= v[15] && v[16] <= v[17];
            prop_assert_eq!(out.sensor_invalid, !usable, "{:?}", input);
        }
    }
}

/// The two legs of the built-in robot (loaded once).
fn builtin_legs() -> &'static [Leg; 2] {
    static LEGS: std::sync::OnceLock<[Leg; 2]> = std::sync::OnceLock::new();
    LEGS.get_or_init(|| *sqd_sim::robot_model::RobotModel::builtin().unwrap().legs())
}

/// Regression (found by the property tests): a single reference/measurement of
/// huge but finite magnitude drove `inf - inf` into the S4 integrator, and the
/// saturation test `offset.abs() > max_com_offset` did not catch NaN, so every
/// later output was NaN although the later inputs were ordinary.
#[test]
fn stabilizer_recovers_after_one_extreme_reading() {
    let mut stab = Stabilizer::new(StabilizerSettings::default()).unwrap();
    let mut out = StabilizerOutput::default();
    let support = [-0.1, 0.1, -0.1, 0.1];
    // CoM error +inf (MAX - (-MAX) overflows) and a velocity error of the sign
    // that makes k1·e1 + k2·e2 = inf - inf = NaN in S2.
    let [k1, k2, _] = stab.gains();
    let s = -(k1 * k2).signum();
    let extreme = StabilizerInput {
        com_ref: [-f64::MAX, 0.0],
        com: [f64::MAX, 0.0],
        com_velocity: [s * f64::MAX, 0.0],
        com_velocity_ref: [-s * f64::MAX, 0.0],
        foot_force: [300.0, 300.0],
        support,
        ..StabilizerInput::default()
    };
    stab.step(&extreme, &mut out);
    let ordinary = StabilizerInput {
        foot_force: [300.0, 300.0],
        support,
        ..StabilizerInput::default()
    };
    for _ in 0..1000 {
        stab.step(&ordinary, &mut out);
    }
    assert!(all_finite(&out.com_offset), "{out:?}");
}
