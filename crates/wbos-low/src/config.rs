//! The configuration space: `q ⊕ v·dt` on SE(3) × ℝⁿ, and conversions between the generalized coordinates and
//! world-frame base quantities (what a simulator reports). Layout: see the crate docs.

use nalgebra::{DVector, Isometry3, Matrix3, Quaternion, Translation3, UnitQuaternion, Vector3};

use crate::error::DynamicsError;
use crate::model::RobotModel;
use crate::spatial::skew;

/// Checks the length of `q` and the base quaternion; returns the unit quaternion world ← base.
pub fn base_rotation(
    model: &RobotModel,
    q: &DVector<f64>,
) -> Result<UnitQuaternion<f64>, DynamicsError> {
    check_len("q", model.nq(), q.len())?;
    let quat = Quaternion::new(q[6], q[3], q[4], q[5]);
    let n = quat.norm();
    if !(n.is_finite() && n > 1e-9) {
        return Err(DynamicsError::InvalidQuaternion {
            quat: [q[3], q[4], q[5], q[6]],
        });
    }
    Ok(UnitQuaternion::new_unchecked(quat / n))
}

pub(crate) fn check_len(
    what: &'static str,
    expected: usize,
    got: usize,
) -> Result<(), DynamicsError> {
    if expected == got {
        Ok(())
    } else {
        Err(DynamicsError::DimensionMismatch {
            what,
            expected,
            got,
        })
    }
}

/// Pose of the base in the world, `iso_world_base`, read from `q`.
pub fn base_pose(model: &RobotModel, q: &DVector<f64>) -> Result<Isometry3<f64>, DynamicsError> {
    let r = base_rotation(model, q)?;
    Ok(Isometry3::from_parts(
        Translation3::new(q[0], q[1], q[2]),
        r,
    ))
}

/// Builds `q` from the base pose in the world and the joint positions [rad or m].
pub fn q_from_world(
    model: &RobotModel,
    iso_world_base: &Isometry3<f64>,
    joint_positions: &[f64],
) -> Result<DVector<f64>, DynamicsError> {
    check_len("joint positions", model.n_joints(), joint_positions.len())?;
    let mut q = DVector::zeros(model.nq());
    let t = iso_world_base.translation.vector;
    let r = iso_world_base.rotation.quaternion();
    q.fixed_rows_mut::<3>(0).copy_from(&t);
    q[3] = r.i;
    q[4] = r.j;
    q[5] = r.k;
    q[6] = r.w;
    q.rows_mut(7, model.n_joints())
        .copy_from_slice(joint_positions);
    Ok(q)
}

/// Builds `v` from the world-frame twist of the base: `v_world_base_lin` is the velocity of the base origin
/// [m/s] and `w_world_base` the angular velocity [rad/s], both in world axes; joint velocities follow.
pub fn v_from_world(
    model: &RobotModel,
    q: &DVector<f64>,
    v_world_base_lin: &Vector3<f64>,
    w_world_base: &Vector3<f64>,
    joint_velocities: &[f64],
) -> Result<DVector<f64>, DynamicsError> {
    let r = base_rotation(model, q)?;
    check_len("joint velocities", model.n_joints(), joint_velocities.len())?;
    let mut v = DVector::zeros(model.nv());
    v.fixed_rows_mut::<3>(0)
        .copy_from(&r.inverse_transform_vector(v_world_base_lin));
    v.fixed_rows_mut::<3>(3)
        .copy_from(&r.inverse_transform_vector(w_world_base));
    v.rows_mut(6, model.n_joints())
        .copy_from_slice(joint_velocities);
    Ok(v)
}

/// World-frame twist of the base from `v`: (velocity of the base origin [m/s], angular velocity [rad/s]).
pub fn world_twist_of_base(
    model: &RobotModel,
    q: &DVector<f64>,
    v: &DVector<f64>,
) -> Result<(Vector3<f64>, Vector3<f64>), DynamicsError> {
    let r = base_rotation(model, q)?;
    check_len("v", model.nv(), v.len())?;
    Ok((
        r * v.fixed_rows::<3>(0).into_owned(),
        r * v.fixed_rows::<3>(3).into_owned(),
    ))
}

