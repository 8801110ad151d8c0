//! Standing still on the built-in robot: force balance, ZMP under the CoM, no drift.

use sqd_sim::sim::{Disturbance, SimConfig};

use super::common::{builtin, G};

#[test]
fn builtin_stands_10_s_with_zmp_under_com_and_no_drift() {
    let mut sim = builtin(SimConfig::default());
    assert_eq!((sim.config().dt, sim.config().physics_dt), (0.002, 0.001));
    let q0 = vec![0.0; sim.joint_names().len()];
    sim.reset(&q0).unwrap();
    let mg = sim.mass() * G;
    // The first 0.5 s are the landing transient: the robot starts with unloaded
    // springs, sinks into their deflection and sways once (peak ZMP–CoM 2.0 mm at
    // 0.3 s). The figures below are for the remaining 9.5 s.
    let settle = 250;
    let (mut worst_f, mut worst_zmp, mut sum_f) = (0.0f64, 0.0f64, 0.0);
    let mut start = None;
    let mut feet0 = None;
    let n = 5000;
    for i in 0..n {
        let s = sim.step_with(&q0).unwrap().clone();
        if i < settle {
            continue;
        }
        let fz = s.total_normal_force();
        sum_f += fz;
        worst_f = worst_f.max((fz - mg).abs() / mg);
        let d = ((s.zmp[0] - s.com[0]).powi(2) + (s.zmp[1] - s.com[1]).powi(2)).sqrt();
        worst_zmp = worst_zmp.max(d);
        assert!(s.foot_contact == [true, true]);
        start.get_or_insert(s.base_position);
        feet0.get_or_insert([
            sim.link_pose("L_SOLE").unwrap().0,
            sim.link_pose("R_SOLE").unwrap().0,
        ]);
    }
    let s = sim.sensors();
    let b0 = start.unwrap();
    let drift = ((s.base_position[0] - b0[0]).powi(2)
        + (s.base_position[1] - b0[1]).powi(2)
        + (s.base_position[2] - b0[2]).powi(2))
    .sqrt();
    let feet0 = feet0.unwrap();
    let slip = ["L_SOLE", "R_SOLE"]
        .iter()
        .zip(feet0)
        .map(|(l, p0)| {
            let p = sim.link_pose(l).unwrap().0;
            ((p[0] - p0[0]).powi(2) + (p[1] - p0[1]).powi(2)).sqrt()
        })
        .fold(0.0, f64::max);
    let mean_f = sum_f / (n - settle) as f64;
    println!(
        "standing 10 s: max |ΣFz − mg|/mg = {:.2e}, mean ΣFz/mg − 1 = {:.2e}, max |ZMP − CoM_xy| = {:.3} mm, base drift {:.3} mm, foot slip {:.3} mm",
        worst_f,
        mean_f / mg - 1.0,
        worst_zmp * 1e3,
        drift * 1e3,
        slip * 1e3
    );
    // Issue 5 figures: 0.5 % force balance, 2 mm ZMP–CoM, 1 mm drift.
    assert!(worst_f < 0.005, "force balance {worst_f}");
    assert!(
        worst_zmp < 0.002,
        "ZMP off the CoM projection by {worst_zmp} m"
    );
    assert!(drift < 0.001, "base drift {drift} m");
    assert!(slip < 0.001, "foot slip {slip} m");
    // The implicit servo reports τ = kp(q* − q) − kd q̇; standing needs no saturation.
    assert!(sim.saturation_count().iter().all(|&c| c == 0));
}

