//! The kinematic walking pattern on the built-in robot, checked by forward
//! kinematics, closed-form stretched-leg geometry and an independent CoM sum.

#![allow(clippy::needless_range_loop)] // tests index legs and joints by number

mod common;

use std::collections::HashMap;

use sqd_core::kinematics::{IkSettings, IkStatus, KNEE};
use sqd_core::mass_model::MassModel;
use sqd_core::nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use sqd_core::walking_pattern::{generate, Biped, Contact, FootstepPlan, PatternNode};
use sqd_sim::robot_model::{LoadOptions, RobotModel};
use sqd_sim::urdf_rs;

/// FK placement tolerance of the issue (0.5 mm); the IK reaches ~1e-12.
const FOOT_TOL: f64 = 5e-4;

fn pattern(
    model: &RobotModel,
    plan: &FootstepPlan,
) -> (Vec<PatternNode>, sqd_core::walking_pattern::PatternSummary) {
    let biped = Biped {
        legs: *model.legs(),
        sole: model.sole().unwrap(),
        masses: MassModel::new(model.point_masses()).unwrap(),
    };
    let n = plan.validate().unwrap();
    let mut nodes = vec![PatternNode::default(); n + 1];
    let summary = generate(&biped, plan, &IkSettings::default(), &mut nodes).unwrap();
    (nodes, summary)
}

fn sole_world(model: &RobotModel, node: &PatternNode, leg: usize) -> Isometry3<f64> {
    Isometry3::translation(node.x, 0.0, node.base_z) * model.legs()[leg].forward(&node.q[leg])
}

#[test]
fn paper_example_has_1501_nodes_on_the_hip_grid() {
    let model = RobotModel::builtin().unwrap();
    let (nodes, summary) = pattern(&model, &FootstepPlan::default());
    assert_eq!(nodes.len(), 1501);
    assert_eq!(summary.unreachable_nodes, 0);
    for (k, n) in nodes.iter().enumerate() {
        assert_eq!(n.x, 0.001 * k as f64);
    }
}

#[test]
fn feet_are_where_the_plan_says_flat_or_on_their_edges() {
    let model = RobotModel::builtin().unwrap();
    let plan = FootstepPlan::default();
    let (nodes, _) = pattern(&model, &plan);
    let sole = model.sole().unwrap();
    let footprints: Vec<f64> = (0..=plan.n_steps).map(|j| plan.footprint(j).x).collect();
    let mut worst: f64 = 0.0;
    for (k, node) in nodes.iter().enumerate() {
        for leg in 0..2 {
            let fk = sole_world(&model, node, leg);
            let planned = node.feet[leg].isometry();
            let err = (fk.translation.vector - planned.translation.vector).norm();
            worst = worst.max(err);
            assert!(err < FOOT_TOL, "node {k} leg {leg}: {err} m off the plan");
            assert!(
                fk.rotation.angle_to(&planned.rotation) < 1e-6,
                "node {k} leg {leg}"
            );
            // Independent ground checks from FK alone.
            let heel = fk * Point3::new(-sole.heel, 0.0, 0.0);
            let toe = fk * Point3::new(sole.toe, 0.0, 0.0);
            match node.feet[leg].contact {
                Contact::Flat => {
                    assert!(
                        fk.translation.z.abs() < FOOT_TOL && fk.rotation.angle() < 1e-6,
                        "node {k}"
                    );
                    let x = fk.translation.x;
                    assert!(
                        footprints.iter().any(|f| (f - x).abs() < FOOT_TOL),
                        "node {k}: flat at x {x}"
                    );
                }
                Contact::Toe => {
                    assert!(
                        toe.z.abs() < FOOT_TOL && heel.z > 0.0,
                        "node {k}: toe {toe} heel {heel}"
                    );
                }
                Contact::Heel => {
                    assert!(
                        heel.z.abs() < FOOT_TOL && toe.z > 0.0,
                        "node {k}: toe {toe} heel {heel}"
                    );
                }
                Contact::Swing => {}
            }
        }
    }
    println!("largest FK-vs-plan sole error: {worst:.3e} m");
}

#[test]
fn swing_feet_clear_the_floor() {
    let model = RobotModel::builtin().unwrap();
    let plan = FootstepPlan::default();
    let (nodes, _) = pattern(&model, &plan);
    let sole = model.sole().unwrap();
    let mut highest: f64 = 0.0;
    for (k, node) in nodes.iter().enumerate() {
        for leg in 0..2 {
            if node.feet[leg].contact != Contact::Swing {
                continue;
            }
            let fk = sole_world(&model, node, leg);
            let lowest = [
                (-sole.heel, -0.05),
                (-sole.heel, 0.05),
                (sole.toe, -0.05),
                (sole.toe, 0.05),
            ]
            .iter()
            .map(|&(x, y)| (fk * Point3::new(x, y, 0.0)).z)
            .fold(f64::INFINITY, f64::min);
            // Lift-off and touchdown are rotations about a sole edge: the edge
            // leaves the floor at second order, so allow 1e-9 m of rounding.
            assert!(
                lowest > -1e-9,
                "node {k} leg {leg}: lowest sole corner at {lowest} m"
            );
            highest = highest.max(lowest);
        }
    }
    assert!(
        highest > plan.swing_height * 0.5,
        "swing clearance only {highest} m"
    );
    println!("highest swing-sole clearance: {highest:.4} m");
}

