//! Malformed URDFs and missing meshes give typed errors, never a silent fallback.

use std::path::PathBuf;

use sqd_sim::sim::{LoadError, RobotDescription, SimConfig, SimError, Simulator};
use sqd_sim::urdf::UrdfError;

const LINK: &str = r#"<link name="NAME"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>GEOM</link>"#;

fn link(name: &str, geom: &str) -> String {
    LINK.replace("NAME", name).replace("GEOM", geom)
}

fn joint(name: &str, parent: &str, child: &str, extra: &str) -> String {
    format!(
        r#"<joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="10" velocity="1"/>{extra}</joint>"#
    )
}

fn robot(body: &str) -> String {
    format!(r#"<?xml version="1.0"?><robot name="t">{body}</robot>"#)
}

fn load(text: &str) -> Result<Simulator, SimError> {
    let desc = RobotDescription::from_urdf_str(text, &[PathBuf::from("/nonexistent-root")])?;
    Simulator::new(desc, SimConfig::default())
}

fn load_err(text: &str) -> LoadError {
    match load(text) {
        Err(SimError::Load(e)) => e,
        Err(e) => panic!("expected a load error, got {e}"),
        Ok(_) => panic!("expected a load error, the robot loaded"),
    }
}

const BOX: &str = r#"<collision><geometry><box size="0.1 0.1 0.1"/></geometry></collision>"#;

// Parsing, URI resolution and tree / inertia validation are the robot model's loader
// (crate::urdf, crate::robot_model; its own tests hold the full corpus): these check
// that the simulator goes through it and surfaces its typed errors.
#[test]
fn malformed_xml_is_a_parse_error() {
    assert!(matches!(
        load_err("<robot name=\"x\"><link name="),
        LoadError::Urdf(UrdfError::Parse { .. })
    ));
    assert!(matches!(
        load_err("not xml at all"),
        LoadError::Urdf(UrdfError::Parse { .. })
    ));
}

#[test]
fn structure_errors_are_typed() {
    // Unknown child link.
    let t = robot(&(link("a", BOX) + &joint("j", "a", "nope", "")));
    assert!(
        matches!(load_err(&t), LoadError::Urdf(UrdfError::MissingLink { .. })),
        "{}",
        load_err(&t)
    );
    // Two roots.
    let t =
        robot(&(link("a", BOX) + &link("b", BOX) + &link("c", BOX) + &joint("j", "a", "b", "")));
    assert!(
        matches!(
            load_err(&t),
            LoadError::Urdf(UrdfError::MultipleRoots { .. })
        ),
        "{}",
        load_err(&t)
    );
    // A cycle (and so no root).
    let t = robot(
        &(link("a", BOX)
            + &link("b", BOX)
            + &joint("j1", "a", "b", "")
            + &joint("j2", "b", "a", "")),
    );
    assert!(
        matches!(load_err(&t), LoadError::Urdf(_)),
        "{}",
        load_err(&t)
    );
    // No movable joint (the simulator's own check).
    let t = robot(
        &(link("a", BOX)
            + &link("b", BOX)
            + r#"<joint name="f" type="fixed"><parent link="a"/><child link="b"/></joint>"#),
    );
    assert!(
        matches!(load_err(&t), LoadError::NoJoints),
        "{}",
        load_err(&t)
    );
    // Mimic of an unknown joint.
    let t = robot(
        &(link("a", BOX) + &link("b", BOX) + &joint("j", "a", "b", r#"<mimic joint="ghost"/>"#)),
    );
    assert!(matches!(load_err(&t), LoadError::BadMimic { .. }));
}

#[test]
fn invalid_inertia_is_typed() {
    let bad = r#"<link name="b"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0.5" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>"#;
    let t = robot(&(link("a", BOX) + bad + &joint("j", "a", "b", "")));
    assert!(
        matches!(load_err(&t), LoadError::Urdf(_)),
        "{}",
        load_err(&t)
    );
    let neg = r#"<link name="b"><inertial><mass value="-1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>"#;
    let t = robot(&(link("a", BOX) + neg + &joint("j", "a", "b", "")));
    assert!(
        matches!(load_err(&t), LoadError::Urdf(_)),
        "{}",
        load_err(&t)
    );
}

#[test]
fn missing_meshes_and_packages_are_typed_errors() {
    let mesh = |uri: &str| {
        format!(r#"<collision><geometry><mesh filename="{uri}"/></geometry></collision>"#)
    };
    let t = robot(
        &(link("a", BOX) + &link("b", &mesh("package://nopkg/m.stl")) + &joint("j", "a", "b", "")),
    );
    match load_err(&t) {
        LoadError::Urdf(UrdfError::PackageNotFound { uri, .. }) => {
            assert_eq!(uri, "package://nopkg/m.stl")
        }
        e => panic!("{e}"),
    }
    let t = robot(
        &(link("a", BOX) + &link("b", &mesh("no_such_mesh_file.stl")) + &joint("j", "a", "b", "")),
    );
    assert!(
        matches!(
            load_err(&t),
            LoadError::Urdf(UrdfError::FileNotFound { .. })
        ),
        "{}",
        load_err(&t)
    );
    // A mesh that exists but is not a mesh: typed as unloadable, not dropped.
    let junk = std::env::temp_dir().join(format!("sqd-junk-{}.stl", std::process::id()));
    std::fs::write(&junk, b"this is not an STL file").unwrap();
    let t = robot(
        &(link("a", BOX) + &link("b", &mesh(junk.to_str().unwrap())) + &joint("j", "a", "b", "")),
    );
    assert!(
        matches!(load_err(&t), LoadError::MeshLoad { .. }),
        "{}",
        load_err(&t)
    );
    let txt = junk.with_extension("ply");
    std::fs::write(&txt, b"ply").unwrap();
    let t = robot(
        &(link("a", BOX) + &link("b", &mesh(txt.to_str().unwrap())) + &joint("j", "a", "b", "")),
    );
    assert!(matches!(load_err(&t), LoadError::UnsupportedMesh { .. }));
    std::fs::remove_file(junk).ok();
    std::fs::remove_file(txt).ok();
}

#[test]
fn bad_configuration_and_arguments_are_typed() {
    let desc = RobotDescription::builtin().unwrap();
    let cfg = SimConfig {
        dt: 0.0025,
        ..SimConfig::default()
    };
    assert!(matches!(
        Simulator::new(desc.clone(), cfg),
        Err(SimError::InvalidInput { name: "dt", .. })
    ));
    let mut sim = Simulator::new(
        desc.clone().with_foot_links("L_SOLE", "R_SOLE"),
        SimConfig::default(),
    )
    .unwrap();
    assert!(matches!(
        sim.set_targets(&[0.0; 3]),
        Err(SimError::LengthMismatch {
            expected: 12,
            got: 3,
            ..
        })
    ));
    let mut q = vec![0.0; 12];
    q[3] = f64::NAN;
    assert!(matches!(
        sim.step_with(&q),
        Err(SimError::InvalidInput { .. })
    ));
    assert!(matches!(
        Simulator::new(desc.with_foot_links("HEAD", "nope"), SimConfig::default()),
        Err(SimError::Load(LoadError::BadFootLink(_)))
    ));
}

#[test]
fn time_steps_and_disturbances_out_of_range_are_typed() {
    use sqd_sim::sim::Disturbance;
    let desc = RobotDescription::builtin().unwrap();
    let err = |cfg: SimConfig| match Simulator::new(desc.clone(), cfg) {
        Err(SimError::InvalidInput { name, .. }) => name,
        Err(e) => panic!("expected InvalidInput, got {e}"),
        Ok(_) => panic!("accepted"),
    };
    // A 2 ms cycle of 2000 physics steps, a 10 s cycle: minutes per step.
    let fine = SimConfig {
        physics_dt: 1e-6,
        ..SimConfig::default()
    };
    assert_eq!(err(fine), "physics_dt");
    let slow = SimConfig {
        dt: 10.0,
        physics_dt: 0.01,
        ..SimConfig::default()
    };
    assert_eq!(err(slow), "dt");
    // The largest accepted: 1000 steps per cycle.
    let most = SimConfig {
        physics_dt: 2e-6,
        ..SimConfig::default()
    };
    assert!(Simulator::new(desc.clone(), most).is_ok());

    let with = |d: Disturbance| SimConfig {
        disturbances: vec![d],
        ..SimConfig::default()
    };
    for d in [
        Disturbance::Impulse {
            time: f64::NAN,
            impulse: [10.0, 0.0, 0.0],
        },
        Disturbance::Impulse {
            time: -1.0,
            impulse: [10.0, 0.0, 0.0],
        },
        Disturbance::Impulse {
            time: 0.1,
            impulse: [f64::NAN, 0.0, 0.0],
        },
        Disturbance::Force {
            start: 0.1,
            duration: -1.0,
            force: [10.0, 0.0, 0.0],
        },
        Disturbance::Force {
            start: 0.1,
            duration: f64::INFINITY,
            force: [10.0, 0.0, 0.0],
        },
        Disturbance::Force {
            start: 0.1,
            duration: 0.1,
            force: [0.0, f64::INFINITY, 0.0],
        },
    ] {
        assert_eq!(err(with(d)), "disturbances", "{d:?}");
    }
    let ok = Disturbance::Force {
        start: 0.0,
        duration: 0.1,
        force: [10.0, 0.0, 0.0],
    };
    assert!(Simulator::new(desc, with(ok)).is_ok());
}
