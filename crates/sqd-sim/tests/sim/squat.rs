//! A scripted squat: the servos track their targets, and the measured ZMP stays where
//! the CoM dynamics put it.

use sqd_sim::sim::SimConfig;

use super::common::{builtin, G};

#[test]
fn squat_tracks_targets_and_zmp_follows_com_dynamics() {
    let mut sim = builtin(SimConfig::default());
    let names = sim.joint_names().to_vec();
    let idx = |n: &str| names.iter().position(|x| x == n).unwrap();
    let (hips, knees, ankles) = (
        [idx("L_HIP_P"), idx("R_HIP_P")],
        [idx("L_KNEE"), idx("R_KNEE")],
        [idx("L_ANKLE_P"), idx("R_ANKLE_P")],
    );
    let n = names.len();
    let dt = sim.config().dt;
    // Knee 0 → 0.8 rad → 0 over 2 s along ((1 − cos)/2)² (acceleration continuous, so the
    // finite differences below see no step), hip and ankle pitch −knee/2 each: the feet
    // stay flat and the trunk upright. 0.5 s of standing before and after.
    let (t_squat, theta_max, lead) = (2.0, 0.8, 0.5);
    let total = ((2.0 * lead + t_squat) / dt).round() as usize;
    let mut q_err = 0.0f64;
    let mut com = Vec::with_capacity(total);
    let mut ang = Vec::with_capacity(total);
    let mut vel = Vec::with_capacity(total);
    let mut zmp = Vec::with_capacity(total);
    let mut inside = true;
    for i in 0..total {
        let t = (i + 1) as f64 * dt;
        let phase = ((t - lead) / t_squat).clamp(0.0, 1.0);
        let u = 0.5 * (1.0 - (std::f64::consts::TAU * phase).cos());
        let theta = theta_max * u * u;
        let mut q = vec![0.0; n];
        for k in 0..2 {
            q[knees[k]] = theta;
            q[hips[k]] = -0.5 * theta;
            q[ankles[k]] = -0.5 * theta;
        }
        let s = sim.step_with(&q).unwrap();
        for (qs, qt) in s.q.iter().zip(&q) {
            q_err = q_err.max((qs - qt).abs());
        }
        com.push(s.com);
        ang.push(s.angular_momentum);
        vel.push(s.com_velocity);
        zmp.push(s.zmp);
        inside &= point_in_polygon(s.zmp, &s.support_polygon);
    }
    // Two estimates of the ZMP from the motion alone (no contact forces), with central
    // differences over h = 10 cycles (20 ms: f32 position noise ~1e-7 m gives ~3e-4 m/s²):
    // - the CoM (LIPM-type) one, p = x − z ẍ / (g + z̈);
    // - the whole-body one with the angular momentum L_O = L_G + c × m ċ about the origin,
    //   p_x = (m g x − L̇_O,y) / (m (g + z̈)) (moment balance about the ground point).
    let m = sim.mass();
    let h = 10;
    let hs = h as f64 * dt;
    let (mut worst_dyn, mut worst_static, mut max_term, mut worst_full) =
        (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let l_oy = |i: usize| ang[i][1] + m * (com[i][2] * vel[i][0] - com[i][0] * vel[i][2]);
    // The first 0.3 s are the landing transient (see the standing test).
    for i in 150.max(h)..total - h {
        let acc = |a: usize| (com[i + h][a] - 2.0 * com[i][a] + com[i - h][a]) / (hs * hs);
        let (ax, az) = (acc(0), acc(2));
        let p_est = com[i][0] - com[i][2] * ax / (G + az);
        let dl = (l_oy(i + h) - l_oy(i - h)) / (2.0 * hs);
        let p_full = (m * G * com[i][0] - dl) / (m * (G + az));
        worst_full = worst_full.max((zmp[i][0] - p_full).abs());
        worst_dyn = worst_dyn.max((zmp[i][0] - p_est).abs());
        worst_static = worst_static.max((zmp[i][0] - com[i][0]).abs());
        max_term = max_term.max((com[i][0] - p_est).abs());
    }
    println!(
        "squat: max joint error {:.4} rad ({:.2}°); |ZMP_x − whole-body estimate| ≤ {:.2} mm; |ZMP_x − (x − z ẍ/(g + z̈))| ≤ {:.2} mm, |ZMP_x − x| ≤ {:.2} mm, CoM dynamic term ≤ {:.2} mm",
        q_err,
        q_err.to_degrees(),
        worst_full * 1e3,
        worst_dyn * 1e3,
        worst_static * 1e3,
        max_term * 1e3
    );
    // kp = 3000 N·m/rad on a 62 kg robot: notes/rapier.md measured ~1° knee error at kp 1000.
    assert!(q_err < 0.02, "tracking error {q_err} rad");
    assert!(inside, "ZMP left the support polygon");
    // Contact ZMP and the momentum-rate ZMP agree to the differencing error (1 mm).
    assert!(
        worst_full < 0.001,
        "contact ZMP off the whole-body estimate by {worst_full} m"
    );
}

/// Whether `p` lies in the counter-clockwise convex polygon `poly` (1 mm tolerance).
fn point_in_polygon(p: [f64; 2], poly: &[[f64; 2]]) -> bool {
    poly.len() >= 3
        && (0..poly.len()).all(|i| {
            let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
            let cross = (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]);
            let len = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
            cross >= -1e-3 * len
        })
}