#[test]
fn single_support_knee_is_stretched_and_hip_height_is_the_stretched_leg_height() {
    let model = RobotModel::builtin().unwrap();
    let plan = FootstepPlan::default();
    let (nodes, summary) = pattern(&model, &plan);
    let mut worst_knee: f64 = 0.0;
    let mut single = 0;
    // Built-in leg in the sagittal plane: hip-to-ankle 0.39 + 0.36 m, ankle 0.108 m high.
    let leg_len: f64 = 0.75;
    for node in &nodes {
        let contacts = [node.feet[0].contact, node.feet[1].contact];
        let support = match contacts {
            [Contact::Flat, Contact::Swing] => 0,
            [Contact::Swing, Contact::Flat] => 1,
            _ => continue,
        };
        single += 1;
        worst_knee = worst_knee.max(node.q[support][KNEE].abs());
        let dx = node.x - node.feet[support].position.x;
        let z = 0.108 + (leg_len * leg_len - dx * dx).sqrt();
        assert!(
            (node.base_z - z).abs() < 1e-9,
            "x {}: hip {} vs {}",
            node.x,
            node.base_z,
            z
        );
    }
    assert!(single > 1000, "{single} single-support nodes");
    assert!(worst_knee.to_degrees() <= 0.5);
    let (lo, hi) = summary.base_z_range;
    println!(
        "support knee in single support: max {:.3e} deg; hip height {lo:.4}..{hi:.4} m (swing {:.1} mm)",
        worst_knee.to_degrees(),
        (hi - lo) * 1e3
    );
    // "A few centimetres" (Fig. 3).
    assert!((0.01..0.08).contains(&(hi - lo)), "hip swing {} m", hi - lo);
    // Standing at both ends: stretched legs, hip at full height 0.858 m.
    for n in [&nodes[0], &nodes[nodes.len() - 1]] {
        assert!((n.base_z - 0.858).abs() < 1e-9);
        assert_eq!(n.feet.map(|f| f.contact), [Contact::Flat; 2]);
    }
    // In double support one knee is exactly stretched.
    for n in &nodes {
        if n.feet.iter().all(|f| f.contact != Contact::Swing) {
            assert!(n.q[0][KNEE].min(n.q[1][KNEE]) == 0.0, "x {}", n.x);
        }
    }
}

#[test]
fn pattern_is_continuous() {
    let model = RobotModel::builtin().unwrap();
    let (nodes, _) = pattern(&model, &FootstepPlan::default());
    let mut worst: f64 = 0.0;
    for w in nodes.windows(2) {
        for leg in 0..2 {
            for j in 0..6 {
                worst = worst.max((w[1].q[leg][j] - w[0].q[leg][j]).abs());
            }
        }
    }
    // No IK branch flip (that would be ~1 rad). The largest steps are the
    // square-root-shaped knee kinks where the exactly stretched leg changes in
    // double support (knee ∝ √(length deficit)): about 0.034 rad per 1 mm node.
    let at = nodes
        .windows(2)
        .position(|w| (0..2).any(|l| (0..6).any(|j| (w[1].q[l][j] - w[0].q[l][j]).abs() == worst)));
    println!("largest joint change per 1 mm node: {worst:.4} rad at node {at:?}");
    assert!(
        worst < 0.05,
        "largest joint change per node {worst} rad at {at:?}"
    );
}

/// World poses of every URDF link for joint angles by name (independent FK).
fn link_poses(
    robot: &urdf_rs::Robot,
    base: &Isometry3<f64>,
    q: &HashMap<String, f64>,
) -> HashMap<String, Isometry3<f64>> {
    let mut poses = HashMap::new();
    fn pose_of(
        name: &str,
        robot: &urdf_rs::Robot,
        base: &Isometry3<f64>,
        q: &HashMap<String, f64>,
        poses: &mut HashMap<String, Isometry3<f64>>,
    ) -> Isometry3<f64> {
        if let Some(p) = poses.get(name) {
            return *p;
        }
        let p = match robot.joints.iter().find(|j| j.child.link == name) {
            None => *base,
            Some(j) => {
                let parent = pose_of(&j.parent.link, robot, base, q, poses);
                let o = &j.origin;
                let origin = Isometry3::from_parts(
                    Translation3::new(o.xyz[0], o.xyz[1], o.xyz[2]),
                    UnitQuaternion::from_euler_angles(o.rpy[0], o.rpy[1], o.rpy[2]),
                );
                let angle = q.get(&j.name).copied().unwrap_or(0.0);
                let axis = sqd_core::nalgebra::Unit::new_normalize(Vector3::from(j.axis.xyz.0));
                parent * origin * UnitQuaternion::from_axis_angle(&axis, angle)
            }
        };
        poses.insert(name.to_owned(), p);
        p
    }
    for l in &robot.links {
        pose_of(&l.name, robot, base, q, &mut poses);
    }
    poses
}

