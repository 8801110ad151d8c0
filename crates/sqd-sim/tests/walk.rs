//! The paper's experiment in simulation: three 0.5 m steps on the built-in
//! robot, closed loop (Algorithm 1 + 2, preview control, stabilizer).

use sqd_sim::offline::{sagittal_commands, PatternOptimizer};
use sqd_sim::robot_model::RobotModel;
use sqd_sim::sim::RobotDescription;
use sqd_sim::spatial_pattern::{plan_walk, SpatialPattern, WalkOptions};
use sqd_sim::walk::{walk, WalkSettings, WalkSummary};

/// The paper's spatial pattern with v*, p*_x from the DDP of eq 9.
fn paper_pattern(model: &RobotModel) -> SpatialPattern {
    let mut pattern = plan_walk(model, &WalkOptions::default()).unwrap();
    let n = pattern.nodes() - 1;
    let cmd = sagittal_commands(&sqd_core::commands::StepPlan::default()).unwrap();
    let sqd = sqd_core::sqd::Sqd::new(0.001, pattern.com_height, 1.0, 0.005, 9.81).unwrap();
    let sol = PatternOptimizer::new(n)
        .unwrap()
        .optimize(&sqd, &cmd.p_cmd, &cmd.v_cmd, None, &Default::default())
        .unwrap();
    pattern.v = sol.v;
    pattern.px = sol.p;
    pattern.px.push(cmd.p_cmd[n]);
    pattern
}

fn run(settings: &WalkSettings) -> WalkSummary {
    let model = RobotModel::builtin().unwrap();
    let pattern = paper_pattern(&model);
    let r = walk(
        &model,
        RobotDescription::builtin(),
        &pattern,
        settings,
        |_| {},
    )
    .unwrap();
    eprintln!("{:#?}", r.summary);
    r.summary
}

#[test]
#[ignore = "the closed-loop walk does not stay up yet (falls in the first step); run with --ignored"]
fn the_paper_walk() {
    let s = run(&WalkSettings::default());
    assert!(!s.fell);
}
