//! Errors of the controller's model: the simulated robot made to differ
//! from the robot model the pattern and the controller use.

use crate::sim::RobotDescription;
use crate::urdf_rs::Inertia;
use crate::walk::WalkError;

/// Which property of the simulated robot differs from the model.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModelErrorKind {
    /// Every link's mass and inertia scaled by `1 + value` (the robot is
    /// heavier or lighter than modelled; the mass distribution is kept).
    Mass,
    /// The whole-body CoM moved by `value` (m) along the root link's x
    /// (forward): the root link's CoM moved by `value · M / m_root`.
    ComX,
    /// As [`Self::ComX`] along the root link's y (left).
    ComY,
    /// Every link's inertia tensor scaled by `1 + value` (masses kept).
    Inertia,
}

impl ModelErrorKind {
    /// The four kinds.
    pub const ALL: [ModelErrorKind; 4] = [
        ModelErrorKind::Mass,
        ModelErrorKind::ComX,
        ModelErrorKind::ComY,
        ModelErrorKind::Inertia,
    ];

    /// Name (`"mass"`, `"com_x"`, `"com_y"`, `"inertia"`).
    pub fn name(self) -> &'static str {
        match self {
            ModelErrorKind::Mass => "mass",
            ModelErrorKind::ComX => "com_x",
            ModelErrorKind::ComY => "com_y",
            ModelErrorKind::Inertia => "inertia",
        }
    }

    /// Unit of the value (`"relative"` or `"m"`).
    pub fn unit(self) -> &'static str {
        match self {
            ModelErrorKind::Mass | ModelErrorKind::Inertia => "relative",
            ModelErrorKind::ComX | ModelErrorKind::ComY => "m",
        }
    }
}

/// The simulated robot's deviation from the robot model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelError {
    /// What differs.
    pub kind: ModelErrorKind,
    /// By how much (relative for mass and inertia, `> −1`; m for the CoM).
    pub value: f64,
}

impl ModelError {
    /// The simulated robot: `description` with this error applied. `root` is
    /// the root link's name.
    ///
    /// # Errors
    /// [`WalkError::Core`] (`OutOfRange`) for a non-finite value or a scale
    /// `1 + value <= 0`; [`WalkError::Mismatch`] if `root` is not a link or
    /// has no mass.
    pub fn apply(
        &self,
        description: &RobotDescription,
        root: &str,
    ) -> Result<RobotDescription, WalkError> {
        let v = self.value;
        let relative = matches!(self.kind, ModelErrorKind::Mass | ModelErrorKind::Inertia);
        let min = if relative { -1.0 } else { f64::NEG_INFINITY };
        if !v.is_finite() || v <= min {
            return Err(WalkError::Core(sqd_core::Error::OutOfRange {
                name: "model_error",
                value: v,
                min,
                max: f64::INFINITY,
                bounds: sqd_core::Bounds::Open,
            }));
        }
        let mut d = description.clone();
        let total = description.mass();
        let scale_inertia = |i: &mut Inertia, s: f64| {
            i.ixx *= s;
            i.ixy *= s;
            i.ixz *= s;
            i.iyy *= s;
            i.iyz *= s;
            i.izz *= s;
        };
        match self.kind {
            ModelErrorKind::Mass => {
                for l in &mut d.urdf.links {
                    l.inertial.mass.value *= 1.0 + v;
                    scale_inertia(&mut l.inertial.inertia, 1.0 + v);
                }
            }
            ModelErrorKind::Inertia => {
                for l in &mut d.urdf.links {
                    scale_inertia(&mut l.inertial.inertia, 1.0 + v);
                }
            }
            ModelErrorKind::ComX | ModelErrorKind::ComY => {
                let axis = usize::from(self.kind == ModelErrorKind::ComY);
                let link = d
                    .urdf
                    .links
                    .iter_mut()
                    .find(|l| l.name == root)
                    .ok_or_else(|| WalkError::Mismatch(format!("no root link {root}")))?;
                let m = link.inertial.mass.value;
                if !(m.is_finite() && m > 0.0) {
                    return Err(WalkError::Mismatch(format!("root link {root} has no mass")));
                }
                link.inertial.origin.xyz.0[axis] += v * total / m;
            }
        }
        Ok(d)
    }
}
#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot_model::RobotModel;

    fn builtin() -> (RobotModel, RobotDescription) {
        let model = RobotModel::builtin().unwrap();
        let d = RobotDescription::from_model(&model);
        (model, d)
    }

    /// Whole-body CoM of the simulated robot at q = 0 (m).
    fn sim_com(d: RobotDescription) -> [f64; 3] {
        let mut sim = crate::sim::Simulator::new(d, crate::sim::SimConfig::default()).unwrap();
        let n = sim.joint_names().len();
        sim.reset(&vec![0.0; n]).unwrap().com
    }

    /// The CoM error moves the simulated robot's whole-body CoM (computed by
    /// the simulator from its bodies) by exactly the error, and nothing else.
    #[test]
    fn com_error_moves_the_simulated_com() {
        let (model, d) = builtin();
        let c0 = sim_com(d.clone());
        for (kind, axis) in [(ModelErrorKind::ComX, 0), (ModelErrorKind::ComY, 1)] {
            let e = ModelError { kind, value: -0.02 };
            let dd = e.apply(&d, model.root_link()).unwrap();
            assert!((dd.mass() - d.mass()).abs() < 1e-12);
            let c = sim_com(dd);
            for a in 0..3 {
                let want = if a == axis { -0.02 } else { 0.0 };
                // rapier stores bodies in f32: positions to ~1e-7 relative (1 m scale).
                assert!(
                    (c[a] - c0[a] - want).abs() < 1e-5,
                    "{kind:?} axis {a}: {c:?} vs {c0:?}"
                );
            }
        }
    }

    #[test]
    fn mass_and_inertia_errors_scale_the_links() {
        let (model, d) = builtin();
        let heavy = ModelError {
            kind: ModelErrorKind::Mass,
            value: 0.1,
        }
        .apply(&d, model.root_link())
        .unwrap();
        assert!((heavy.mass() / d.mass() - 1.1).abs() < 1e-12);
        let soft = ModelError {
            kind: ModelErrorKind::Inertia,
            value: -0.2,
        }
        .apply(&d, model.root_link())
        .unwrap();
        assert_eq!(soft.mass(), d.mass());
        for (a, b) in d.urdf.links.iter().zip(&soft.urdf.links) {
            assert!((b.inertial.inertia.ixx - 0.8 * a.inertial.inertia.ixx).abs() <= 1e-15);
            assert!((b.inertial.inertia.izz - 0.8 * a.inertial.inertia.izz).abs() <= 1e-15);
            assert_eq!(a.inertial.origin.xyz.0, b.inertial.origin.xyz.0);
        }
        let bad = ModelError {
            kind: ModelErrorKind::Mass,
            value: -1.0,
        };
        assert!(bad.apply(&d, model.root_link()).is_err());
    }
}
