//! Standing simulation of the built-in robot with sensing and MCAP logging on.
//!
//! One iteration = 1 s of simulated time (500 control cycles of 2 ms, 1000 physics
//! steps of 1 ms), so the real-time factor is `1 s / median`. Issue 5 asks for ≥ 20×.
//!
//! `sensing+logging` uses the default log writer, which encodes, compresses and
//! writes on a thread of its own (a second core; at most 64 cycles behind, so an
//! iteration of 500 cycles measures its throughput too); `sensing+logging_inline`
//! does all of it on the simulation's thread (one core).
//!
//! `bare_rapier_18dof` is a reference point, not a floor: rapier alone, no sqd
//! code, on a humanoid of the same structure (floating base + two 6-joint legs
//! = 13 bodies, 18 DoF, implicit spring servos, box feet on the ground, one
//! solver iteration, 1 ms, no joint limits), standing for 1 s. The simulator's
//! `sensing_only` runs faster than it (by 21 % on 2026-12-13): the robots differ
//! (masses, collision shapes — a ball on every link here — and collider sets),
//! so the difference is not what the sensing costs. Both run on the workspace's
//! patched rapier3d (`vendor/README.md`; same results as upstream, and the
//! simulator's variants take 20–26 % less time than on it).
//! Run: `cargo bench --bench sim -- --warm-up-time 1 --measurement-time 3`.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use rapier3d::prelude::*;
use sqd_sim::log::{LogSetup, SimLog};
use sqd_sim::sim::{RobotDescription, SimConfig, Simulator};

/// The built-in robot standing; `log`: `None` no log, `Some(background)` a log
/// written on its own thread (`true`) or inline (`false`).
fn standing(log: Option<bool>) -> Simulator {
    let mut sim = Simulator::new(
        RobotDescription::builtin().expect("built-in URDF"),
        SimConfig::default(),
    )
    .expect("built-in robot");
    if let Some(background) = log {
        let path = std::env::temp_dir().join(format!("sqd-bench-sim-{}.mcap", std::process::id()));
        let setup = LogSetup {
            background,
            ..LogSetup::default()
        };
        let l = SimLog::create(&path, &sim, setup).expect("log file");
        sim.attach_log(l).expect("log");
    }
    sim
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("sim_standing_1s");
    g.sample_size(10);
    for (name, log) in [
        ("sensing+logging", Some(true)),
        ("sensing+logging_inline", Some(false)),
        ("sensing_only", None),
    ] {
        let mut sim = standing(log);
        let q0 = vec![0.0; sim.joint_names().len()];
        let z0 = sim.true_sensors().base_position[2];
        g.bench_function(name, |b| {
            b.iter(|| {
                for _ in 0..500 {
                    black_box(sim.step_with(&q0).expect("step"));
                }
            })
        });
        // What was timed is a robot standing on both feet (a fallen one has
        // other contacts and another cost): pelvis within 1 cm of its start,
        // both feet loaded. (No cycle ran when a filter skipped this variant.)
        let s = sim.true_sensors();
        assert!(
            sim.cycle() == 0
                || ((s.base_position[2] - z0).abs() < 0.01 && s.foot_contact == [true, true]),
            "{name}: the robot did not stand ({:?}, {:?})",
            s.base_position,
            s.foot_contact
        );
        sim.finish_log().expect("finish");
    }
    g.finish();
}

/// The bare-rapier humanoid: pelvis box, per leg hip yaw/roll/pitch at the hip,
/// knee and ankle pitch 0.4 m apart, ankle roll, a 0.22 x 0.12 m foot box
/// resting on the ground; every joint an implicit spring (kp 1e4, kd 100).
fn bare_rapier_humanoid() -> (PhysicsWorld, RigidBodyHandle) {
    let mut world = PhysicsWorld::new();
    world.gravity = Vector::new(0.0, 0.0, -9.81);
    world.integration_parameters.dt = 0.001;
    world.integration_parameters.num_solver_iterations = 1;
    let ground = world
        .bodies
        .insert(RigidBodyBuilder::fixed().translation(Vector::new(0.0, 0.0, -1.0)));
    world.colliders.insert_with_parent(
        ColliderBuilder::cuboid(100.0, 100.0, 1.0),
        ground,
        &mut world.bodies,
    );
    let hip_height = 0.9;
    let body = |z: f32, y: f32| {
        RigidBodyBuilder::dynamic()
            .can_sleep(false)
            .translation(Vector::new(0.0, y, z))
    };
    let pelvis = world.bodies.insert(body(hip_height, 0.0));
    world.colliders.insert_with_parent(
        ColliderBuilder::cuboid(0.1, 0.15, 0.1).density(500.0),
        pelvis,
        &mut world.bodies,
    );
    let axes = [
        Vector::Z,
        Vector::X,
        Vector::Y,
        Vector::Y,
        Vector::Y,
        Vector::X,
    ];
    let drops = [0.0, 0.0, 0.0, 0.4, 0.4, 0.0];
    for side in [-0.1f32, 0.1] {
        let (mut parent, mut z) = (pelvis, hip_height);
        for (i, (axis, drop)) in axes.iter().zip(drops).enumerate() {
            z -= drop;
            let link = world.bodies.insert(body(z, side));
            let shape = if i == 5 {
                ColliderBuilder::cuboid(0.11, 0.06, 0.02).translation(Vector::new(0.0, 0.0, -0.08))
            } else {
                ColliderBuilder::ball(0.03)
            };
            world
                .colliders
                .insert_with_parent(shape.density(1000.0), link, &mut world.bodies);
            let anchor = if i == 0 {
                Vector::new(0.0, side, 0.0)
            } else {
                Vector::new(0.0, 0.0, -drop)
            };
            let joint = RevoluteJointBuilder::new(*axis)
                .local_anchor1(anchor)
                .local_anchor2(Vector::ZERO)
                .contacts_enabled(false);
            let handle = world
                .multibody_joints
                .insert(parent, link, joint, true)
                .expect("a tree");
            let (mb, id) = world.multibody_joints.get_mut(handle).expect("inserted");
            if let Some(l) = mb.link_mut(id) {
                l.joint.set_spring(3, 1.0e4, 0.0);
            }
            parent = link;
        }
    }
    let mb_handle = world
        .multibody_joints
        .rigid_body_link(pelvis)
        .expect("pelvis in the multibody")
        .multibody;
    let mb = world
        .multibody_joints
        .get_multibody_mut(mb_handle)
        .expect("multibody");
    for (dof, d) in mb.damping_mut().iter_mut().enumerate() {
        *d = if dof < 6 { 0.0 } else { 100.0 };
    }
    (world, pelvis)
}

fn bare_rapier(c: &mut Criterion) {
    let (mut world, pelvis) = bare_rapier_humanoid();
    c.bench_function("sim_standing_1s/bare_rapier_18dof", |b| {
        b.iter(|| {
            for _ in 0..1000 {
                world.step();
            }
        })
    });
    // A fallen robot has other contacts and costs: the baseline must have stood.
    let z = world.bodies[pelvis].translation().z;
    assert!(
        (z - 0.9).abs() < 0.01,
        "the bare-rapier humanoid fell: pelvis z = {z}"
    );
}

criterion_group!(benches, bench, bare_rapier);
criterion_main!(benches);
