//! The paper's experiment in simulation on the built-in robot, closed loop
//! (Algorithm 1 + 2, preview control, leg IK; stabilizer per the settings).

use sqd_sim::robot_model::RobotModel;
use sqd_sim::robustness::{ModelError, ModelErrorKind};
use sqd_sim::sim::RobotDescription;
use sqd_sim::spatial_pattern::{plan_walk, WalkOptions};
use sqd_sim::walk::{walk, WalkSettings, WalkSummary};

/// Walks three steps of `step_length` (m) (the paper's plan otherwise:
/// v_max 0.5 m/s, v*, p*_x from the DDP of eq 9) with `settings`.
fn run(step_length: f64, settings: &WalkSettings) -> WalkSummary {
    let model = RobotModel::builtin().unwrap();
    let mut options = WalkOptions::default();
    options.plan.step_length = step_length;
    let pattern = plan_walk(&model, &options).unwrap();
    let r = walk(
        &model,
        RobotDescription::builtin().unwrap(),
        &pattern,
        settings,
        |_| {},
    )
    .unwrap();
    eprintln!("{:#?}", r.summary);
    r.summary
}

/// The paper's experiment with the default settings: three 0.5 m steps
/// (D = 1.5 m), the paper's gains K_v = −0.03 and K_zmp = −1.5, the
/// stabilizer on (LIPM tracking realised by ankle damping control,
/// `StabilizerSettings::default`, and its foot force difference control in
/// the heel/toe double supports, `FootForceSettings::default`), stiff servos
/// kp 3e4 / kd 300 with a compliant ankle roll (kp 6000 / kd 60), toe-off
/// angle 0.3 rad (`FootstepPlan::default`), CoM and ZMP compared with the
/// pattern relative to the loaded soles, ZMP commands held 2 cm inside the
/// support polygon, the CoM bias calibrated in the first 0.4 s, the terminal
/// speed ramp over the last 100 nodes, the planned ZMP kept 4 cm inside the
/// planned support region (`WalkOptions::zmp_support_margin`).
/// Measured 2026-12-13 (`cargo run --release -p sqd-sim --example
/// walk_debug`): no fall, CoM travel 1.4937 m, support knee ≤ 0.08°, heel
/// strike and toe-off on the three full steps, sole slip 2.9 mm, CoM speed
/// 0.0002 m/s 1 s after the end, Algorithm 1 at the last node at 6.22 s (the
/// pattern's own t_N is 6.85 s), its speed error over the last 0.5 s at most
/// 0.0030 m/s, ZMP strictly inside the measured support polygon in 98.25 % of
/// the cycles with a measured ZMP, min margin −0.39 mm (every miss is within
/// 0.4 mm of an edge). By phase (walk_debug's list): single support 31
/// misses of 1602 cycles, heel/toe double support 35 of 236, flat double
/// support 1 of 1993; 30 cycles airborne (both feet unloaded, not counted),
/// right after the heel strikes. Calibrated CoM bias (−0.01, −0.9) mm: the
/// robot is its own model. Without the swing-sole levelling
/// (`swing_roll_gain` 0): 1.4923 m, last node at 6.20 s, ZMP 98.1 % (32, 39
/// and 1 misses), min margin −2.1 mm. On the eq 9 pattern
/// (`zmp_support_margin: None`): 1.484 m, last node at 6.34 s, ZMP 97.6 %
/// (40, 53 and 0 misses), 40 cycles airborne.
/// NOT met and not asserted: ZMP inside ≥ 99 %. The misses: (1) 39 of the
/// 67 come as the rear foot lifts off at the end of a heel/toe double
/// support while the front sole is still on its heel edge (toe up by about
/// as much as the trunk leans back, 0.4–0.5°) or on a corner, for 8–18
/// cycles until it lands flat; (2) each heel strike is an impact (1.3–2.6
/// kN on the landing heel edge, then a few cycles with the robot thrown off
/// both feet) and the soles rock on their edges for a few ms after it.
/// Almost every miss is on an edge.
///
/// Ablations (same run, one change, ZMP inside; 2026-12-13, with the
/// planned-support margin and the swing soles levelled):
/// - no foot force control (`foot_force_control: None`): 93.9 % (single
///   support 100 misses, heel/toe double support 157 of 242), slip 3.7 mm,
///   last node at 7.06 s;
/// - stabilizer off (and with it the foot force control): no fall, 83.2 %:
///   the final stop rocks on the toes and heels (388 misses with both soles
///   flat), single support 129 misses, heel/toe double support 69;
/// - K_v = K_zmp = 0: walks, 89.8 %, slip 5.7 mm, last node at 6.87 s (test
///   below; on the eq 9 pattern it fell at 5.03 s after slipping 5.9 cm);
/// - no swing-sole levelling (`swing_roll_gain` 0): 98.1 %;
/// - world-frame CoM/ZMP (`sole_anchor: false`; the CoM bias calibration
///   then stays off too): 98.2 %, last node at 6.88 s (a foot that lands
///   short reads as a constant ZMP error), min margin −15 mm;
/// - no ZMP command bound (`zmp_command_margin: None`): 98.6 %, last node
///   at 6.01 s; on the eq 9 pattern the command bound is what kept the walk
///   up under stronger disturbances (README);
/// - the whole soles in the support box (`rolling_edge_angle: None`): 98.7
///   %, but the last node at 7.85 s (a closing crawl);
/// - stiff ankle roll (`ankle_roll_servo: None`): 97.4 %;
/// - no CoM bias calibration: 98.3 %; what it is for is the test further
///   below;
/// - the stabilizer's CoM shift (`com_share` 1): falls (5.2 s);
/// - toe-off 0.2 rad: 96.8 %, slip 2.7 mm, min margin −8.3 mm.
///
/// Robustness of the default (all stay up and come to rest): 2 and 3 solver
/// substeps (ZMP 98.5 %, 97.6 %), physics step 0.5 ms (98.5 %), friction 0.9
/// and 1.2 (98.4 %, 98.2 %), two and four steps (0.991 m, 98.4 %; 1.994 m,
/// 98.2 %), K_zmp −0.9 and −2 (98.1 %, 98.1 %), K_v −0.1 and −0.3 (98.3 %,
/// 98.4 %), slip ≤ 3.4 mm; the simulator's default servos kp 1e4 / kd 100:
/// knee 0.20°, 1.483 m, 91.6 %, slip 9.3 mm; servos kp 5000 / kd 100:
/// 94.9 %, slip 11.2 mm (fell on the eq 9 pattern). The last node comes at
/// 5.92–6.57 s on the three-step plan.
///
/// Why the toe-off angle is 0.3: with 0.2 the ZMP is inside 87.4 % of the
/// cycles against 97.6 % on the eq 9 pattern (96.6 % against 98.1 % with the
/// planned-support margin, 96.8 % against 98.25 % with the swing soles
/// levelled too; 93.0 % against 96.9 % with the whole-sole support box). Without the foot force control 0.2 slipped 4.5 cm
/// and did not come to rest; the mechanism, measured in an earlier
/// configuration (world-frame feedback, no stabilizer, K_zmp −0.9, where
/// 0.2 fell): the trailing sole was unloaded before the leading heel landed
/// (1.7 kN on the right heel edge, 0 N on the left), the CoM lagged the
/// pattern by 5 cm and passed behind the new stance sole's heel edge, the
/// stance sole rocked back onto its heel, and the swing leg's yaw reaction
/// turned the whole robot about that heel (sole and trunk yaw 0.3° → 6.9°
/// in 0.2 s); the next foot landed 5–15 cm off. The longer toe roll of 0.3
/// keeps the trailing toe loaded at the heel strike.
#[test]
fn the_paper_walk() {
    let d = 3.0 * 0.5;
    let s = run(0.5, &WalkSettings::default());
    assert!(!s.fell, "fell at {:?} s", s.fall_time_s);
    assert!(s.finished);
    // The issue: D ± 3 cm. The CoM starts and ends over the middle of the
    // feet, so its travel is the walk's distance.
    assert!(
        (s.distance_m - d).abs() <= 0.03,
        "distance {}",
        s.distance_m
    );
    // The issue: support knee stretched, <= 2° in single support.
    assert!(s.max_support_knee_deg <= 2.0);
    // No closing crawl: Algorithm 1 reaches its last node within 1 s of the
    // pattern's own t_N (measured 0.63 s early; it crawled 1.6 s late with
    // the ankle roll kp 3000).
    assert!(
        s.walk_time_s < s.pattern_time_s + 1.0,
        "{} s",
        s.walk_time_s
    );
    // The issue: the speed deviation from the pattern vanishes at the end
    // (Algorithm 1's node speed against v* over the last 0.5 s of the
    // pattern; measured 0.0030 m/s, about the fall of v* over one node).
    assert!(
        s.final_speed_error_mps < 0.01,
        "{}",
        s.final_speed_error_mps
    );
    // The issue: at rest within 1 s after the pattern ends, feet slip < 1 cm.
    assert!(
        s.final_com_speed_mps.is_some_and(|v| v < 0.01),
        "{:?}",
        s.final_com_speed_mps
    );
    assert!(s.max_foot_slip_m < 0.01, "slip {}", s.max_foot_slip_m);
    // Heel strike (toe up, pitch < 0) at the first touchdown and toe-off
    // (heel up, pitch > 0) at the first lift-off; 0.1 rad is half the
    // pattern's heel angle, well above the sole's flat-contact wobble.
    assert!(s.touchdown_pitch_rad.len() >= 3 && s.liftoff_pitch_rad.len() >= 3);
    assert!(s.touchdown_pitch_rad[0] < -0.1 && s.liftoff_pitch_rad[0] > 0.1);
    // The ZMP metric counts exactly the cycles with a measured ZMP.
    assert_eq!(
        s.zmp_cycles + s.airborne_cycles,
        (s.sim_time_s / 0.002).round() as usize
    );
    assert!(s.zmp_inside_ratio > 0.0 && s.zmp_inside_ratio <= 1.0);
    // Not the 99 % (doc above), but a guard on what the foot force
    // control, the planned-support margin and the swing-sole levelling
    // bought: measured 98.25 %, 93.9 % without the control (next test), 97.6
    // % on the eq 9 pattern, 98.1 % without the levelling.
    assert!(s.zmp_inside_ratio > 0.95, "{}", s.zmp_inside_ratio);
}

