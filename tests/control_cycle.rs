//! The control cycle never allocates and loops a bounded number of times,
//! whatever the sensors say (issue 7): 10⁶ `GaitController::step` cycles on
//! the paper's walk under a counting global allocator, with ideal sensors,
//! NaN, infinities, huge ZMPs, zero speed and a "fall" mixed in.

mod common;

use common::walk_fixture::{count_allocations, ideal_sensors, CountingAllocator, Fixture};
use sqd::core::controller::{GaitInput, GaitOutput};

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

#[test]
fn a_million_cycles_allocate_nothing_and_stay_bounded() {
    let mut fx = Fixture::paper_walk();
    let cap = fx.settings.tracker.max_iterations;
    let n_joints = fx.robot.n_joints;
    let intervals = fx.nodes.len() - 1;
    let mut ctl = fx.controller();
    let mut q = vec![0.0; n_joints];
    let mut input = GaitInput::default();
    let ((max_iter, walks, bad), allocations) = count_allocations(|| {
        let mut max_iter = 0usize;
        let mut walks = 0usize;
        let mut bad = 0usize;
        let mut lcg: u64 = 1;
        for cycle in 0..1_000_000u64 {
            // Every 7th cycle a wild reading, in turn NaN, ±inf, a huge ZMP,
            // zero speed, a fallen robot (CoM on the ground, 1 m off).
            lcg = lcg
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let mut sensed = input;
            if cycle % 7 == 3 {
                match (lcg >> 33) % 6 {
                    0 => sensed.zmp = [f64::NAN, f64::NAN],
                    1 => sensed.com_velocity = [f64::INFINITY, f64::NEG_INFINITY, 0.0],
                    2 => sensed.zmp = [1e12, -1e12],
                    3 => sensed.com_velocity = [0.0; 3],
                    4 => sensed.com = [sensed.com[0] + 1.0, 0.5, 0.1],
                    _ => sensed.foot_force = [f64::NAN, -1e9],
                }
            }
            let mut out = GaitOutput::new(&mut q);
            ctl.step(&sensed, &mut out);
            max_iter = max_iter.max(out.tracker.iterations);
            if out.q.iter().any(|v| !v.is_finite()) || out.flags.internal_error {
                bad += 1;
            }
            ideal_sensors(&out, &mut input);
            if out.tracker.finished && out.tracker.iterations == 0 {
                walks += 1;
                ctl.reset();
            }
        }
        (max_iter, walks, bad)
    });
    assert_eq!(allocations, 0, "the control cycle allocated");
    assert_eq!(bad, 0, "non-finite joint targets or internal errors");
    // Algorithm 1's cap; the structural bound N − k is larger.
    assert!(max_iter <= cap && max_iter <= intervals, "{max_iter}");
    assert!(walks >= 10, "only {walks} walks completed");
    eprintln!("max iterations {max_iter}, walks {walks}");
}
