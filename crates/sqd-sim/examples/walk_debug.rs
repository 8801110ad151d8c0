//! Runs the closed-loop walk and prints per-phase diagnostics (development
//! tool for finding why and how a walk falls).
//!
//! Usage: `cargo run --release -p sqd-sim --example walk_debug`; settings from
//! the environment: `STEP` (step length, m), `NSTEPS`, `VMAX` (m/s), `BETA` (ZMP weight of eq 7), `ZSUP` (planned-ZMP support margin, m; < 0: eq 9 alone), `ZSUP_EDGE` (its rolling-edge angle, rad; < 0: none), `KV`,
//! `KZMP`, `RAMP` (terminal ramp, nodes), `STAB` (0/1), `FFC` (0: no foot force control), `FFD`, `FFT` (its damping, N·s/m, and return time, s), `KP`, `KD` (servo gains), `EVERY` (print period,
//! cycles), `MU` (friction), `ANKLEKP`, `ANKLEKD` (ankle servo gains), `ROLLKP`, `ROLLKD`, `PITCHKP`, `PITCHKD`, `HIPRKP`, `HIPRKD` (ankle roll, ankle pitch, hip roll servo gains), `HEEL`, `TOE` (heel-strike and toe-off angles,
//! rad), `SWING` (swing height, m), `DS` (double support, m), `TMAX` (s), `PDT`
//! (physics step, s), `SUB` (substeps), `ANCHOR` (0/1: sole anchor), `COMBIAS` (s; ≤ 0: no CoM bias calibration), `ZMARGIN` (m; < 0: no ZMP command bound), `EDGE` (rolling edge angle, rad; < 0: none), `SWING_PITCH`, `SWING_ROLL` (swing pitch and roll gains, 0–1), `TILT` (IMU pitch and roll noise, rad), `SEED` (its seed), `PUSH` (`t,dvx,dvy`: an impulse of M·dv at t s), `NOROLL` (1: no ankle roll servo default), `ADP` (stabilizer ankle
//! damping, N·m·s/rad), `DCM` (stabilizer DCM pole, rad/s), `CS` (com_share), `ADPP`, `ADPR` (ankle damping pitch, roll), `ZPOLE` (ZMP pole), `TC` (ankle return time, s), `LOG` (path: write the walk's MCAP log there), `MODEL` (`kind,value`, several separated by `;`: the simulated robot off from the model, as in `sqd robustness`: mass, com_x, com_y, inertia).
//! After the per-cycle lines it lists the runs of cycles in which the ZMP is not strictly inside the measured
//! support polygon, and the misses per pattern phase.
use sqd_sim::robot_model::RobotModel;
use sqd_sim::robustness::{ModelError, ModelErrorKind};
use sqd_sim::sim::RobotDescription;
use sqd_sim::spatial_pattern::{plan_walk, WalkOptions};
use sqd_sim::walk::{walk, WalkSettings};

fn env(name: &str) -> Option<f64> {
    std::env::var(name).ok().and_then(|s| s.parse().ok())
}

