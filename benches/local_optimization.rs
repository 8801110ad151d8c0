//! The whole-grid local optimisation (eq 8 + floored eq 6) over the Fig. 4
//! grid of 1500 intervals. Target: median <= 20 µs.

use criterion::{criterion_group, criterion_main, Criterion};
use sqd::core::commands::StepPlan;
use sqd::core::local_optimization::local_optimization;
use sqd::core::sqd::Sqd;

fn local_fig4(c: &mut Criterion) {
    let plan = StepPlan::default();
    let len = plan.node_len().expect("Fig. 4 plan");
    let (mut x, mut p_cmd, mut v_cmd) = (vec![0.0; len], vec![0.0; len], vec![0.0; len]);
    plan.commands(&mut x, &mut p_cmd, &mut v_cmd)
        .expect("commands");
    let sqd = Sqd::new(plan.dx, 0.8, 1.0, plan.eps, 9.81).expect("model");
    let (mut v, mut p) = (vec![0.0; len], vec![0.0; len - 1]);
    c.bench_function("local_optimization_n1500", |b| {
        b.iter(|| {
            local_optimization(&sqd, &p_cmd, &v_cmd, &mut v, &mut p).expect("local optimisation");
            v[len - 1]
        })
    });
}

criterion_group!(benches, local_fig4);
criterion_main!(benches);
