//! The local optimisation (eq 8) applied over the whole grid, offline: the
//! ZMP and speed pattern of the paper's Fig. 4 ("bold" lines), and the default
//! initial guess of the global problem (eq 9, [`crate::ddp`]).
//!
//! Following DESIGN.md §3 item 5, for `k = 0..N-1` the ZMP `p_k` of eq 8 targets
//! `v_cmd_k` (index `k`, as in Algorithm 1 lines 8 and 12) and
//! `v_{k+1} = max(eq 6, eps)` (Algorithm 1 line 15), starting from `v_0 = eps`.
//! `p_N` is not produced (it would be `p_cmd_N`).

use crate::sqd::{SpeedFloor, Sqd};
use crate::Error;

/// Checks the commands of eqs 7–9 (`p_cmd`, `v_cmd`: equal lengths `N + 1 >= 2`,
/// finite) and returns `N + 1`.
pub(crate) fn check_commands(p_cmd: &[f64], v_cmd: &[f64]) -> Result<usize, Error> {
    let len = v_cmd.len();
    if len < 2 {
        return Err(Error::TooFewNodes {
            name: "v_cmd",
            min: 2,
            got: len,
        });
    }
    Error::check_len("p_cmd", len, p_cmd.len())?;
    Error::check_all_finite("p_cmd", p_cmd)?;
    Error::check_all_finite("v_cmd", v_cmd)?;
    Ok(len)
}

/// Runs the local optimisation over the grid `k = 0..N`.
///
/// - `p_cmd`: commanded ZMP, length `N + 1` (m); `p_cmd_N` is not used but keeps
///   the command arrays on the grid;
/// - `v_cmd`: commanded speed, length `N + 1` (m/s);
/// - `v`: output speeds `v_0..v_N`, length `N + 1` (m/s), `v_0 = eps`, all `>= eps`;
/// - `p`: output ZMP `p_0..p_{N-1}` of eq 8, length `N` (m).
///
/// Errors: fewer than 2 nodes, length mismatches, non-finite commands, or a
/// result that overflows to a non-finite value (reported as
/// [`Error::NonFinite`] naming `v` or `p` and the node).
pub fn local_optimization(
    sqd: &Sqd,
    p_cmd: &[f64],
    v_cmd: &[f64],
    v: &mut [f64],
    p: &mut [f64],
) -> Result<(), Error> {
    let len = check_commands(p_cmd, v_cmd)?;
    Error::check_len("v", len, v.len())?;
    Error::check_len("p", len - 1, p.len())?;
    let mut speed = sqd.eps();
    v[0] = speed;
    for (k, ((pk, vnext), (&vc, &pc))) in p
        .iter_mut()
        .zip(v[1..].iter_mut())
        .zip(v_cmd.iter().zip(p_cmd.iter()))
        .enumerate()
    {
        let step = sqd.local_step(k, speed, vc, pc, SpeedFloor::Eps);
        if !step.zmp.is_finite() {
            return Err(Error::NonFinite {
                name: "p",
                index: k,
            });
        }
        if !step.next_speed.is_finite() {
            return Err(Error::NonFinite {
                name: "v",
                index: k + 1,
            });
        }
        *pk = step.zmp;
        *vnext = step.next_speed;
        speed = step.next_speed;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::commands::StepPlan;

    fn fig4() -> ([f64; 1501], [f64; 1501]) {
        let (mut x, mut p, mut v) = ([0.0; 1501], [0.0; 1501], [0.0; 1501]);
        StepPlan::default()
            .commands(&mut x, &mut p, &mut v)
            .unwrap();
        (p, v)
    }

    #[test]
    fn each_node_minimises_eq7_and_follows_eq6_with_the_floor() {
        let m = Sqd::new(0.001, 0.8, 1.0, 0.005, 9.81).unwrap();
        let (pc, vc) = fig4();
        let (mut v, mut p) = ([0.0; 1501], [0.0; 1500]);
        local_optimization(&m, &pc, &vc, &mut v, &mut p).unwrap();
        assert_eq!(v[0], 0.005);
        for k in 0..1500 {
            let x = 0.001 * k as f64;
            // Independent evaluation of eq 6 (LIPM acceleration times dx/v).
            let raw = v[k] + 9.81 / 0.8 * (x - p[k]) * 0.001 / v[k];
            assert!((v[k + 1] - raw.max(0.005)).abs() <= 1e-15 * raw.abs().max(1.0));
            let cost = |q: f64| {
                let vn = v[k] + 9.81 / 0.8 * (x - q) * 0.001 / v[k];
                (vn - vc[k]).powi(2) + (q - pc[k]).powi(2)
            };
            // eq 8 minimises eq 7 (a convex quadratic in p): perturbations cost more.
            let j0 = cost(p[k]);
            assert!(cost(p[k] + 1e-4) > j0 && cost(p[k] - 1e-4) > j0, "node {k}");
        }
    }

    #[test]
    fn fig4_local_optimisation_does_not_stop() {
        let m = Sqd::new(0.001, 0.8, 1.0, 0.005, 9.81).unwrap();
        let (pc, vc) = fig4();
        let (mut v, mut p) = ([0.0; 1501], [0.0; 1500]);
        local_optimization(&m, &pc, &vc, &mut v, &mut p).unwrap();
        // The paper: "the speed still remains 0.2 m/s" at x = 1.5 m, i.e. 40 eps.
        assert!(v[1500] > 20.0 * 0.005, "v_N = {}", v[1500]);
    }

    #[test]
    fn bad_buffers_are_rejected() {
        let m = Sqd::new(0.001, 0.8, 1.0, 0.005, 9.81).unwrap();
        let (mut v, mut p) = ([0.0; 3], [0.0; 2]);
        assert!(matches!(
            local_optimization(&m, &[0.0], &[0.0], &mut v[..1], &mut p[..0]),
            Err(Error::TooFewNodes { .. })
        ));
        assert!(matches!(
            local_optimization(&m, &[0.0; 3], &[0.1; 3], &mut v, &mut p[..1]),
            Err(Error::LengthMismatch { name: "p", .. })
        ));
        assert!(matches!(
            local_optimization(&m, &[0.0, f64::NAN, 0.0], &[0.1; 3], &mut v, &mut p),
            Err(Error::NonFinite {
                name: "p_cmd",
                index: 1
            })
        ));
        assert!(matches!(
            local_optimization(&m, &[0.0; 3], &[1e308; 3], &mut v, &mut p),
            Err(Error::NonFinite { .. })
        ));
    }
}
