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
    let v_max = std::env::var("SQD_WALK_VMAX")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(0.5);
    let cmd = sagittal_commands(&sqd_core::commands::StepPlan {
        v_max,
        ..Default::default()
    })
    .unwrap();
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

/// Experiments: `SQD_WALK_EXPERIMENT=kv,kzmp,stabilizer[,csv]` prints the summary (and
/// dumps the record as CSV to the given path).
#[test]
#[ignore = "manual experiment"]
fn experiment() {
    let spec = std::env::var("SQD_WALK_EXPERIMENT").unwrap_or_else(|_| "-0.03,-1.5,1".into());
    let f: Vec<&str> = spec.split(',').collect();
    let mut settings = WalkSettings {
        kv: f[0].parse().unwrap(),
        kzmp: f[1].parse().unwrap(),
        stabilizer: f[2] == "1",
        ..WalkSettings::default()
    };
    if let Ok(share) = std::env::var("SQD_WALK_COM_SHARE") {
        settings.stabilizer_settings.com_share = share.parse().unwrap();
    }
    let model = RobotModel::builtin().unwrap();
    let pattern = paper_pattern(&model);
    let r = walk(
        &model,
        RobotDescription::builtin(),
        &pattern,
        &settings,
        |_| {},
    )
    .unwrap();
    eprintln!("{:#?}", r.summary);
    if let Some(path) = f.get(3).filter(|p| !p.is_empty()) {
        use std::io::Write;
        let mut out = std::fs::File::create(path).unwrap();
        let rec = &r.record;
        writeln!(out, "t,k,it,speed,vref,psqd,pref,comx,comy,comz,vx,zx,zy,comrefx,comrefy,fl,fr,kl,kr,cl,cr,bx,by,bz,dx,dy").unwrap();
        for i in 0..rec.t.len() {
            writeln!(
                out,
                "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
                rec.t[i],
                rec.k[i],
                rec.iterations[i],
                rec.speed[i],
                rec.speed_ref[i],
                rec.zmp_sqd[i],
                rec.zmp_ref_x[i],
                rec.com[i][0],
                rec.com[i][1],
                rec.com[i][2],
                rec.com_velocity[i][0],
                rec.zmp[i][0],
                rec.zmp[i][1],
                rec.com_ref[i][0],
                rec.com_ref[i][1],
                rec.foot_force[i][0],
                rec.foot_force[i][1],
                rec.knee[i][0],
                rec.knee[i][1],
                rec.contact[i][0],
                rec.contact[i][1],
                rec.base_position[i][0],
                rec.base_position[i][1],
                rec.base_position[i][2],
                rec.com_offset[i][0],
                rec.com_offset[i][1]
            )
            .unwrap();
        }
    }
}
