//! plan_walk on the built-in robot and the pattern file format.

use sqd_sim::robot_model::{LoadOptions, RobotModel, SoleBoxMiss, BUILTIN_URDF};
use sqd_sim::spatial_pattern::{
    plan_walk, PatternFileError, PlanError, SpatialPattern, WalkOptions,
};

fn planned() -> (RobotModel, SpatialPattern) {
    let model = RobotModel::builtin().unwrap();
    let p = plan_walk(&model, &WalkOptions::default()).unwrap();
    (model, p)
}

#[test]
fn plan_has_the_documented_shapes_and_commands() {
    let (model, p) = planned();
    let n = p.nodes();
    assert_eq!(n, 1501);
    assert_eq!(p.q.len(), n * model.joint_names().len());
    assert_eq!(p.base_position.len(), n * 3);
    assert_eq!(p.base_orientation.len(), n * 4);
    assert_eq!(p.com.len(), n * 3);
    assert_eq!(p.leg_points.len(), n * 24);
    assert_eq!(p.footsteps.len(), 4);
    // com_height is the mean CoM height (eq 3's z).
    let mean = p.com.chunks_exact(3).map(|c| c[2]).sum::<f64>() / n as f64;
    assert!((p.com_height - mean).abs() < 1e-12);
    // The DDP of eq 9 converged; v* starts at eps and keeps v >= eps (a true
    // constraint, to the solver's tolerance); p_N is the command.
    let ddp = p.ddp.unwrap();
    assert_eq!(ddp.status, sqd_core::ddp::DdpStatus::Converged, "{ddp:?}");
    assert_eq!(p.v[0], 0.005);
    assert!(p.v.iter().all(|&v| v >= 0.005 - 1e-9));
    assert_eq!(p.px[n - 1], 1.5);
    // Eq 6 holds between consecutive nodes (no floor inside the dynamics).
    let w2 = 9.81 / p.com_height;
    for k in 0..n - 1 {
        let next = p.v[k] + w2 * (p.x[k] - p.px[k]) * p.dx / p.v[k];
        assert!((p.v[k + 1] - next).abs() < 1e-12, "node {k}");
    }
    // Node times of eq 4.
    for k in 0..n - 1 {
        assert!((p.t[k + 1] - p.t[k] - p.dx / p.v[k]).abs() < 1e-9 * p.t[k + 1]);
    }
    // Footsteps are the support-foot staircase of DESIGN.md §3 item 2.
    let xs: Vec<f64> = p.footsteps.iter().map(|f| f[0]).collect();
    assert_eq!(xs, vec![0.0, 0.5, 1.0, 1.5]);
}

#[test]
fn save_load_round_trip_is_exact() {
    let (model, p) = planned();
    let path = std::env::temp_dir().join(format!("sqd-robot-test-{}.sqdpat", std::process::id()));
    p.save(&path).unwrap();
    let back = SpatialPattern::load_for(&path, &model).unwrap();
    std::fs::remove_file(&path).ok();
    // Bit-exact arrays; the DDP outcome is not part of the file.
    assert!(back.ddp.is_none());
    assert_eq!(SpatialPattern { ddp: p.ddp, ..back }, p);
}

#[test]
fn wrong_truncated_and_mismatched_files_give_typed_errors() {
    let (_, p) = planned();
    let bytes = p.to_bytes();
    let mut bad = bytes.clone();
    bad[0] = b'X';
    assert!(matches!(
        SpatialPattern::from_bytes(&bad),
        Err(PatternFileError::BadMagic)
    ));
    let mut bad = bytes.clone();
    bad[8] = 2;
    assert!(matches!(
        SpatialPattern::from_bytes(&bad),
        Err(PatternFileError::UnsupportedVersion {
            found: 2,
            supported: 1
        })
    ));
    for cut in [0, 5, 20, bytes.len() / 2, bytes.len() - 1] {
        let e = SpatialPattern::from_bytes(&bytes[..cut]).unwrap_err();
        assert!(
            matches!(
                e,
                PatternFileError::Truncated { .. } | PatternFileError::BadMagic
            ),
            "{cut}: {e}"
        );
    }
    let mut bad = bytes.clone();
    let mid = bytes.len() / 2;
    bad[mid] ^= 0x40;
    assert!(matches!(
        SpatialPattern::from_bytes(&bad),
        Err(PatternFileError::Checksum { .. })
    ));
    let mut long = bytes.clone();
    long.push(0);
    assert!(matches!(
        SpatialPattern::from_bytes(&long),
        Err(PatternFileError::Malformed(_))
    ));
    // A robot with other joint names.
    let other = RobotModel::from_text(
        &BUILTIN_URDF.replace("L_KNEE", "L_KNEE_PITCH"),
        &LoadOptions::default(),
    )
    .unwrap();
    let path = std::env::temp_dir().join(format!(
        "sqd-robot-test-mismatch-{}.sqdpat",
        std::process::id()
    ));
    p.save(&path).unwrap();
    let e = SpatialPattern::load_for(&path, &other).unwrap_err();
    std::fs::remove_file(&path).ok();
    assert!(matches!(e, PatternFileError::Mismatch(_)), "{e}");
    assert!(e.to_string().contains("L_KNEE_PITCH"));
}

