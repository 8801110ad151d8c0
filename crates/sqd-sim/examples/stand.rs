//! Stands a robot still and prints what the sensors say.
//!
//! Usage: `cargo run --release -p sqd-sim --example stand -- [URDF [PACKAGE_DIR [SECONDS]]]`
//! (no URDF: the built-in robot).
use std::path::PathBuf;

use sqd_sim::sim::{RobotDescription, SimConfig, Simulator};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let pkgs: Vec<PathBuf> = args
        .get(2)
        .filter(|s| !s.is_empty())
        .map(PathBuf::from)
        .into_iter()
        .collect();
    let desc = match args.get(1) {
        Some(urdf) => RobotDescription::from_urdf_file(urdf.as_ref(), &pkgs)?,
        None => RobotDescription::builtin(),
    };
    let secs: f64 = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(2.0);
    let mut sim = Simulator::new(desc, SimConfig::default())?;
    println!(
        "mass {:.3} kg, feet {:?}, {} joints",
        sim.mass(),
        sim.foot_links(),
        sim.joint_names().len()
    );
    for n in &sim.load_report().notes {
        println!("  load report: {n}");
    }
    let q0 = sim.targets().to_vec();
    let mg = sim.mass() * 9.81;
    let start = std::time::Instant::now();
    let cycles = (secs / sim.config().dt).round() as usize;
    for i in 0..cycles {
        let s = sim.step_with(&q0)?;
        if (i + 1) % 250 == 0 {
            println!(
                "t {:.3} s  ΣFz/mg {:.5}  ZMP ({:+.5}, {:+.5})  CoM ({:+.5}, {:+.5}, {:.5}) m  contact {:?}",
                s.t,
                s.total_normal_force() / mg,
                s.zmp[0],
                s.zmp[1],
                s.com[0],
                s.com[1],
                s.com[2],
                s.foot_contact
            );
        }
    }
    println!(
        "real-time factor (wall clock) {:.1}",
        secs / start.elapsed().as_secs_f64()
    );
    Ok(())
}
