//! Foot force difference control in the heel/toe double support: the load is
//! shared between the rear toe and the front heel as the ZMP reference says,
//! by raising the sole target of the foot that carries more than its share
//! and lowering the other's.
//!
//! This is the foot force difference control of S. Kajita et al., "Biped
//! walking stabilization based on linear inverted pendulum tracking", IROS
//! 2010, used there in double support with bent knees. With stretched knees
//! it is still available, because the merge of the controller
//! ([`crate::controller`]) keeps one loaded knee **exactly stretched** (it sets
//! the pelvis height) and lets the other bend slightly: a difference of the
//! two sole heights is taken up by the bent knee. Without it the two rigid
//! stretched legs share the load by sub-millimetre geometry errors: on the
//! built-in robot the rear toe carried the whole robot for most of each
//! heel/toe double support, with the ZMP on its edge (the measured ZMP was
//! strictly inside the support polygon in 80 of 239 such cycles; 172 of 234
//! with the control).
//!
//! # The law
//!
//! Let `x_r = x_rear + toe` and `x_f = x_front − heel` (m) be the facing edges
//! of the two pattern soles (the rear toe and the front heel, the edges the
//! soles roll on), `p` the ZMP reference (m, the stabilizer's modified ZMP)
//! and `F = f_L + f_R` the measured total vertical force (N). The reference
//! shares the load in proportion to where `p` lies between the edges,
//!
//! ```text
//! α_front = clamp((p − x_r) / (x_f − x_r), 0, 1),        Δf_d = (2 α_L − 1) F     (F1)
//! ```
//!
//! (`α_L` the left foot's share: `α_front` if the left foot is in front,
//! `1 − α_front` otherwise), and the sole height difference `z = z_L − z_R`
//! (m) follows the force difference error with damping `D` and a return to
//! zero with time constant `T_z` (Kajita 2010):
//!
//! ```text
//! ż = ((f_L − f_R) − Δf_d) / D − z / T_z,     z_L += z / 2,   z_R −= z / 2        (F2)
//! ```
//!
//! integrated over the control cycle `T` by forward Euler and clamped to
//! `±max_offset`. The control acts while the pattern loads both feet, the
//! facing edges are at least `min_separation` apart (a heel/toe double
//! support; with the feet side by side `F1` is undefined) and `F` exceeds the
//! contact threshold; otherwise only the return term acts, so `z` has decayed
//! by the time the rear foot swings.
//!
//! **Default gains and why** (measured 2026-12-12 on the built-in robot's
//! default walk, the `walk_debug` example with `FFD`, `FFT`; the share of
//! cycles with the measured ZMP strictly inside the support polygon, 92.9 %
//! without the control): `D = 4·10⁴ N·s/m` — a force error of 1 kN moves
//! the soles apart at 2.5 cm/s —, `T_z = 0.05 s` (a fifth of a double
//! support), giving 96.9 %. The loop closes through the stiff servos and the
//! contact, so it becomes faster as `D` falls, and too fast a loop rocks the
//! robot: `D` = 1·10⁴ falls, 2·10⁴ and 2.5·10⁴ give 90.5 % and 89.7 %,
//! 3·10⁴–4·10⁴ 96.6–96.9 %, 5·10⁴ 95.5 %, 10⁵ 94.1 %, 2·10⁵ 93.4 %. With
//! `D = 4·10⁴`: `T_z` = 0.02 s 94.4 %, 0.1 s 96.9 %, 0.2 s 97.4 %; over six
//! variants of the walk (solver substeps, softer servos, four steps, other
//! K_v, K_zmp) 0.05, 0.1 and 0.2 s differ by at most 1.2 points per variant
//! (92.8–97.2 %) with no consistent winner, so the default keeps the
//! shortest, which leaves the least of `z` to the next single support. `D` sits in the middle of its plateau,
//! not at its edge. These sweeps counted a rolling sole whole in the support
//! box; with [`crate::controller::GaitSettings::rolling_edge_angle`] (the
//! default since) the walk gives 97.6 % (93.3 % without the control; 98.1 and
//! 94.4 % with the planned-support margin of `sqd_sim`'s `plan_walk`), and
//! the plateau is where it was: `D` = 2·10⁴ 90.3 %, 3·10⁴ 97.2 %, 5·10⁴
//! 96.2 %, 10⁵ 94.4 %; `T_z` = 0.02 s 95.4 %, 0.1 s 97.6 %, 0.2 s 97.4 %.
//!
//! # Bound on the work per cycle
//! Constant: two feet, no loops over data.

