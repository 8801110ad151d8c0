//! MCAP logs: round trip, determinism, and a writer killed with SIGKILL.

use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

use sqd_sim::log::{read_log, read_log_bytes, LogError, LogSetup, SimLog, SIM_GAIT_FIELDS};
use sqd_sim::sim::{SensorNoise, SimConfig, Simulator};

use super::common::{builtin, tmp};

/// Runs `cycles` cycles with a little feedback from the (noisy) sensors, so that the
/// noise seed reaches the physics, and logs them to `path` (on the log's background
/// thread or inline). Returns the true states.
fn run_logged(
    path: &Path,
    seed: u64,
    cycles: usize,
    background: bool,
) -> (Simulator, Vec<sqd_sim::sim::Sensors>) {
    let cfg = SimConfig {
        seed,
        noise: SensorNoise {
            q_std: 1e-3,
            ..SensorNoise::default()
        },
        ..SimConfig::default()
    };
    let mut sim = builtin(cfg);
    let setup = LogSetup {
        gait_fields: vec!["speed".into(), "k".into()],
        background,
        ..LogSetup::default()
    };
    let log = SimLog::create(path, &sim, setup).unwrap();
    sim.attach_log(log).unwrap();
    sim.log_mut()
        .unwrap()
        .set_footsteps(&[[0.0, 0.1, 0.0], [0.0, -0.1, 0.0]])
        .unwrap();
    let mut truth = vec![sim.true_sensors().clone()];
    let n = sim.joint_names().len();
    for i in 0..cycles {
        let measured = sim.sensors().q.clone();
        let q: Vec<f64> = (0..n).map(|k| -0.05 * measured[k]).collect();
        let log = sim.log_mut().unwrap();
        log.set_gait("speed", 0.001 * i as f64).unwrap();
        log.set_gait("k", i as f64).unwrap();
        sim.step_with(&q).unwrap();
        truth.push(sim.true_sensors().clone());
    }
    sim.finish_log().unwrap();
    (sim, truth)
}

#[test]
fn log_round_trips_and_is_bit_identical_for_the_same_seed() {
    let (a, b, c) = (tmp("a.mcap"), tmp("b.mcap"), tmp("c.mcap"));
    let (sim, truth) = run_logged(&a, 7, 600, true);
    run_logged(&b, 7, 600, true);
    run_logged(&c, 8, 600, true);
    let (ba, bb, bc) = (
        std::fs::read(&a).unwrap(),
        std::fs::read(&b).unwrap(),
        std::fs::read(&c).unwrap(),
    );
    assert!(ba == bb, "same seed, different log bytes");
    assert!(ba != bc, "the seed does not reach the simulation");

    let log = read_log(&a).unwrap();
    assert_eq!(log.truncated, None);
    assert_eq!(log.len(), truth.len());
    assert_eq!(log.joint_names, sim.joint_names());
    let nj = log.joint_names.len();
    for (i, s) in truth.iter().enumerate() {
        assert!(
            (log.t[i] - s.t).abs() < 1e-9,
            "sample {i}: t {} vs {}",
            log.t[i],
            s.t
        );
        assert_eq!(&log.q[i * nj..(i + 1) * nj], &s.q[..]);
        assert_eq!(&log.tau[i * nj..(i + 1) * nj], &s.tau[..]);
        assert_eq!(log.base_position[i], s.base_position);
        let z = log.gait["zmp_x"][i];
        assert!(z == s.zmp[0] || (z.is_nan() && s.zmp[0].is_nan()));
        assert_eq!(log.gait["com_z"][i], s.com[2]);
    }
    // The caller's fields: NaN (null) before the first set, then what was set.
    assert!(log.gait["speed"][0].is_nan());
    assert_eq!(log.gait["k"][600], 599.0);
    assert_eq!(log.gait_fields.len(), SIM_GAIT_FIELDS.len() + 2);
    let meta = &log.metadata["sqd.sim"];
    assert_eq!(meta["dt"], "0.002");
    assert_eq!(meta["physics_dt"], "0.001");
    assert_eq!(meta["seed"], "7");
    assert_eq!(
        log.robot_description.as_deref(),
        Some(sim.description().urdf_text.as_str())
    );
}

