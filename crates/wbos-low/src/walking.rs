//! [`WalkingController`]: the state machine, foot placement (Eq. 45) and swing trajectory around the
//! [`WbosController`]. Feed it the state, the sensed foot contacts and a [`WalkingCommand`] each tick.

use nalgebra::{DVector, Vector3};

use crate::WholeBodyController;
use crate::controller::{ControllerError, Stance, WbosController, WbosOutput, WbosSettings};
use crate::dynamics::{DynamicsData, com_jacobian, point_position, point_velocity};
use crate::foot_placement::{
    FootPlacement, FootPlacementInput, FootPlacementSettings, Side, place_foot,
};
use crate::model::RobotModel;
use crate::swing::{SwingSettings, swing_target};
use crate::tasks::{ScalarTarget, TaskTargets, yaw_rotation};
use crate::walking_fsm::{FootContacts, FsmEvent, FsmSettings, Phase, WalkingStateMachine};

/// Settings of the walking controller (one struct per component inside).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct WalkingSettings {
    /// The WBOS controller.
    pub wbos: WbosSettings,
    /// The state machine.
    pub fsm: FsmSettings,
    /// Foot placement.
    pub placement: FootPlacementSettings,
    /// Swing trajectory.
    pub swing: SwingSettings,
}

/// What the upper levels ask for at one tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WalkingCommand {
    /// Time [s].
    pub time: f64,
    /// Keep stepping (false: stop in double support at the next touchdown).
    pub walking: bool,
    /// CoM height target (from the mid level) [m].
    pub com_height: ScalarTarget,
    /// Torso roll target [rad].
    pub torso_roll: ScalarTarget,
    /// Torso pitch target [rad].
    pub torso_pitch: ScalarTarget,
    /// Heading: desired torso yaw, and the frame of step length and width [rad].
    pub heading: f64,
    /// Nominal step time `T` [s].
    pub step_time: f64,
    /// Planned step length ℓ [m].
    pub step_length: f64,
    /// Planned half step width d [m].
    pub half_width: f64,
    /// Height of the contact point when a foot is on the ground (ground height + ankle height) [m].
    pub landing_z: f64,
}

/// The walking controller.
#[derive(Debug, Clone)]
pub struct WalkingController {
    settings: WalkingSettings,
    wbos: WbosController,
    fsm: WalkingStateMachine,
    data: DynamicsData,
    p_lift: Vector3<f64>,
    placement: Option<FootPlacement>,
    last_event: FsmEvent,
}

impl WalkingController {
    /// Builds the controller; the state machine starts in double support at `t0` [s].
    pub fn new(
        model: &RobotModel,
        settings: WalkingSettings,
        t0: f64,
    ) -> Result<Self, ControllerError> {
        settings.fsm.validate().map_err(ControllerError::Settings)?;
        settings
            .placement
            .validate()
            .map_err(ControllerError::Settings)?;
        settings
            .swing
            .validate()
            .map_err(ControllerError::Settings)?;
        Ok(Self {
            wbos: WbosController::new(model, settings.wbos.clone())?,
            fsm: WalkingStateMachine::new(settings.fsm, t0),
            data: DynamicsData::new(model),
            p_lift: Vector3::zeros(),
            placement: None,
            last_event: FsmEvent::None,
            settings,
        })
    }

    /// The inner WBOS controller.
    pub fn wbos(&self) -> &WbosController {
        &self.wbos
    }

    /// The current phase.
    pub fn phase(&self) -> Phase {
        self.fsm.phase()
    }

    /// The event of the last tick.
    pub fn last_event(&self) -> FsmEvent {
        self.last_event
    }

    /// The foot placement of the last swing tick.
    pub fn placement(&self) -> Option<&FootPlacement> {
        self.placement.as_ref()
    }

    /// Completed steps.
    pub fn steps(&self) -> usize {
        self.fsm.steps()
    }

