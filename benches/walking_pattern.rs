//! Generating the paper's kinematic walking pattern (three 0.5 m steps, D = 1.5 m,
//! dx = 1 mm: 1501 poses, with the whole-body CoM) on the built-in robot.
//! Target (issue 4): median <= 5 ms.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use sqd_core::kinematics::IkSettings;
use sqd_core::mass_model::MassModel;
use sqd_core::walking_pattern::{generate, Biped, FootstepPlan, PatternNode};
use sqd_sim::robot_model::RobotModel;

fn bench(c: &mut Criterion) {
    let model = RobotModel::builtin().expect("built-in robot");
    let biped = Biped {
        legs: *model.legs(),
        sole: model.sole().expect("sole box"),
        masses: MassModel::new(model.point_masses()).expect("masses"),
    };
    let plan = FootstepPlan::default();
    let mut nodes = vec![PatternNode::default(); 1501];
    let ik = IkSettings::default();
    c.bench_function("walking_pattern_1501_nodes_with_com", |b| {
        b.iter(|| generate(black_box(&biped), black_box(&plan), &ik, &mut nodes).expect("pattern"))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
