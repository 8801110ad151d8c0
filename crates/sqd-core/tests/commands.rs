//! Commands of random step plans against their defining properties
//! (DESIGN.md §3 items 2-3).

use proptest::prelude::*;
use sqd_core::commands::StepPlan;
use sqd_core::local_optimization::local_optimization;
use sqd_core::sqd::Sqd;

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn staircase_and_trapezoid_properties(
        n_steps in 1usize..6,
        step_length in 0.05f64..0.8,
        v_ratio in 0.0f64..1.0,
        dx_index in 0usize..3,
        com_height in 0.3f64..1.5,
    ) {
        let dx = [0.001, 0.002, 0.005][dx_index];
        let eps = 0.005;
        let v_max = eps + v_ratio;
        let plan = StepPlan { n_steps, step_length, v_max, dx, eps };
        let len = plan.node_len().unwrap();
        let (mut x, mut p, mut v) = (vec![0.0; len], vec![0.0; len], vec![0.0; len]);
        plan.commands(&mut x, &mut p, &mut v).unwrap();
        prop_assert_eq!(v[0], eps);
        prop_assert!((v[len - 1] - eps).abs() < 1e-12);
        for k in 0..len {
            // A foot position j * L, j in 0..=n_steps, the nearest one to x_k
            // (ties at midpoints go forward).
            let j = (p[k] / step_length).round();
            prop_assert!((p[k] - j * step_length).abs() < 1e-12 && (0.0..=n_steps as f64).contains(&j));
            // Nearest foot: within half a step of the hip (the grid may end a
            // little before the last foot, never after it).
            prop_assert!((p[k] - x[k]).abs() <= 0.5 * step_length + 1e-9);
            prop_assert!(v[k] >= eps - 1e-15 && v[k] <= v_max + 1e-12);
            if k > 0 {
                prop_assert!(p[k] >= p[k - 1]);
            }
        }
        // The whole-grid local optimisation stays above eps and finite.
        let sqd = Sqd::new(dx, com_height, 1.0, eps, 9.81).unwrap();
        let (mut vl, mut pl) = (vec![0.0; len], vec![0.0; len - 1]);
        local_optimization(&sqd, &p, &v, &mut vl, &mut pl).unwrap();
        prop_assert!(vl.iter().all(|&s| s >= eps && s.is_finite()));
        prop_assert!(pl.iter().all(|z| z.is_finite()));
    }
}