/// Ablation: without the stabilizer's foot force control the two stretched
/// legs share the load in the heel/toe double supports by chance, the rear
/// toe mostly carrying the whole robot with the ZMP on its edge: ZMP inside
/// 93.9 % of the cycles (157 misses in 242 heel/toe double-support cycles)
/// against 98.25 % (35 in 236) with it (measured 2026-12-13; 93.3 % against
/// 97.6 % on the eq 9 pattern). The bound 0.95 lies between the two.
#[test]
fn without_the_foot_force_control_the_zmp_is_inside_less_often() {
    let settings = WalkSettings {
        foot_force_control: None,
        ..WalkSettings::default()
    };
    let s = run(0.5, &settings);
    assert!(!s.fell);
    assert!(s.zmp_inside_ratio < 0.95, "{}", s.zmp_inside_ratio);
}

/// Ablation: without the terminal speed ramp (Algorithm 1 exactly as
/// printed) the walk arrives at its last node too fast: a node speed error
/// of 0.195 m/s over the last 0.5 s of the pattern (measured 2026-12-13;
/// 0.104 m/s on the eq 9 pattern), against 0.0030 m/s with the default ramp
/// (`the_paper_walk`).
#[test]
fn without_the_terminal_ramp_the_speed_error_stays_at_the_end() {
    let settings = WalkSettings {
        terminal_ramp_nodes: 0,
        ..WalkSettings::default()
    };
    let s = run(0.5, &settings);
    assert!(!s.fell);
    assert!(
        s.final_speed_error_mps > 0.05,
        "{}",
        s.final_speed_error_mps
    );
}