use crate::sensor_reading::plausible;
use crate::walking_pattern::SoleGeometry;
use crate::Error;

/// Settings of [`FootForceControl`]. `Default` gives the values documented on
/// each field.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FootForceSettings {
    /// Damping `D` of F2 (N·s/m), `> 0`. Default 4e4 (module docs).
    pub damping: f64,
    /// Return time constant `T_z` of F2 (s), `> 0`. Default 0.05.
    pub return_time: f64,
    /// Limit of the height difference `|z|` (m), `> 0`. Default 0.005.
    pub max_offset: f64,
    /// Smallest distance between the facing edges `x_f − x_r` (m) at which
    /// the control acts, `>= 0`. Default 0.05.
    pub min_separation: f64,
}

impl Default for FootForceSettings {
    fn default() -> Self {
        Self {
            damping: 4e4,
            return_time: 0.05,
            max_offset: 0.005,
            min_separation: 0.05,
        }
    }
}

impl FootForceSettings {
    /// Checks every field against the range documented on it.
    pub fn validate(&self) -> Result<(), Error> {
        Error::check_positive("foot_force_damping", self.damping)?;
        Error::check_positive("foot_force_return_time", self.return_time)?;
        Error::check_positive("foot_force_max_offset", self.max_offset)?;
        Error::check_at_least("foot_force_min_separation", self.min_separation, 0.0)?;
        Ok(())
    }
}

/// What one cycle of [`FootForceControl`] reads.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FootForceInput {
    /// Pattern sole positions `x` of the left and right foot (m).
    pub sole_x: [f64; 2],
    /// The pattern loads both feet.
    pub double_support: bool,
    /// ZMP reference `p` along x (m).
    pub zmp_ref: f64,
    /// Measured vertical force of the left and right foot (N).
    pub foot_force: [f64; 2],
}

/// What one cycle of [`FootForceControl`] produced.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FootForceOutput {
    /// Offsets `[z / 2, −z / 2]` to add to the left and right sole target
    /// heights (m).
    pub height_offset: [f64; 2],
    /// The force feedback of F2 acted this cycle (otherwise `z` only decayed).
    pub active: bool,
    /// `z` hit `max_offset`.
    pub saturated: bool,
}

/// The controller of the module docs; its state is the height difference `z`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FootForceControl {
    settings: FootForceSettings,
    sole: SoleGeometry,
    dt: f64,
    contact_force: f64,
    z: f64,
}

impl FootForceControl {
    /// Validates the settings, the sole, the control cycle `dt` (s, `> 0`) and
    /// the contact threshold `contact_force` (N, `>= 0`; the total force above
    /// which the feet count as loaded).
    pub fn new(
        settings: FootForceSettings,
        sole: SoleGeometry,
        dt: f64,
        contact_force: f64,
    ) -> Result<Self, Error> {
        settings.validate()?;
        Error::check_positive("sole.toe", sole.toe)?;
        Error::check_positive("sole.heel", sole.heel)?;
        Error::check_positive("dt", dt)?;
        Error::check_at_least("contact_force", contact_force, 0.0)?;
        Ok(Self {
            settings,
            sole,
            dt,
            contact_force,
            z: 0.0,
        })
    }

    /// The settings.
    pub fn settings(&self) -> &FootForceSettings {
        &self.settings
    }

    /// The height difference `z = z_L − z_R` (m).
    pub fn height_difference(&self) -> f64 {
        self.z
    }

    /// Back to `z = 0`.
    pub fn reset(&mut self) {
        self.z = 0.0;
    }

