//! The whole-grid local optimisation (eq 8 + floored eq 6) over the Fig. 4
//! grid of 1500 intervals. Target: median <= 20 µs.

#[path = "common/fig4.rs"]
mod fig4;

use criterion::{criterion_group, criterion_main, Criterion};
use sqd::core::local_optimization::local_optimization;

fn local_fig4(c: &mut Criterion) {
    let (sqd, p_cmd, v_cmd) = fig4::fig4_commands();
    let len = v_cmd.len();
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
