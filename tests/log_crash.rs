//! Logs survive a crash, and are deterministic.
//!
//! A child process (this test binary re-run with `SQD_LOG_CRASH_CHILD` set, see
//! [`child_writer`]) simulates the built-in robot standing with a log attached,
//! closing a chunk every 50 ms of simulation time. The parent:
//!
//! 1. runs the child twice to completion with the same seed: the two files are
//!    byte-identical (the log digest is a function of the seed), and a third run
//!    with another seed differs;
//! 2. kills the child with SIGKILL at seeded random moments of its progress
//!    (when its file reaches a seeded fraction of the complete file's size;
//!    several trials):
//!    the complete records of every killed file are those of the complete run,
//!    byte for byte, and both our reader
//!    (`sqd_sim::log::read_log_bytes`) and the Python `mcap` package (if
//!    installed) return exactly the samples of the complete chunks in the file —
//!    nothing before the last complete chunk is lost — bit-equal to the complete
//!    run's first samples.
//!
//! "Complete chunk" is decided independently of both readers, by walking the
//! MCAP record framing (opcode, u64 length) of the file.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use sqd_sim::log::{read_log_bytes, LogData, LogSetup, SimLog};
use sqd_sim::sim::{RobotDescription, SensorNoise, SimConfig, Simulator};

/// Environment variable that turns [`child_writer`] into the log-writing child:
/// `PATH,SEED,CYCLES`.
const CHILD_ENV: &str = "SQD_LOG_CRASH_CHILD";
/// Chunk period of the child's log (s of simulation time): short, so a kill
/// after a fraction of a second already leaves several complete chunks.
const CHUNK_SECONDS: f64 = 0.05;
/// Cycles of one complete child run (2 ms each: 1.2 s of simulation).
const CYCLES: usize = 600;
/// Number of SIGKILL trials.
const TRIALS: u64 = 12;

/// Not a test of its own: the body of the child process. Without
/// `SQD_LOG_CRASH_CHILD` it returns at once.
#[test]
fn child_writer() {
    let Ok(spec) = std::env::var(CHILD_ENV) else {
        return;
    };
    let mut parts = spec.split(',');
    let path = PathBuf::from(parts.next().expect("path"));
    let seed: u64 = parts.next().expect("seed").parse().expect("seed is a u64");
    let cycles: usize = parts
        .next()
        .expect("cycles")
        .parse()
        .expect("cycles is a usize");
    let config = SimConfig {
        seed,
        noise: SensorNoise {
            q_std: 1e-3,
            force_std: 1.0,
            ..SensorNoise::default()
        },
        ..SimConfig::default()
    };
    let mut sim = Simulator::new(RobotDescription::builtin().expect("built-in URDF"), config)
        .expect("built-in robot");
    let setup = LogSetup {
        chunk_seconds: CHUNK_SECONDS,
        ..LogSetup::default()
    };
    let log = SimLog::create(&path, &sim, setup).expect("log file");
    sim.attach_log(log).expect("attach");
    let q0 = sim.targets().to_vec();
    for _ in 0..cycles {
        sim.step_with(&q0).expect("standing step");
    }
    sim.finish_log().expect("finish");
}

fn run_child(path: &Path, seed: u64) -> std::process::Child {
    Command::new(std::env::current_exe().expect("test binary"))
        .args(["--exact", "child_writer", "--nocapture", "--test-threads=1"])
        .env(CHILD_ENV, format!("{},{seed},{CYCLES}", path.display()))
        .stdout(Stdio::null())
        .stderr(Stdio::inherit())
        .spawn()
        .expect("spawn child")
}

fn complete_run(path: &Path, seed: u64) -> (Vec<u8>, Duration) {
    let start = Instant::now();
    let status = run_child(path, seed).wait().expect("wait");
    assert!(status.success(), "child run failed: {status}");
    (std::fs::read(path).expect("log written"), start.elapsed())
}