#[test]
fn com_matches_an_independent_sum_over_the_urdf_links() {
    let model = RobotModel::builtin().unwrap();
    let (nodes, summary) = pattern(&model, &FootstepPlan::default());
    let robot = &model.source().robot;
    let idx = model.leg_joint_indices();
    for k in (0..nodes.len()).step_by(37) {
        let n = &nodes[k];
        let mut q = HashMap::new();
        for leg in 0..2 {
            for i in 0..6 {
                q.insert(model.joint_names()[idx[leg][i]].clone(), n.q[leg][i]);
            }
        }
        let base = Isometry3::translation(n.x, 0.0, n.base_z);
        let poses = link_poses(robot, &base, &q);
        let mut m = 0.0;
        let mut c = Vector3::zeros();
        for l in &robot.links {
            let mass = l.inertial.mass.value;
            m += mass;
            c += (poses[&l.name] * Point3::from(Vector3::from(l.inertial.origin.xyz.0))).coords
                * mass;
        }
        c /= m;
        assert!((c - n.com).norm() < 1e-12, "node {k}: {c} vs {}", n.com);
    }
    let mean = nodes.iter().map(|n| n.com.z).sum::<f64>() / nodes.len() as f64;
    assert!((summary.com_height - mean).abs() < 1e-12);
    println!(
        "com_height (mean CoM height) = {:.4} m; IK iterations {}",
        summary.com_height, summary.ik_iterations
    );
}

#[test]
fn lateral_zmp_is_under_the_support_foot_and_moves_in_double_support() {
    let model = RobotModel::builtin().unwrap();
    let plan = FootstepPlan::default();
    let (nodes, _) = pattern(&model, &plan);
    assert_eq!(nodes[0].zmp_y, 0.0);
    assert!(nodes[nodes.len() - 1].zmp_y.abs() < 1e-12);
    for w in nodes.windows(2) {
        let n = &w[1];
        match [n.feet[0].contact, n.feet[1].contact] {
            [Contact::Flat, Contact::Swing] => {
                assert!((n.zmp_y - n.feet[0].position.y).abs() < 1e-12)
            }
            [Contact::Swing, Contact::Flat] => {
                assert!((n.zmp_y - n.feet[1].position.y).abs() < 1e-12)
            }
            _ => {
                // Between the feet, and moving by at most w / (d/2) per metre of hip travel.
                let (a, b) = (n.feet[0].position.y, n.feet[1].position.y);
                assert!(n.zmp_y <= a.max(b) + 1e-12 && n.zmp_y >= a.min(b) - 1e-12);
                let rate = (w[1].zmp_y - w[0].zmp_y).abs() / plan.dx;
                assert!(
                    rate <= plan.step_width / (0.5 * plan.double_support) + 1e-9,
                    "{rate}"
                );
            }
        }
    }
}

#[test]
fn an_infeasible_plan_is_reported() {
    let model = RobotModel::builtin().unwrap();
    // 0.9 m support steps (1.8 m swings) are beyond the 0.858 m legs.
    let plan = FootstepPlan {
        step_length: 0.9,
        n_steps: 2,
        ..FootstepPlan::default()
    };
    let (_, summary) = pattern(&model, &plan);
    assert!(summary.unreachable_nodes > 0);
    assert!(summary.first_unreachable.is_some());
}

#[test]
fn jvrc1_legs_ik_round_trips_fk() {
    let Some(path) = common::jvrc1() else { return };
    let model = RobotModel::from_file(&path, &LoadOptions::default()).unwrap();
    let mut seed = 11u64;
    let mut rnd = |lo: f64, hi: f64| {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        lo + (hi - lo) * ((seed >> 11) as f64 / (1u64 << 53) as f64)
    };
    for leg in model.legs() {
        // JVRC-1 leg order: hip pitch, roll, yaw, knee, ankle roll, pitch.
        for _ in 0..300 {
            let q_true = [
                rnd(-1.0, 0.3),
                rnd(-0.2, 0.2),
                rnd(-0.3, 0.3),
                rnd(0.2, 1.8),
                rnd(-0.2, 0.2),
                rnd(-0.6, 0.6),
            ];
            let target = leg.forward(&q_true);
            let mut q = [-0.3, 0.0, 0.0, 0.6, 0.0, -0.3];
            let rep = leg
                .inverse(&target, &mut q, &IkSettings::default())
                .unwrap();
            assert_eq!(rep.status, IkStatus::Converged, "{q_true:?}: {rep:?}");
            let fk = leg.forward(&q);
            // Newton converges to ~1e-15; 1e-9 is the figure.
            assert!((fk.translation.vector - target.translation.vector).norm() < 1e-9);
            assert!(fk.rotation.angle_to(&target.rotation) < 1e-9);
        }
    }
}
