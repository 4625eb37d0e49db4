//! What the logs and the summary read of the plant's true state when the controller does not see it: the
//! true CoM and its velocity (the model's, at the plant's true `q, v`) and the true torso state.

use biped_sim::Sensed;
use nalgebra::DVector;
use wbos_low::{DynamicsData, RobotModel};

use crate::convert::sensed_to_qv_into;
use crate::record::BaseState;
use crate::stages::Estimate;

/// The true CoM of the plant's state, on the controller's model.
#[derive(Debug, Clone)]
pub(super) struct TrueCom {
    model: RobotModel,
    data: DynamicsData,
    q: DVector<f64>,
    v: DVector<f64>,
}

impl TrueCom {
    pub(super) fn new(model: &RobotModel) -> Self {
        Self {
            data: DynamicsData::new(model),
            q: DVector::zeros(model.nq()),
            v: DVector::zeros(model.nv()),
            model: model.clone(),
        }
    }

    /// CoM `[m]` and its velocity ċ = J_com v `[m/s]` of `truth`, world frame (`None` for a state that does
    /// not fit the model).
    pub(super) fn of(&mut self, truth: &Sensed) -> Option<([f64; 3], [f64; 3])> {
        sensed_to_qv_into(truth, &mut self.q, &mut self.v).ok()?;
        let (j, _) = wbos_low::com_jacobian(&self.model, &mut self.data, &self.q, &self.v).ok()?;
        let mut cd = [0.0; 3];
        for (r, c) in cd.iter_mut().enumerate() {
            *c = (0..self.v.len()).map(|k| j[(r, k)] * self.v[k]).sum();
        }
        let c = self.data.com();
        Some(([c.x, c.y, c.z], cd))
    }
}

/// The torso's state of the plant's true state.
pub(super) fn base_of_truth(s: &Sensed) -> BaseState {
    let (r, p, y) = s.q_world_torso.euler_angles();
    BaseState {
        p: s.p_world_torso.into(),
        rpy: [r, p, y],
        v: s.v_world_torso.into(),
    }
}

/// The torso's state of an estimate.
pub(super) fn base_of_estimate(e: &Estimate) -> BaseState {
    BaseState {
        p: e.p_world_torso.into(),
        rpy: e.rpy_torso,
        v: e.v_world_torso.into(),
    }
}

impl<P: biped_sim::Plant> super::ClosedLoop<P> {
    /// The plant, mutably, between ticks: for a plant whose state its owner sets from outside each tick
    /// (the Python bindings' external plant, driven by the user's own simulator). Changing a simulating
    /// plant's state here is a teleport the loop does not know of.
    pub fn plant_mut(&mut self) -> &mut P {
        &mut self.plant
    }
}