/// Ablation: the same walk with K_v = K_zmp = 0. Measured 2026-12-13 on the
/// pattern planned inside its support region (the default
/// `WalkOptions::zmp_support_margin`): it walks, with the measured ZMP
/// strictly inside the support polygon in 89.8 % of the cycles (98.25 % with
/// the feedback, `the_paper_walk`) and the soles slipping 5.7 mm (2.9 mm).
/// On the pattern of eq 9 alone it fell at 5.03 s with 57.4 %. A fall or a
/// ratio below 0.95 passes: the bound lies between 89.8 % and 98.25 %.
#[test]
fn without_the_feedback_of_eqs_11_12_the_zmp_leaves_the_support_polygon() {
    let settings = WalkSettings {
        kv: 0.0,
        kzmp: 0.0,
        ..WalkSettings::default()
    };
    let s = run(0.5, &settings);
    assert!(
        s.fell || s.zmp_inside_ratio < 0.95,
        "{}",
        s.zmp_inside_ratio
    );
}

/// Walks the paper's plan on a simulated robot whose whole-body CoM is off
/// the controller's model by `offset` (m, x forward and y left; the root
/// link's CoM moved, as `sqd robustness` does).
fn run_with_com_offset(offset: [f64; 2], settings: &WalkSettings) -> WalkSummary {
    let model = RobotModel::builtin().unwrap();
    let pattern = plan_walk(&model, &WalkOptions::default()).unwrap();
    let mut robot = RobotDescription::builtin().unwrap();
    for (kind, value) in [
        (ModelErrorKind::ComX, offset[0]),
        (ModelErrorKind::ComY, offset[1]),
    ] {
        robot = ModelError { kind, value }
            .apply(&robot, model.root_link())
            .unwrap();
    }
    let r = walk(&model, robot, &pattern, settings, |_| {}).unwrap();
    eprintln!("{:#?}", r.summary);
    r.summary
}

