//! The `/sqd/scene` markers: footsteps, ZMP, CoM (and its ground projection), support polygon.

use foxglove::schemas::{
    line_primitive, Color, CubePrimitive, LinePrimitive, Point3, Pose, Quaternion, SceneEntity,
    SceneUpdate, SpherePrimitive, Timestamp, Vector3,
};

use crate::sim::Sensors;

fn pose(p: [f64; 3], yaw: f64) -> Option<Pose> {
    let (s, c) = (0.5 * yaw).sin_cos();
    Some(Pose {
        position: Some(Vector3 {
            x: p[0],
            y: p[1],
            z: p[2],
        }),
        orientation: Some(Quaternion {
            x: 0.0,
            y: 0.0,
            z: s,
            w: c,
        }),
    })
}

fn color(r: f64, g: f64, b: f64, a: f64) -> Option<Color> {
    Some(Color { r, g, b, a })
}

fn sphere(p: [f64; 3], d: f64, c: Option<Color>) -> SpherePrimitive {
    SpherePrimitive {
        pose: pose(p, 0.0),
        size: Some(Vector3 { x: d, y: d, z: d }),
        color: c,
    }
}

fn entity(stamp: Timestamp, id: &str) -> SceneEntity {
    SceneEntity {
        timestamp: Some(stamp),
        frame_id: "world".into(),
        id: id.into(),
        ..SceneEntity::default()
    }
}

/// The scene at one instant.
///
/// - `footsteps`: planned footsteps (x m, y m, yaw rad), drawn as thin boxes of `foot_size` (m, length × width).
pub fn scene(
    s: &Sensors,
    footsteps: &[[f64; 3]],
    foot_size: [f64; 2],
    stamp: Timestamp,
) -> SceneUpdate {
    let mut zmp = entity(stamp, "zmp");
    if s.zmp.iter().all(|v| v.is_finite()) {
        zmp.spheres.push(sphere(
            [s.zmp[0], s.zmp[1], 0.0],
            0.03,
            color(1.0, 0.1, 0.1, 1.0),
        ));
    }
    let mut com = entity(stamp, "com");
    com.spheres
        .push(sphere(s.com, 0.05, color(0.1, 0.8, 0.1, 1.0)));
    com.spheres.push(sphere(
        [s.com[0], s.com[1], 0.0],
        0.025,
        color(0.1, 0.8, 0.1, 0.6),
    ));
    let mut poly = entity(stamp, "support_polygon");
    if !s.support_polygon.is_empty() {
        poly.lines.push(LinePrimitive {
            r#type: line_primitive::Type::LineLoop as i32,
            pose: pose([0.0; 3], 0.0),
            thickness: 0.005,
            scale_invariant: false,
            points: s
                .support_polygon
                .iter()
                .map(|p| Point3 {
                    x: p[0],
                    y: p[1],
                    z: 0.001,
                })
                .collect(),
            color: color(0.2, 0.4, 1.0, 1.0),
            ..LinePrimitive::default()
        });
    }
    let mut steps = entity(stamp, "footsteps");
    for f in footsteps {
        steps.cubes.push(CubePrimitive {
            pose: pose([f[0], f[1], 0.0005], f[2]),
            size: Some(Vector3 {
                x: foot_size[0],
                y: foot_size[1],
                z: 0.001,
            }),
            color: color(1.0, 0.8, 0.0, 0.5),
        });
    }
    SceneUpdate {
        deletions: Vec::new(),
        entities: vec![zmp, com, poly, steps],
    }
}
