//! Forward kinematics of joints whose origin is rotated (URDF `rpy` ≠ 0) and of joints whose origin is not,
//! revolute and prismatic, against the pose composed by hand from the URDF's definition:
//! `X_parent_child = T(xyz) R(rpy) · R(axis, q)` (revolute) or `T(xyz) R(rpy) · T(axis q)` (prismatic).
//! The kinematics takes a shorter path for an unrotated origin; both paths must give the URDF's pose.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use wbos_low::{DynamicsData, RobotModel};

fn link(name: &str) -> String {
    format!(
        r#"<link name="{name}"><inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="1"/>
        <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>"#
    )
}

/// One joint of the chain: (type, origin xyz, origin rpy, axis).
type JointSpec = (&'static str, [f64; 3], [f64; 3], [f64; 3]);

const CHAIN: [JointSpec; 4] = [
    (
        "revolute",
        [0.0, 0.1, -0.05],
        [0.3, -0.2, 0.9],
        [1.0, 0.0, 0.0],
    ),
    (
        "revolute",
        [0.0, 0.0, -0.2],
        [0.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
    ),
    (
        "prismatic",
        [0.05, 0.0, -0.1],
        [-0.4, 0.1, 0.2],
        [0.0, 0.6, 0.8],
    ),
    (
        "prismatic",
        [0.0, 0.02, -0.1],
        [0.0, 0.0, 0.0],
        [0.0, 0.0, 1.0],
    ),
];

fn urdf() -> String {
    let mut body = link("l0");
    for (i, (kind, xyz, rpy, axis)) in CHAIN.iter().enumerate() {
        body += &link(&format!("l{}", i + 1));
        body += &format!(
            r#"<joint name="j{i}" type="{kind}"><parent link="l{i}"/><child link="l{}"/>
            <origin xyz="{} {} {}" rpy="{} {} {}"/><axis xyz="{} {} {}"/>
            <limit lower="-1" upper="1" effort="10" velocity="5"/></joint>"#,
            i + 1,
            xyz[0],
            xyz[1],
            xyz[2],
            rpy[0],
            rpy[1],
            rpy[2],
            axis[0],
            axis[1],
            axis[2]
        );
    }
    format!(r#"<?xml version="1.0"?><robot name="t">{body}</robot>"#)
}

#[test]
fn rotated_and_unrotated_joint_origins_give_the_urdf_pose() {
    let m = RobotModel::from_urdf_str(&urdf()).expect("loads");
    let mut d = DynamicsData::new(&m);
    let base = Isometry3::from_parts(
        Translation3::new(0.3, -0.2, 0.9),
        UnitQuaternion::from_euler_angles(0.1, -0.3, 1.2),
    );
    for (trial, qs) in [
        [0.0, 0.0, 0.0, 0.0],
        [0.7, -0.4, 0.3, -0.2],
        [-1.0, 1.0, -0.5, 0.6],
    ]
    .iter()
    .enumerate()
    {
        let mut q = m.neutral_q();
        q[0] = base.translation.x;
        q[1] = base.translation.y;
        q[2] = base.translation.z;
        let r = base.rotation;
        (q[3], q[4], q[5], q[6]) = (r.i, r.j, r.k, r.w);
        for (i, x) in qs.iter().enumerate() {
            q[7 + i] = *x;
        }
        wbos_low::forward_kinematics(&m, &mut d, &q).expect("kinematics");
        let mut want = base;
        for (i, ((kind, xyz, rpy, axis), qi)) in CHAIN.iter().zip(qs).enumerate() {
            let origin = Isometry3::from_parts(
                Translation3::new(xyz[0], xyz[1], xyz[2]),
                UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]),
            );
            let a = Vector3::from(*axis).normalize();
            let motion = if *kind == "revolute" {
                Isometry3::rotation(a * *qi)
            } else {
                Isometry3::translation(a.x * qi, a.y * qi, a.z * qi)
            };
            want = want * origin * motion;
            let got = d
                .link_pose(&m, m.link_id(&format!("l{}", i + 1)).expect("link"))
                .expect("pose");
            // Both are a handful of rotation products of unit quaternions / matrices: rounding, 1e-12.
            let e_t = (got.translation.vector - want.translation.vector).norm();
            let e_r = got.rotation.angle_to(&want.rotation);
            assert!(
                e_t < 1e-12 && e_r < 1e-12,
                "trial {trial}, joint j{i} ({kind}, rpy {rpy:?}): translation off by {e_t:e} m, rotation by {e_r:e} rad"
            );
        }
    }
}
