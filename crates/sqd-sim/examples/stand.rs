//! Stands a robot for a few seconds and prints the sensor summary.
//! Usage: stand URDF [PACKAGE_DIR] [SECONDS]
use std::path::PathBuf;

use sqd_sim::sim::{RobotDescription, SimConfig, Simulator};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let urdf = PathBuf::from(&args[1]);
    let pkgs: Vec<PathBuf> = args.get(2).map(PathBuf::from).into_iter().collect();
    let secs: f64 = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(2.0);
    let desc = RobotDescription::from_urdf_file(&urdf, &pkgs).unwrap();
    let t0 = std::time::Instant::now();
    let mut sim = Simulator::new(desc, SimConfig::default()).unwrap();
    println!(
        "load {:?} mass {} feet {:?} joints {}",
        t0.elapsed(),
        sim.mass(),
        sim.foot_links(),
        sim.joint_names().len()
    );
    for n in &sim.load_report().notes {
        println!("  note: {n}");
    }
    let q0 = sim.targets().to_vec();
    let s0 = sim.sensors().clone();
    println!("t0 com {:?} base {:?}", s0.com, s0.base_position);
    let t0 = std::time::Instant::now();
    let n = (secs / 0.002) as usize;
    let m = sim.mass();
    let mut a1 = 0.0;
    for i in 0..n {
        let fz = sim.step_with(&q0).unwrap().total_normal_force();
        a1 += fz;
        if i % 250 == 249 {
            println!("mean fz over 0.5 s {:.2}", a1 / 250.0);
            a1 = 0.0;
        }
        let s = sim.sensors();
        if i % 250 == 0 || i == n - 1 {
            println!(
                "t {:.3} fz {:.3} (mg {:.3}) zmp {:?} com {:?} contact {:?}",
                s.t,
                s.total_normal_force(),
                m * 9.81,
                s.zmp,
                s.com,
                s.foot_contact
            );
        }
    }
    let el = t0.elapsed().as_secs_f64();
    println!("rtf {:.1}", secs / el);
}