/// The complete records of `bytes`, by the MCAP framing: 8 magic bytes, then
/// records `opcode: u8, length: u64 LE, body`; a chunk (opcode 0x06) body
/// starts with `message_start_time, message_end_time`. Returns the end time (ns)
/// of the last complete chunk, and the byte offset where the complete records
/// end (a chunk being written when the writer died has a placeholder length).
fn complete_records(bytes: &[u8]) -> (Option<u64>, usize) {
    const MAGIC: &[u8] = b"\x89MCAP0\r\n";
    if !bytes.starts_with(MAGIC) {
        return (None, 0);
    }
    let mut pos = MAGIC.len();
    let mut end = None;
    while pos + 9 <= bytes.len() {
        let opcode = bytes[pos];
        let len = u64::from_le_bytes(bytes[pos + 1..pos + 9].try_into().unwrap());
        let body = pos + 9;
        let Some(next) = usize::try_from(len).ok().and_then(|l| body.checked_add(l)) else {
            break;
        };
        if next > bytes.len() {
            break;
        }
        if opcode == 0x06 && len >= 16 {
            end = Some(u64::from_le_bytes(
                bytes[body + 8..body + 16].try_into().unwrap(),
            ));
        }
        pos = next;
    }
    (end, pos)
}

/// `/joint_states` messages the Python `mcap` package reads from `path`
/// (streaming, stopping at the damage), or None if Python/mcap is unavailable.
fn python_joint_states(path: &Path) -> Option<usize> {
    let script = r#"
import sys
try:
    from mcap.reader import NonSeekingReader
except ImportError:
    print("unavailable"); sys.exit(0)
n = 0
with open(sys.argv[1], "rb") as f:
    try:
        for _s, ch, _m in NonSeekingReader(f, validate_crcs=True).iter_messages(log_time_order=False):
            if ch.topic == "/joint_states":
                n += 1
    except Exception:
        pass
print(n)
"#;
    let out = Command::new("python3")
        .args(["-c", script])
        .arg(path)
        .output()
        .ok()?;
    let text = String::from_utf8_lossy(&out.stdout).trim().to_owned();
    if !out.status.success() || text == "unavailable" {
        eprintln!("skipping the Python mcap check: python3 with `mcap` is not available");
        return None;
    }
    Some(text.parse().expect("a count"))
}

/// `got` holds exactly the first `n` samples of `full`, bit for bit.
fn assert_prefix(got: &LogData, full: &LogData, n: usize, what: &str) {
    assert_eq!(got.len(), n, "{what}: samples");
    let nj = full.joint_names.len();
    if n == 0 {
        return;
    }
    assert_eq!(got.joint_names, full.joint_names, "{what}");
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&got.t), bits(&full.t[..n]), "{what}: t");
    assert_eq!(bits(&got.q), bits(&full.q[..n * nj]), "{what}: q");
    assert_eq!(bits(&got.tau), bits(&full.tau[..n * nj]), "{what}: tau");
    assert_eq!(got.base_position, full.base_position[..n], "{what}: base");
}

