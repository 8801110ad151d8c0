//! Embedding sqd-core in a robot's 2 ms control loop, with no simulator:
//! plan the paper's walk offline (kinematic pattern + DDP of eq 9), build a
//! `GaitController` over caller-owned buffers, then call `step` every 2 ms.
//! Here the "robot" reports back the commanded motion (replace `read_sensors`
//! and `send_joint_targets` with the real I/O).
//!
//! Run: `cargo run --release --example embed`

use std::time::{Duration, Instant};

use sqd::core::commands::StepPlan as SagittalPlan;
use sqd::core::controller::{
    GaitController, GaitInput, GaitOutput, GaitPattern, GaitRobot, GaitSettings, GaitWorkspace,
    WorkspaceSizes,
};
use sqd::core::ddp::{optimize_pattern, DdpSettings, DdpWorkspace};
use sqd::core::kinematics::{IkSettings, Leg, LegJoint};
use sqd::core::mass_model::{MassFrame, MassModel, PointMass};
use sqd::core::nalgebra::{Isometry3, Unit, Vector3};
use sqd::core::sqd::Sqd;
use sqd::core::walking_pattern::{generate, Biped, FootstepPlan, PatternNode, SoleGeometry};

/// A 6-DoF leg (hip yaw-roll-pitch, knee, ankle pitch-roll): the built-in
/// robot's geometry (thigh 0.39 m, shank 0.36 m, sole 0.108 m below the ankle).
fn leg(y: f64) -> Leg {
    let j = |z: f64, axis: Vector3<f64>| LegJoint {
        origin: Isometry3::translation(0.0, 0.0, z),
        axis: Unit::new_normalize(axis),
    };
    let mut hip = j(0.0, Vector3::z());
    hip.origin = Isometry3::translation(0.0, y, 0.0);
    Leg::new(
        [
            hip,
            j(0.0, Vector3::x()),
            j(0.0, Vector3::y()),
            j(-0.39, Vector3::y()),
            j(-0.36, Vector3::y()),
            j(0.0, Vector3::x()),
        ],
        Isometry3::translation(0.0, 0.0, -0.108),
        0.0,
    )
    .expect("leg")
}

fn main() {
    // ---- offline (allocating is fine here) ----
    let legs = [leg(0.095), leg(-0.095)];
    let mut masses = vec![PointMass {
        frame: MassFrame::Base,
        mass: 38.2,
        com: Vector3::new(0.0, 0.0, 0.3),
    }];
    for l in 0..2 {
        for (joint, m, z) in [(2, 6.2, -0.17), (3, 3.0, -0.15), (5, 2.9, -0.05)] {
            masses.push(PointMass {
                frame: MassFrame::Leg { leg: l, joint },
                mass: m,
                com: Vector3::new(0.0, 0.0, z),
            });
        }
    }
    let sole = SoleGeometry {
        toe: 0.125,
        heel: 0.125,
    };
    let biped = Biped {
        legs,
        sole,
        masses: MassModel::new(&masses).expect("masses"),
    };
    let plan = FootstepPlan::default();
    let n = plan.validate().expect("plan");
    let mut nodes = vec![PatternNode::default(); n + 1];
    let summary = generate(&biped, &plan, &IkSettings::default(), &mut nodes).expect("pattern");
    let (mut x, mut p_cmd, mut v_cmd) = (vec![0.0; n + 1], vec![0.0; n + 1], vec![0.0; n + 1]);
    SagittalPlan::default()
        .commands(&mut x, &mut p_cmd, &mut v_cmd)
        .expect("commands");
    let sqd = Sqd::new(0.001, summary.com_height, 1.0, 0.005, 9.81).expect("model");
    let mut buf = vec![0.0; DdpWorkspace::required_len(n)];
    let mut ws = DdpWorkspace::new(&mut buf, n).expect("workspace");
    optimize_pattern(&sqd, &p_cmd, &v_cmd, None, &DdpSettings::default(), &mut ws).expect("ddp");
    let v_star = ws.v().to_vec();
    let mut px_star = ws.p().to_vec();
    px_star.push(p_cmd[n]);

    let mut settings = GaitSettings::new(summary.com_height);
    // The terminal speed ramp that `sqd walk` uses (sqd_core::terminal_ramp):
    // over the last 100 nodes eq 8 hands over to the speed command, so the
    // speed error vanishes at the last node. 0 is the paper's Algorithm 1.
    settings.tracker.terminal_ramp_nodes = 100;
    let sizes =
        WorkspaceSizes::new(n + 1, settings.tracker.dt, settings.preview_horizon).expect("sizes");
    let (mut gp, mut window, mut py) = (
        vec![0.0; sizes.preview_gains],
        vec![0.0; sizes.previewed_zmp],
        vec![0.0; sizes.py_star],
    );
    let robot = GaitRobot {
        legs,
        leg_joints: [[0, 1, 2, 3, 4, 5], [6, 7, 8, 9, 10, 11]],
        n_joints: 12,
        sole,
    };
    let mut ctl = GaitController::new(
        settings,
        robot,
        GaitPattern {
            v_star: &v_star,
            px_star: &px_star,
            nodes: &nodes,
        },
        GaitWorkspace {
            preview_gains: &mut gp,
            previewed_zmp: &mut window,
            py_star: &mut py,
        },
    )
    .expect("controller");

    // ---- the real-time loop: no allocation, bounded work per cycle ----
    let period = Duration::from_millis(2);
    let mut q = [0.0; 12];
    let mut input = GaitInput {
        foot_force: [300.0, 300.0],
        ..GaitInput::default()
    };
    let mut next = Instant::now();
    let mut worst = Duration::ZERO;
    let mut cycles = 0u32;
    loop {
        let start = Instant::now();
        let mut out = GaitOutput::new(&mut q);
        ctl.step(&input, &mut out);
        worst = worst.max(start.elapsed());
        // send_joint_targets(out.q); input = read_sensors();
        input.com = out.com_ref;
        input.com_velocity = [out.tracker.speed, out.lateral_com[1], 0.0];
        // A measured ZMP lags the commanded one (servos, structure: ~10 ms).
        for (z, r) in input.zmp.iter_mut().zip(out.zmp_ref) {
            *z += 0.2 * (r - *z);
        }
        if cycles % 500 == 0 {
            println!(
                "t = {:5.2} s  k = {:4}  x = {:.3} m  v = {:.3} m/s  lateral CoM {:+.3} m",
                out.tracker.t, out.tracker.k, out.tracker.x, out.tracker.speed, out.lateral_com[0]
            );
        }
        cycles += 1;
        if out.tracker.finished && out.tracker.iterations == 0 {
            break;
        }
        next += period;
        std::thread::sleep(next.saturating_duration_since(Instant::now()));
    }
    println!("walk done in {cycles} cycles; slowest step {worst:?}");
}
