//! The robot model against the URDF's own numbers, and the malformed-URDF corpus.

mod common;

use std::path::PathBuf;

use sqd_core::nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use sqd_sim::robot_model::{LoadOptions, RobotModel};
use sqd_sim::urdf::{UrdfError, MAX_URDF_BYTES};
use sqd_sim::urdf_rs;

/// Mass and zero-pose CoM summed straight from the parsed URDF (an independent
/// walk of the joint tree from the root).
fn urdf_sums(robot: &urdf_rs::Robot) -> (f64, Vector3<f64>) {
    fn pose(p: &urdf_rs::Pose) -> Isometry3<f64> {
        Isometry3::from_parts(
            Translation3::new(p.xyz[0], p.xyz[1], p.xyz[2]),
            UnitQuaternion::from_euler_angles(p.rpy[0], p.rpy[1], p.rpy[2]),
        )
    }
    let mut mass = 0.0;
    let mut moment = Vector3::zeros();
    for link in &robot.links {
        // The link's zero pose: compose joint origins up to the root.
        let mut t = Isometry3::identity();
        let mut name = link.name.clone();
        while let Some(j) = robot.joints.iter().find(|j| j.child.link == name) {
            t = pose(&j.origin) * t;
            name = j.parent.link.clone();
        }
        let m = link.inertial.mass.value;
        mass += m;
        moment += (t * Point3::from(Vector3::from(link.inertial.origin.xyz.0))).coords * m;
    }
    (mass, moment / mass)
}

#[test]
fn builtin_mass_and_com_match_the_urdf_sums() {
    let model = RobotModel::builtin().unwrap();
    let (mass, com) = urdf_sums(&model.source().robot);
    // Same sums in a different order: equal to rounding.
    assert!((model.total_mass() - mass).abs() < 1e-12);
    assert!((model.com_zero_pose() - com).norm() < 1e-12);
    // The documented figures (robots/README.md).
    assert!((mass - 62.4).abs() < 1e-9, "mass {mass}");
    assert!(
        (com.z + 0.858 - 0.914).abs() < 1e-3,
        "CoM above the soles {}",
        com.z + 0.858
    );
    assert_eq!(
        model.foot_links(),
        &["L_SOLE".to_owned(), "R_SOLE".to_owned()]
    );
    assert_eq!(model.joint_names().len(), 12);
    assert_eq!(model.root_link(), "WAIST");
    let sole = model.sole().unwrap();
    assert!((sole.toe - 0.125).abs() < 1e-12 && (sole.heel - 0.125).abs() < 1e-12);
}

#[test]
fn builtin_is_physical_and_stands_at_the_documented_dimensions() {
    let model = RobotModel::builtin().unwrap();
    for leg in 0..2 {
        let sole = model.legs()[leg].forward(&[0.0; 6]);
        let y = if leg == 0 { 0.095 } else { -0.095 };
        assert!((sole.translation.vector - Vector3::new(0.0, y, -0.858)).norm() < 1e-12);
        assert!(sole.rotation.angle() < 1e-12);
        assert_eq!(model.legs()[leg].knee_stretched(), 0.0);
    }
    for j in model.movable_joints() {
        assert!(j.limits.0 < j.limits.1, "{}", j.name);
        assert!(
            j.effort > 0.0 && j.velocity > 0.0 && j.damping > 0.0,
            "{}",
            j.name
        );
        if j.name.ends_with("KNEE") {
            assert_eq!(j.limits.0, 0.0);
        }
    }
    // Every collision shape is a primitive.
    for link in &model.source().robot.links {
        for c in &link.collision {
            assert!(
                !matches!(c.geometry, urdf_rs::Geometry::Mesh { .. }),
                "{}",
                link.name
            );
        }
    }
}

#[test]
fn jvrc1_mass_com_and_legs() {
    let Some(path) = common::jvrc1() else { return };
    let model = RobotModel::from_file(&path, &LoadOptions::default()).unwrap();
    let (mass, com) = urdf_sums(&model.source().robot);
    assert!((model.total_mass() - mass).abs() < 1e-9);
    assert!((model.com_zero_pose() - com).norm() < 1e-12);
    // Mesh URIs were resolved to files that exist.
    for link in &model.source().robot.links {
        for v in &link.visual {
            if let urdf_rs::Geometry::Mesh { filename, .. } = &v.geometry {
                assert!(PathBuf::from(filename).is_file(), "{filename}");
            }
        }
    }
    let [l, r] = model.foot_links();
    assert_eq!((l.as_str(), r.as_str()), ("l_ankle", "r_ankle"));
    // A wrong package root is an error, never a silent drop.
    let options = LoadOptions {
        package_dirs: vec![std::env::temp_dir()],
        foot_links: None,
    };
    let err = RobotModel::from_file(&path, &options).unwrap_err();
    assert!(matches!(err, UrdfError::PackageNotFound { .. }), "{err}");
}

#[test]
fn oversized_text_is_rejected_before_parsing() {
    let text = " ".repeat(MAX_URDF_BYTES as usize + 1);
    let err = RobotModel::from_text(&text, &LoadOptions::default()).unwrap_err();
    assert!(matches!(err, UrdfError::TooLarge { .. }), "{err}");
}