/// `*field = $name` when the environment sets it.
fn set(name: &str, field: &mut f64) {
    if let Some(v) = env(name) {
        *field = v;
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let model = RobotModel::builtin()?;
    let mut opts = WalkOptions::default();
    set("STEP", &mut opts.plan.step_length);
    if let Some(v) = env("NSTEPS") {
        opts.plan.n_steps = v as usize;
    }
    set("HEEL", &mut opts.plan.heel_strike_angle);
    set("TOE", &mut opts.plan.toe_off_angle);
    set("SWING", &mut opts.plan.swing_height);
    set("DS", &mut opts.plan.double_support);
    set("BETA", &mut opts.beta);
    set("VMAX", &mut opts.v_max);
    if let Some(v) = env("ZSUP") {
        // The planned ZMP's support margin (m); negative: eq 9 alone.
        opts.zmp_support_margin = (v >= 0.0).then_some(v);
    }
    if let Some(v) = env("ZSUP_EDGE") {
        // The planned support's rolling-edge angle (rad); negative: none.
        opts.zmp_support_rolling_angle = (v >= 0.0).then_some(v);
    }
    let pattern = plan_walk(&model, &opts)?;
    let mut s = WalkSettings::default();
    set("KV", &mut s.kv);
    set("KZMP", &mut s.kzmp);
    if let Some(v) = env("RAMP") {
        s.terminal_ramp_nodes = v as usize;
    }
    if let Some(v) = env("STAB") {
        s.stabilizer = v != 0.0;
    }
    if env("FFC").is_some_and(|v| v == 0.0) {
        s.foot_force_control = None;
    }
    if let Some(f) = s.foot_force_control.as_mut() {
        set("FFD", &mut f.damping);
        set("FFT", &mut f.return_time);
    }
    set("KP", &mut s.sim.kp);
    set("KD", &mut s.sim.kd);
    set("PDT", &mut s.sim.physics_dt);
    if let Some(v) = env("SUB") {
        s.sim.substeps = v as usize;
    }
    if let Some(v) = env("ADP") {
        s.stabilizer_settings.ankle_damping_pitch = v;
        s.stabilizer_settings.ankle_damping_roll = v;
    }
    set("DCM", &mut s.stabilizer_settings.dcm_pole);
    set("CS", &mut s.stabilizer_settings.com_share);
    set("ADPP", &mut s.stabilizer_settings.ankle_damping_pitch);
    set("ADPR", &mut s.stabilizer_settings.ankle_damping_roll);
    set("ZPOLE", &mut s.stabilizer_settings.zmp_pole);
    set("TC", &mut s.stabilizer_settings.ankle_return_time);
    if let Some(v) = env("ANKLEKP") {
        let kd = env("ANKLEKD").unwrap_or(v / 100.0);
        for leg in ["L", "R"] {
            for j in ["ANKLE_P", "ANKLE_R"] {
                s.sim.joint_gains.insert(format!("{leg}_{j}"), (v, kd));
            }
        }
    }
    if env("NOROLL").is_some_and(|v| v != 0.0) {
        s.ankle_roll_servo = None;
    }
    if let Some(v) = env("ZMARGIN") {
        s.zmp_command_margin = (v >= 0.0).then_some(v);
    }
    if let Some(v) = env("EDGE") {
        s.rolling_edge_angle = (v >= 0.0).then_some(v);
    }
    set("SWING_PITCH", &mut s.swing_pitch_gain);
    set("SWING_ROLL", &mut s.swing_roll_gain);
    set("TILT", &mut s.input_noise.tilt_std);
    if let Some(v) = env("SEED") {
        s.input_noise.seed = v as u64;
    }
    if let Some(v) = env("COMBIAS") {
        s.com_bias_calibration = (v > 0.0).then_some(v);
    }
    if let Some(v) = env("ANCHOR") {
        s.sole_anchor = v != 0.0;
    }
    for (kp, kd, joint) in [
        ("ROLLKP", "ROLLKD", "ANKLE_R"),
        ("PITCHKP", "PITCHKD", "ANKLE_P"),
        ("HIPRKP", "HIPRKD", "HIP_R"),
    ] {
        if let Some(v) = env(kp) {
            let d = env(kd).unwrap_or(v / 100.0);
            for leg in ["L", "R"] {
                s.sim.joint_gains.insert(format!("{leg}_{joint}"), (v, d));
            }
        }
    }
    if let Ok(push) = std::env::var("PUSH") {
        // "t,dvx,dvy": a push of dv (m/s) on the whole robot at time t (s).
        let v: Vec<f64> = push.split(',').filter_map(|x| x.parse().ok()).collect();
        if let [time, dvx, dvy] = v[..] {
            let m = model.total_mass();
            s.sim.disturbances.push(sqd_sim::sim::Disturbance::Impulse {
                time,
                impulse: [m * dvx, m * dvy, 0.0],
            });
        }
    }
    set("MU", &mut s.sim.friction);
    if let Ok(path) = std::env::var("LOG") {
        s.log = Some(path.into());
    }
    s.max_time = env("TMAX").unwrap_or(s.max_time);
    let every = env("EVERY").unwrap_or(50.0) as usize;
    let mut description = RobotDescription::from_model(&model);
    if let Ok(specs) = std::env::var("MODEL") {
        // "kind,value[;kind,value...]": the simulated robot off from the
        // model (robustness::ModelError), one error after the other.
        for spec in specs.split(';') {
            let (kind, value) = spec.split_once(',').ok_or("MODEL is kind,value")?;
            let kind = ModelErrorKind::ALL
                .into_iter()
                .find(|k| k.name() == kind)
                .ok_or("MODEL kind is mass, com_x, com_y or inertia")?;
            description = ModelError {
                kind,
                value: value.parse()?,
            }
            .apply(&description, model.root_link())?;
        }
    }
    let r = walk(&model, description, &pattern, &s, |_| {})?;
    let rec = &r.record;
    println!(
        "com_height {:.4}  base_z0 {:.4}  nodes {}  pattern time t_N {:.3} s",
        pattern.com_height,
        pattern.base_position[2],
        pattern.v.len(),
        pattern.t.last().copied().unwrap_or(0.0)
    );
    println!("    t     k   bz     roll  pitch | com x  ref x  | com y  ref y  | zmp x  ref x | zmp y  ref y | ctc  Fl    Fr    | knL   knR  (deg) | marg (m) | dx dy");
    for i in (0..rec.t.len()).step_by(every.max(1)) {
        let c = rec.com[i];
        let cr = rec.com_ref[i];
        let z = rec.zmp[i];
        let b = rec.base_position[i];
        let rpy = rec.base_rpy[i];
        let d = rec.com_offset[i];
        println!(
            "{:6.3} {:5} {:.3}/{:.3} {:+6.2} {:+6.2} | {:+.3} {:+.3} | {:+.3} {:+.3} | {:+.3} {:+.3} | {:+.3} {:+.3} | {}{} {:5.0} {:5.0} | {:5.1} {:5.1} | {:+.6} | {:+.3} {:+.3} | yaw {:+.1} fL {:+.3} {:+.3} fR {:+.3} {:+.3} | fyaw {:+.1} {:+.1} pts {} {} | fp {:+.2} {:+.2} | anchor {:+.4} {:+.4}",
            rec.t[i],
            rec.k[i],
            b[2],
            pattern.base_position[3 * rec.k[i].min(pattern.v.len() - 1) + 2],
            rpy[0].to_degrees(),
            rpy[1].to_degrees(),
            c[0],
            cr[0],
            c[1],
            cr[1],
            z[0],
            rec.zmp_sqd[i],
            z[1],
            rec.zmp_preview_y[i],
            rec.contact[i][0],
            rec.contact[i][1],
            rec.foot_force[i][0],
            rec.foot_force[i][1],
            rec.knee[i][0].to_degrees(),
            rec.knee[i][1].to_degrees(),
            rec.zmp_margin[i],
            d[0],
            d[1],
            rpy[2].to_degrees(),
            rec.foot_position[i][0][0],
            rec.foot_position[i][0][1],
            rec.foot_position[i][1][0],
            rec.foot_position[i][1][1],
            rec.foot_yaw[i][0].to_degrees(),
            rec.foot_yaw[i][1].to_degrees(),
            rec.contact_points[i][0],
            rec.contact_points[i][1],
            rec.foot_pitch[i][0].to_degrees(),
            rec.foot_pitch[i][1].to_degrees(),
            rec.sole_anchor[i][0],
            rec.sole_anchor[i][1],
        );
    }
    print_zmp_misses(rec);
    println!("{:#?}", r.summary);
    Ok(())
}

/// Where the ZMP is not strictly inside the measured support polygon: one
/// line per run of consecutive missed cycles (times, nodes, the pattern's
/// contacts, foot forces L/R in N, sole corners carrying force, the smallest
/// and the median margin), then the misses per pattern phase.
fn print_zmp_misses(rec: &sqd_sim::walk::WalkRecord) {
    // Pattern contact codes (WalkRecord::contact): 0 swing, 1 flat, 2 heel, 3 toe.
    const PHASES: [&str; 3] = ["both flat", "single support", "heel/toe double support"];
    let phase = |c: [u8; 2]| match c {
        [1, 1] => 0,
        [0, _] | [_, 0] => 1,
        _ => 2,
    };
    println!("ZMP misses (margin <= 0):");
    let n = rec.zmp_margin.len();
    // NaN (no measured ZMP) is not a miss.
    let missed = |i: usize| rec.zmp_margin[i] <= 0.0;
    // Per phase: (missed cycles, cycles with a measured ZMP).
    let mut per_phase = [(0usize, 0usize); 3];
    for i in (0..n).filter(|&i| rec.zmp_margin[i].is_finite()) {
        let counts = &mut per_phase[phase(rec.contact[i])];
        counts.0 += usize::from(missed(i));
        counts.1 += 1;
    }
    let mut i = 0;
    while i < n {
        if !missed(i) {
            i += 1;
            continue;
        }
        let start = i;
        while i < n && missed(i) {
            i += 1;
        }
        let end = i - 1;
        let mut margins: Vec<f64> = rec.zmp_margin[start..i].to_vec();
        margins.sort_by(f64::total_cmp);
        let code = |c: [u8; 2]| format!("{}{}", c[0], c[1]);
        println!(
            "  {:.3}-{:.3} s  {:3} cycles  nodes {}-{}  contact {}..{}  F {:.0}/{:.0}..{:.0}/{:.0} N  corners {:?}..{:?}  margin min {:.2} median {:.3} mm",
            rec.t[start],
            rec.t[end],
            i - start,
            rec.k[start],
            rec.k[end],
            code(rec.contact[start]),
            code(rec.contact[end]),
            rec.foot_force[start][0],
            rec.foot_force[start][1],
            rec.foot_force[end][0],
            rec.foot_force[end][1],
            rec.contact_points[start],
            rec.contact_points[end],
            margins[0] * 1e3,
            margins[margins.len() / 2] * 1e3,
        );
    }
    for (name, (missed, cycles)) in PHASES.iter().zip(per_phase) {
        println!("  {name}: {missed} of {cycles} cycles with a measured ZMP");
    }
}
