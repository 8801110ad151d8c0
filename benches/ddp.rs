//! DDP on the Fig. 4 problem (eq 9; N = 1500, com_height = 0.8 m), from the
//! default start (the local optimisation), with a workspace allocated once.
//! Target: median <= 0.5 ms.

use criterion::{criterion_group, criterion_main, Criterion};
use sqd::core::commands::StepPlan;
use sqd::core::ddp::{optimize_pattern, DdpSettings, DdpStatus, DdpWorkspace};
use sqd::core::sqd::Sqd;

fn ddp_fig4(c: &mut Criterion) {
    let plan = StepPlan::default();
    let len = plan.node_len().expect("Fig. 4 plan");
    let (mut x, mut p_cmd, mut v_cmd) = (vec![0.0; len], vec![0.0; len], vec![0.0; len]);
    plan.commands(&mut x, &mut p_cmd, &mut v_cmd)
        .expect("commands");
    let sqd = Sqd::new(plan.dx, 0.8, 1.0, plan.eps, 9.81).expect("model");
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