#[test]
fn bad_options_are_errors() {
    let model = RobotModel::builtin().unwrap();
    let mut o = WalkOptions::default();
    o.plan.double_support = 0.3;
    assert!(matches!(plan_walk(&model, &o), Err(PlanError::Core(_))));
    let mut o = WalkOptions::default();
    o.plan.step_length = 0.9;
    o.plan.n_steps = 2;
    assert!(matches!(
        plan_walk(&model, &o),
        Err(PlanError::Unreachable { .. })
    ));
    let o = WalkOptions {
        v_max: f64::NAN,
        ..WalkOptions::default()
    };
    assert!(plan_walk(&model, &o).is_err());
}

/// Largest distance (m) of the pattern's `p*_k` outside the support region of
/// its kinematic pattern (sqd_core::support_region, soles rolled by more than
/// `edge` rad counting at their edge) shrunk by `margin`.
fn support_excursion(
    model: &RobotModel,
    options: &WalkOptions,
    p: &SpatialPattern,
    edge: Option<f64>,
    margin: f64,
) -> f64 {
    use sqd_core::kinematics::IkSettings;
    use sqd_core::mass_model::MassModel;
    use sqd_core::support_region::shrunk_support_x;
    use sqd_core::walking_pattern::{generate, Biped, PatternNode};
    let biped = Biped {
        legs: *model.legs(),
        sole: model.sole().unwrap(),
        masses: MassModel::new(model.point_masses()).unwrap(),
    };
    let n = p.nodes() - 1;
    let mut nodes = vec![PatternNode::default(); n + 1];
    generate(&biped, &options.plan, &IkSettings::default(), &mut nodes).unwrap();
    let (mut lo, mut hi) = (vec![0.0; n], vec![0.0; n]);
    shrunk_support_x(&nodes, &biped.sole, edge, margin, &mut lo, &mut hi).unwrap();
    (0..n)
        .map(|k| (lo[k] - p.px[k]).max(p.px[k] - hi[k]))
        .fold(f64::NEG_INFINITY, f64::max)
}

#[test]
fn the_planned_zmp_stays_inside_the_planned_support_region() {
    let model = RobotModel::builtin().unwrap();
    let on = WalkOptions::default();
    assert_eq!(on.zmp_support_margin, Some(0.04));
    let default_edge = Some(sqd_core::support_region::DEFAULT_ROLLING_EDGE_ANGLE);
    assert_eq!(on.zmp_support_rolling_angle, default_edge);
    let p = plan_walk(&model, &on).unwrap();
    assert_eq!(p.ddp.unwrap().status, sqd_core::ddp::DdpStatus::Converged);
    // Inside the region everywhere, and within 0.5 mm of the 4 cm margin (the
    // penalty's excursion, 0.3 mm measured at weight 1000).
    assert!(support_excursion(&model, &on, &p, default_edge, 0.0) <= 0.0);
    let e = support_excursion(&model, &on, &p, default_edge, 0.04);
    assert!(e < 5e-4, "{e}");
    // A smaller rolling-edge angle keeps p* on the rolling edges longer: the
    // pattern planned for it keeps that stricter region as the default keeps
    // its own, and the default pattern leaves it (by 0.175 m, measured: p* on
    // the front sole while it still rolls by 0.0015-0.01 rad).
    let strict = WalkOptions {
        zmp_support_rolling_angle: Some(0.0015),
        ..WalkOptions::default()
    };
    let r = plan_walk(&model, &strict).unwrap();
    assert_eq!(r.ddp.unwrap().status, sqd_core::ddp::DdpStatus::Converged);
    let strict_edge = strict.zmp_support_rolling_angle;
    let e = support_excursion(&model, &strict, &r, strict_edge, 0.04);
    assert!(e < 5e-4, "{e}");
    let e = support_excursion(&model, &on, &p, strict_edge, 0.0);
    assert!(e > 0.05, "{e}");
    // Eq 9 as printed leaves it by 16.5 cm in the heel/toe double supports.
    let off = WalkOptions {
        zmp_support_margin: None,
        ..WalkOptions::default()
    };
    let q = plan_walk(&model, &off).unwrap();
    let e = support_excursion(&model, &off, &q, default_edge, 0.0);
    assert!(e > 0.15, "{e}");
}