/// The CoM bias calibration (`sqd_core::com_bias`) against the issue's
/// ±2 cm CoM model error. Measured 2026-12-12: a CoM 2 cm behind and 2 cm
/// right of the model's walks with it (bias measured within 0.2 mm; CoM
/// travel 1.488 m) and falls without it (5.5 s; 1.4 cm behind alone stalls
/// and falls backwards over the last stance foot at 9.1 s, 2.4 cm right
/// alone falls in the second step). Further margins are in
/// docs/robustness.md.
#[test]
fn the_com_bias_calibration_walks_a_robot_whose_com_is_off_the_model() {
    let offset = [-0.02, -0.02];
    let s = run_with_com_offset(offset, &WalkSettings::default());
    assert!(!s.fell && s.finished, "fell at {:?} s", s.fall_time_s);
    // Within 1 mm: the standing start's own dynamic CoM error (0.9 mm in y
    // on the exact model, as the lateral sway begins) is averaged in too.
    for (b, o) in s.com_bias_m.iter().zip(offset) {
        assert!((b - o).abs() < 1e-3, "bias {b} for an offset {o}");
    }
    let without = WalkSettings {
        com_bias_calibration: None,
        ..WalkSettings::default()
    };
    let s = run_with_com_offset(offset, &without);
    assert!(s.fell || !s.finished);
}

/// The support polygon and margin of the ZMP metric against closed forms:
/// a flat sole gives its 0.25 × 0.1 m rectangle (margin at its centre = the
/// half width), a sole rolled onto its heel edge gives that edge (a ZMP on
/// it has margin 0, i.e. not strictly inside), an unloaded sole nothing.
#[test]
fn support_polygon_of_flat_and_rolling_soles() {
    use sqd_sim::sqd_core::nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
    use sqd_sim::sqd_core::walking_pattern::SoleGeometry;
    use sqd_sim::walk::{support_margin, support_polygon};
    let sole = SoleGeometry {
        toe: 0.125,
        heel: 0.125,
    };
    let flat = Isometry3::translation(0.3, 0.1, 0.0);
    let away = Isometry3::translation(0.0, -0.1, 0.05);
    let hull = support_polygon(&[flat, away], [true, true], &sole, 0.05);
    assert_eq!(hull.len(), 4);
    // Rounding of the corner coordinates only.
    assert!((support_margin(&hull, [0.3, 0.1]) - 0.05).abs() < 1e-12);
    assert!((support_margin(&hull, [0.3, 0.2]) + 0.05).abs() < 1e-12);
    // Rolled by 0.2 rad about the heel edge (toe up): the heel corners stay
    // on the ground, the toe corners are 0.25 sin 0.2 = 5 cm up.
    let heel = Vector3::new(0.3 - 0.125, 0.1, 0.0);
    let rot = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), -0.2);
    let rolled = Isometry3::from_parts(
        Translation3::from(heel + rot * Vector3::new(0.125, 0.0, 0.0)),
        rot,
    );
    let edge = support_polygon(&[rolled, away], [true, false], &sole, 0.05);
    assert_eq!(edge.len(), 2);
    assert!(support_margin(&edge, [heel.x, 0.12]).abs() < 1e-12);
    assert!((support_margin(&edge, [heel.x + 0.01, 0.1]) + 0.01).abs() < 1e-12);
    // Two soles: the hull spans both.
    let both = support_polygon(&[flat, rolled], [true, true], &sole, 0.05);
    assert!(support_margin(&both, [0.3, 0.1]) > 0.0);
    assert!(support_polygon(&[flat, away], [false, false], &sole, 0.05).is_empty());
    assert!(support_margin(&[], [0.0, 0.0]).is_nan());
}

