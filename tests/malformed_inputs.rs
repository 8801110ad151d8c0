//! The malformed-input corpus (`tests/data/malformed/`, described in its
//! README.md): every file is loaded by every Rust loader it is meant for, and
//! the error must be the variant `manifest.json` names AND its message must
//! name the damaged element (every string of the entry's `names`).
//!
//! URDFs go through both loaders of the project: the validated robot model
//! (`sqd_sim::robot_model::RobotModel::from_file` → `UrdfError`) and the
//! simulator (`RobotDescription::from_urdf_file` + `Simulator::new` →
//! `LoadError`). Logs go through `sqd_sim::log::read_log` → `LogError`; pattern
//! files through `SpatialPattern::load_for(path, built-in robot)` → `PatternFileError`.
//! A file the manifest does not list, or an entry without its file, fails the
//! test, so the corpus and its manifest cannot drift apart.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use serde_json::Value;
use sqd_sim::log::read_log;
use sqd_sim::robot_model::{LoadOptions, RobotModel};
use sqd_sim::sim::{RobotDescription, SimConfig, SimError, Simulator};
use sqd_sim::spatial_pattern::SpatialPattern;
use sqd_sim::urdf::{UrdfError, MAX_URDF_BYTES};

fn corpus() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/malformed")
}

fn manifest() -> Value {
    let path = corpus().join("manifest.json");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path:?}: {e}"));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{path:?}: {e}"))
}

/// The name of an enum variant from its `Debug` text (`Cycle { .. }` → `Cycle`).
fn variant(debug: &str) -> &str {
    let end = debug
        .find(|c: char| !c.is_ascii_alphanumeric())
        .unwrap_or(debug.len());
    &debug[..end]
}

/// The variant of a simulator error: the `LoadError` inside `SimError::Load`.
fn sim_variant(e: &SimError) -> String {
    match e {
        SimError::Load(inner) => variant(&format!("{inner:?}")).to_owned(),
        other => format!("SimError::{}", variant(&format!("{other:?}"))),
    }
}

fn names(expect: &Value) -> Vec<&str> {
    expect["names"]
        .as_array()
        .map(|a| a.iter().filter_map(Value::as_str).collect())
        .unwrap_or_default()
}

/// Checks one error against its expectation `{"error": VARIANT, "names": [..]}`;
/// returns a failure line or None.
fn check(file: &str, loader: &str, expect: &Value, got: &str, message: &str) -> Option<String> {
    eprintln!("{file} [{loader}]: {got}: {message}");
    let expected = expect["error"]
        .as_str()
        .unwrap_or("<no `error` in manifest>");
    if got != expected {
        return Some(format!(
            "{file} [{loader}]: expected {expected}, got {got}: {message}"
        ));
    }
    let missing: Vec<&str> = names(expect)
        .into_iter()
        .filter(|n| !message.contains(n))
        .collect();
    if !missing.is_empty() {
        return Some(format!(
            "{file} [{loader}]: message does not name {missing:?}: {message}"
        ));
    }
    None
}

/// Files of a corpus folder, by name.
fn files(dir: &Path) -> BTreeSet<String> {
    std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{dir:?}: {e}"))
        .map(|e| {
            e.expect("readable directory entry")
                .file_name()
                .to_string_lossy()
                .into_owned()
        })
        .collect()
}

fn entries<'m>(manifest: &'m Value, kind: &str) -> &'m serde_json::Map<String, Value> {
    manifest[kind]
        .as_object()
        .unwrap_or_else(|| panic!("manifest.json has no object `{kind}`"))
}

/// The corpus and the manifest list the same files.
fn assert_listed(kind: &str) {
    let m = manifest();
    let listed: BTreeSet<String> = entries(&m, kind).keys().cloned().collect();
    let present = files(&corpus().join(kind));
    assert_eq!(
        listed, present,
        "manifest `{kind}` entries vs files in {kind}/"
    );
}

#[test]
fn every_malformed_urdf_is_rejected_by_both_loaders_naming_the_element() {
    assert_listed("urdf");
    let m = manifest();
    let mut failures = Vec::new();
    for (file, entry) in entries(&m, "urdf") {
        let path = corpus().join("urdf").join(file);
        // The robot model (the project's validator).
        let expect = &entry["robot_model"];
        match RobotModel::from_file(&path, &LoadOptions::default()) {
            Ok(_) => failures.push(format!("{file} [robot_model]: accepted, expected {expect}")),
            Err(e) => failures.extend(check(
                file,
                "robot_model",
                expect,
                variant(&format!("{e:?}")),
                &e.to_string(),
            )),
        }
        // The simulator: its description parser, then the multibody builder
        // (which resolves meshes). `null`: the simulator accepts this file (a
        // gap, explained in the entry's `simulator_gap`); it must not panic.
        let sim = RobotDescription::from_urdf_file(&path, &[])
            .map_err(SimError::from)
            .and_then(|d| Simulator::new(d, SimConfig::default()));
        let expect = &entry["simulator"];
        match (expect.is_null(), sim) {
            (false, Ok(_)) => {
                failures.push(format!("{file} [simulator]: accepted, expected {expect}"))
            }
            (false, Err(e)) => failures.extend(check(
                file,
                "simulator",
                expect,
                &sim_variant(&e),
                &e.to_string(),
            )),
            (true, Ok(_)) => {}
            (true, Err(e)) => failures.push(format!(
                "{file} [simulator]: manifest says accepted (gap), but it now fails with {}: {e} \
                 — update the manifest",
                sim_variant(&e)
            )),
        }
    }
    assert!(failures.is_empty(), "\n{}", failures.join("\n"));
}

