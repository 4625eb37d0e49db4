//! Loading robots/biped.urdf, and one broken URDF per validation error (none may panic).

#![allow(clippy::needless_range_loop)]

use std::path::Path;

use wbos_low::{ModelError, RobotModel};

fn biped_path() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/biped.urdf")
}

fn link(name: &str, mass: f64) -> String {
    format!(
        r#"<link name="{name}"><inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="{mass}"/>
        <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>"#
    )
}

fn joint(name: &str, kind: &str, parent: &str, child: &str) -> String {
    format!(
        r#"<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>
        <origin xyz="0 0 -0.1" rpy="0 0 0"/><axis xyz="0 1 0"/>
        <limit lower="-1" upper="1" effort="10" velocity="5"/></joint>"#
    )
}

fn robot(body: &str) -> String {
    format!(r#"<?xml version="1.0"?><robot name="t">{body}</robot>"#)
}

/// A valid two-link robot used as the base of the broken variants.
fn valid() -> String {
    robot(&format!(
        "{}{}{}",
        link("base", 1.0),
        link("arm", 1.0),
        joint("j", "revolute", "base", "arm")
    ))
}

#[test]
fn biped_loads_with_documented_order_and_masses() {
    let model = RobotModel::from_urdf_path(&biped_path()).expect("biped.urdf loads");
    let expected = [
        "left_hip_roll",
        "left_hip_pitch",
        "left_knee",
        "left_ankle",
        "right_hip_roll",
        "right_hip_pitch",
        "right_knee",
        "right_ankle",
    ];
    assert_eq!(model.joint_names(), expected);
    assert_eq!((model.nq(), model.nv(), model.n_joints()), (15, 14, 8));
    assert_eq!(model.root_link(), "torso");
    // The URDF header and docs/robot.md say 29.3 kg; the sum of link masses read independently:
    let urdf = urdf_rs::read_file(biped_path()).expect("urdf-rs parses");
    let sum: f64 = urdf.links.iter().map(|l| l.inertial.mass.value).sum();
    assert!(
        (model.total_mass() - sum).abs() < 1e-12,
        "total {} vs sum {}",
        model.total_mass(),
        sum
    );
    assert!((sum - 29.3).abs() < 1e-9, "sum of masses {sum}");
    assert_eq!(
        model.actuated_joints(),
        &[0, 1, 2, 4, 5, 6],
        "the ankles are passive"
    );
    let q = model.neutral_q();
    assert_eq!(q.len(), 15);
    assert_eq!(q[6], 1.0);
}

#[test]
fn valid_minimal_robot_loads() {
    let m = RobotModel::from_urdf_str(&valid()).expect("valid");
    assert_eq!(m.joint_names(), ["j"]);
}

#[test]
fn children_in_file_order_depth_first() {
    // base → a (j1) → a2 (j2); base → b (j3); j3 declared before j1 in the file.
    let body = format!(
        "{}{}{}{}{}{}{}",
        link("base", 1.0),
        link("a", 1.0),
        link("a2", 1.0),
        link("b", 1.0),
        joint("j3", "revolute", "base", "b"),
        joint("j2", "revolute", "a", "a2"),
        joint("j1", "revolute", "base", "a")
    );
    let m = RobotModel::from_urdf_str(&robot(&body)).expect("valid");
    assert_eq!(m.joint_names(), ["j3", "j1", "j2"]);
}

#[test]
fn fixed_joint_merges_mass_and_missing_mesh_is_fine() {
    let body = format!(
        r#"{}{}<link name="cam"><inertial><mass value="0.5"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
        <visual><geometry><mesh filename="package://nowhere/missing.stl"/></geometry></visual></link>
        {}<joint name="cam_mount" type="fixed"><parent link="arm"/><child link="cam"/><origin xyz="0 0 -0.2"/></joint>"#,
        link("base", 1.0),
        link("arm", 1.0),
        joint("j", "revolute", "base", "arm")
    );
    let m = RobotModel::from_urdf_str(&robot(&body)).expect("missing mesh files do not matter");
    assert_eq!(m.n_joints(), 1);
    assert!(
        (m.total_mass() - 2.5).abs() < 1e-12,
        "total mass {}",
        m.total_mass()
    );
    assert_eq!(m.link_names().len(), 3);
}

fn err(urdf: &str) -> ModelError {
    RobotModel::from_urdf_str(urdf).expect_err("broken URDF must be rejected")
}

#[test]
fn broken_xml_is_a_parse_error() {
    assert!(matches!(
        err("<robot name='x'><link name='a'>"),
        ModelError::Parse(_)
    ));
}

#[test]
fn missing_file_is_an_io_error() {
    let e = RobotModel::from_urdf_path(Path::new("/nonexistent/robot.urdf")).expect_err("no file");
    assert!(matches!(e, ModelError::Io { .. }), "{e:?}");
}

#[test]
fn duplicate_link() {
    let u = robot(&format!("{}{}", link("a", 1.0), link("a", 1.0)));
    assert_eq!(err(&u), ModelError::DuplicateLink { link: "a".into() });
}

#[test]
fn duplicate_joint() {
    let u = robot(&format!(
        "{}{}{}{}{}",
        link("base", 1.0),
        link("a", 1.0),
        link("b", 1.0),
        joint("j", "revolute", "base", "a"),
        joint("j", "revolute", "base", "b")
    ));
    assert_eq!(err(&u), ModelError::DuplicateJoint { joint: "j".into() });
}

#[test]
fn missing_parent_link() {
    let u = robot(&format!(
        "{}{}",
        link("a", 1.0),
        joint("j", "revolute", "ghost", "a")
    ));
    assert_eq!(
        err(&u),
        ModelError::MissingParentLink {
            joint: "j".into(),
            link: "ghost".into()
        }
    );
}

#[test]
fn missing_child_link() {
    let u = robot(&format!(
        "{}{}",
        link("a", 1.0),
        joint("j", "revolute", "a", "ghost")
    ));
    assert_eq!(
        err(&u),
        ModelError::MissingChildLink {
            joint: "j".into(),
            link: "ghost".into()
        }
    );
}

#[test]
fn two_roots() {
    let u = robot(&format!("{}{}", link("a", 1.0), link("b", 1.0)));
    assert_eq!(
        err(&u),
        ModelError::MultipleRoots {
            roots: vec!["a".into(), "b".into()]
        }
    );
}

#[test]
fn loop_with_two_parents() {
    let u = robot(&format!(
        "{}{}{}{}{}{}",
        link("base", 1.0),
        link("a", 1.0),
        link("b", 1.0),
        joint("j1", "revolute", "base", "a"),
        joint("j2", "revolute", "base", "b"),
        joint("j3", "revolute", "a", "b")
    ));
    assert_eq!(err(&u), ModelError::Loop { link: "b".into() });
}

#[test]
fn loop_detached_cycle() {
    // base is the root; a ↔ b form a cycle that no path from the root reaches.
    let u = robot(&format!(
        "{}{}{}{}{}",
        link("base", 1.0),
        link("a", 1.0),
        link("b", 1.0),
        joint("j1", "revolute", "a", "b"),
        joint("j2", "revolute", "b", "a")
    ));
    assert!(matches!(err(&u), ModelError::Loop { .. }), "{:?}", err(&u));
}

#[test]
fn negative_mass() {
    let u = valid().replace(r#"<mass value="1"/>"#, r#"<mass value="-2"/>"#);
    assert_eq!(
        err(&u),
        ModelError::NonPositiveMass {
            link: "base".into(),
            mass: -2.0
        }
    );
}

#[test]
fn zero_mass_on_moving_link() {
    let u = robot(&format!(
        r#"{}<link name="arm"/>{}"#,
        link("base", 1.0),
        joint("j", "revolute", "base", "arm")
    ));
    assert_eq!(
        err(&u),
        ModelError::NonPositiveMass {
            link: "arm".into(),
            mass: 0.0
        }
    );
}

#[test]
fn non_finite_mass() {
    let u = valid().replace(r#"<mass value="1"/>"#, r#"<mass value="NaN"/>"#);
    assert!(
        matches!(err(&u), ModelError::NonFiniteMass { ref link, .. } if link == "base"),
        "{:?}",
        err(&u)
    );
}

#[test]
fn inertia_not_positive_definite() {
    let u = valid().replacen(r#"ixx="0.1""#, r#"ixx="-0.1""#, 1);
    assert!(
        matches!(err(&u), ModelError::InertiaNotPositiveDefinite { ref link, .. } if link == "base"),
        "{:?}",
        err(&u)
    );
}

#[test]
fn inertia_breaks_triangle_inequality() {
    let u = valid().replacen(r#"izz="0.1""#, r#"izz="0.5""#, 1);
    assert!(
        matches!(err(&u), ModelError::InertiaTriangleInequality { ref link, .. } if link == "base"),
        "{:?}",
        err(&u)
    );
}

#[test]
fn lower_above_upper() {
    let u = valid().replace(r#"lower="-1" upper="1""#, r#"lower="1" upper="-1""#);
    assert_eq!(
        err(&u),
        ModelError::LimitOrder {
            joint: "j".into(),
            lower: 1.0,
            upper: -1.0
        }
    );
}

#[test]
fn zero_axis() {
    let u = valid().replace(r#"<axis xyz="0 1 0"/>"#, r#"<axis xyz="0 0 0"/>"#);
    assert_eq!(
        err(&u),
        ModelError::ZeroAxis {
            joint: "j".into(),
            axis: [0.0; 3]
        }
    );
}

#[test]
fn floating_and_planar_joints_unsupported() {
    for kind in ["floating", "planar"] {
        let u = valid().replace(r#"type="revolute""#, &format!(r#"type="{kind}""#));
        assert_eq!(
            err(&u),
            ModelError::UnsupportedJoint {
                joint: "j".into(),
                kind: kind.into()
            }
        );
    }
}

#[test]
fn no_links() {
    assert_eq!(err(&robot("")), ModelError::NoLinks);
}

#[test]
fn non_finite_origin() {
    let u = valid().replace(r#"<origin xyz="0 0 -0.1""#, r#"<origin xyz="0 inf -0.1""#);
    assert!(
        matches!(err(&u), ModelError::NonFiniteValue { .. }),
        "{:?}",
        err(&u)
    );
}

#[test]
fn rotated_inertial_origin_rotates_the_inertia() {
    // diag(1, 2, 2.5) in a frame turned 90° about z is diag(2, 1, 2.5) in the link frame. Read it back through
    // the mass matrix of a free body: its angular block at the identity pose is the inertia about the origin
    // (CoM at the origin here).
    let u = robot(
        r#"<link name="b"><inertial><origin xyz="0 0 0" rpy="0 0 1.5707963267948966"/><mass value="3"/>
        <inertia ixx="1" ixy="0" ixz="0" iyy="2" iyz="0" izz="2.5"/></inertial></link>"#,
    );
    let m = RobotModel::from_urdf_str(&u).expect("valid");
    let mut d = wbos_low::DynamicsData::new(&m);
    let a = wbos_low::crba(&m, &mut d, &m.neutral_q()).expect("crba");
    let expected = nalgebra::Matrix3::from_diagonal(&nalgebra::Vector3::new(2.0, 1.0, 2.5));
    let got = a.fixed_view::<3, 3>(3, 3).into_owned();
    // Only rounding of cos(π/2) ≈ 6e-17 separates the two.
    assert!(
        (got - expected).norm() < 1e-12,
        "got {got}, expected {expected}"
    );
}
