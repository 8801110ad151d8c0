//! Runs the robustness experiments of `sqd_sim::robustness` on the built-in
//! robot and prints the markdown tables (stdout) and the JSON report
//! (`$OUT`, if set). `sqd robustness` is the supported command; this is
//! its Rust-only twin for development without the Python extension.
//!
//! Usage: `STEP=0.5 cargo run --release -p sqd-sim --example robustness`
//! (`STEP`: step length, m; default the planner's; `STAB=0`: the walk without
//! the stabilizer, `FFC=0`: without its foot force control — the ablations;
//! `SWING_PITCH`, `SWING_ROLL`: the swing pitch and roll gains, 0–1; `RAMP`:
//! the terminal ramp, nodes; `ZSUP_EDGE`: the planned support's rolling-edge
//! angle, rad, < 0 for none).
use sqd_sim::robot_model::RobotModel;
use sqd_sim::robustness::{robustness, RobustnessOptions};
use sqd_sim::sim::RobotDescription;
use sqd_sim::spatial_pattern::{plan_walk, WalkOptions};
use sqd_sim::walk::WalkSettings;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let model = RobotModel::builtin()?;
    let mut opts = WalkOptions::default();
    fn number<T: std::str::FromStr>(name: &str) -> Option<T> {
        std::env::var(name).ok().and_then(|v| v.parse().ok())
    }
    if let Some(v) = number("STEP") {
        opts.plan.step_length = v;
    }
    if let Some(v) = number::<f64>("ZSUP_EDGE") {
        opts.zmp_support_rolling_angle = (v >= 0.0).then_some(v);
    }
    let pattern = plan_walk(&model, &opts)?;
    let off = |name: &str| std::env::var(name).is_ok_and(|v| v == "0");
    let defaults = WalkSettings::default();
    let settings = WalkSettings {
        stabilizer: !off("STAB"),
        foot_force_control: defaults.foot_force_control.filter(|_| !off("FFC")),
        swing_pitch_gain: number("SWING_PITCH").unwrap_or(defaults.swing_pitch_gain),
        swing_roll_gain: number("SWING_ROLL").unwrap_or(defaults.swing_roll_gain),
        terminal_ramp_nodes: number("RAMP").unwrap_or(defaults.terminal_ramp_nodes),
        ..defaults
    };
    let t0 = std::time::Instant::now();
    let report = robustness(
        &model,
        RobotDescription::from_model(&model),
        &pattern,
        &settings,
        &RobustnessOptions::default(),
        |line| eprintln!("[{:7.1} s] {line}", t0.elapsed().as_secs_f64()),
    )?;
    println!("{}", report.markdown());
    if let Ok(path) = std::env::var("OUT") {
        std::fs::write(path, serde_json::to_string_pretty(&report.to_json())?)?;
    }
    Ok(())
}
