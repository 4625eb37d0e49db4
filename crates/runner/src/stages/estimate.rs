//! Estimate: the controller's view of the robot state, chosen by the scenario key `estimator`.
//! `"ground_truth"` (the default, [`GroundTruth`]) takes the torso's pose and twist from the plant's true
//! state and the joints from the sensors ([`super::Measurements`]): with perfect sensing it is the identity
//! on the plant's state. `"kinematic_inertial"` ([`KinematicInertial`]) sees nothing but the sensors.

use biped_sim::Sensed;
use nalgebra::{DVector, Vector3};
use serde::{Deserialize, Serialize};

use super::kinematic_inertial::KinematicInertial;
use super::sense::Measurements;
use crate::convert::{ConvertError, sensed_to_qv_into};

/// The scenario key `estimator`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EstimatorKind {
    /// The torso's true state, the sensed joints.
    #[default]
    GroundTruth,
    /// IMU and leg kinematics ([`KinematicInertial`]).
    KinematicInertial,
}

/// A failed estimate.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EstimateError {
    /// The sensed state does not fit the model's coordinates.
    #[error(transparent)]
    Convert(#[from] ConvertError),
    /// The model refused the encoder angles.
    #[error("leg kinematics: {0}")]
    Kinematics(#[from] wbos_low::DynamicsError),
}

/// The estimator of a run.
#[derive(Debug, Clone)]
pub enum Estimator {
    /// `estimator = "ground_truth"`.
    GroundTruth(GroundTruth),
    /// `estimator = "kinematic_inertial"`.
    KinematicInertial(Box<KinematicInertial>),
}

impl Estimator {
    /// The estimate of this tick from the plant's true state `truth` (read by the ground-truth estimator
    /// only) and the measurements `m`, `dt` `[s]` after the last one.
    ///
    /// # Errors
    /// [`EstimateError`] for a state that does not fit the model.
    pub fn update(
        &mut self,
        truth: &Sensed,
        m: &Measurements,
        dt: f64,
    ) -> Result<&Estimate, EstimateError> {
        match self {
            Self::GroundTruth(g) => Ok(g.update_with(truth, m)?),
            Self::KinematicInertial(k) => Ok(k.update(m, dt)?),
        }
    }

    /// The last estimate.
    pub fn estimate(&self) -> &Estimate {
        match self {
            Self::GroundTruth(g) => g.estimate(),
            Self::KinematicInertial(k) => k.estimate(),
        }
    }
}

/// The estimated state of one tick.
#[derive(Debug, Clone, PartialEq)]
pub struct Estimate {
    /// Time of the state `[s]`.
    pub t: f64,
    /// Generalized coordinates (wbos-low layout: base pose, then joints).
    pub q: DVector<f64>,
    /// Generalized velocities (base twist in the base frame, then joints).
    pub v: DVector<f64>,
    /// Torso (base) origin, world frame `[m]`.
    pub p_world_torso: Vector3<f64>,
    /// Torso roll, pitch, yaw (ZYX Euler angles of world ← torso) `[rad]`.
    pub rpy_torso: [f64; 3],
    /// Linear velocity of the torso origin, world axes `[m/s]`.
    pub v_world_torso: Vector3<f64>,
}

/// The ground-truth estimator: copies the sensed state into the controller's coordinates (no allocation).
#[derive(Debug, Clone)]
pub struct GroundTruth {
    est: Estimate,
}

impl GroundTruth {
    /// An estimator for a model of `nq` coordinates and `nv` velocities.
    pub fn new(nq: usize, nv: usize) -> Self {
        Self {
            est: Estimate {
                t: 0.0,
                q: DVector::zeros(nq),
                v: DVector::zeros(nv),
                p_world_torso: Vector3::zeros(),
                rpy_torso: [0.0; 3],
                v_world_torso: Vector3::zeros(),
            },
        }
    }

    /// The last estimate.
    pub fn estimate(&self) -> &Estimate {
        &self.est
    }

    /// The estimate of the sensed state.
    ///
    /// # Errors
    /// [`ConvertError`] when the sensed joints do not match the model's coordinates.
    pub fn update(&mut self, sensed: &Sensed) -> Result<&Estimate, ConvertError> {
        sensed_to_qv_into(sensed, &mut self.est.q, &mut self.est.v)?;
        self.est.t = sensed.time;
        self.est.p_world_torso = sensed.p_world_torso;
        self.est.v_world_torso = sensed.v_world_torso;
        let (roll, pitch, yaw) = sensed.q_world_torso.euler_angles();
        self.est.rpy_torso = [roll, pitch, yaw];
        Ok(&self.est)
    }

    /// The torso's state from `truth`, the joints from the measurements `m` (with perfect sensing, the
    /// same as [`Self::update`]).
    ///
    /// # Errors
    /// [`ConvertError`] when the sensed joints do not match the model's coordinates.
    pub fn update_with(
        &mut self,
        truth: &Sensed,
        m: &Measurements,
    ) -> Result<&Estimate, ConvertError> {
        self.update(truth)?;
        let n = truth.joint_positions.len();
        if m.joint_positions.len() != n || m.joint_velocities.len() != n {
            return Err(ConvertError::Inconsistent {
                positions: m.joint_positions.len(),
                velocities: m.joint_velocities.len(),
            });
        }
        self.est
            .q
            .rows_mut(7, n)
            .copy_from_slice(&m.joint_positions);
        self.est
            .v
            .rows_mut(6, n)
            .copy_from_slice(&m.joint_velocities);
        Ok(&self.est)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use biped_sim::Plant;
    use nalgebra::UnitQuaternion;

    fn sensed() -> Sensed {
        let plant = biped_sim::RapierBiped::from_urdf_path(
            &crate::workspace_root().join("robots/biped.urdf"),
            biped_sim::SimSettings::default(),
            &biped_sim::World::empty(),
            &biped_sim::InitialState::biped_in_air(1.0),
        )
        .expect("biped builds");
        let mut s = plant.sensed().clone();
        s.time = 0.25;
        s.q_world_torso = UnitQuaternion::from_euler_angles(0.1, -0.2, 0.7);
        s
    }

    /// The ground truth is passed through: the time, the torso's pose and its Euler angles, the joints.
    #[test]
    fn ground_truth_passes_the_sensed_state_through() {
        let s = sensed();
        let mut g = GroundTruth::new(15, 14);
        let e = g.update(&s).expect("lengths match");
        assert_eq!(e.t, 0.25);
        assert_eq!(e.p_world_torso, s.p_world_torso);
        let [r, p, y] = e.rpy_torso;
        assert!((r - 0.1).abs() < 1e-12 && (p + 0.2).abs() < 1e-12 && (y - 0.7).abs() < 1e-12);
        assert_eq!(e.q.rows(7, 8).as_slice(), s.joint_positions.as_slice());
    }

    #[test]
    fn a_model_of_another_size_is_an_error() {
        let mut g = GroundTruth::new(14, 14);
        assert!(g.update(&sensed()).is_err());
    }
}
