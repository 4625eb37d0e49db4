//! Kinematics of the estimated state, computed once per tick by the WBOS's first half
//! ([`wbos_low::WbosController::prepare`]): the CoM, its velocity ċ = J_com v, the feet's contact points.

use biped_core::Side;
use nalgebra::{DVector, Vector3};
use wbos_low::{FailReason, WbosController};

/// What the stages above the WBOS read of the robot's kinematics, world frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Kinematics {
    /// CoM position `[m]`.
    pub com: Vector3<f64>,
    /// CoM velocity [m/s].
    pub com_vel: Vector3<f64>,
    /// Contact points of the left and right foot ([`Side::index`]) `[m]`.
    pub p_feet: [Vector3<f64>; 2],
}

impl Kinematics {
    /// Prepares the WBOS for the state `(q, v)` and reads the kinematics from it (no allocation).
    ///
    /// # Errors
    /// The WBOS's reason for a state the model cannot take (wrong length, not finite).
    pub fn prepare(
        wbos: &mut WbosController,
        q: &DVector<f64>,
        v: &DVector<f64>,
    ) -> Result<Self, FailReason> {
        let d = wbos.prepare(q, v)?;
        let j = d.com_jacobian();
        let mut com_vel = Vector3::zeros();
        for r in 0..3 {
            com_vel[r] = (0..v.len()).map(|k| j[(r, k)] * v[k]).sum();
        }
        let com = d.com();
        Ok(Self {
            com,
            com_vel,
            p_feet: [
                wbos.foot_position(Side::Left),
                wbos.foot_position(Side::Right),
            ],
        })
    }

    /// The contact point of `side`'s foot `[m]`.
    pub fn foot(&self, side: Side) -> Vector3<f64> {
        self.p_feet[side.index()]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use wbos_low::{DynamicsData, RobotModel, WbosSettings};

    /// The prepared kinematics equal wbos-low's stand-alone functions (a second route through the model):
    /// CoM and ċ = J v from `com_jacobian`, the feet from `point_position`. Tolerance: rounding.
    #[test]
    fn kinematics_agree_with_the_models_own_functions() {
        let model = RobotModel::from_urdf_path(&crate::workspace_root().join("robots/biped.urdf"))
            .expect("model");
        let mut q = model.neutral_q();
        q[2] = 0.8;
        for (i, x) in [0.1, -0.4, 0.7, -0.3, -0.05, -0.3, 0.6, -0.3]
            .iter()
            .enumerate()
        {
            q[7 + i] = *x;
        }
        let v = DVector::from_fn(model.nv(), |i, _| 0.1 * (i as f64 - 6.0));
        let mut wbos = WbosController::new(&model, WbosSettings::default()).expect("wbos");
        let k = Kinematics::prepare(&mut wbos, &q, &v).expect("prepares");
        let mut data = DynamicsData::new(&model);
        let (jc, _) = wbos_low::com_jacobian(&model, &mut data, &q, &v).expect("jacobian");
        let want = jc * &v;
        assert!(
            (k.com - data.com()).norm() < 1e-12,
            "{} vs {}",
            k.com,
            data.com()
        );
        assert!(
            (k.com_vel - &want).norm() < 1e-12,
            "{} vs {want}",
            k.com_vel
        );
        wbos_low::forward_kinematics(&model, &mut data, &q).expect("fk");
        for side in Side::BOTH {
            let link = model
                .link_id(&format!("{}_foot", side.name()))
                .expect("foot");
            let p =
                wbos_low::point_position(&model, &data, link, &Vector3::zeros()).expect("point");
            assert!(
                (k.foot(side) - p).norm() < 1e-12,
                "{side:?}: {} vs {p}",
                k.foot(side)
            );
        }
    }
}
