//! Joint limit rows only where they can act.
//!
//! rapier 0.36 builds a velocity-constraint row for every limited axis of a
//! multibody in every solver substep (`unit_joint_limit_constraint`, from the
//! joint coordinates at the start of that substep): a column of the inverse
//! mass matrix (one LU solve of the ndofs-square augmented mass matrix) and a
//! row in every solver iteration. The row can only push when the joint already
//! violates its limit at the start of the substep: its impulse bounds are
//! `[−∞, 0]` below the lower limit, `[0, +∞]` above the upper one and `[0, 0]`
//! in between, where its bias is zero too, so it adds exactly zero impulse.
//! (Multibody rows are not warm-started, so dropping rows shifts nothing else;
//! the simulator drives no rapier motors, whose rows also read the limits.)
//!
//! [`arm_violated_limits`] therefore switches each limited axis's limit on
//! before a physics step only if the joint is outside its range at that
//! moment, from the same coordinates and comparisons rapier uses. With one
//! solver substep per step (the simulator's default,
//! [`super::SimConfig::substeps`]) that step computes what it would with every
//! row, bit for bit (the walk's log and the test below), with 12 fewer LU
//! solves per step on the built-in robot's 12 limited joints when none is at a
//! limit (about 7 % of the simulator's time). With several substeps a joint
//! could cross its limit between substeps, so the simulator keeps every row
//! then.

use rapier3d::prelude::{JointAxesMask, Multibody};

use super::loader::JointDof;

/// Sets each limited joint's limit bit iff its coordinate is outside its
/// limits now (module docs). Joints without limits are left alone.
pub(crate) fn arm_violated_limits(multibody: &mut Multibody, joints: &[JointDof]) {
    for j in joints.iter().filter(|j| j.limited) {
        let Some(link) = multibody.link_mut(j.link_id) else {
            continue;
        };
        let q = link.joint.coords()[j.axis];
        let data = &mut link.joint.data;
        let limits = data.limits[j.axis];
        let bit = JointAxesMask::from_bits_truncate(1 << j.axis);
        if q < limits.min || limits.max < q {
            data.limit_axes |= bit;
        } else {
            data.limit_axes &= !bit;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::{RobotDescription, SimConfig, Simulator};

    /// 1.5 s of the built-in robot driven against its limits: both knees
    /// commanded 0.3 rad beyond their lower limit (stretched, 0), the left hip
    /// roll 0.2 rad beyond its upper one, and the hip and ankle pitches swinging
    /// inside their ranges, so limit rows switch on and off. With only the
    /// violated limits armed, every sensor reading is bit-identical to rapier
    /// with a row on every limited joint (compared through `{:?}`, which prints
    /// every f64 exactly and NaN as NaN), and the knee limit still holds.
    ///
    /// With two substeps a joint can cross its limit between them, so the
    /// simulator keeps every row: the same comparison holds there too (it
    /// failed at cycle 0 while substeps were armed as well).
    #[test]
    fn arming_only_violated_limits_changes_no_step() {
        for substeps in [1, 2] {
            compare_with_every_limit_row(substeps);
        }
    }

    fn compare_with_every_limit_row(substeps: usize) {
        let run = |every_limit_row: bool| {
            let cfg = SimConfig {
                substeps,
                ..SimConfig::default()
            };
            let mut sim = Simulator::new(RobotDescription::builtin().unwrap(), cfg).unwrap();
            sim.every_limit_row = every_limit_row;
            let names = sim.joint_names().to_vec();
            let index = |name: &str| names.iter().position(|n| n == name).unwrap();
            let mut readings = Vec::new();
            let mut lowest_knee = f64::INFINITY;
            for cycle in 0..750 {
                let phase = (cycle as f64 * 0.002 * core::f64::consts::TAU).sin();
                let mut q = vec![0.0; names.len()];
                for knee in ["L_KNEE", "R_KNEE"] {
                    q[index(knee)] = -0.3;
                }
                q[index("L_HIP_R")] = 0.785 + 0.2;
                for (hip, ankle) in [("L_HIP_P", "L_ANKLE_P"), ("R_HIP_P", "R_ANKLE_P")] {
                    q[index(hip)] = -0.3 * phase;
                    q[index(ankle)] = 0.3 * phase;
                }
                sim.set_targets(&q).unwrap();
                let s = sim.step().unwrap();
                lowest_knee = lowest_knee.min(s.q[index("L_KNEE")]);
                readings.push(format!("{s:?}"));
            }
            (readings, lowest_knee)
        };
        let (armed, lowest_knee) = run(false);
        let (every_row, _) = run(true);
        for (cycle, (a, b)) in armed.iter().zip(&every_row).enumerate() {
            assert_eq!(a, b, "substeps {substeps}, cycle {cycle}");
        }
        // Without the limit the servo would take the knee to its −0.3 rad target
        // (kp = 1e4 N·m/rad, 3 kN·m at the limit); the soft limit row (rapier's
        // default softness) lets it in by 0.021 rad against that torque.
        assert!(lowest_knee > -0.05, "knee went to {lowest_knee} rad");
    }
}
