//! Worst-case timing and allocations of the whole control cycle:
//! 10⁶ `GaitController::step` cycles on the paper's walk (restarted whenever
//! it finishes), under a counting global allocator. Prints
//! `control_cycle: median_ns=… p9999_ns=… max_ns=… allocations=…`.
//!
//! Wall-clock times include whatever the OS does to the thread (preemption by
//! other processes, interrupts): on a shared machine the wall maximum is the
//! machine's, not the controller's. The thread's CPU time of each cycle
//! (`CLOCK_THREAD_CPUTIME_ID`, which stops while the thread is descheduled) is
//! printed beside it as `cpu_median_ns`, `cpu_max_ns`: closer to the
//! controller's own worst case, though on a virtual machine it still counts
//! time the hypervisor takes from a running vCPU (cycles of 8 ms CPU were seen
//! on the loaded 2-core VM, 500x the work of any cycle).
//!
//! The walk repeats identically (ideal sensors, the same pattern), so cycle `i`
//! of every walk does the same work. `work_max_ns` is the largest over `i` of the
//! *smallest* wall time cycle `i` took in any of the walks: the slowest cycle's
//! own cost with the machine's interference filtered out (an interruption would
//! have to hit the same cycle in every walk to count).

#[path = "../tests/common/walk_fixture.rs"]
#[allow(dead_code)]
mod walk_fixture;

use std::time::Instant;

/// CPU time consumed by the calling thread, ns.
fn thread_cpu_ns() -> u64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid, writable timespec; the clock id is a constant.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    assert_eq!(rc, 0, "clock_gettime(CLOCK_THREAD_CPUTIME_ID)");
    ts.tv_sec as u64 * 1_000_000_000 + ts.tv_nsec as u64
}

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
    let mut cpu_times = vec![0u64; cycles];
    // Fastest time of cycle i of a walk over all walks (a walk is ~7000 cycles).
    let mut fastest_by_index = vec![u64::MAX; cycles];
    let mut input = GaitInput::default();
    let (walks, allocations) = count_allocations(|| {
        let mut walks = 0usize;
        let mut index = 0usize;
        for (t, cpu) in times.iter_mut().zip(cpu_times.iter_mut()) {
            let mut out = GaitOutput::new(&mut q);
            let cpu_start = thread_cpu_ns();
            let start = Instant::now();
            ctl.step(&input, &mut out);
            *t = start.elapsed().as_nanos() as u64;
            *cpu = thread_cpu_ns() - cpu_start;
            if let Some(f) = fastest_by_index.get_mut(index) {
                *f = (*f).min(*t);
            }
            index += 1;
            ideal_sensors(&out, &mut input);
            if out.tracker.finished && out.tracker.iterations == 0 {
                walks += 1;
                index = 0;
                ctl.reset();
            }
        }
        walks
    });
    times.sort_unstable();
    cpu_times.sort_unstable();
    // Indices past the end of every walk were never timed.
    let work_max = fastest_by_index
        .iter()
        .filter(|&&f| f != u64::MAX)
        .max()
        .copied()
        .unwrap_or(0);
    let pick = |v: &[u64], f: f64| v[((v.len() - 1) as f64 * f) as usize];
    println!(
        "control_cycle: median_ns={} p9999_ns={} max_ns={} allocations={} \
         cpu_median_ns={} cpu_p9999_ns={} cpu_max_ns={} work_max_ns={} (cycles={} walks={})",
        pick(&times, 0.5),
        pick(&times, 0.9999),
        pick(&times, 1.0),
        allocations,
        pick(&cpu_times, 0.5),
        pick(&cpu_times, 0.9999),
        pick(&cpu_times, 1.0),
        work_max,
        cycles,
        walks
    );
}