/// splitmix64: the seeded kill times (no extra dependency).
fn splitmix(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

#[test]
fn killed_logs_keep_every_complete_chunk_and_runs_are_deterministic() {
    // A fresh folder: a file left by an earlier run must not pass for this one's.
    let dir = std::env::temp_dir().join(format!("sqd-log-crash-{}", std::process::id()));
    std::fs::remove_dir_all(&dir).ok();
    std::fs::create_dir_all(&dir).unwrap();

    // 1. Determinism: same seed, same bytes; another seed, other bytes.
    let (full_bytes, duration) = complete_run(&dir.join("a.mcap"), 7);
    let (again, _) = complete_run(&dir.join("b.mcap"), 7);
    assert!(
        full_bytes == again,
        "two runs with seed 7 wrote different logs ({} vs {} bytes, first difference at byte {:?})",
        full_bytes.len(),
        again.len(),
        full_bytes.iter().zip(&again).position(|(a, b)| a != b)
    );
    let (other, _) = complete_run(&dir.join("c.mcap"), 8);
    assert!(other != full_bytes, "the seed does not reach the log");
    let full = read_log_bytes(&full_bytes).unwrap();
    assert!(full.truncated.is_none(), "{:?}", full.truncated);
    assert!(full.len() > CYCLES / 2, "{} samples", full.len());

    // 2. SIGKILL at seeded random moments of the child's progress: once its
    //    file has grown to a seeded fraction of the complete file. (Timing the
    //    kill by the wall clock of the first, cold run made most kills land
    //    after a warm child had already finished.)
    let mut rng = 0x5eed_u64;
    let mut outcomes = Vec::new();
    for trial in 0..TRIALS {
        let path = dir.join(format!("killed-{trial}.mcap"));
        let fraction = 0.05 + 0.9 * (splitmix(&mut rng) >> 11) as f64 / (1u64 << 53) as f64;
        let kill_at = (fraction * full_bytes.len() as f64) as u64;
        let mut child = run_child(&path, 7);
        let deadline = Instant::now() + 20 * duration + Duration::from_secs(10);
        while std::fs::metadata(&path).map_or(0, |m| m.len()) < kill_at
            && child.try_wait().expect("child status").is_none()
            && Instant::now() < deadline
        {
            std::thread::sleep(Duration::from_micros(200));
        }
        child.kill().ok(); // std sends SIGKILL on Unix; Err if it already exited
        let status = child.wait().expect("wait");
        let bytes = std::fs::read(&path).unwrap_or_default();
        // The complete records are those of the complete run, bit for bit (the
        // record being written at the kill has a placeholder header).
        let (chunk_end, complete) = complete_records(&bytes);
        if !(full_bytes.len() >= complete && full_bytes[..complete] == bytes[..complete]) {
            let first = full_bytes.iter().zip(&bytes).position(|(a, b)| a != b);
            panic!(
                "trial {trial}: the complete records of the killed log differ from the complete \
                 run's: {} complete of {} bytes, complete run {} bytes, first difference at byte \
                 {first:?}; files kept in {}",
                complete,
                bytes.len(),
                full_bytes.len(),
                dir.display()
            );
        }
        // Samples in the complete chunks of this file.
        let n = chunk_end.map_or(0, |end| {
            full.t
                .iter()
                .filter(|&&t| (t * 1e9).round() as u64 <= end)
                .count()
        });
        let what = format!(
            "trial {trial} (killed at {fraction:.2} of the file, {} bytes, {status})",
            bytes.len()
        );
        let data = read_log_bytes(&bytes).unwrap_or_else(|e| panic!("{what}: {e}"));
        // `n` counts the samples stamped at or before the last complete chunk's
        // end time; a sample stamped exactly at that time may sit in the next
        // chunk (the header chunk closes at t = 0 before the first cycle), so
        // the reader must return n or n - 1 samples, and exactly as many as the
        // Python `mcap` package finds in the complete chunks.
        let got = data.len();
        assert!(
            got == n || got + 1 == n,
            "{what}: {got} samples, {n} expected"
        );
        assert_prefix(&data, &full, got, &what);
        if let Some(py) = python_joint_states(&path) {
            assert_eq!(py, got, "{what}: Python mcap /joint_states messages");
        }
        outcomes.push((fraction, bytes.len(), complete, n));
    }
    // The kills must land mid-run, or this tests only finished files.
    let mid_run = outcomes.iter().filter(|o| o.1 < full_bytes.len()).count();
    assert!(
        mid_run * 2 >= TRIALS as usize,
        "only {mid_run} of {TRIALS} kills landed before the child finished: {outcomes:?}"
    );
    eprintln!("complete run {duration:?}, {} samples; kills (fraction, bytes, complete bytes, samples kept): {outcomes:?}", full.len());
    std::fs::remove_dir_all(&dir).ok();
}