    /// One tick.
    pub fn step(
        &mut self,
        q: &DVector<f64>,
        v: &DVector<f64>,
        contacts: FootContacts,
        cmd: &WalkingCommand,
    ) -> &WbosOutput {
        let model = self.wbos.model();
        let cp = self.settings.wbos.contact_point;
        let (lf, rf) = (self.wbos.foot_link(true), self.wbos.foot_link(false));
        let Ok((jc, _)) = com_jacobian(model, &mut self.data, q, v) else {
            // Invalid state: let the WBOS report it.
            return self
                .wbos
                .compute(q, v, self.fsm.stance(), &TaskTargets::default());
        };
        // ċ = J_com v without a temporary vector.
        let mut com_vel = Vector3::zeros();
        for c in 0..v.len() {
            for r in 0..3 {
                com_vel[r] += jc[(r, c)] * v[c];
            }
        }
        let com = self.data.com();
        let foot = |data: &DynamicsData, side: Side| {
            let link = if side == Side::Left { lf } else { rf };
            (
                point_position(model, data, link, &cp).unwrap_or_default(),
                point_velocity(model, data, link, &cp).unwrap_or_default(),
            )
        };
        let swing_desc = match self.fsm.phase() {
            Phase::Swing { side, .. } => foot(&self.data, side).1.z < 0.0,
            Phase::DoubleSupport { .. } => false,
        };
        self.fsm.set_walking(cmd.walking);
        let event = self.fsm.update(cmd.time, contacts, swing_desc);
        self.last_event = event;
        if event != FsmEvent::None
            && let Phase::Swing { side, .. } = self.fsm.phase()
        {
            self.p_lift = foot(&self.data, side).0;
        }
        let mut targets = TaskTargets {
            com_height: cmd.com_height,
            torso_roll: cmd.torso_roll,
            torso_pitch: cmd.torso_pitch,
            torso_yaw: ScalarTarget::hold(cmd.heading),
            ..TaskTargets::default()
        };
        match self.fsm.phase() {
            Phase::Swing { side, since } => {
                let elapsed = cmd.time - since;
                let p_stance = foot(&self.data, side.other()).0;
                let placement = place_foot(
                    &self.settings.placement,
                    &FootPlacementInput {
                        p_stance,
                        com,
                        com_vel,
                        p_torso: self.data.base_pose().trans,
                        heading: cmd.heading,
                        swing_side: side,
                        t_remaining: (cmd.step_time - elapsed).max(0.0),
                        step_time: cmd.step_time,
                        step_length: cmd.step_length,
                        half_width: cmd.half_width,
                        landing_z: cmd.landing_z,
                    },
                );
                targets.swing_foot = swing_target(
                    &self.settings.swing,
                    &self.p_lift,
                    &placement.target,
                    elapsed,
                    cmd.step_time,
                );
                self.placement = Some(placement);
            }
            Phase::DoubleSupport { .. } => {
                // Keep the CoM midway between the feet, laterally in the heading frame.
                let rz = yaw_rotation(cmd.heading);
                let mid = 0.5 * (foot(&self.data, Side::Left).0 + foot(&self.data, Side::Right).0);
                targets.com_lateral = ScalarTarget::hold((rz.transpose() * mid).y);
            }
        }
        self.wbos.compute(q, v, self.fsm.stance(), &targets)
    }
}

impl WholeBodyController for WbosController {
    type Contact = Stance;
    type Targets = TaskTargets;
    type Output = WbosOutput;

    fn compute(
        &mut self,
        q: &DVector<f64>,
        v: &DVector<f64>,
        contact: &Stance,
        targets: &TaskTargets,
    ) -> &WbosOutput {
        WbosController::compute(self, q, v, *contact, targets)
    }
}

impl WholeBodyController for WalkingController {
    type Contact = FootContacts;
    type Targets = WalkingCommand;
    type Output = WbosOutput;

    fn compute(
        &mut self,
        q: &DVector<f64>,
        v: &DVector<f64>,
        contact: &FootContacts,
        targets: &WalkingCommand,
    ) -> &WbosOutput {
        self.step(q, v, *contact, targets)
    }
}