    /// The desired force difference `Δf_d` of F1 (N), or `None` when the
    /// control does not act (module docs; also for non-finite or implausible
    /// readings).
    pub fn desired_difference(&self, input: &FootForceInput) -> Option<f64> {
        let readings = [input.zmp_ref, input.foot_force[0], input.foot_force[1]];
        if !(input.double_support
            && readings.into_iter().all(plausible)
            && input.sole_x.into_iter().all(plausible))
        {
            return None;
        }
        let left_in_front = input.sole_x[0] > input.sole_x[1];
        let (front, rear) = if left_in_front { (0, 1) } else { (1, 0) };
        let x_r = input.sole_x[rear] + self.sole.toe;
        let x_f = input.sole_x[front] - self.sole.heel;
        let gap = x_f - x_r;
        let total = input.foot_force[0] + input.foot_force[1];
        if !(gap >= self.settings.min_separation && gap > 0.0 && total > self.contact_force) {
            return None;
        }
        let share_front = ((input.zmp_ref - x_r) / gap).clamp(0.0, 1.0);
        let share_left = if left_in_front {
            share_front
        } else {
            1.0 - share_front
        };
        Some((2.0 * share_left - 1.0) * total)
    }

    /// One control cycle of F2. Any input is accepted: a non-finite or
    /// implausible reading makes the cycle inactive (`z` only decays).
    pub fn step(&mut self, input: &FootForceInput) -> FootForceOutput {
        let s = self.settings;
        let desired = self.desired_difference(input);
        let drive = desired.map_or(0.0, |d| {
            (input.foot_force[0] - input.foot_force[1] - d) / s.damping
        });
        self.z += self.dt * (drive - self.z / s.return_time);
        let saturated = self.z.abs() > s.max_offset;
        self.z = self.z.clamp(-s.max_offset, s.max_offset);
        FootForceOutput {
            height_offset: [0.5 * self.z, -0.5 * self.z],
            active: desired.is_some(),
            saturated,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SOLE: SoleGeometry = SoleGeometry {
        toe: 0.125,
        heel: 0.125,
    };
    const DT: f64 = 0.002;

    fn control() -> FootForceControl {
        FootForceControl::new(FootForceSettings::default(), SOLE, DT, 30.0).unwrap()
    }

    /// A heel/toe double support: the right foot behind at 0, the left in
    /// front at 0.5 m (facing edges at 0.125 and 0.375 m).
    fn heel_toe(zmp_ref: f64, foot_force: [f64; 2]) -> FootForceInput {
        FootForceInput {
            sole_x: [0.5, 0.0],
            double_support: true,
            zmp_ref,
            foot_force,
        }
    }

    #[test]
    fn the_share_is_where_the_zmp_lies_between_the_facing_edges() {
        let c = control();
        // At the rear toe edge the front (left) foot carries nothing:
        // Δf_d = (2·0 − 1) F.
        assert_eq!(
            c.desired_difference(&heel_toe(0.125, [300.0, 300.0])),
            Some(-600.0)
        );
        // At the front heel edge it carries all.
        assert_eq!(
            c.desired_difference(&heel_toe(0.375, [300.0, 300.0])),
            Some(600.0)
        );
        // A quarter of the way: α_L = 0.25, Δf_d = −0.5 F.
        let d = c
            .desired_difference(&heel_toe(0.1875, [100.0, 500.0]))
            .unwrap();
        assert!((d + 300.0).abs() < 1e-9, "{d}");
        // Beyond the edges the share is clamped.
        assert_eq!(
            c.desired_difference(&heel_toe(-1.0, [300.0, 300.0])),
            Some(-600.0)
        );
        // Mirrored (the right foot in front): the signs swap.
        let mirrored = FootForceInput {
            sole_x: [0.0, 0.5],
            ..heel_toe(0.125, [300.0, 300.0])
        };
        assert_eq!(c.desired_difference(&mirrored), Some(600.0));
    }

    #[test]
    fn it_acts_only_in_a_loaded_heel_toe_double_support() {
        let c = control();
        let single = FootForceInput {
            double_support: false,
            ..heel_toe(0.2, [600.0, 0.0])
        };
        assert_eq!(c.desired_difference(&single), None);
        let side_by_side = FootForceInput {
            sole_x: [1.5, 1.5],
            ..heel_toe(1.5, [300.0, 300.0])
        };
        assert_eq!(c.desired_difference(&side_by_side), None);
        // Edges 4 cm apart, below the 5 cm default.
        let close = FootForceInput {
            sole_x: [0.29, 0.0],
            ..heel_toe(0.14, [300.0, 300.0])
        };
        assert_eq!(c.desired_difference(&close), None);
        // Airborne: the total force is below the contact threshold.
        assert_eq!(c.desired_difference(&heel_toe(0.2, [10.0, 10.0])), None);
        for bad in [f64::NAN, f64::INFINITY, 1e300] {
            assert_eq!(c.desired_difference(&heel_toe(bad, [300.0, 300.0])), None);
            assert_eq!(c.desired_difference(&heel_toe(0.2, [bad, 300.0])), None);
            let mut input = heel_toe(0.2, [300.0, 300.0]);
            input.sole_x[1] = bad;
            assert_eq!(c.desired_difference(&input), None);
        }
    }

    /// F2 with a constant error `e = Δf − Δf_d` is the linear recursion
    /// `z_{n+1} = (1 − T/T_z) z_n + T e / D`, whose closed form is
    /// `z_n = z_∞ (1 − (1 − T/T_z)^n)`, `z_∞ = T_z e / D`.
    #[test]
    fn a_constant_force_error_gives_the_closed_form_response() {
        let mut c = control();
        let s = FootForceSettings::default();
        // ZMP at the rear toe: Δf_d = −F; the front (left) foot carries 200 N
        // of 600: e = (200 − 400) − (−600) = 400 N.
        let input = heel_toe(0.125, [200.0, 400.0]);
        let e = 400.0;
        let z_inf = s.return_time * e / s.damping;
        let a = 1.0 - DT / s.return_time;
        for n in 1..=200 {
            let out = c.step(&input);
            let expected = z_inf * (1.0 - a.powi(n));
            // Rounding of 200 Euler steps in f64: far below 1e-15 m.
            assert!((c.height_difference() - expected).abs() < 1e-15, "n {n}");
            assert!(out.active && !out.saturated);
            // The loaded-too-much foot is the left: it is raised.
            let z = c.height_difference();
            assert!(z > 0.0);
            assert_eq!(out.height_offset, [0.5 * z, -0.5 * z]);
        }
        assert!(z_inf > 0.0 && z_inf < s.max_offset);
    }

    #[test]
    fn out_of_double_support_the_difference_decays_and_large_errors_saturate() {
        let mut c = control();
        let s = FootForceSettings::default();
        // The whole robot on the front heel with the ZMP at the rear toe.
        let input = heel_toe(0.125, [1e4, 0.0]);
        let mut saturated = false;
        for _ in 0..100 {
            saturated |= c.step(&input).saturated;
        }
        assert!(saturated);
        assert_eq!(c.height_difference(), s.max_offset);
        let single = FootForceInput {
            double_support: false,
            ..input
        };
        let z0 = c.height_difference();
        let out = c.step(&single);
        assert!(!out.active);
        let expected = z0 * (1.0 - DT / s.return_time);
        assert!((c.height_difference() - expected).abs() < 1e-18);
        // A NaN reading is inactive too and never reaches the state.
        let out = c.step(&heel_toe(f64::NAN, [f64::NAN, 0.0]));
        assert!(!out.active && c.height_difference().is_finite());
        c.reset();
        assert_eq!(c.height_difference(), 0.0);
    }

    #[test]
    fn bad_settings_are_named() {
        let cases: [(&str, FootForceSettings); 4] = [
            (
                "foot_force_damping",
                FootForceSettings {
                    damping: 0.0,
                    ..Default::default()
                },
            ),
            (
                "foot_force_return_time",
                FootForceSettings {
                    return_time: f64::NAN,
                    ..Default::default()
                },
            ),
            (
                "foot_force_max_offset",
                FootForceSettings {
                    max_offset: -1.0,
                    ..Default::default()
                },
            ),
            (
                "foot_force_min_separation",
                FootForceSettings {
                    min_separation: -0.01,
                    ..Default::default()
                },
            ),
        ];
        for (name, settings) in cases {
            match FootForceControl::new(settings, SOLE, DT, 30.0) {
                Err(Error::OutOfRange { name: got, .. } | Error::NonFinite { name: got, .. }) => {
                    assert_eq!(got, name)
                }
                other => panic!("{name}: {other:?}"),
            }
        }
        assert!(FootForceControl::new(FootForceSettings::default(), SOLE, 0.0, 30.0).is_err());
    }
}
