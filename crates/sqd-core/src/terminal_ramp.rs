//! The terminal speed ramp: an extension of the local optimisation of eq 7
//! that makes the speed error of Algorithm 1 vanish at the end of the walk.
//! Off by default: a ramp of 0 nodes is Algorithm 1 exactly (DESIGN.md §3
//! item 7).
//!
//! # Why
//!
//! Eq 7 weighs the speed error `(v_{k+1} − v_cmd)²` against
//! `β (p_k − p_cmd)²`, and `v_{k+1} = A p_k + B` (eq 6) with
//! `A = −ω² dx / v_k`, so in the solution of eq 8 the speed command counts
//! with the weight `A²` against `β`. At the end of a walk the speed is low
//! but `A²` is still small: at `v_k = 0.1` m/s, `dx = 1` mm and
//! `ω² = 11.4` 1/s², `A² = 1.3·10⁻²` against `β = 1`. The local
//! optimisation then follows the ZMP command and carries into the last node
//! whatever speed error the robot built up (the paper's Fig. 4 shows the same
//! myopia of eq 7 alone: 0.2 m/s left at x = 1.5 m). On the built-in robot
//! (three 0.5 m steps, the paper's gains) Algorithm 1 reaches the last node
//! at `v_k = 0.11` m/s against `v*_N = 0.005` m/s, and the final pose stops
//! the robot with the ZMP on the toe edges.
//!
//! # What
//!
//! Over the last `n` nodes before `N` the ZMP weight of eqs 7 and 8 falls
//! quadratically to zero:
//!
//! ```text
//! β_k = β ((N − k) / n)²   for N − k < n,      β_k = β   otherwise.
//! ```
//!
//! At `β_k → 0`, eq 8 gives `p_k = (B − v_cmd) / A`, which makes eq 6 land on
//! `v_{k+1} = v_cmd` exactly: the speed is handed over from the ZMP command
//! to the speed command along the ramp, and the ZMP `p_k` becomes whatever
//! brakes the remaining error (it is not bounded by the ZMP command range,
//! which bounds `p_cmd`). With `n = 100` (10 cm at `dx = 1` mm) the walk
//! of `sqd walk` reaches its last node at 0.007 m/s against 0.005 m/s.
//! Algorithm 2 (`previewed_zmp.rs`) uses the same schedule, so its
//! prediction of the node times stays that of Algorithm 1 without feedback.

use crate::sqd::Sqd;

/// The factor on `β` at node `k` (module docs): `((N − k) / nodes)²` when
/// `N − k < nodes`, else 1 (always 1 for `nodes = 0`). `intervals` is `N`,
/// the number of grid intervals of the pattern; `k <= N`.
pub fn beta_factor(k: usize, intervals: usize, nodes: usize) -> f64 {
    let left = intervals.saturating_sub(k);
    if left < nodes {
        let r = left as f64 / nodes as f64;
        r * r
    } else {
        1.0
    }
}

/// `sqd` with the ZMP weight of node `k`: `β · beta_factor(k, intervals, nodes)`.
pub fn model_at(sqd: &Sqd, k: usize, intervals: usize, nodes: usize) -> Sqd {
    sqd.with_beta_factor(beta_factor(k, intervals, nodes))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sqd::SpeedFloor;

    #[test]
    fn factor_is_one_before_the_ramp_and_quadratic_on_it() {
        assert_eq!(beta_factor(0, 1500, 0), 1.0);
        assert_eq!(beta_factor(1499, 1500, 0), 1.0);
        assert_eq!(beta_factor(1400, 1500, 100), 1.0);
        // N − k = 50 of 100: (1/2)².
        assert_eq!(beta_factor(1450, 1500, 100), 0.25);
        assert_eq!(beta_factor(1499, 1500, 100), 1e-4);
        assert_eq!(beta_factor(1500, 1500, 100), 0.0);
        // A ramp longer than the walk scales the whole of it.
        assert_eq!(beta_factor(0, 100, 200), 0.25);
    }

    /// On the ramp the local step tracks the speed command more and more
    /// closely: eq 8 in closed form gives
    /// `v_{k+1} − v_cmd = β_k (A p_cmd + B − v_cmd) / (β_k + A²)`, so at
    /// node `k` the ramp leaves the fraction
    /// `β_k (β + A²) / (β (β_k + A²))` of the error the full weight leaves,
    /// whatever the ZMP command.
    #[test]
    fn the_speed_command_takes_over_along_the_ramp() {
        let sqd = Sqd::new(0.001, 0.86, 1.0, 0.005, 9.81).unwrap();
        let (n, ramp) = (1500, 100);
        let (v, v_cmd, p_cmd) = (0.15, 0.05, 1.42);
        let a2 = (sqd.omega2() * sqd.dx() / v).powi(2);
        let mut last = f64::INFINITY;
        for k in [1300, 1400, 1450, 1480, 1499] {
            let ramped =
                model_at(&sqd, k, n, ramp).local_step(k, v, v_cmd, p_cmd, SpeedFloor::None);
            let full = sqd.local_step(k, v, v_cmd, p_cmd, SpeedFloor::None);
            let fraction = (ramped.next_speed - v_cmd) / (full.next_speed - v_cmd);
            let beta_k = sqd.beta() * beta_factor(k, n, ramp);
            let expected = beta_k * (sqd.beta() + a2) / (sqd.beta() * (beta_k + a2));
            // 1e-9: the same rational expression evaluated in two orders, and
            // divided by an error of about 0.1 m/s.
            assert!(
                (fraction - expected).abs() <= 1e-9,
                "k {k}: {fraction} vs {expected}"
            );
            assert!(fraction <= last, "k {k}: {fraction} above {last}");
            last = fraction;
        }
        // At the last interval (β/10⁴, A² = 5.8·10⁻³ at 0.15 m/s): 1.7 %.
        assert!(last > 0.016 && last < 0.018, "{last}");
    }
}
