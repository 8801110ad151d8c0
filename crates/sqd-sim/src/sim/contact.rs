//! Foot contact wrenches, centres of pressure and the ZMP, from the solver's contact impulses.
//!
//! Each contact point `i` between a foot and the ground carries the force
//! `f_i = (λ_n n + λ_t) / Δt` on the foot (normal and friction impulses of the physics step divided
//! by its duration, read from `solver_manifolds()`; notes/rapier.md). The sensors
//! average these over the physics steps of a control cycle, so that the momentum
//! balance `m Δv_CoM = Σ (F_contact + F_ext + m g) Δt` holds cycle by cycle. With the ground
//! plane at z = 0 the ZMP is the point of the plane about which the horizontal
//! moment of all contact forces vanishes:
//!
//! `p_x = Σ (x_i f_zi − z_i f_xi) / Σ f_zi`,  `p_y = Σ (y_i f_zi − z_i f_yi) / Σ f_zi`.
//!
//! The same formula restricted to one foot is that foot's centre of pressure (CoP).

use rapier3d::prelude::*;
use rapier3d::utils::OrthonormalBasis;

/// Contact forces of one foot, averaged over the physics steps of the last control cycle.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FootContact {
    /// Force on the foot, N, world frame (fx, fy, fz), and moment about the foot
    /// link origin, N·m, world-aligned axes (tx, ty, tz): `[fx, fy, fz, tx, ty, tz]`.
    pub wrench: [f64; 6],
    /// Centre of pressure on the ground plane, m (x, y, 0); NaN without normal force.
    pub cop: [f64; 3],
    /// Contact points carrying a positive normal force in the last physics step, m (x, y).
    pub points: Vec<[f64; 2]>,
}

/// Running sums of the contact forces of both feet over the physics steps of a cycle.
#[derive(Clone, Debug, Default)]
pub(crate) struct ContactSums {
    /// Per foot: Σ(x f_z − z f_x), Σ(y f_z − z f_y), Σ f_z, weighted like the wrench.
    moments: [[f64; 3]; 2],
}

impl ContactSums {
    /// Starts a cycle: clears `out` and the sums.
    pub(crate) fn clear(&mut self, out: &mut [FootContact; 2]) {
        self.moments = [[0.0; 3]; 2];
        for o in out.iter_mut() {
            o.wrench = [0.0; 6];
            o.points.clear();
        }
    }

    /// Ends a cycle: the CoP of each foot from the sums.
    pub(crate) fn finish(&self, out: &mut [FootContact; 2]) {
        for (o, mo) in out.iter_mut().zip(self.moments) {
            o.cop = if mo[2] > 0.0 {
                [mo[0] / mo[2], mo[1] / mo[2], 0.0]
            } else {
                [f64::NAN, f64::NAN, 0.0]
            };
        }
    }
}

/// Adds `weight ×` the ground contact forces of the last physics step on the bodies of
/// each foot to `out` (wrench) and `sums` (ZMP moments); the contact points are replaced.
///
/// - `feet`: the bodies of the (left, right) foot.
/// - `foot_origins`: world position of each foot link origin, m (moment reference).
/// - `dt`: physics step, s. `weight`: 1 / (physics steps per cycle).
#[allow(clippy::too_many_arguments)]
pub(crate) fn add_foot_contacts(
    world: &PhysicsWorld,
    ground: ColliderHandle,
    feet: &[Vec<RigidBodyHandle>; 2],
    foot_origins: [[f64; 3]; 2],
    dt: f64,
    weight: f64,
    sums: &mut ContactSums,
    out: &mut [FootContact; 2],
) {
    let moments = &mut sums.moments;
    for o in out.iter_mut() {
        o.points.clear();
    }
    for pair in world.narrow_phase.contact_pairs_with(ground) {
        let (other, ground_is_first) = if pair.collider1 == ground {
            (pair.collider2, true)
        } else {
            (pair.collider1, false)
        };
        let Some(body) = world.colliders.get(other).and_then(|c| c.parent()) else {
            continue;
        };
        let Some(side) = feet.iter().position(|f| f.contains(&body)) else {
            continue;
        };
        for m in pair.solver_manifolds() {
            let n = m.data.normal;
            for sc in &m.data.solver_contacts {
                let [id] = sc.contact_indices();
                let Some(pt) = m.points.get(id as usize) else {
                    continue;
                };
                // The normal n points from collider1 to collider2. The solver applies
                // λ_n along −n and the total friction impulse λ_t along its tangent basis
                // (t1 = (−n).orthonormal_vector(), t2 = −n × t1) to collider1's body, and
                // the opposite to collider2's: the force on the foot follows.
                let sign: f64 = if ground_is_first { -1.0 } else { 1.0 };
                let d = -n;
                let t1 = d.orthonormal_vector();
                let t2 = d.cross(t1);
                let ti = pt.data.tangent_impulse;
                let lin = d * pt.data.impulse + t1 * ti.x + t2 * ti.y;
                let f = [
                    weight * sign * f64::from(lin.x) / dt,
                    weight * sign * f64::from(lin.y) / dt,
                    weight * sign * f64::from(lin.z) / dt,
                ];
                let (p1, p2) = m.data.solver_contact_world_points(sc, &world.bodies);
                let p = (p1 + p2) * 0.5;
                let p = [f64::from(p.x), f64::from(p.y), f64::from(p.z)];
                let o = &mut out[side];
                let r = [
                    p[0] - foot_origins[side][0],
                    p[1] - foot_origins[side][1],
                    p[2] - foot_origins[side][2],
                ];
                o.wrench[0] += f[0];
                o.wrench[1] += f[1];
                o.wrench[2] += f[2];
                o.wrench[3] += r[1] * f[2] - r[2] * f[1];
                o.wrench[4] += r[2] * f[0] - r[0] * f[2];
                o.wrench[5] += r[0] * f[1] - r[1] * f[0];
                let mo = &mut moments[side];
                mo[0] += p[0] * f[2] - p[2] * f[0];
                mo[1] += p[1] * f[2] - p[2] * f[1];
                mo[2] += f[2];
                if f[2] > 0.0 {
                    o.points.push([p[0], p[1]]);
                }
            }
        }
    }
}

