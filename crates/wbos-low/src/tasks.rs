//! The operational-space tasks of Eq. 43–44 and their feedback `u = ẍ_des + K_p e + K_d ė`.
//!
//! Task coordinates (rows of `J_walking`, Eq. 43, in the order of Eq. 44):
//! - `z_com`: CoM height in the world `[m]`;
//! - torso pitch and roll: the torso's angular velocity about the y and x axes of the **heading frame** (world
//!   frame turned by the torso's current yaw about z, frozen over the tick) [rad/s]; the errors are the y and
//!   x components, in that frame, of the rotation vector `log(R_des R_torsoᵀ)`, where `R_des` has the torso's
//!   current yaw and the desired pitch and roll (ZYX angles);
//! - swing foot x, y, z: world position of the swing foot's contact point `[m]`.
//!
//! With the yaw tasks of a hip-yaw robot (`WbosSettings::yaw_tasks`, module `controller::yaw`) single
//! support adds torso yaw and swing-foot yaw (world z angular velocities) after the swing foot's position.
//!
//! Double support keeps: CoM height, torso pitch, roll, yaw (world z angular velocity) and the CoM's lateral
//! position along the heading y axis. The CoM's motion along the heading x axis is left passive (with point
//! feet side by side it cannot be actuated: no internal torque changes the angular momentum about the line
//! through the two contacts).

use biped_core::Range;
use nalgebra::{Matrix3, Rotation3, Vector3};

use crate::error::SettingsError;

/// A proportional–derivative gain pair.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Pd {
    /// Stiffness `K_p` [1/s²]. Range [0, 1e5].
    pub kp: f64,
    /// Damping `K_d` [1/s]. Range [0, 1e3].
    pub kd: f64,
}

impl Pd {
    /// New gain pair.
    pub const fn new(kp: f64, kd: f64) -> Self {
        Self { kp, kd }
    }

    /// `K_p e + K_d ė`.
    #[inline]
    pub fn feedback(&self, e: f64, e_dot: f64) -> f64 {
        self.kp * e + self.kd * e_dot
    }

    pub(crate) fn validate(
        &self,
        kp_name: &'static str,
        kd_name: &'static str,
    ) -> Result<(), SettingsError> {
        Range::closed(0.0, 1e5).check(kp_name, self.kp)?;
        Range::closed(0.0, 1e3).check(kd_name, self.kd)?;
        Ok(())
    }
}

/// Task gains (defaults from the reference run of DESIGN.md; the scenario table `[gains]`).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TaskGains {
    /// CoM height. Default 100 / 20.
    pub com_height: Pd,
    /// Torso roll. Default 200 / 30.
    pub torso_roll: Pd,
    /// Torso pitch. Default 200 / 30.
    pub torso_pitch: Pd,
    /// Torso yaw (double support; single support too with the yaw tasks). Default 100 / 20: ω_n = 10 rad/s,
    /// critically damped (K_d = 2 √K_p), slower than roll and pitch (ω_n ≈ 14) because the sole's yaw friction
    /// must carry the reaction.
    pub torso_yaw: Pd,
    /// CoM lateral position (double support only). Default 100 / 20.
    pub com_lateral: Pd,
    /// Swing-foot position, each axis. Default 1500 / 80.
    pub swing_foot: Pd,
    /// Swing-foot yaw (single support with the yaw tasks only). Default 400 / 40: ω_n = 20 rad/s, critically
    /// damped, so the foot turns to the step's heading within about a quarter of a 0.4 s swing (4/ω_n). Like
    /// the others, scale K_p by g/l and K_d by √(g/l) for another leg length l (docs/robot.md).
    pub swing_foot_yaw: Pd,
}

impl Default for TaskGains {
    fn default() -> Self {
        Self {
            com_height: Pd::new(100.0, 20.0),
            torso_roll: Pd::new(200.0, 30.0),
            torso_pitch: Pd::new(200.0, 30.0),
            torso_yaw: Pd::new(100.0, 20.0),
            com_lateral: Pd::new(100.0, 20.0),
            swing_foot: Pd::new(1500.0, 80.0),
            swing_foot_yaw: Pd::new(400.0, 40.0),
        }
    }
}

