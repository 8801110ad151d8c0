//! Building one reduced-coordinate rapier multibody with a floating base from a URDF.
//!
//! What rapier3d-urdf 0.36 leaves out is done here (notes/rapier.md): `package://`
//! mesh URIs resolved (a missing mesh is an error, never dropped), `<mimic>` joints
//! coupled with `Multibody::add_dof_coupling`, `<dynamics damping>` put on the DoF,
//! effort limits kept for the servo, masses recomputed after insertion, sleeping
//! off, the floating base's default angular damping zeroed, gravity along −Z.

use std::collections::HashMap;
use std::path::Path;

use rapier3d::prelude::*;
use rapier3d_urdf::{urdf_rs, UrdfLoaderOptions, UrdfMultibodyOptions, UrdfRobot};

use super::config::SimConfig;
use super::description::{is_movable, RobotDescription};
use super::error::LoadError;
use super::lumping::{lump_fixed_links, Frame};

/// What the loader substituted or decided on its own. Each entry is one sentence.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct LoadReport {
    /// The substitutions and fallbacks, in the order they were made.
    pub notes: Vec<String>,
}

/// One actuated (or mimicking) URDF joint mapped onto the multibody.
#[derive(Clone, Debug)]
pub(crate) struct JointDof {
    /// URDF joint name.
    pub name: String,
    /// Multibody link id of the joint's child link.
    pub link_id: usize,
    /// Index of the DoF in the multibody's generalized vectors.
    pub dof: usize,
    /// Spatial axis of the DoF in the joint frame: 3 (AngX) revolute, 0 (LinX) prismatic.
    pub axis: usize,
    /// URDF effort limit, N·m (or N); `f64::INFINITY` when the URDF gives none (0).
    pub effort: f64,
    /// URDF `<dynamics damping>`, N·m·s/rad.
    pub damping: f64,
    /// `(leader joint index, multiplier, offset)` for a `<mimic>` joint (not servoed).
    pub mimic: Option<(usize, f64, f64)>,
    /// Whether the joint has position limits in rapier.
    pub limited: bool,
}

/// The rapier world holding the robot on flat ground, and the maps into it.
pub(crate) struct LoadedWorld {
    pub world: PhysicsWorld,
    pub multibody: MultibodyIndex,
    /// Movable joints in URDF order.
    pub joints: Vec<JointDof>,
    /// The robot's rigid bodies (one per link left after lumping fixed joints).
    pub bodies: Vec<RigidBodyHandle>,
    /// For every URDF link: (index into `bodies`, the link's pose in that body's frame).
    pub link_frames: Vec<(usize, Frame)>,
    /// The root link's body (the floating base).
    pub root: RigidBodyHandle,
    /// Bodies whose ground contacts make the (left, right) foot wrench.
    pub feet: [Vec<RigidBodyHandle>; 2],
    /// URDF index of the (left, right) foot link (its origin is the foot wrench's moment reference).
    pub foot_links: [usize; 2],
    /// The ground's collider (top face at z = 0).
    pub ground: ColliderHandle,
    /// Total mass, kg.
    pub mass: f64,
    pub report: LoadReport,
}

