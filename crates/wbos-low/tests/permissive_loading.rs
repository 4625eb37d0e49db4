//! Permissive loading (`LoadOptions::permissive()`): each URDF habit of the example-robot-data corpus loads with
//! a warning naming the link, and is an error in strict mode; truly broken files are errors in both modes.

use wbos_low::{LoadOptions, LoadWarning, ModelError, RobotModel, WarningKind};

fn inertial(mass: f64, i: [f64; 3]) -> String {
    format!(
        r#"<inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="{mass}"/>
        <inertia ixx="{}" ixy="0" ixz="0" iyy="{}" iyz="0" izz="{}"/></inertial>"#,
        i[0], i[1], i[2]
    )
}

fn link(name: &str, mass: f64, i: [f64; 3]) -> String {
    format!(r#"<link name="{name}">{}</link>"#, inertial(mass, i))
}

fn joint(name: &str, kind: &str, parent: &str, child: &str) -> String {
    format!(
        r#"<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>
        <origin xyz="0 0 -0.1" rpy="0 0 0"/><axis xyz="0 1 0"/>
        <limit lower="-1" upper="1" effort="10" velocity="5"/></joint>"#
    )
}

fn robot(parts: &[String]) -> String {
    format!(
        r#"<?xml version="1.0"?><robot name="t">{}</robot>"#,
        parts.concat()
    )
}

const UNIT: [f64; 3] = [0.1, 0.1, 0.1];

fn permissive(u: &str) -> (RobotModel, Vec<LoadWarning>) {
    let l = RobotModel::load_urdf_str(u, LoadOptions::permissive()).expect("permissive loads");
    (l.model, l.warnings)
}

fn strict_err(u: &str) -> ModelError {
    RobotModel::load_urdf_str(u, LoadOptions::strict()).expect_err("strict rejects")
}

#[test]
fn default_options_are_permissive() {
    assert_eq!(LoadOptions::default(), LoadOptions::permissive());
    assert!(LoadOptions::strict().strict);
}

#[test]
fn point_mass_frame_on_fixed_joint_merges_into_parent() {
    // Talos's rgbd_optical_frame: 10 g, zero inertia, on a fixed joint.
    let u = robot(&[
        link("base", 1.0, UNIT),
        link("arm", 1.0, UNIT),
        link("optical_frame", 0.01, [0.0; 3]),
        joint("j", "revolute", "base", "arm"),
        joint("f", "fixed", "arm", "optical_frame"),
    ]);
    assert!(
        matches!(strict_err(&u), ModelError::InertiaNotPositiveDefinite { ref link, .. } if link == "optical_frame")
    );
    let (m, w) = permissive(&u);
    assert_eq!(w.len(), 1, "{w:?}");
    assert_eq!(w[0].link, "optical_frame");
    assert!(matches!(w[0].kind, WarningKind::SingularInertia { .. }));
    assert_eq!(m.n_joints(), 1, "the fixed link is no joint");
    assert!((m.total_mass() - 2.01).abs() < 1e-12, "{}", m.total_mass());
    // The frame stays addressable by name.
    assert!(m.link_id("optical_frame").is_some());
}

#[test]
fn massless_link_on_moving_joint_with_massive_child() {
    // Human's *_virtual links: a massless link between two joints of a universal hip.
    let u = robot(&[
        link("base", 1.0, UNIT),
        r#"<link name="virtual"/>"#.to_string(),
        link("leg", 1.0, UNIT),
        joint("a", "revolute", "base", "virtual"),
        joint("b", "revolute", "virtual", "leg")
            .replace(r#"<axis xyz="0 1 0"/>"#, r#"<axis xyz="1 0 0"/>"#),
    ]);
    assert_eq!(
        strict_err(&u),
        ModelError::NonPositiveMass {
            link: "virtual".into(),
            mass: 0.0
        }
    );
    let (m, w) = permissive(&u);
    assert_eq!(m.n_joints(), 2);
    assert_eq!(
        w,
        [LoadWarning {
            link: "virtual".into(),
            kind: WarningKind::MasslessMovingLink { joint: "a".into() }
        }],
        "the child's inertia moves with joint a: M stays regular"
    );
}

#[test]
fn massless_leaf_on_moving_joint_warns_of_a_singular_mass_matrix() {
    // Romeo's finger links: a massless leaf on a moving joint.
    let u = robot(&[
        link("base", 1.0, UNIT),
        r#"<link name="finger"/>"#.to_string(),
        joint("j", "revolute", "base", "finger"),
    ]);
    let (_, w) = permissive(&u);
    let kinds: Vec<_> = w.iter().map(|w| (&w.link[..], &w.kind)).collect();
    assert_eq!(kinds.len(), 2, "{w:?}");
    assert!(matches!(
        kinds[0],
        ("finger", WarningKind::MasslessMovingLink { .. })
    ));
    assert!(
        matches!(kinds[1], ("finger", WarningKind::SingularMassMatrix { joint, diagonal }) if joint == "j" && *diagonal == 0.0),
        "{w:?}"
    );
}

#[test]
fn triangle_inequality_by_rounding_and_gross() {
    // A violation by 1e-4 relative (rounding), and PR2's sensor mount (0.001 + 0.001 < 0.01: gross).
    for (moments, rounding) in [([0.1, 0.1, 0.20002], true), ([0.001, 0.001, 0.01], false)] {
        let u = robot(&[link("base", 1.0, moments)]);
        assert!(matches!(
            strict_err(&u),
            ModelError::InertiaTriangleInequality { .. }
        ));
        let (_, w) = permissive(&u);
        assert_eq!(w.len(), 1, "{w:?}");
        assert!(
            matches!(w[0].kind, WarningKind::TriangleInequality { rounding: r, .. } if r == rounding),
            "{moments:?}: {w:?}"
        );
        assert!(w[0].to_string().contains("`base`"), "{}", w[0]);
    }
}

#[test]
fn tiny_negative_moment_warns_and_a_real_one_is_an_error() {
    // Tiago's antenna: −3.5e-8 kg·m² (accepted); a sign error of −0.1 kg·m² (rejected in both modes).
    let tiny = robot(&[link("base", 1.0, [-3.5e-8, 0.1, 0.1])]);
    let (_, w) = permissive(&tiny);
    assert!(
        matches!(w[0].kind, WarningKind::SingularInertia { .. }),
        "{w:?}"
    );
    let wrong = robot(&[link("base", 1.0, [-0.1, 0.1, 0.1])]);
    for opts in [LoadOptions::strict(), LoadOptions::permissive()] {
        let e = RobotModel::load_urdf_str(&wrong, opts).expect_err("rejected");
        assert!(
            matches!(e, ModelError::InertiaNotPositiveDefinite { ref link, .. } if link == "base"),
            "{e:?}"
        );
    }
}

#[test]
fn texture_without_filename() {
    // iCub's `<texture />`.
    let u = robot(&[r#"<link name="base"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>
        <visual><geometry><box size="1 1 1"/></geometry><material name="grey"><texture /></material></visual></link>"#
        .to_string()]);
    assert!(matches!(strict_err(&u), ModelError::Parse(_)));
    let (_, w) = permissive(&u);
    assert_eq!(
        w,
        [LoadWarning {
            link: "base".into(),
            kind: WarningKind::MissingFilename {
                element: "texture".into()
            }
        }]
    );
}

/// A predicate on the error a broken file must give.
type Expected = fn(&ModelError) -> bool;

#[test]
fn broken_files_are_errors_in_permissive_mode_too() {
    let base = link("base", 1.0, UNIT);
    let arm = link("arm", 1.0, UNIT);
    let cases: Vec<(String, Expected)> = vec![
        ("<robot name='x'><link name='a'>".into(), |e| {
            matches!(e, ModelError::Parse(_))
        }),
        (robot(&[base.clone(), base.clone()]), |e| {
            matches!(e, ModelError::DuplicateLink { .. })
        }),
        (
            robot(&[arm.clone(), joint("j", "revolute", "ghost", "arm")]),
            |e| matches!(e, ModelError::MissingParentLink { .. }),
        ),
        (robot(&[link("base", -2.0, UNIT)]), |e| {
            matches!(e, ModelError::NonPositiveMass { .. })
        }),
        (robot(&[link("base", f64::NAN, UNIT)]), |e| {
            matches!(e, ModelError::NonFiniteMass { .. })
        }),
        (
            robot(&[
                base.clone(),
                arm.clone(),
                joint("j", "revolute", "base", "arm").replace("0 1 0", "0 0 0"),
            ]),
            |e| matches!(e, ModelError::ZeroAxis { .. }),
        ),
        (
            robot(&[
                base.clone(),
                arm.clone(),
                joint("j", "revolute", "base", "arm")
                    .replace(r#"lower="-1" upper="1""#, r#"lower="1" upper="-1""#),
            ]),
            |e| matches!(e, ModelError::LimitOrder { .. }),
        ),
        (
            robot(&[
                base.clone(),
                arm.clone(),
                joint("j", "planar", "base", "arm"),
            ]),
            |e| matches!(e, ModelError::UnsupportedJoint { .. }),
        ),
        (robot(&[base.clone(), arm]), |e| {
            matches!(e, ModelError::MultipleRoots { .. })
        }),
    ];
    for (u, expected) in cases {
        let e = RobotModel::load_urdf_str(&u, LoadOptions::permissive()).expect_err("broken");
        assert!(expected(&e), "unexpected error {e:?} for {u}");
    }
}