/// World-frame acceleration of the base from `(q, v, a)`: (classical acceleration of the base origin
/// `p̈` [m/s²], angular acceleration [rad/s²]). Since `v_lin = Rᵀ ṗ`, `p̈ = R (a_lin + ω × v_lin)`.
pub fn world_acceleration_of_base(
    model: &RobotModel,
    q: &DVector<f64>,
    v: &DVector<f64>,
    a: &DVector<f64>,
) -> Result<(Vector3<f64>, Vector3<f64>), DynamicsError> {
    let r = base_rotation(model, q)?;
    check_len("v", model.nv(), v.len())?;
    check_len("a", model.nv(), a.len())?;
    let vl: Vector3<f64> = v.fixed_rows::<3>(0).into_owned();
    let w: Vector3<f64> = v.fixed_rows::<3>(3).into_owned();
    let al: Vector3<f64> = a.fixed_rows::<3>(0).into_owned();
    let aw: Vector3<f64> = a.fixed_rows::<3>(3).into_owned();
    Ok((r * (al + w.cross(&vl)), r * aw))
}

/// The inverse of [`world_acceleration_of_base`] for the base part: writes `a[0..6]` from the world-frame
/// classical acceleration of the base origin [m/s²] and angular acceleration [rad/s²].
pub fn set_base_acceleration_from_world(
    model: &RobotModel,
    q: &DVector<f64>,
    v: &DVector<f64>,
    a_world_base_lin: &Vector3<f64>,
    alpha_world_base: &Vector3<f64>,
    a: &mut DVector<f64>,
) -> Result<(), DynamicsError> {
    let r = base_rotation(model, q)?;
    check_len("v", model.nv(), v.len())?;
    check_len("a", model.nv(), a.len())?;
    let vl: Vector3<f64> = v.fixed_rows::<3>(0).into_owned();
    let w: Vector3<f64> = v.fixed_rows::<3>(3).into_owned();
    let al = r.inverse_transform_vector(a_world_base_lin) - w.cross(&vl);
    a.fixed_rows_mut::<3>(0).copy_from(&al);
    a.fixed_rows_mut::<3>(3)
        .copy_from(&r.inverse_transform_vector(alpha_world_base));
    Ok(())
}

/// `q ⊕ v·dt`: the base moves along the SE(3) exponential of its body-frame twist `v[0..6]·dt`; joints by
/// `v[6..]·dt`. Writes into `q_out`.
pub fn integrate_into(
    model: &RobotModel,
    q: &DVector<f64>,
    v: &DVector<f64>,
    dt: f64,
    q_out: &mut DVector<f64>,
) -> Result<(), DynamicsError> {
    let r = base_rotation(model, q)?;
    check_len("v", model.nv(), v.len())?;
    check_len("q_out", model.nq(), q_out.len())?;
    let u: Vector3<f64> = v.fixed_rows::<3>(0) * dt;
    let phi: Vector3<f64> = v.fixed_rows::<3>(3) * dt;
    let th = phi.norm();
    let k = skew(&phi);
    // Left Jacobian of SO(3): V = I + (1 − cos θ)/θ² K + (θ − sin θ)/θ³ K² (Taylor series near θ = 0).
    let (c1, c2) = if th < 1e-6 {
        (0.5 - th * th / 24.0, 1.0 / 6.0 - th * th / 120.0)
    } else {
        (
            (1.0 - th.cos()) / (th * th),
            (th - th.sin()) / (th * th * th),
        )
    };
    let vmat = Matrix3::identity() + k * c1 + k * k * c2;
    let dp = r * (vmat * u);
    let r_new = r * UnitQuaternion::from_scaled_axis(phi);
    for i in 0..3 {
        q_out[i] = q[i] + dp[i];
    }
    let qn = r_new.quaternion();
    q_out[3] = qn.i;
    q_out[4] = qn.j;
    q_out[5] = qn.k;
    q_out[6] = qn.w;
    for i in 0..model.n_joints() {
        q_out[7 + i] = q[7 + i] + v[6 + i] * dt;
    }
    Ok(())
}

/// Allocating form of [`integrate_into`].
pub fn integrate(
    model: &RobotModel,
    q: &DVector<f64>,
    v: &DVector<f64>,
    dt: f64,
) -> Result<DVector<f64>, DynamicsError> {
    let mut out = DVector::zeros(model.nq());
    integrate_into(model, q, v, dt, &mut out)?;
    Ok(out)
}
