//! The sensed state of the plant (biped-sim) → the controller's generalized coordinates (wbos-low).
//!
//! biped-sim reports the torso (floating base) in the world frame: origin position, orientation
//! world ← torso, linear velocity of the torso frame origin and angular velocity, both in world
//! axes. wbos-low uses
//! `q = [p_world_base (3), quaternion world ← base (x, y, z, w) (4), joints (n)]` and
//! `v = [v_base_lin in the BASE frame (3), ω_base in the BASE frame (3), joint velocities (n)]`
//! (Pinocchio's local convention). Both order the joints the same way (depth-first pre-order of
//! the URDF tree), so only the base needs converting:
//! `v_lin = Rᵀ v_world_origin`, `ω = Rᵀ ω_world`.

use biped_sim::Sensed;
use nalgebra::DVector;

/// A length mismatch between the sensed state and the coordinate vectors.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ConvertError {
    /// `q` or `v` does not have `7 + n` / `6 + n` entries for the `n` sensed joints.
    #[error("{what} has {got} entries, expected {expected} for {joints} sensed joints")]
    Length {
        /// "q" or "v".
        what: &'static str,
        /// Required length.
        expected: usize,
        /// Given length.
        got: usize,
        /// Number of sensed joints.
        joints: usize,
    },
    /// The sensed joint position and velocity vectors differ in length.
    #[error("sensed state has {positions} joint positions but {velocities} joint velocities")]
    Inconsistent {
        /// Number of joint positions.
        positions: usize,
        /// Number of joint velocities.
        velocities: usize,
    },
}

/// Writes the sensed state into `q` (length `7 + n`) and `v` (length `6 + n`); no allocation.
pub fn sensed_to_qv_into(
    sensed: &Sensed,
    q: &mut DVector<f64>,
    v: &mut DVector<f64>,
) -> Result<(), ConvertError> {
    let n = sensed.joint_positions.len();
    if sensed.joint_velocities.len() != n {
        return Err(ConvertError::Inconsistent {
            positions: n,
            velocities: sensed.joint_velocities.len(),
        });
    }
    for (what, vec, expected) in [("q", &*q, 7 + n), ("v", &*v, 6 + n)] {
        if vec.len() != expected {
            return Err(ConvertError::Length {
                what,
                expected,
                got: vec.len(),
                joints: n,
            });
        }
    }
    let r = &sensed.q_world_torso;
    q.fixed_rows_mut::<3>(0).copy_from(&sensed.p_world_torso);
    let quat = r.quaternion();
    q[3] = quat.i;
    q[4] = quat.j;
    q[5] = quat.k;
    q[6] = quat.w;
    q.rows_mut(7, n).copy_from_slice(&sensed.joint_positions);
    v.fixed_rows_mut::<3>(0)
        .copy_from(&r.inverse_transform_vector(&sensed.v_world_torso));
    v.fixed_rows_mut::<3>(3)
        .copy_from(&r.inverse_transform_vector(&sensed.w_world_torso));
    v.rows_mut(6, n).copy_from_slice(&sensed.joint_velocities);
    Ok(())
}

/// Allocating convenience around [`sensed_to_qv_into`]: returns `(q, v)`.
pub fn sensed_to_qv(sensed: &Sensed) -> Result<(DVector<f64>, DVector<f64>), ConvertError> {
    let n = sensed.joint_positions.len();
    let mut q = DVector::zeros(7 + n);
    let mut v = DVector::zeros(6 + n);
    sensed_to_qv_into(sensed, &mut q, &mut v)?;
    Ok((q, v))
}

/// The actuated torques (one per actuated joint, in joint order) from a full vector of joint
/// torques `tau_joints` (one per moving joint), with the actuated mask of
/// [`biped_sim::Plant::joint_info`]. Writes into `out`, whose length must be the actuated count.
pub fn actuated_torques_into(
    tau_joints: &[f64],
    actuated: &[bool],
    out: &mut [f64],
) -> Result<(), ConvertError> {
    if tau_joints.len() != actuated.len() {
        return Err(ConvertError::Length {
            what: "joint torques",
            expected: actuated.len(),
            got: tau_joints.len(),
            joints: actuated.len(),
        });
    }
    let n_act = actuated.iter().filter(|a| **a).count();
    if out.len() != n_act {
        return Err(ConvertError::Length {
            what: "actuated torques",
            expected: n_act,
            got: out.len(),
            joints: actuated.len(),
        });
    }
    let actuated_tau = tau_joints.iter().zip(actuated).filter(|(_, a)| **a);
    for (slot, (t, _)) in out.iter_mut().zip(actuated_tau) {
        *slot = *t;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{UnitQuaternion, Vector3};

    fn sensed() -> Sensed {
        let mut s = biped_sim::RapierBiped::from_urdf_path(
            &crate::workspace_root().join("robots/biped.urdf"),
            biped_sim::SimSettings::default(),
            &biped_sim::World::empty(),
            &biped_sim::InitialState::biped_in_air(1.0),
        )
        .map(|p| biped_sim::Plant::sensed(&p).clone())
        .expect("biped builds");
        s.q_world_torso = UnitQuaternion::from_euler_angles(0.1, -0.2, 0.7);
        s.v_world_torso = Vector3::new(0.3, -0.1, 0.2);
        s.w_world_torso = Vector3::new(-0.4, 0.5, 0.6);
        s.joint_velocities = (0..8).map(|i| i as f64 * 0.1).collect();
        s
    }

    #[test]
    fn base_velocities_are_rotated_into_the_base_frame() {
        let s = sensed();
        let (q, v) = sensed_to_qv(&s).expect("lengths match");
        let quat =
            UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(q[6], q[3], q[4], q[5]));
        assert!(quat.angle_to(&s.q_world_torso) < 1e-12);
        // Rotating back gives the world-frame twist.
        let v_world = quat * Vector3::new(v[0], v[1], v[2]);
        let w_world = quat * Vector3::new(v[3], v[4], v[5]);
        assert!((v_world - s.v_world_torso).norm() < 1e-12, "{v_world:?}");
        assert!((w_world - s.w_world_torso).norm() < 1e-12, "{w_world:?}");
        assert_eq!(v.rows(6, 8).as_slice(), s.joint_velocities.as_slice());
        assert_eq!(q.rows(7, 8).as_slice(), s.joint_positions.as_slice());
    }

    #[test]
    fn wrong_lengths_are_errors() {
        let s = sensed();
        let mut q = DVector::zeros(14);
        let mut v = DVector::zeros(14);
        assert!(matches!(
            sensed_to_qv_into(&s, &mut q, &mut v),
            Err(ConvertError::Length {
                what: "q",
                expected: 15,
                got: 14,
                ..
            })
        ));
        let mut out = [0.0; 5];
        assert!(actuated_torques_into(&[0.0; 8], &[true; 8], &mut out).is_err());
    }

    #[test]
    fn actuated_torques_skip_the_passive_joints() {
        let actuated = [true, true, true, false, true, true, true, false];
        let tau: Vec<f64> = (0..8).map(f64::from).collect();
        let mut out = [0.0; 6];
        actuated_torques_into(&tau, &actuated, &mut out).expect("lengths match");
        assert_eq!(out, [0.0, 1.0, 2.0, 4.0, 5.0, 6.0]);
    }
}
