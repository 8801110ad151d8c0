//! The control cycle never allocates and loops a bounded number of times,
//! whatever the sensors say (issue 7): 10⁶ `GaitController::step` cycles on
//! the paper's walk under a counting global allocator, with ideal sensors,
//! NaN, infinities, huge ZMPs, zero speed and a "fall" mixed in, then each
//! wild reading held for many consecutive cycles.

mod common;

use common::walk_fixture::{count_allocations, ideal_sensors, CountingAllocator, Fixture};
use sqd::core::controller::{GaitController, GaitInput, GaitOutput};

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

#[test]
fn a_million_cycles_allocate_nothing_and_stay_bounded() {
    let mut fx = Fixture::paper_walk();
    // The swing legs solved in the pitched pelvis frame, their soles
    // levelled against the roll (the ideal sensors lean 0.3° and roll 0.3°):
    // the longest path of the merge.
    fx.settings.swing_pitch_gain = 1.0;
    fx.settings.swing_roll_gain = 1.0;
    let cap = fx.settings.tracker.max_iterations;
    // The module docs' bound on the IK work of a cycle.
    let ik_cap = 6 * fx.settings.ik.max_iterations;
    let n_joints = fx.robot.n_joints;
    let intervals = fx.nodes.len() - 1;
    let mut ctl = fx.controller();
    let mut q = vec![0.0; n_joints];
    let mut input = GaitInput::default();
    let ((max_iter, max_ik, walks, bad, falls, unflagged), allocations) = count_allocations(|| {
        let mut max_iter = 0usize;
        // Wild readings (all but zero speed and the fall, which are states)
        // that the flags did not report as invalid.
        let mut unflagged = 0usize;
        let mut max_ik = 0usize;
        let mut walks = 0usize;
        let mut bad = 0usize;
        // Fall flags: (on the fallen readings, missed there, on ideal readings).
        let mut falls = (0usize, 0usize, 0usize);
        // The first cycle (a zero reading) and the first after a reset (the
        // end of the last walk, 1.5 m from the new reference) read a CoM far
        // from the reference: a genuine "fall", not an ideal reading.
        let mut restarted = true;
        let mut lcg: u64 = 1;
        for cycle in 0..1_000_000u64 {
            // Every 7th cycle a wild reading, in turn NaN, ±inf, a huge ZMP,
            // zero speed, a fallen robot (CoM on the ground, 1 m off), bad
            // forces, non-finite and implausible sole positions, non-finite
            // and impossible trunk pitch and roll readings.
            lcg = lcg
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let mut sensed = input;
            let wild = cycle % 7 == 3;
            let kind = ((lcg >> 33) % WILD_KINDS as u64) as usize;
            if wild {
                apply_wild(kind, &mut sensed);
            }
            let mut out = GaitOutput::new(&mut q);
            ctl.step(&sensed, &mut out);
            max_iter = max_iter.max(out.tracker.iterations);
            max_ik = max_ik.max(out.ik_iterations);
            if out.q.iter().any(|v| !v.is_finite()) || out.flags.internal_error {
                bad += 1;
            }
            if wild && kind != 3 && kind != 4 && !out.flags.sensor_invalid {
                unflagged += 1;
            }
            match (wild, kind, out.flags.fall_detected) {
                (true, 4, true) => falls.0 += 1,
                (true, 4, false) => falls.1 += 1,
                (false, _, true) if !restarted => falls.2 += 1,
                _ => {}
            }
            restarted = false;
            ideal_sensors(&out, &mut input);
            if out.tracker.finished && out.tracker.iterations == 0 {
                walks += 1;
                ctl.reset();
                restarted = true;
            }
        }
        (max_iter, max_ik, walks, bad, falls, unflagged)
    });
    assert_eq!(allocations, 0, "the control cycle allocated");
    assert_eq!(bad, 0, "non-finite joint targets or internal errors");
    assert_eq!(unflagged, 0, "wild readings not reported as sensor_invalid");
    // Algorithm 1's cap; the structural bound N − k is larger.
    assert!(max_iter <= cap && max_iter <= intervals, "{max_iter}");
    assert!(max_ik <= ik_cap, "{max_ik} IK iterations > {ik_cap}");
    assert!(walks >= 10, "only {walks} walks completed");
    // The controller reports every fallen reading as a fall, and no ideal one.
    assert!(falls.0 > 1000 && falls.1 == 0 && falls.2 == 0, "{falls:?}");
    eprintln!("max iterations {max_iter}, IK {max_ik}, walks {walks}, falls {falls:?}");
}