/// The ZMP of both feet together on the plane z = 0, m (x, y); NaN without normal force.
///
/// Combines the per-foot centres of pressure weighted by their normal forces, which is
/// the formula of the module documentation applied to all contact points.
pub fn zmp(feet: &[FootContact; 2]) -> [f64; 2] {
    let fz: f64 = feet.iter().map(|f| f.wrench[2].max(0.0)).sum();
    if fz <= 0.0 {
        return [f64::NAN, f64::NAN];
    }
    let mut p = [0.0; 2];
    for f in feet.iter().filter(|f| f.wrench[2] > 0.0) {
        p[0] += f.cop[0] * f.wrench[2];
        p[1] += f.cop[1] * f.wrench[2];
    }
    [p[0] / fz, p[1] / fz]
}

/// Convex hull (counter-clockwise, Andrew's monotone chain) of 2D points, m.
/// This is the support polygon when given the contact points of both feet.
pub fn convex_hull(points: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let mut pts: Vec<[f64; 2]> = points
        .iter()
        .copied()
        .filter(|p| p[0].is_finite() && p[1].is_finite())
        .collect();
    pts.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    pts.dedup();
    if pts.len() < 3 {
        return pts;
    }
    let cross = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| {
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    };
    let mut hull: Vec<[f64; 2]> = Vec::with_capacity(2 * pts.len());
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &[f64; 2]>> = if pass == 0 {
            Box::new(pts.iter())
        } else {
            Box::new(pts.iter().rev())
        };
        for &p in iter {
            while hull.len() >= start + 2
                && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0.0
            {
                hull.pop();
            }
            hull.push(p);
        }
        hull.pop();
    }
    hull
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hull_of_square_with_interior_point() {
        let pts = [
            [0.0, 0.0],
            [1.0, 0.0],
            [1.0, 1.0],
            [0.0, 1.0],
            [0.5, 0.5],
            [1.0, 0.0],
        ];
        let h = convex_hull(&pts);
        assert_eq!(h.len(), 4);
        // Counter-clockwise: positive signed area of 1.
        let area: f64 = (0..h.len())
            .map(|i| {
                let (a, b) = (h[i], h[(i + 1) % h.len()]);
                a[0] * b[1] - b[0] * a[1]
            })
            .sum::<f64>()
            / 2.0;
        assert!((area - 1.0).abs() < 1e-12);
    }

    #[test]
    fn zmp_weights_cops_by_normal_force() {
        let mut feet = [FootContact::default(), FootContact::default()];
        feet[0].wrench[2] = 300.0;
        feet[0].cop = [0.1, 0.1, 0.0];
        feet[1].wrench[2] = 100.0;
        feet[1].cop = [0.0, -0.1, 0.0];
        let p = zmp(&feet);
        assert!((p[0] - 0.075).abs() < 1e-12 && (p[1] - 0.05).abs() < 1e-12);
        assert!(zmp(&[FootContact::default(), FootContact::default()])[0].is_nan());
    }
}
