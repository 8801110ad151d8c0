//! Worst-case timing and allocations of the whole control cycle:
//! 10⁶ `GaitController::step` cycles on the paper's walk (restarted whenever
//! it finishes), under a counting global allocator. Prints
//! `control_cycle: median_ns=… p9999_ns=… max_ns=… allocations=…`.

#[path = "../tests/common/walk_fixture.rs"]
#[allow(dead_code)]
mod walk_fixture;

use std::time::Instant;

use sqd::core::controller::{GaitInput, GaitOutput};
use walk_fixture::{count_allocations, ideal_sensors, CountingAllocator, Fixture};

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

fn main() {
    let cycles: usize = std::env::var("SQD_BENCH_CYCLES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1_000_000);
    let mut fx = Fixture::paper_walk();
    let n_joints = fx.robot.n_joints;
    let mut ctl = fx.controller();
    let mut q = vec![0.0; n_joints];
    let mut times = vec![0u64; cycles];
    let mut input = GaitInput::default();
    let (walks, allocations) = count_allocations(|| {
        let mut walks = 0usize;
        for t in times.iter_mut() {
            let mut out = GaitOutput::new(&mut q);
            let start = Instant::now();
            ctl.step(&input, &mut out);
            *t = start.elapsed().as_nanos() as u64;
            ideal_sensors(&out, &mut input);
            if out.tracker.finished && out.tracker.iterations == 0 {
                walks += 1;
                ctl.reset();
            }
        }
        walks
    });
    times.sort_unstable();
    let pick = |f: f64| times[((times.len() - 1) as f64 * f) as usize];
    println!(
        "control_cycle: median_ns={} p9999_ns={} max_ns={} allocations={} (cycles={} walks={})",
        pick(0.5),
        pick(0.9999),
        times[times.len() - 1],
        allocations,
        cycles,
        walks
    );
}