/// Builds the world. Masses are recomputed; joints are at q = 0, the root at the URDF origin.
pub(crate) fn build_world(
    desc: &RobotDescription,
    cfg: &SimConfig,
) -> Result<LoadedWorld, LoadError> {
    let mut report = LoadReport {
        notes: desc.notes.clone(),
    };
    let mut urdf = desc.urdf.clone();
    super::description::validate(&urdf)?;

    // Mesh URIs were resolved to existing absolute paths by the URDF loader
    // (crate::urdf); check that rapier can read their format.
    for link in &mut urdf.links {
        for col in &mut link.collision {
            if let urdf_rs::Geometry::Mesh { filename, .. } = &mut col.geometry {
                let path = std::path::PathBuf::from(filename.as_str());
                let ext = path
                    .extension()
                    .and_then(|e| e.to_str())
                    .map(str::to_ascii_lowercase)
                    .unwrap_or_default();
                if !matches!(ext.as_str(), "stl" | "dae" | "obj") {
                    return Err(LoadError::UnsupportedMesh {
                        link: link.name.clone(),
                        path,
                    });
                }
            }
        }
    }
    let n_meshes: usize = urdf
        .links
        .iter()
        .flat_map(|l| &l.collision)
        .filter(|c| matches!(c.geometry, urdf_rs::Geometry::Mesh { .. }))
        .count();
    if n_meshes > 0 {
        report.notes.push(format!(
            "{n_meshes} collision meshes replaced by their convex hulls (MeshConverter::ConvexHull)"
        ));
    }
    report
        .notes
        .push("self-collisions disabled (only robot-ground contacts are simulated)".into());

    let original = urdf;
    let lumped = lump_fixed_links(&original);
    let n_fixed = original.joints.len() - lumped.robot.joints.len();
    if n_fixed > 0 {
        report.notes.push(format!(
            "{n_fixed} fixed joints welded: their child links are lumped into the parent body (exact for rigid joints, fewer multibody links)"
        ));
    }
    let urdf = lumped.robot;
    let options = UrdfLoaderOptions {
        create_colliders_from_collision_shapes: true,
        create_colliders_from_visual_shapes: false,
        apply_imported_mass_props: true,
        enable_joint_collisions: false,
        make_roots_fixed: false,
        mesh_converter: Some(MeshConverter::ConvexHull),
        collider_blueprint: ColliderBuilder::default()
            .density(0.0)
            .friction(cfg.friction as Real),
        rigid_body_blueprint: RigidBodyBuilder::dynamic().can_sleep(false),
        // Keep every URDF link as a body: squeezing an empty root joined by a fixed
        // joint would make its child a *fixed* body (no floating base).
        squeeze_empty_fixed_links: false,
        ..UrdfLoaderOptions::default()
    };
    // Every mesh path is absolute: the loader's base folder is never used.
    let mesh_dir = Path::new("/");
    let robot = UrdfRobot::from_robot(&urdf, options, mesh_dir);
    for (link, loaded) in urdf.links.iter().zip(&robot.links) {
        let has_mesh = link
            .collision
            .iter()
            .any(|c| matches!(c.geometry, urdf_rs::Geometry::Mesh { .. }));
        if has_mesh && loaded.colliders.is_empty() {
            let path = link
                .collision
                .iter()
                .find_map(|c| match &c.geometry {
                    urdf_rs::Geometry::Mesh { filename, .. } => Some(filename.into()),
                    _ => None,
                })
                .unwrap_or_default();
            return Err(LoadError::MeshLoad {
                link: link.name.clone(),
                path,
            });
        }
    }

    let mut world = PhysicsWorld::new();
    world.gravity = Vector::new(0.0, 0.0, -(cfg.gravity as Real));
    world.integration_parameters.dt = cfg.physics_dt as Real;
    world.integration_parameters.num_solver_iterations = cfg.substeps;

    let ground_body = world
        .bodies
        .insert(RigidBodyBuilder::fixed().translation(Vector::new(0.0, 0.0, -1.0)));
    let ground = world.colliders.insert_with_parent(
        ColliderBuilder::cuboid(100.0, 100.0, 1.0).friction(cfg.friction as Real),
        ground_body,
        &mut world.bodies,
    );

    let handles = robot.insert_using_multibody_joints(
        &mut world.bodies,
        &mut world.colliders,
        &mut world.multibody_joints,
        UrdfMultibodyOptions::DISABLE_SELF_CONTACTS,
    );
    let bodies: Vec<RigidBodyHandle> = handles.links.iter().map(|l| l.body).collect();
    let link_bodies = &bodies;
    for &h in link_bodies {
        if let Some(rb) = world.bodies.get_mut(h) {
            rb.recompute_mass_properties_from_colliders(&world.colliders);
        }
    }

    let link_index: HashMap<&str, usize> = urdf
        .links
        .iter()
        .enumerate()
        .map(|(i, l)| (l.name.as_str(), i))
        .collect();
    let children: HashMap<&str, ()> = urdf
        .joints
        .iter()
        .map(|j| (j.child.link.as_str(), ()))
        .collect();
    let root_link = urdf
        .links
        .iter()
        .position(|l| !children.contains_key(l.name.as_str()))
        .ok_or_else(|| LoadError::Multibody("no root link".into()))?;
    let root = link_bodies[root_link];
    let mb_link = *world
        .multibody_joints
        .rigid_body_link(root)
        .ok_or_else(|| LoadError::Multibody("root link is not part of a multibody".into()))?;
    let multibody = mb_link.multibody;
    {
        let mb = world
            .multibody_joints
            .get_multibody_mut(multibody)
            .ok_or_else(|| LoadError::Multibody("multibody missing".into()))?;
        // Turns the root joint into a 6-DoF free joint (floating base).
        mb.forward_kinematics(&world.bodies, true);
        if mb.root().rigid_body_handle() != root {
            return Err(LoadError::Multibody(
                "the URDF root is not the multibody root".into(),
            ));
        }
    }

    // Movable joints → multibody DoFs.
    let movable: Vec<usize> = (0..urdf.joints.len())
        .filter(|&i| is_movable(&urdf.joints[i]))
        .collect();
    let joint_pos: HashMap<&str, usize> = movable
        .iter()
        .enumerate()
        .map(|(k, &i)| (urdf.joints[i].name.as_str(), k))
        .collect();
    let mut joints = Vec::with_capacity(movable.len());
    let mut unlimited = Vec::new();
    for &i in &movable {
        let j = &urdf.joints[i];
        let child = link_bodies[link_index[j.child.link.as_str()]];
        let link_id = world
            .multibody_joints
            .rigid_body_link(child)
            .filter(|l| l.multibody == multibody)
            .ok_or_else(|| {
                LoadError::Multibody(format!(
                    "joint '{}' is not in the robot's multibody",
                    j.name
                ))
            })?
            .id;
        let mb = world
            .multibody_joints
            .get_multibody(multibody)
            .ok_or_else(|| LoadError::Multibody("multibody missing".into()))?;
        let link = mb.link(link_id).ok_or_else(|| {
            LoadError::Multibody(format!("joint '{}' has no multibody link", j.name))
        })?;
        let dof = link.assembly_id();
        let axis = if matches!(j.joint_type, urdf_rs::JointType::Prismatic) {
            0
        } else {
            3
        };
        let effort = if j.limit.effort > 0.0 {
            j.limit.effort
        } else {
            f64::INFINITY
        };
        if effort.is_infinite() {
            unlimited.push(j.name.clone());
        }
        let mimic = match &j.mimic {
            Some(m) => Some((
                *joint_pos
                    .get(m.joint.as_str())
                    .ok_or_else(|| LoadError::BadMimic {
                        joint: j.name.clone(),
                        leader: m.joint.clone(),
                    })?,
                m.multiplier.unwrap_or(1.0),
                m.offset.unwrap_or(0.0),
            )),
            None => None,
        };
        joints.push(JointDof {
            name: j.name.clone(),
            link_id,
            dof,
            axis,
            effort,
            damping: j.dynamics.as_ref().map_or(0.0, |d| d.damping),
            mimic,
            limited: link.joint.data.limit_axes.bits() & (1 << axis) != 0,
        });
    }
    if !unlimited.is_empty() {
        report.notes.push(format!(
            "no effort limit in the URDF (treated as unlimited, saturation never flagged): {}",
            unlimited.join(", ")
        ));
    }
    let n_friction = urdf
        .joints
        .iter()
        .filter(|j| j.dynamics.as_ref().is_some_and(|d| d.friction != 0.0))
        .count();
    if n_friction > 0 {
        report.notes.push(format!(
            "<dynamics friction> of {n_friction} joints ignored (no dry joint friction)"
        ));
    }
    {
        let mb = world
            .multibody_joints
            .get_multibody_mut(multibody)
            .ok_or_else(|| LoadError::Multibody("multibody missing".into()))?;
        for jd in &joints {
            if let Some((leader, coeff, offset)) = jd.mimic {
                let l = &joints[leader];
                mb.add_dof_coupling(MultibodyDofCoupling {
                    link1: l.link_id,
                    dof1: 0,
                    axis1: l.axis,
                    link2: jd.link_id,
                    dof2: 0,
                    axis2: jd.axis,
                    coeff: coeff as Real,
                    offset: offset as Real,
                });
            }
        }
        let n_mimic = joints.iter().filter(|j| j.mimic.is_some()).count();
        if n_mimic > 0 && mb.couplings().len() != n_mimic {
            return Err(LoadError::Multibody(
                "a mimic coupling was rejected by the multibody".into(),
            ));
        }
    }

    let mass: f64 = link_bodies
        .iter()
        .filter_map(|&h| world.bodies.get(h))
        .map(|rb| f64::from(rb.mass()))
        .sum();
    if mass <= 0.0 {
        return Err(LoadError::Multibody(
            "the total mass is not positive".into(),
        ));
    }

    // Feet: named, or the lowest colliding link on each side at q = 0. A foot's bodies
    // are the body carrying the foot link and everything below it.
    let subtree = |link: usize| -> Vec<RigidBodyHandle> {
        let mut out = vec![link_bodies[link]];
        let mut stack = vec![urdf.links[link].name.as_str()];
        while let Some(name) = stack.pop() {
            for j in urdf.joints.iter().filter(|j| j.parent.link == name) {
                out.push(link_bodies[link_index[j.child.link.as_str()]]);
                stack.push(j.child.link.as_str());
            }
        }
        out
    };
    let foot_links = match &desc.foot_links {
        Some([l, r]) => {
            let find = |n: &String| {
                original
                    .links
                    .iter()
                    .position(|l| &l.name == n)
                    .filter(|&i| {
                        !subtree(lumped.link_to_body[i].0)
                            .iter()
                            .all(|&h| world.bodies[h].colliders().is_empty())
                    })
                    .ok_or_else(|| LoadError::BadFootLink(n.clone()))
            };
            [find(l)?, find(r)?]
        }
        None => {
            let mut best: [Option<(f32, usize)>; 2] = [None, None];
            for (i, &h) in link_bodies.iter().enumerate() {
                let rb = &world.bodies[h];
                for &c in rb.colliders() {
                    let aabb = world.colliders[c].compute_aabb();
                    let side = usize::from(rb.position().translation.y < 0.0);
                    let z = aabb.mins.z;
                    if best[side].is_none_or(|(bz, _)| z < bz) {
                        best[side] = Some((z, i));
                    }
                }
            }
            let pick = |b: Option<(f32, usize)>, side: &str| {
                b.and_then(|(_, i)| {
                    original
                        .links
                        .iter()
                        .position(|l| l.name == urdf.links[i].name)
                })
                .ok_or_else(|| {
                    LoadError::BadFootLink(format!("<no colliding link on the {side} side>"))
                })
            };
            let feet = [pick(best[0], "left")?, pick(best[1], "right")?];
            report.notes.push(format!(
                "foot links detected as the lowest colliding links: left '{}', right '{}'",
                original.links[feet[0]].name, original.links[feet[1]].name
            ));
            feet
        }
    };
    let feet = foot_links.map(|f| subtree(lumped.link_to_body[f].0));

    Ok(LoadedWorld {
        world,
        multibody,
        joints,
        bodies,
        link_frames: lumped.link_to_body,
        root,
        feet,
        foot_links,
        ground,
        mass,
        report,
    })
}