#[test]
fn the_background_writer_writes_the_same_bytes_as_the_inline_one() {
    // 600 cycles: 37 full batches and a partial one, and a chunk closed every
    // 500 cycles, so batch and chunk boundaries both fall mid-run.
    let (a, b) = (tmp("background.mcap"), tmp("inline.mcap"));
    run_logged(&a, 3, 600, true);
    run_logged(&b, 3, 600, false);
    let (ba, bb) = (std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    assert!(!ba.is_empty());
    assert!(ba == bb, "background and inline logs differ");
}

const CHILD_ENV: &str = "SQD_LOG_CHILD_PATH";

/// Not a test on its own: the writer process of the SIGKILL test (runs until killed,
/// at most 120 s of simulated time).
#[test]
#[ignore = "child process of killed_writer_leaves_a_log_readable_up_to_its_last_complete_chunk"]
fn log_writer_child() {
    let Ok(path) = std::env::var(CHILD_ENV) else {
        return;
    };
    let mut sim = builtin(SimConfig::default());
    let log = SimLog::create(Path::new(&path), &sim, LogSetup::default()).unwrap();
    sim.attach_log(log).unwrap();
    let q = vec![0.0; sim.joint_names().len()];
    for _ in 0..60_000 {
        sim.step_with(&q).unwrap();
    }
}

#[test]
fn killed_writer_leaves_a_log_readable_up_to_its_last_complete_chunk() {
    let path = tmp("killed.mcap");
    std::fs::remove_file(&path).ok();
    let mut child = Command::new(std::env::current_exe().unwrap())
        .args([
            "--ignored",
            "--exact",
            "sim::logs::log_writer_child",
            "--test-threads=1",
        ])
        .env(CHILD_ENV, &path)
        .spawn()
        .unwrap();
    // Wait until at least 3 chunks (3 s of simulated time) are on disk.
    let start = Instant::now();
    let mut seen = 0;
    while seen < 1500 {
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "the writer is too slow"
        );
        std::thread::sleep(Duration::from_millis(50));
        if let Ok(bytes) = std::fs::read(&path) {
            seen = read_log_bytes(&bytes).map(|l| l.len()).unwrap_or(0);
        }
    }
    child.kill().unwrap(); // SIGKILL on Unix
    child.wait().unwrap();
    let log = read_log(&path).unwrap();
    println!(
        "killed writer: {} bytes, {} samples ({:.3} s) recovered; reader says: {:?}",
        std::fs::metadata(&path).unwrap().len(),
        log.len(),
        log.t.last().unwrap(),
        log.truncated
    );
    assert!(
        log.truncated.is_some(),
        "a killed writer's log must be flagged as truncated"
    );
    assert!(log.len() >= seen);
    // Whole chunks only: the t = 0 sample plus 500 cycles (1 s) per chunk.
    assert_eq!(
        log.len() % 500,
        1,
        "{} samples is not a whole number of chunks",
        log.len()
    );
    for (i, t) in log.t.iter().enumerate() {
        assert!((t - 0.002 * i as f64).abs() < 1e-9);
    }
    let nj = log.joint_names.len();
    assert_eq!(log.q.len(), log.len() * nj);
    assert_eq!(log.gait["zmp_x"].len(), log.len());

    // The Python `mcap` package reads the same messages (skipped without python3 + mcap).
    let script = r#"
import sys
from mcap.reader import NonSeekingReader
n = 0
try:
    with open(sys.argv[1], "rb") as f:
        for schema, channel, message in NonSeekingReader(f).iter_messages(log_time_order=False):
            if channel.topic == "/joint_states":
                n += 1
except Exception as e:
    print("stopped:", type(e).__name__, file=sys.stderr)
print(n)
"#;
    match Command::new("python3")
        .args(["-c", script, path.to_str().unwrap()])
        .output()
    {
        Ok(out) if out.status.success() => {
            let n: usize = String::from_utf8_lossy(&out.stdout).trim().parse().unwrap();
            println!(
                "python mcap read {n} /joint_states messages ({})",
                String::from_utf8_lossy(&out.stderr).trim()
            );
            assert_eq!(n, log.len(), "python mcap and our reader disagree");
        }
        Ok(out) => println!(
            "SKIPPED python mcap check: {}",
            String::from_utf8_lossy(&out.stderr).trim()
        ),
        Err(e) => println!("SKIPPED python mcap check: no python3 ({e})"),
    }
}

/// A log setup the file could not carry faithfully is refused, naming the
/// entry: gait fields the simulator writes itself (their values would be
/// overwritten), `t`, a name given twice or with characters a JSON key or a
/// Foxglove path would mangle, and a metadata record under the simulator's
/// own name (the reader would return it in place of the parameters).
#[test]
fn a_log_setup_that_would_lose_data_is_refused() {
    let path = tmp("setup.mcap");
    let sim = builtin(SimConfig::default());
    let gait = |fields: &[&str]| LogSetup {
        gait_fields: fields.iter().map(|s| s.to_string()).collect(),
        ..LogSetup::default()
    };
    for (setup, name) in [
        (gait(&["zmp_x"]), "zmp_x"),
        (gait(&["t"]), "t"),
        (gait(&["speed", "speed"]), "speed"),
        (gait(&["a b"]), "a b"),
        (gait(&[""]), ""),
    ] {
        match SimLog::create(&path, &sim, setup) {
            Err(e @ LogError::InvalidSetup { .. }) => {
                assert!(e.to_string().contains(&format!("'{name}'")), "{e}")
            }
            Err(e) => panic!("{name}: {e}"),
            Ok(_) => panic!("{name}: accepted"),
        }
    }
    let mut reserved = LogSetup::default();
    reserved
        .metadata
        .insert(sqd_sim::log::SIM_METADATA.to_string(), Default::default());
    let err = SimLog::create(&path, &sim, reserved).err().unwrap();
    assert!(matches!(err, LogError::InvalidSetup { .. }), "{err}");
    assert!(err.to_string().contains("sqd.sim"), "{err}");
    // A field of its own name is fine.
    assert!(SimLog::create(&path, &sim, gait(&["speed", "k"])).is_ok());
}

/// A reset would set the time back to 0 under an attached log, and a second
/// log would leave the first unfinished: both are errors, and the log still
/// reads back complete once finished.
#[test]
fn a_log_is_finished_before_a_reset_or_another_log() {
    let path = tmp("reset.mcap");
    let mut sim = builtin(SimConfig::default());
    let log = SimLog::create(&path, &sim, LogSetup::default()).unwrap();
    sim.attach_log(log).unwrap();
    for _ in 0..10 {
        sim.step().unwrap();
    }
    let n = sim.joint_names().len();
    let err = sim.reset(&vec![0.0; n]).unwrap_err();
    assert!(err.to_string().contains("finish the log"), "{err}");
    let other = SimLog::create(&tmp("reset2.mcap"), &sim, LogSetup::default()).unwrap();
    assert!(sim.attach_log(other).is_err());
    sim.step().unwrap();
    sim.finish_log().unwrap();
    let read = read_log(&path).unwrap();
    assert_eq!((read.len(), read.truncated), (12, None));
    // Without a log the reset works, and time starts again.
    assert_eq!(sim.reset(&vec![0.0; n]).unwrap().t, 0.0);
}