#[test]
fn explicit_foot_links_are_checked() {
    let options = LoadOptions {
        package_dirs: Vec::new(),
        foot_links: Some(["L_SOLE".into(), "NOPE".into()]),
    };
    let err = RobotModel::from_text(sqd_sim::robot_model::BUILTIN_URDF, &options).unwrap_err();
    assert!(err.to_string().contains("NOPE"), "{err}");
}

/// The built-in robot with an IMU frame: a 50 g point mass (all-zero inertia
/// tensor) welded to the pelvis 0.1 m forward and 0.2 m up.
fn builtin_with_point_mass_imu() -> String {
    let imu = r#"<joint name="IMU_FIXED" type="fixed">
    <parent link="WAIST"/>
    <child link="IMU"/>
    <origin xyz="0.1 0 0.2" rpy="0 0 0"/>
  </joint>
  <link name="IMU">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>
</robot>"#;
    let text = sqd_sim::robot_model::BUILTIN_URDF;
    assert_eq!(text.matches("</robot>").count(), 1);
    text.replace("</robot>", imu)
}

#[test]
fn a_point_mass_welded_to_a_moving_body_loads_and_counts() {
    let text = builtin_with_point_mass_imu();
    let model = RobotModel::from_text(&text, &LoadOptions::default()).unwrap();
    let builtin = RobotModel::builtin().unwrap();
    // Against the independent sums over the URDF, and in closed form: 50 g more,
    // the CoM moved towards (0.1, 0, 0.2) by 0.05 / (M + 0.05) of the way.
    let (mass, com) = urdf_sums(&model.source().robot);
    assert!((model.total_mass() - mass).abs() < 1e-12);
    assert!((model.com_zero_pose() - com).norm() < 1e-12);
    let m0 = builtin.total_mass();
    assert!((model.total_mass() - (m0 + 0.05)).abs() < 1e-12);
    let expect = builtin.com_zero_pose()
        + (Vector3::new(0.1, 0.0, 0.2) - builtin.com_zero_pose()) * (0.05 / (m0 + 0.05));
    assert!((model.com_zero_pose() - expect).norm() < 1e-12);
    // The simulator welds it into the pelvis body and keeps its mass.
    let desc = sqd_sim::sim::RobotDescription::from_urdf_str(&text, &[]).unwrap();
    let sim = sqd_sim::sim::Simulator::new(desc, sqd_sim::sim::SimConfig::default()).unwrap();
    assert!((sim.mass() - (m0 + 0.05)).abs() < 1e-4, "{}", sim.mass());
}

/// The built-in robot with its head on a neck yaw joint (a moving body) made a
/// 3 kg point mass at (0, 0, 0.133) in its frame, with `welded` more point
/// masses `(name, kg, [x, y, z])` welded to it.
fn builtin_with_point_mass_head(welded: &[(&str, f64, [f64; 3])]) -> String {
    let mut text = sqd_sim::robot_model::BUILTIN_URDF
        .replace(
            r#"<joint name="HEAD_FIXED" type="fixed">"#,
            r#"<joint name="NECK_Y" type="revolute"><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="10" velocity="1"/>"#,
        )
        .replace(
            r#"<inertia ixx="0.01728" ixy="0" ixz="0" iyy="0.01728" iyz="0" izz="0.01728"/>"#,
            r#"<inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>"#,
        );
    assert_eq!(text.matches("NECK_Y").count(), 1);
    assert_eq!(text.matches(r#"ixx="0" ixy"#).count(), 1);
    for (name, mass, [x, y, z]) in welded {
        let part = format!(
            r#"<joint name="{name}_FIXED" type="fixed"><parent link="HEAD"/><child link="{name}"/><origin xyz="{x} {y} {z}" rpy="0 0 0"/></joint>
  <link name="{name}"><inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="{mass}"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
</robot>"#
        );
        text = text.replace("</robot>", &part);
    }
    text
}

#[test]
fn a_moving_body_of_point_masses_only_is_refused_naming_it() {
    // One point mass, or two (all on a line): nothing resists turning the head
    // about that line. (The corpus file point_mass_body.urdf does the first to
    // the left shank.)
    for welded in [vec![], vec![("EAR", 0.2, [0.0, 0.1, 0.133])]] {
        let text = builtin_with_point_mass_head(&welded);
        let err = RobotModel::from_text(&text, &LoadOptions::default()).unwrap_err();
        assert!(
            matches!(&err, UrdfError::NoRotationalInertia { link } if link == "HEAD"),
            "{err}"
        );
        assert!(err.to_string().contains("point masses only"), "{err}");
    }
    // Three not on a line: the parallel-axis terms alone make the body's
    // inertia positive definite, and it loads.
    let text = builtin_with_point_mass_head(&[
        ("EAR", 0.2, [0.0, 0.1, 0.133]),
        ("NOSE", 0.1, [0.1, 0.0, 0.133]),
    ]);
    RobotModel::from_text(&text, &LoadOptions::default()).unwrap();
}
