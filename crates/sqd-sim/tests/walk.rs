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

/// Status (measured with `examples/walk_debug.rs` on `plan_walk`'s pattern,
/// whose v*, p*_x come from the same DDP of eq 9): the walk does not stay up.
///
/// - Defaults (stabilizer on, K_v = −0.03, K_zmp = −1.5, servos kp 1e4 /
///   kd 100): fell at 2.97 s, CoM travel 0.44 m, support knee ≤ 0.41°, ZMP
///   inside 73 % of cycles, slip 0.12 m. How: at the first heel strike
///   (t ≈ 2.56 s) the robot is 6–8 mm below the pattern's pelvis height (servo
///   sag in single support), the heel lands early while the swing knee is
///   still at 18° and its stretching (18° → 0° in 40 ms) throws the robot up:
///   both foot forces are 0 for ~160 ms and the pelvis rises 5 cm above the
///   pattern's 0.821 m; afterwards the CoM lags the pattern by 9–15 cm and the
///   lateral CoM never transfers onto the new support foot (falls sideways).
/// - Stiffer servos with the stabilizer on (kp 3e4 / kd 300; 1e5 / 1000) are
///   worse (0.26 m; 0.08 m): the robot rocks from foot to foot even while
///   standing (foot forces alternate 0 ↔ 1500 N); without the stabilizer the
///   same servos stand calmly, so the stabilizer's loop (ankle damping and
///   CoM shift) is unstable with stiff joints. Ankle damping ×10 or off does
///   not fix it (0.52–1.0 m).
/// - Stabilizer off, kp 3e4 / kd 300: best so far — Algorithm 1 reaches the
///   last node, CoM travel 1.28 m, support knee ≤ 0.13°, ZMP inside 71 %,
///   slip 3.5 cm, but it falls at the end (9.6 s). The first step is taken;
///   after the first heel strike the robot yaws +14° about the stance foot
///   (0.2° → 13.9° in 0.4 s), so the second swing foot lands 0.15 m off its
///   planned y, the CoM stays 0.1 m outside the pattern's lateral sway, the
///   feedback of eqs 11–12 slows Algorithm 1 to a crawl and the robot
///   finally topples forward. Friction 2–3 does not remove the yaw.
/// - Stabilizer off, K_v = K_zmp = 0, kp 3e4: 0.88 m then falls.
/// - Slower (v_max 0.3) or shorter steps (0.3 m): fall too; heel/toe angles
///   0.1 rad make the stretched pattern unreachable.
///
/// Next steps: a yaw-moment compensation (swing-leg reaction torque) or a
/// hip-yaw correction from the measured trunk yaw; a touchdown compliance so
/// an early heel contact does not launch the robot; a stabilizer retuned for
/// stiff servos.
#[test]
#[ignore = "the closed-loop walk does not stay up yet (falls in the first steps, see the doc comment); run with --ignored"]
fn the_paper_walk() {
    let s = run(&WalkSettings::default());
    assert!(!s.fell);
}