/// Number of kinds of wild reading of [`apply_wild`].
const WILD_KINDS: usize = 12;

/// Applies wild reading `kind` (`0..WILD_KINDS`) to `input`.
fn apply_wild(kind: usize, input: &mut GaitInput) {
    match kind {
        0 => input.zmp = [f64::NAN, f64::NAN],
        1 => input.com_velocity = [f64::INFINITY, f64::NEG_INFINITY, 0.0],
        2 => input.zmp = [1e12, -1e12],
        3 => input.com_velocity = [0.0; 3],
        4 => input.com = [input.com[0] + 1.0, 0.5, 0.1],
        5 => input.foot_force = [f64::NAN, -1e9],
        6 => input.sole_position = Some([[f64::NAN, 0.1], [f64::INFINITY, -0.1]]),
        7 => {
            // One sole beyond any plausible reading, the other 7 m off, both loaded.
            input.sole_position = Some([[1e300, -1e300], [0.3, 7.0]]);
            input.foot_force = [600.0, 600.0];
        }
        8 => input.base_pitch = Some(f64::NAN),
        // Beyond ±π/2, where the Euler pitch is undefined.
        9 => input.base_pitch = Some(3.0),
        10 => input.base_roll = Some(f64::INFINITY),
        // Upside down.
        _ => input.base_roll = Some(-3.0),
    }
}

/// Runs `cycles` cycles of `ctl` with `input` held, returns (largest
/// Algorithm 1 iterations, largest IK iterations, cycles with a non-finite
/// target or an internal error, cycles with the fall flag).
fn hold(
    ctl: &mut GaitController<'_>,
    input: &GaitInput,
    q: &mut [f64],
    cycles: usize,
) -> [usize; 4] {
    let mut r = [0usize; 4];
    for _ in 0..cycles {
        let mut out = GaitOutput::new(q);
        ctl.step(input, &mut out);
        r[0] = r[0].max(out.tracker.iterations);
        r[1] = r[1].max(out.ik_iterations);
        r[2] += usize::from(out.q.iter().any(|v| !v.is_finite()) || out.flags.internal_error);
        r[3] += usize::from(out.flags.fall_detected);
    }
    r
}

/// Each wild reading held for 2000 cycles (4 s) from the middle of the walk:
/// a sensor that stays broken or a robot lying on the ground. Still no
/// allocation, bounded loops, finite targets; a held fall is reported every
/// cycle.
#[test]
fn sustained_wild_readings_stay_bounded() {
    let mut fx = Fixture::paper_walk();
    // The swing legs solved in the pitched pelvis frame, their soles
    // levelled against the roll (the ideal sensors lean 0.3° and roll 0.3°):
    // the longest path of the merge.
    fx.settings.swing_pitch_gain = 1.0;
    fx.settings.swing_roll_gain = 1.0;
    let cap = fx.settings.tracker.max_iterations;
    let ik_cap = 6 * fx.settings.ik.max_iterations;
    let n_joints = fx.robot.n_joints;
    let mut ctl = fx.controller();
    let mut q = vec![0.0; n_joints];
    for kind in 0..WILD_KINDS {
        ctl.reset();
        // Walk ideally to the middle of the pattern's time (2000 cycles).
        let mut input = GaitInput::default();
        for _ in 0..2000 {
            let mut out = GaitOutput::new(&mut q);
            ctl.step(&input, &mut out);
            ideal_sensors(&out, &mut input);
        }
        apply_wild(kind, &mut input);
        let (r, allocations) = count_allocations(|| hold(&mut ctl, &input, &mut q, 2000));
        assert_eq!(allocations, 0, "kind {kind}: the control cycle allocated");
        assert!(
            r[0] <= cap && r[1] <= ik_cap,
            "kind {kind}: iterations {r:?}"
        );
        assert_eq!(
            r[2], 0,
            "kind {kind}: non-finite targets or internal errors"
        );
        if kind == 4 {
            assert_eq!(r[3], 2000, "the held fall was not reported every cycle");
        }
    }
}