#[test]
fn a_bad_support_margin_or_rolling_angle_is_an_error_naming_it() {
    let model = RobotModel::builtin().unwrap();
    let refused_naming = |o: WalkOptions, expect: &str| match plan_walk(&model, &o) {
        Err(PlanError::Core(sqd_core::Error::OutOfRange { name, .. })) => assert_eq!(name, expect),
        other => panic!("{o:?}: {other:?}"),
    };
    // Negative, non-finite, and half the sole length (0.125 m: a flat sole's region a point).
    for m in [-0.01, f64::NAN, f64::INFINITY, 0.125, 0.2] {
        let o = WalkOptions {
            zmp_support_margin: Some(m),
            ..WalkOptions::default()
        };
        refused_naming(o, "zmp_support_margin");
    }
    for a in [-0.01, f64::NAN, f64::INFINITY, 1.5] {
        let o = WalkOptions {
            zmp_support_rolling_angle: Some(a),
            ..WalkOptions::default()
        };
        refused_naming(o, "zmp_support_rolling_angle");
    }
    // The range's ends and None (every loaded sole whole) are accepted.
    for a in [Some(0.0), Some(1.0), None] {
        let o = WalkOptions {
            zmp_support_rolling_angle: a,
            ..WalkOptions::default()
        };
        plan_walk(&model, &o).unwrap();
    }
}

/// The built-in robot with the left foot's collision element rewritten by `edit`.
fn builtin_with_left_foot_collision(edit: impl Fn(&str) -> String) -> RobotModel {
    let start = BUILTIN_URDF.find(r#"<link name="L_FOOT">"#).unwrap();
    let end = start + BUILTIN_URDF[start..].find("</link>").unwrap();
    let c0 = start + BUILTIN_URDF[start..end].find("<collision>").unwrap();
    let c1 = c0 + BUILTIN_URDF[c0..end].find("</collision>").unwrap();
    let text = format!(
        "{}{}{}",
        &BUILTIN_URDF[..c0],
        edit(&BUILTIN_URDF[c0..c1]),
        &BUILTIN_URDF[c1..]
    );
    RobotModel::from_text(&text, &LoadOptions::default()).unwrap()
}

#[test]
fn a_missing_sole_box_is_an_error_saying_what_the_nearest_box_misses() {
    // The left foot's box (0.25 × 0.1 × 0.03 m at z = -0.093 in L_FOOT: its
    // bottom at -0.108, the sole link L_SOLE's plane) moved by `(dx, dz)`.
    let moved = |dx: f64, dz: f64| {
        builtin_with_left_foot_collision(|c| {
            assert_eq!(c.matches(r#"xyz="0 0 -0.093""#).count(), 1);
            c.replace(
                r#"xyz="0 0 -0.093""#,
                &format!(r#"xyz="{dx} 0 {}""#, -0.093 + dz),
            )
        })
    };
    // (dx, dz, the offset and span the error reports, its words).
    let cases = [
        // 3 mm below the sole plane, as in TALOS's URDF.
        (
            0.0,
            -0.003,
            -0.003,
            true,
            "on `L_FOOT`, has its bottom face 3.0 mm below it",
        ),
        (
            0.0,
            0.002,
            0.002,
            true,
            "has its bottom face 2.0 mm above it",
        ),
        // In the plane, but wholly ahead of the sole origin (x from 0.005 to 0.255 m).
        (
            0.13,
            0.0,
            0.0,
            false,
            "lies in that plane but does not reach from behind to ahead",
        ),
    ];
    for (dx, dz, expect_offset, expect_span, words) in cases {
        let err = plan_walk(&moved(dx, dz), &WalkOptions::default()).unwrap_err();
        match &err {
            PlanError::NoSoleBox {
                foot,
                miss:
                    SoleBoxMiss::NearestBoxMisses {
                        link,
                        offset,
                        spans_origin,
                    },
            } => {
                assert_eq!((foot.as_str(), link.as_str()), ("L_SOLE", "L_FOOT"));
                assert!((offset - expect_offset).abs() < 1e-9, "{offset}");
                assert_eq!(*spans_origin, expect_span);
            }
            other => panic!("{other}"),
        }
        let text = err.to_string();
        assert!(text.contains(words), "{text}");
    }
    // No box at all (a sphere instead).
    let model = builtin_with_left_foot_collision(|c| {
        c.replace(
            r#"<box size="0.25 0.1 0.03"/>"#,
            r#"<sphere radius="0.05"/>"#,
        )
    });
    let err = plan_walk(&model, &WalkOptions::default()).unwrap_err();
    assert!(
        matches!(
            &err,
            PlanError::NoSoleBox {
                miss: SoleBoxMiss::NoBox,
                ..
            }
        ),
        "{err}"
    );
    assert!(
        err.to_string()
            .contains("neither the foot link nor the links it is welded to have a collision box"),
        "{err}"
    );
}