impl TaskGains {
    /// Checks every gain's range.
    ///
    /// # Errors
    /// [`SettingsError::OutOfRange`] naming the first gain outside its range (`com_height.kp`, …).
    pub fn validate(&self) -> Result<(), SettingsError> {
        self.com_height.validate("com_height.kp", "com_height.kd")?;
        self.torso_roll.validate("torso_roll.kp", "torso_roll.kd")?;
        self.torso_pitch
            .validate("torso_pitch.kp", "torso_pitch.kd")?;
        self.torso_yaw.validate("torso_yaw.kp", "torso_yaw.kd")?;
        self.com_lateral
            .validate("com_lateral.kp", "com_lateral.kd")?;
        self.swing_foot.validate("swing_foot.kp", "swing_foot.kd")?;
        self.swing_foot_yaw
            .validate("swing_foot_yaw.kp", "swing_foot_yaw.kd")
    }
}

/// Desired value, rate and acceleration of a scalar task.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ScalarTarget {
    /// Position [m or rad].
    pub pos: f64,
    /// Rate [m/s or rad/s].
    pub vel: f64,
    /// Feed-forward acceleration [m/s² or rad/s²].
    pub acc: f64,
}

impl ScalarTarget {
    /// A fixed set point.
    pub const fn hold(pos: f64) -> Self {
        Self {
            pos,
            vel: 0.0,
            acc: 0.0,
        }
    }
}

/// Desired position, velocity and acceleration of a point in the world.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointTarget {
    /// Position `[m]`.
    pub pos: Vector3<f64>,
    /// Velocity [m/s].
    pub vel: Vector3<f64>,
    /// Feed-forward acceleration [m/s²].
    pub acc: Vector3<f64>,
}

impl Default for PointTarget {
    fn default() -> Self {
        Self {
            pos: Vector3::zeros(),
            vel: Vector3::zeros(),
            acc: Vector3::zeros(),
        }
    }
}

/// Targets of one tick (Eq. 44). Which ones are used depends on the stance (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TaskTargets {
    /// CoM height in the world `[m]`.
    pub com_height: ScalarTarget,
    /// Torso pitch (ZYX) `[rad]`.
    pub torso_pitch: ScalarTarget,
    /// Torso roll (ZYX) `[rad]`.
    pub torso_roll: ScalarTarget,
    /// Swing-foot contact point in the world (single support only) `[m]`.
    pub swing_foot: PointTarget,
    /// Torso yaw (ZYX) `[rad]` (double support; single support too with the yaw tasks).
    pub torso_yaw: ScalarTarget,
    /// Swing foot's yaw (ZYX of the foot link) `[rad]` (single support with the yaw tasks only).
    pub swing_foot_yaw: ScalarTarget,
    /// CoM position along the heading frame's y axis, `(R_z(ψ)ᵀ p_world_com).y` `[m]` (double support only).
    pub com_lateral: ScalarTarget,
}

/// ZYX angles (roll, pitch, yaw) of a rotation matrix `[rad]`.
pub fn roll_pitch_yaw(r: &Matrix3<f64>) -> (f64, f64, f64) {
    Rotation3::from_matrix_unchecked(*r).euler_angles()
}

/// Rotation about z by `yaw` `[rad]`.
pub fn yaw_rotation(yaw: f64) -> Matrix3<f64> {
    *Rotation3::from_axis_angle(&Vector3::z_axis(), yaw).matrix()
}

/// Orientation error `log(R_des R_torsoᵀ)` in world axes, `R_des` having the torso's yaw and the desired
/// roll and pitch `[rad]`.
pub fn torso_orientation_error(
    r_world_torso: &Matrix3<f64>,
    roll_des: f64,
    pitch_des: f64,
) -> Vector3<f64> {
    let (_, _, yaw) = roll_pitch_yaw(r_world_torso);
    let r_des = Rotation3::from_euler_angles(roll_des, pitch_des, yaw);
    (r_des * Rotation3::from_matrix_unchecked(r_world_torso.transpose())).scaled_axis()
}
