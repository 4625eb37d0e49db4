//! Load the biped, print its nominal CoM height, then compute one WBOS tick standing (double support) and one
//! in single support with a swing-foot target from the foot-placement rule. Uses only `wbos-low`.
//!
//! Run: `cargo run -p wbos-low --example stand_and_step [path/to/robot.urdf]`

use biped_core::Side;
use biped_core::Support;
use std::path::PathBuf;

use nalgebra::{DVector, Isometry3, Translation3, UnitQuaternion, Vector3};
use wbos_low::{
    DynamicsData, FootPlacementInput, FootPlacementSettings, RobotModel, ScalarTarget,
    SwingSettings, TaskTargets, WbosController, WbosSettings, place_foot, swing_target,
};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../robots/biped.urdf")
        });
    let model = RobotModel::from_urdf_path(&path)?;
    println!(
        "{}: {} joints {:?}, {:.3} kg",
        model.name(),
        model.n_joints(),
        model.joint_names(),
        model.total_mass()
    );

    // Nominal stance: hip pitch −0.35, knee 0.70, ankle −0.35; then lift the base so the soles (1 cm below the
    // ankle axes) touch z = 0.
    let joints = [0.0, -0.35, 0.7, -0.35, 0.0, -0.35, 0.7, -0.35];
    let mut q = wbos_low::q_from_world(&model, &Isometry3::identity(), &joints)?;
    let mut data = DynamicsData::new(&model);
    let left = model.link_id("left_foot").ok_or("no left_foot link")?;
    wbos_low::forward_kinematics(&model, &mut data, &q)?;
    let ankle = wbos_low::point_position(&model, &data, left, &Vector3::zeros())?;
    let sole_offset = 0.01;
    q[2] = -(ankle.z - sole_offset);
    let com = wbos_low::center_of_mass(&model, &mut data, &q)?;
    println!(
        "nominal stance: torso origin {:.4} m, CoM ({:.4}, {:.4}, {:.4}) m above the ground",
        q[2], com.x, com.y, com.z
    );

    // Standing: hold the current CoM height and posture.
    let v = DVector::zeros(model.nv());
    let mut wbos = WbosController::new(&model, WbosSettings::default())?;
    let targets = TaskTargets {
        com_height: ScalarTarget::hold(com.z),
        com_lateral: ScalarTarget::hold(com.y),
        ..TaskTargets::default()
    };
    let out = wbos.compute(&q, &v, Support::Double, &targets);
    println!(
        "double support: status {:?}, tau {:.2?} N·m, contact force {:.1?} N",
        out.status,
        out.tau.as_slice(),
        out.contact_force
    );

    // Single support on the right foot, 0.1 s into a 0.35 s step of the left foot.
    let p_right = wbos.foot_position(Side::Right);
    let p_left = wbos.foot_position(Side::Left);
    let r = UnitQuaternion::identity();
    let iso = Isometry3::from_parts(Translation3::new(q[0], q[1], q[2]), r);
    let q1 = wbos_low::q_from_world(&model, &iso, &joints)?;
    let v1 = wbos_low::v_from_world(
        &model,
        &q1,
        &Vector3::new(0.1, 0.2, 0.0),
        &Vector3::zeros(),
        &[0.0; 8],
    )?;
    let placement = place_foot(
        &FootPlacementSettings::default(),
        &FootPlacementInput {
            p_stance: p_right,
            com,
            com_vel: Vector3::new(0.1, 0.2, 0.0),
            p_torso: Vector3::new(q[0], q[1], q[2]),
            heading: 0.0,
            swing_side: Side::Left,
            t_remaining: 0.25,
            step_time: 0.35,
            step_length: 0.0,
            half_width: 0.1,
            landing_z: p_right.z,
        },
    );
    let swing = swing_target(
        &SwingSettings::default(),
        &p_left,
        &placement.target,
        0.1,
        0.35,
    );
    let targets = TaskTargets {
        com_height: ScalarTarget::hold(com.z),
        swing_foot: swing,
        ..TaskTargets::default()
    };
    let out = wbos.compute(&q1, &v1, Support::Right, &targets);
    println!(
        "single support: foothold {:.3?} m, status {:?}, tau {:.2?} N·m, task errors {:.3?}",
        placement.target.as_slice(),
        out.status,
        out.tau.as_slice(),
        &out.task_error[..out.n_tasks]
    );
    Ok(())
}
