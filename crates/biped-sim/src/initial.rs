//! [`InitialState`]: where the robot starts.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

/// The initial configuration: torso pose, joint angles, and how the base is held.
#[derive(Debug, Clone, PartialEq)]
pub struct InitialState {
    /// Pose of the torso (root link) frame in the world. With `feet_on_ground`, its z is replaced.
    pub iso_world_torso: Isometry3<f64>,
    /// Positions of all moving joints, in the plant's joint order `[rad]`.
    pub joint_positions: Vec<f64>,
    /// Lower the robot (change the torso z) until the lowest point of the foot collision shapes
    /// touches the ground plane.
    pub feet_on_ground: bool,
    /// Hold the torso fixed in the world (a fixed-base robot, e.g. hung from a stand).
    pub fixed_base: bool,
    /// Initial linear velocity of the torso frame origin, world axes `[m/s]` (ignored with a
    /// fixed base).
    pub v_world_torso: Vector3<f64>,
    /// Initial angular velocity of the torso, world axes `[rad/s]` (ignored with a fixed base).
    pub w_world_torso: Vector3<f64>,
    /// Initial joint velocities in joint order `[rad/s]`; empty means all zero.
    pub joint_velocities: Vec<f64>,
}

impl InitialState {
    /// The biped's nominal stance (docs/robot.md): hip roll 0, hip pitch −0.35, knee 0.70,
    /// ankle −0.35 rad on both legs, torso upright at the world origin, feet on the ground.
    /// Assumes the joint order of `robots/biped.urdf`.
    pub fn biped_standing() -> Self {
        let leg = [0.0, -0.35, 0.70, -0.35];
        Self {
            iso_world_torso: Isometry3::identity(),
            joint_positions: leg.iter().chain(leg.iter()).copied().collect(),
            feet_on_ground: true,
            fixed_base: false,
            v_world_torso: Vector3::zeros(),
            w_world_torso: Vector3::zeros(),
            joint_velocities: Vec::new(),
        }
    }

    /// The same stance with the torso at height `z` `[m]` and the base free (in the air when `z`
    /// is above the standing height, 0.762 m).
    pub fn biped_in_air(z: f64) -> Self {
        Self {
            iso_world_torso: Isometry3::from_parts(
                Translation3::new(0.0, 0.0, z),
                UnitQuaternion::identity(),
            ),
            feet_on_ground: false,
            ..Self::biped_standing()
        }
    }
}