#[test]
fn pushes_obey_the_momentum_balance_with_measured_contact_forces() {
    // A 30 N push along +x on the pelvis for 1 s, then a 3 N·s impulse along +y.
    // Over every control cycle, m Δv_CoM = (F_push + Σ F_contact,xy) T: the contact
    // forces are cycle averages, so this checks their magnitude and sign (friction
    // included) against an independent quantity, the CoM velocity.
    let (push, impulse) = (30.0, 3.0);
    let cfg = SimConfig {
        disturbances: vec![
            Disturbance::Force {
                start: 0.5,
                duration: 1.0,
                force: [push, 0.0, 0.0],
            },
            Disturbance::Impulse {
                time: 2.0,
                impulse: [0.0, impulse, 0.0],
            },
        ],
        ..SimConfig::default()
    };
    let mut sim = builtin(cfg);
    let q0 = vec![0.0; sim.joint_names().len()];
    let m = sim.mass();
    let dt = sim.config().dt;
    let mut prev = sim.sensors().clone();
    let (mut worst_x, mut worst_y) = (0.0f64, 0.0f64);
    let mut fx_late = Vec::new();
    let mut worst_at = (0.0, 0.0);
    for i in 0..1100 {
        let s = sim.step_with(&q0).unwrap().clone();
        // Cycle i spans [2i, 2i + 2) ms: the push covers cycles 250..750, the impulse cycle 1000.
        let fpx = if (250..750).contains(&i) { push } else { 0.0 };
        let jy = if i == 1000 { impulse } else { 0.0 };
        let fcx = s.feet[0].wrench[0] + s.feet[1].wrench[0];
        let fcy = s.feet[0].wrench[1] + s.feet[1].wrench[1];
        let ex = m * (s.com_velocity[0] - prev.com_velocity[0]) - (fpx + fcx) * dt;
        let ey = m * (s.com_velocity[1] - prev.com_velocity[1]) - (fcy * dt + jy);
        if ex.abs() > worst_x {
            worst_at.0 = s.t;
        }
        if ey.abs() > worst_y {
            worst_at.1 = s.t;
        }
        worst_x = worst_x.max(ex.abs());
        worst_y = worst_y.max(ey.abs());
        if (1.2..1.5).contains(&s.t) {
            fx_late.push(fcx);
        }
        prev = s;
    }
    let fx = fx_late.iter().sum::<f64>() / fx_late.len() as f64;
    println!(
        "push {push} N: mean contact Fx over 1.2–1.5 s {fx:.3} N; worst per-cycle momentum residual x {worst_x:.2e}, y {worst_y:.2e} N·s (impulse {impulse} N·s), at t = {worst_at:?}"
    );
    // The residual is f32 round-off (measured ~1e-5 N·s); 1e-3 N·s is 0.03 % of the
    // impulse and 1.7 % of one cycle of the push, so a wrong sign or a missed physics
    // step fails by orders of magnitude.
    assert!(
        worst_x < 1e-3 && worst_y < 1e-3,
        "momentum residuals {worst_x} {worst_y}"
    );
    // Quasi-static at the end of the push: friction opposes it.
    assert!(fx < -0.8 * push, "contact Fx {fx} does not oppose the push");
}

#[test]
fn sensor_delay_and_noise_are_what_was_asked() {
    use sqd_sim::sim::SensorNoise;
    let cfg = SimConfig {
        seed: 11,
        noise: SensorNoise {
            q_std: 1e-3,
            delay_cycles: 3,
            ..SensorNoise::default()
        },
        ..SimConfig::default()
    };
    let mut sim = builtin(cfg);
    let q0 = vec![0.0; sim.joint_names().len()];
    let mut truth = vec![sim.true_sensors().clone()];
    let mut residuals = Vec::new();
    for i in 0..400 {
        let seen = sim.step_with(&q0).unwrap().clone();
        truth.push(sim.true_sensors().clone());
        // Three cycles late (the first reads hold the initial state).
        let late = &truth[truth.len().saturating_sub(4)];
        assert_eq!(seen.t, late.t, "cycle {i}");
        assert_eq!(seen.com, late.com);
        residuals.extend(seen.q.iter().zip(&late.q).map(|(a, b)| a - b));
    }
    let n = residuals.len() as f64;
    let std = (residuals.iter().map(|r| r * r).sum::<f64>() / n).sqrt();
    // 4800 samples: the sample std is within ~3 % of 1e-3 (5 % margin).
    assert!((std / 1e-3 - 1.0).abs() < 0.05, "noise std {std}");
}
