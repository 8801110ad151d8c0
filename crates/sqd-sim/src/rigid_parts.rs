//! Rigid parts summed into one body: total mass, centre of mass, and the
//! inertia about it by the parallel-axis theorem. Used to weld the links joined
//! by fixed joints (the simulator's lumping, the model's check that every
//! moving body can turn).

use sqd_core::nalgebra::{Matrix3, Vector3};

/// One rigid part, or a body of several: mass (kg), centre of mass (m) and
/// inertia about that centre (kg·m²), all in one frame's axes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct RigidPart {
    pub mass: f64,
    pub com: Vector3<f64>,
    pub inertia: Matrix3<f64>,
}

/// The parts as one body: `M = Σ m_i`, `c = Σ m_i c_i / M` and
/// `I = Σ [I_i + m_i (|d_i|² E − d_i d_iᵀ)]` with `d_i = c_i − c`. Parts of
/// zero total mass give `c = 0` (and the sum of their inertias).
pub(crate) fn combine(parts: &[RigidPart]) -> RigidPart {
    let mass: f64 = parts.iter().map(|p| p.mass).sum();
    let com = if mass > 0.0 {
        parts
            .iter()
            .fold(Vector3::zeros(), |acc, p| acc + p.mass * p.com)
            / mass
    } else {
        Vector3::zeros()
    };
    let inertia = parts.iter().fold(Matrix3::zeros(), |acc, p| {
        let d = p.com - com;
        acc + p.inertia + p.mass * (d.norm_squared() * Matrix3::identity() - d * d.transpose())
    });
    RigidPart { mass, com, inertia }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point(mass: f64, x: f64, y: f64, z: f64) -> RigidPart {
        RigidPart {
            mass,
            com: Vector3::new(x, y, z),
            inertia: Matrix3::zeros(),
        }
    }

    #[test]
    fn point_masses_on_a_square_give_the_closed_form() {
        // Four 1 kg points at (±a, ±a, 0), a = 0.5: c = 0, Ixx = Iyy = 4·a² = 1,
        // Izz = 4·2a² = 2, no products.
        let body = combine(&[
            point(1.0, 0.5, 0.5, 0.0),
            point(1.0, -0.5, 0.5, 0.0),
            point(1.0, 0.5, -0.5, 0.0),
            point(1.0, -0.5, -0.5, 0.0),
        ]);
        assert_eq!(body.mass, 4.0);
        assert!(body.com.norm() < 1e-15);
        let expect = Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, 2.0));
        assert!((body.inertia - expect).norm() < 1e-15, "{}", body.inertia);
    }

    #[test]
    fn a_part_off_the_centre_adds_its_parallel_axis_term() {
        // A 2 kg part with inertia diag(1, 2, 3) and a 1 kg point 3 m along x:
        // c = (1, 0, 0); the part is 1 m, the point 2 m from it:
        // Iyy = 2 + 2·1² + 1·2², Izz = 3 + 2·1² + 1·2², Ixx unchanged.
        let part = RigidPart {
            mass: 2.0,
            com: Vector3::zeros(),
            inertia: Matrix3::from_diagonal(&Vector3::new(1.0, 2.0, 3.0)),
        };
        let body = combine(&[part, point(1.0, 3.0, 0.0, 0.0)]);
        assert!((body.com - Vector3::new(1.0, 0.0, 0.0)).norm() < 1e-15);
        let expect = Matrix3::from_diagonal(&Vector3::new(1.0, 8.0, 9.0));
        assert!((body.inertia - expect).norm() < 1e-14, "{}", body.inertia);
    }
}
