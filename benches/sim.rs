//! Standing simulation of the built-in robot with sensing and MCAP logging on.
//!
//! One iteration = 1 s of simulated time (500 control cycles of 2 ms, 1000 physics
//! steps of 1 ms), so the real-time factor is `1 s / median`. Issue 5 asks for ≥ 20×.
//! Run: `cargo bench --bench sim -- --warm-up-time 1 --measurement-time 3`.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use sqd_sim::log::{LogSetup, SimLog};
use sqd_sim::sim::{RobotDescription, SimConfig, Simulator};

fn standing(log: bool) -> Simulator {
    let mut sim =
        Simulator::new(RobotDescription::builtin(), SimConfig::default()).expect("built-in robot");
    if log {
        let path = std::env::temp_dir().join(format!("sqd-bench-sim-{}.mcap", std::process::id()));
        let l = SimLog::create(&path, &sim, LogSetup::default()).expect("log file");
        sim.attach_log(l).expect("log");
    }
    sim
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("sim_standing_1s");
    g.sample_size(10);
    for (name, log) in [("sensing+logging", true), ("sensing_only", false)] {
        let mut sim = standing(log);
        let q0 = vec![0.0; sim.joint_names().len()];
        g.bench_function(name, |b| {
            b.iter(|| {
                for _ in 0..500 {
                    black_box(sim.step_with(&q0).expect("step"));
                }
            })
        });
        sim.finish_log().expect("finish");
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