/// A huge URDF (generated here, not stored): rejected by size before parsing.
#[test]
fn a_huge_urdf_is_rejected_by_size() {
    let dir = std::env::temp_dir().join(format!("sqd-malformed-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("huge.urdf");
    let base = sqd_sim::robot_model::BUILTIN_URDF;
    let pad = "<!-- padding -->\n".repeat((MAX_URDF_BYTES as usize).div_ceil(17) + 1);
    std::fs::write(&path, format!("{base}{pad}")).unwrap();
    let result = RobotModel::from_file(&path, &LoadOptions::default());
    std::fs::remove_dir_all(&dir).ok();
    match result {
        Err(UrdfError::TooLarge { size, max }) => {
            assert!(size > max && max == MAX_URDF_BYTES, "{size} {max}")
        }
        other => panic!("expected TooLarge, got {other:?}"),
    }
}

#[test]
fn every_malformed_log_is_rejected_naming_the_problem() {
    assert_listed("log");
    let m = manifest();
    let mut failures = Vec::new();
    for (file, entry) in entries(&m, "log") {
        let path = corpus().join("log").join(file);
        let expect = &entry["rust"];
        match read_log(&path) {
            Ok(d) => failures.push(format!(
                "{file}: accepted ({} samples), expected {expect}",
                d.len()
            )),
            Err(e) => failures.extend(check(
                file,
                "read_log",
                expect,
                variant(&format!("{e:?}")),
                &e.to_string(),
            )),
        }
    }
    assert!(failures.is_empty(), "\n{}", failures.join("\n"));
}

#[test]
fn every_malformed_pattern_file_is_rejected_naming_the_problem() {
    assert_listed("pattern");
    let m = manifest();
    let robot = RobotModel::builtin().expect("built-in robot");
    let mut failures = Vec::new();
    for (file, entry) in entries(&m, "pattern") {
        let path = corpus().join("pattern").join(file);
        let expect = &entry["rust"];
        match (expect.is_null(), SpatialPattern::load_for(&path, &robot)) {
            (true, Ok(p)) => assert_eq!(p.joint_names, robot.joint_names(), "{file}"),
            (true, Err(e)) => failures.push(format!("{file}: the control file fails: {e}")),
            (false, Ok(_)) => failures.push(format!("{file}: accepted, expected {expect}")),
            (false, Err(e)) => failures.extend(check(
                file,
                "load_for",
                expect,
                variant(&format!("{e:?}")),
                &e.to_string(),
            )),
        }
    }
    assert!(failures.is_empty(), "\n{}", failures.join("\n"));
}

/// Step plans the robot cannot walk, or that no grid can hold, are typed
/// errors naming the parameter, returned at once (each case well under a
/// second; unbounded, the longest would have planned 5·10^7 nodes for minutes).
#[test]
fn impossible_step_plans_are_rejected_naming_the_parameter() {
    use sqd_sim::spatial_pattern::{plan_walk, PlanError, WalkOptions, MAX_PLAN_NODES};
    let model = RobotModel::builtin().expect("built-in robot");
    let plan = |f: &dyn Fn(&mut WalkOptions)| {
        let mut o = WalkOptions::default();
        f(&mut o);
        let start = std::time::Instant::now();
        let r = plan_walk(&model, &o);
        assert!(
            start.elapsed().as_secs_f64() < 5.0,
            "took {:?}",
            start.elapsed()
        );
        r
    };
    // Too many nodes: n_steps * step_length / dx beyond MAX_PLAN_NODES.
    match plan(&|o| o.plan.n_steps = 100_000) {
        Err(PlanError::Core(sqd_core::Error::OutOfRange { name, value, .. })) => {
            assert!(name.contains("n_steps"), "{name}");
            assert!(value > MAX_PLAN_NODES as f64);
        }
        other => panic!("expected OutOfRange, got {:?}", other.map(|p| p.nodes())),
    }
    // A step shorter than the grid.
    match plan(&|o| {
        o.plan.n_steps = 1_000_000_000;
        o.plan.step_length = 1e-9;
        o.plan.double_support = 0.0;
    }) {
        Err(PlanError::Core(sqd_core::Error::OutOfRange { name, .. })) => {
            assert_eq!(name, "step_length")
        }
        other => panic!("expected OutOfRange, got {:?}", other.map(|p| p.nodes())),
    }
    // Steps beyond the legs' reach (the leg is ~0.8 m long: a 5 m step is
    // impossible; 1.2 m is too, at this CoM height) name the step length.
    for step_length in [5.0, 1.2] {
        match plan(&|o| o.plan.step_length = step_length) {
            Err(e @ PlanError::Unreachable { .. }) => {
                assert!(e.to_string().contains("steps"), "{e}")
            }
            other => panic!(
                "step_length {step_length}: expected Unreachable, got {:?}",
                other.map(|p| p.nodes())
            ),
        }
    }
}
