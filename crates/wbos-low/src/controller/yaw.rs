//! The yaw tasks of a biped with hip-yaw joints ([`super::WbosSettings::yaw_tasks`]).
//!
//! Without hip yaw only the feet's yaw friction holds the torso's heading, and no joint can turn it; with hip
//! yaw the WBOS can steer it. With the setting on:
//!
//! - **Contact.** Each stance foot's yaw rate is a constraint besides its contact point's velocity: the row
//!   `ω_z = e_zᵀ J_ω,foot v` (world z of the foot link's angular velocity) joins `J_c`, with drift
//!   `e_zᵀ J̇_ω v`. The sole's yaw friction holds the foot's yaw; without the row the model's stance leg
//!   would spin freely about its contact under the hip-yaw torque, which the real foot does not.
//! - **Torso yaw** (single support; double support already has it): the torso's world-z angular velocity
//!   `ω_z = (R_world_torso)_{z,·} ω_torso`, error `e = wrap(ψ_des − ψ)` with ψ the ZYX yaw, rate error
//!   `ė = ψ̇_des − ω_z`, feedback `u = ψ̈_des + K_p e + K_d ė` (Eq. 44) with the `torso_yaw` gains. The
//!   drift `J̇ v` of this row is 0: `d/dt (R ω) = R ω̇` because `Ṙ ω = R [ω]× ω = 0`.
//! - **Swing-foot yaw** (single support): the swing foot's world-z angular velocity, error
//!   `wrap(ψ_des − ψ_foot)`, drift `e_zᵀ J̇_ω v`, with the `swing_foot_yaw` gains. It fixes the swing leg's
//!   rotation about its hip–foot line, which the foot's position leaves free, so the sole lands along the
//!   step's heading.
//!
//! ω_z is the yaw rate ψ̇ of a level body (roll and pitch near 0), as for the double-support yaw task.

use nalgebra::DVector;

use super::{WbosController, wrap_angle};
use crate::dynamics::link_rotation;
use crate::model::LinkId;
use crate::tasks::{TaskTargets, roll_pitch_yaw};

impl WbosController {
    /// Row `row` of the contact Jacobian: the yaw rate of the stance foot whose 6 × nv Jacobian is in
    /// `jfoot` (its angular z row), with drift `jdv_yaw` = `e_zᵀ J̇_ω v` [rad/s²].
    pub(super) fn hold_foot_yaw(&mut self, row: usize, jdv_yaw: f64) {
        for c in 0..self.model.nv() {
            self.jc[(row, c)] = self.jfoot[(5, c)];
        }
        self.jc_dot_v[row] = jdv_yaw;
    }

    /// Task row `m`: the torso's yaw, its world-z angular velocity `(R_world_torso)_{z,·} ω_torso` against the
    /// `torso_yaw` target (error wrapped to (−π, π]); `yaw` `[rad]` and `omega_z` [rad/s] are the torso's. Its
    /// drift `J̇ v` is 0 (module docs). Used in double support always and in single support by the yaw tasks.
    pub(super) fn torso_yaw_task(
        &mut self,
        m: usize,
        targets: &TaskTargets,
        yaw: f64,
        omega_z: f64,
    ) {
        let r_torso = self.data.base_pose().rot;
        for c in 0..self.model.nv() {
            self.jt[(m, c)] = if (3..6).contains(&c) {
                r_torso[(2, c - 3)]
            } else {
                0.0
            };
        }
        let t = targets.torso_yaw;
        let gains = self.settings.gains.torso_yaw;
        self.set_task(
            m,
            0.0,
            wrap_angle(t.pos - yaw),
            t.vel - omega_z,
            t.acc,
            gains,
        );
    }

    /// Appends the torso-yaw and swing-foot-yaw tasks at rows `m`, `m + 1`; `jfoot` holds the swing foot's
    /// Jacobian and `jdv_yaw` its angular z drift [rad/s²]; `yaw` `[rad]` and `omega_z` [rad/s] are the torso's.
    /// Returns the number of tasks after them.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn yaw_tasks(
        &mut self,
        m: usize,
        v: &DVector<f64>,
        swing: LinkId,
        jdv_yaw: f64,
        targets: &TaskTargets,
        yaw: f64,
        omega_z: f64,
    ) -> usize {
        let nv = self.model.nv();
        let gains = self.settings.gains;
        self.torso_yaw_task(m, targets, yaw, omega_z);
        let f = m + 1;
        for c in 0..nv {
            self.jt[(f, c)] = self.jfoot[(5, c)];
        }
        let foot_rate = self.row_dot_v(f, v);
        // A link that is in the model (the controller checked it at construction) always has a rotation.
        let foot_yaw = link_rotation(&self.model, &self.data, swing)
            .map(|r| roll_pitch_yaw(&r).2)
            .unwrap_or(yaw);
        let t = targets.swing_foot_yaw;
        self.set_task(
            f,
            jdv_yaw,
            wrap_angle(t.pos - foot_yaw),
            t.vel - foot_rate,
            t.acc,
            gains.swing_foot_yaw,
        );
        f + 1
    }
}
