//! Lateral control benchmarks (issue 3): DARE + all preview gains, one preview
//! controller step, and Algorithm 2 (previewed ZMP), at T = 2 ms, L = 800.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use sqd::core::preview::PreviewController;
use sqd::core::preview_gains::{preview_gains, PreviewParams};
use sqd::core::previewed_zmp::{PatternView, PreviewStart, PreviewedZmp};
use sqd::core::sqd::Sqd;

const L: usize = 800;

fn gains(c: &mut Criterion) {
    let params = PreviewParams::new(0.8);
    let mut gp = [0.0; L];
    c.bench_function("dare_and_preview_gains_T2ms_L800", |b| {
        b.iter(|| preview_gains(black_box(&params), &mut gp).map(|g| g.gi))
    });
}

fn controller_step(c: &mut Criterion) {
    let mut gp = [0.0; L];
    let gains = preview_gains(&PreviewParams::new(0.8), &mut gp).unwrap();
    let mut ctl = PreviewController::new(gains, &gp[..]).unwrap();
    let window: Vec<f64> = (0..=L).map(|j| 0.1 * (j as f64 * 0.004).sin()).collect();
    c.bench_function("preview_controller_step_L800", |b| {
        b.iter(|| ctl.step(black_box(&window)).map(|s| s.jerk))
    });
}

fn algorithm2(c: &mut Criterion) {
    // A constant-speed walk at 0.7 m/s (p*_x = x keeps eq 8 at v*): 1120 nodes
    // of 1 mm inside the 1.6 s horizon, far from the end of the pattern.
    let (n, dx, v) = (3000usize, 0.001, 0.7);
    let v_star = vec![v; n + 1];
    let px_star: Vec<f64> = (0..=n).map(|k| dx * k as f64).collect();
    let py_star: Vec<f64> = (0..=n)
        .map(|k| 0.1 * (std::f64::consts::PI * dx * k as f64 / 0.5).sin())
        .collect();
    let pattern = PatternView::new(&v_star, &px_star, &py_star).unwrap();
    let sqd = Sqd::new(dx, 0.8, 1.0, 0.005, 9.81).unwrap();
    let alg = PreviewedZmp::new(sqd, 0.002, 1.6).unwrap();
    let start = PreviewStart {
        k: 200,
        t_k: 0.2 / v,
        v_k: v,
        t_now: 0.2 / v + 0.0005,
    };
    let mut out = vec![0.0; L + 1];
    assert!(alg.compute(&pattern, &start, &mut out).unwrap().nodes >= 1120);
    c.bench_function("previewed_zmp_0.7mps_L800", |b| {
        b.iter(|| {
            alg.compute(&pattern, black_box(&start), &mut out)
                .map(|i| i.nodes)
        })
    });
}

criterion_group!(benches, gains, controller_step, algorithm2);
criterion_main!(benches);