#[test]
fn a_progress_callback_stops_the_walk_and_the_log_is_finished() {
    use std::ops::ControlFlow;
    let model = RobotModel::builtin().unwrap();
    let pattern = plan_walk(&model, &WalkOptions::default()).unwrap();
    let path = std::env::temp_dir().join(format!("sqd-walk-stop-{}.mcap", std::process::id()));
    let settings = WalkSettings {
        log: Some(path.clone()),
        ..WalkSettings::default()
    };
    let mut calls = 0;
    let r = walk(
        &model,
        RobotDescription::builtin().unwrap(),
        &pattern,
        &settings,
        |_| {
            calls += 1;
            if calls == 2 {
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            }
        },
    );
    assert!(matches!(r, Err(sqd_sim::walk::WalkError::Interrupted)));
    // Stopped at the second report, 500 cycles in; the file is complete
    // (footer written), not cut: the log of the 500 cycles, plus the first sample.
    let log = sqd_sim::log::read_log(&path).unwrap();
    assert_eq!(log.truncated, None);
    assert_eq!(log.len(), 501);
    std::fs::remove_file(&path).ok();
}

#[test]
fn a_push_beyond_the_accepted_range_is_an_error_not_a_no_op() {
    use sqd_sim::robustness::{Direction, Experiment, Phase, Push, Trial, MAX_PUSH_DV};
    let model = RobotModel::builtin().unwrap();
    let pattern = plan_walk(&model, &WalkOptions::default()).unwrap();
    let ex = Experiment::new(
        &model,
        RobotDescription::builtin().unwrap(),
        &pattern,
        &WalkSettings::default(),
    )
    .unwrap();
    // From about 1e30 m/s the impulse vanished in the simulator's f32 and the
    // walk "survived".
    for dv in [1e34, MAX_PUSH_DV * 1.01, f64::NAN, -0.1] {
        let trial = Trial {
            push: Some(Push {
                direction: Direction::Left,
                phase: Phase::SingleSupport,
                dv,
            }),
            ..Trial::default()
        };
        assert!(
            matches!(
                ex.run(&trial),
                Err(sqd_sim::walk::WalkError::Core(
                    sqd_core::Error::OutOfRange { name: "dv", .. }
                ))
            ),
            "dv = {dv}"
        );
    }
}

/// A robustness experiment on a walk that does not survive unpushed is an
/// error, not a table of "largest survived 0 m/s" margins.
#[test]
fn robustness_needs_an_unpushed_walk_that_survives() {
    use sqd_sim::robustness::Experiment;
    use sqd_sim::walk::WalkError;
    let model = RobotModel::builtin().unwrap();
    let pattern = plan_walk(&model, &WalkOptions::default()).unwrap();
    // Stopped at 3 s, the walk never reaches its last node.
    let settings = WalkSettings {
        max_time: 3.0,
        ..WalkSettings::default()
    };
    let result = Experiment::new(
        &model,
        RobotDescription::builtin().unwrap(),
        &pattern,
        &settings,
    );
    assert!(
        matches!(
            result,
            Err(WalkError::NominalFailed {
                fell: false,
                finished: false
            })
        ),
        "{:?}",
        result.err()
    );
}
