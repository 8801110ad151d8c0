//! DDP on the Fig. 4 problem (eq 9; N = 1500, com_height = 0.8 m), from the
//! default start (the local optimisation), with a workspace allocated once.
//! Target: median <= 0.5 ms.

#[path = "common/fig4.rs"]
mod fig4;

use criterion::{criterion_group, criterion_main, Criterion};
use sqd::core::ddp::{optimize_pattern, DdpSettings, DdpStatus, DdpWorkspace};

fn ddp_fig4(c: &mut Criterion) {
    let (sqd, p_cmd, v_cmd) = fig4::fig4_commands();
    let len = v_cmd.len();
    let n = len - 1;
    let mut buffer = vec![0.0; DdpWorkspace::required_len(n)];
    let settings = DdpSettings::default();
    c.bench_function("ddp_fig4_n1500", |b| {
        b.iter(|| {
            let mut ws = DdpWorkspace::new(&mut buffer, n).expect("workspace");
            let r = optimize_pattern(&sqd, &p_cmd, &v_cmd, None, &settings, &mut ws).expect("ddp");
            assert_eq!(r.status, DdpStatus::Converged);
            r.cost
        })
    });
}

criterion_group!(benches, ddp_fig4);
criterion_main!(benches);
