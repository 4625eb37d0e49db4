//! [`WbosController`]: one WBOS tick — dynamics, contact projection (Eq. 40–42), the stacked tasks of Eq. 43–44
//! with their feedback, and the torques of the actuated joints.
//!
//! **Contact point.** The stance contact is the point on the stance foot link at the ankle axis (the foot
//! link origin, 1 cm above the sole in biped.urdf), with 3 constraints (6 in double support). With the small
//! foot resting flat on the ground (as the simulator's box foot does), that point is stationary, and because it
//! lies on the passive ankle's axis the rest of the robot sees exactly a pin at the ankle: the stance foot's
//! own rotation about the ankle decouples (a 0.2 kg pendulum hanging 5 mm below the axis) and no task needs
//! it. Taking the sole point instead would make the foot a 1 cm inverted pendulum between the ground point and
//! the ankle — unstable in the model though not in reality. The swing-foot task uses the same point on the
//! swing foot, whose position does not depend on the swing ankle's angle. Settings allow another point.

use biped_core::{Side, Support};
use nalgebra::{DMatrix, DVector, Vector3};
use thiserror::Error;

use crate::dynamics::{
    DynamicsData, compute_tick_terms, point_jacobian, point_jacobian_dot_v,
    point_jacobian_linear_into, point_position, refresh_gravity,
};
use crate::error::{DynamicsError, SettingsError};
use crate::model::{LinkId, RobotModel};
use crate::projection::{FailReason, Projection, ProjectionInput, ProjectionSettings, SolveStatus};
use crate::tasks::{TaskGains, TaskTargets, roll_pitch_yaw, torso_orientation_error, yaw_rotation};

mod yaw;

/// Which matrix [`WbosController::linear_rows`] writes, and from which row.
#[derive(Clone, Copy)]
enum Rows {
    /// Rows of the contact Jacobian `J_c`.
    Contact(usize),
    /// Rows of the task Jacobian `J`.
    Task(usize),
}

/// The most tasks of one tick: CoM height, torso pitch, roll, swing foot x, y, z, and with the yaw tasks on
/// torso yaw and swing-foot yaw.
pub const MAX_TASKS: usize = 8;

/// Settings of the WBOS controller.
#[derive(Debug, Clone, PartialEq)]
pub struct WbosSettings {
    /// Task gains (Eq. 44 feedback).
    pub gains: TaskGains,
    /// Numerical treatment of the projection.
    pub projection: ProjectionSettings,
    /// Link of the left foot. Default `left_foot`.
    pub left_foot_link: String,
    /// Link of the right foot. Default `right_foot`.
    pub right_foot_link: String,
    /// Contact point in the foot link frame `[m]`. Default (0, 0, 0): the ankle axis (see the module docs).
    pub contact_point: Vector3<f64>,
    /// Clamp torques to the URDF effort limits (reported in the status). Default true.
    pub clamp_to_effort: bool,
    /// The yaw tasks of a robot with hip-yaw joints (module `yaw`): in single support the torso's yaw and the
    /// swing foot's yaw are tasks too, and each stance foot's yaw is held by its contact (the sole's yaw
    /// friction). Needs at least 8 actuated joints. Default false: today's tasks, bit for bit.
    pub yaw_tasks: bool,
    /// The stance foot's yaw held by its contact in single support (a fourth contact row, the foot's world-z
    /// angular acceleration 0), without the yaw tasks: for a foot whose contact carries a yaw moment
    /// (torsional friction) on a robot without hip yaw. Double support keeps 3 rows per foot. Implied by
    /// `yaw_tasks`. Default false: today's contact model, bit for bit.
    pub yaw_contact: bool,
}

impl Default for WbosSettings {
    fn default() -> Self {
        Self {
            gains: TaskGains::default(),
            projection: ProjectionSettings::default(),
            left_foot_link: "left_foot".into(),
            right_foot_link: "right_foot".into(),
            contact_point: Vector3::zeros(),
            clamp_to_effort: true,
            yaw_tasks: false,
            yaw_contact: false,
        }
    }
}

impl WbosSettings {
    /// Checks gains, numerical settings and the contact point.
    pub fn validate(&self) -> Result<(), ControllerError> {
        self.gains.validate()?;
        self.projection.validate()?;
        if !self.contact_point.iter().all(|x| x.is_finite()) {
            return Err(SettingsError::NotFinite {
                name: "contact_point",
            }
            .into());
        }
        Ok(())
    }
}

/// Setup errors of the controller.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ControllerError {
    /// A link named in the settings is not in the model.
    #[error("link `{name}` is not in the model")]
    UnknownLink {
        /// The name.
        name: String,
    },
    /// The model has fewer actuated joints than the six single-support tasks.
    #[error("the model has {got} actuated joints; the six walking tasks need at least 6")]
    NotEnoughActuators {
        /// Actuated joints found.
        got: usize,
    },
    /// The yaw tasks are on but the model has too few actuated joints for them (no hip yaw).
    #[error(
        "yaw_tasks needs at least 8 actuated joints (hip yaw on each leg); the model has {got}"
    )]
    YawTasksNeedHipYaw {
        /// Actuated joints found.
        got: usize,
    },
    /// A setting is out of range.
    #[error(transparent)]
    Settings(#[from] SettingsError),
}

/// Status of one tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WbosStatus {
    /// How the projection was solved; on `Failed` the torques are those of the last successful tick.
    pub solve: SolveStatus,
    /// Some torque hit its effort limit and was clamped.
    pub torque_clamped: bool,
}

/// Result of one tick.
#[derive(Debug, Clone)]
pub struct WbosOutput {
    /// Torques of the actuated joints, in joint order (`RobotModel::actuated_joints`) [N·m].
    pub tau: DVector<f64>,
    /// Torques of all moving joints in joint order, zero on passive joints [N·m].
    pub joint_torques: DVector<f64>,
    /// Status.
    pub status: WbosStatus,
    /// The stance this tick was computed for.
    pub stance: Support,
    /// Number of tasks used (6 in single support, 8 with the yaw tasks; 5 in double support).
    pub n_tasks: usize,
    /// Task errors `x_des − x` (first `n_tasks`, order of Eq. 44 / module docs of `tasks`; with the yaw
    /// tasks torso yaw and swing-foot yaw follow the swing foot's x, y, z) [m or rad].
    pub task_error: [f64; MAX_TASKS],
    /// Task rate errors `ẋ_des − ẋ` [m/s or rad/s].
    pub task_error_rate: [f64; MAX_TASKS],
    /// Commanded task accelerations `u` [m/s² or rad/s²].
    pub u: [f64; MAX_TASKS],
    /// Contact force implied on the robot, world axes (left foot first in double support) `[N]`; first 3 or 6.
    pub contact_force: [f64; 6],
    /// Generalized acceleration predicted by the constrained model (nv).
    pub qdd: DVector<f64>,
}

/// The whole-body operational-space controller for a point-foot biped.
#[derive(Debug, Clone)]
pub struct WbosController {
    model: RobotModel,
    settings: WbosSettings,
    data: DynamicsData,
    projection: Projection,
    left: LinkId,
    right: LinkId,
    actuated_dofs: Vec<usize>,
    effort: Vec<f64>,
    jfoot: DMatrix<f64>,
    jc: DMatrix<f64>,
    jc_dot_v: DVector<f64>,
    jt: DMatrix<f64>,
    jt_dot_v: DVector<f64>,
    u: DVector<f64>,
    out: WbosOutput,
    /// `data` holds the terms of the state given to the last successful [`WbosController::prepare`], not yet
    /// used by [`WbosController::compute_prepared`].
    prepared: bool,
}

impl WbosController {
    /// Builds the controller for `model` (cloned: the model is immutable).
    pub fn new(model: &RobotModel, settings: WbosSettings) -> Result<Self, ControllerError> {
        settings.validate()?;
        let link = |name: &str| {
            model
                .link_id(name)
                .ok_or_else(|| ControllerError::UnknownLink { name: name.into() })
        };
        let left = link(&settings.left_foot_link)?;
        let right = link(&settings.right_foot_link)?;
        let act = model.actuated_joints();
        if act.len() < 6 {
            return Err(ControllerError::NotEnoughActuators { got: act.len() });
        }
        if settings.yaw_tasks && act.len() < MAX_TASKS {
            return Err(ControllerError::YawTasksNeedHipYaw { got: act.len() });
        }
        let actuated_dofs: Vec<usize> = act.iter().map(|j| 6 + j).collect();
        let nv = model.nv();
        // Contact rows and tasks at most: 3 per foot and 6 tasks; 4 per foot and 8 with the yaw tasks.
        let (kmax, mmax) = if settings.yaw_tasks {
            (8, MAX_TASKS)
        } else {
            (6, 6) // Single support with the yaw contact: 4 rows.
        };
        let projection = Projection::new(nv, &actuated_dofs, kmax, mmax, settings.projection);
        let na = act.len();
        Ok(Self {
            data: DynamicsData::new(model),
            projection,
            left,
            right,
            effort: act.iter().map(|&j| model.joint(j).effort).collect(),
            actuated_dofs,
            jfoot: DMatrix::zeros(6, nv),
            jc: DMatrix::zeros(kmax, nv),
            jc_dot_v: DVector::zeros(kmax),
            jt: DMatrix::zeros(mmax, nv),
            jt_dot_v: DVector::zeros(mmax),
            u: DVector::zeros(mmax),
            out: WbosOutput {
                tau: DVector::zeros(na),
                joint_torques: DVector::zeros(model.n_joints()),
                status: WbosStatus {
                    solve: SolveStatus::Exact,
                    torque_clamped: false,
                },
                stance: Support::Double,
                n_tasks: 0,
                task_error: [0.0; MAX_TASKS],
                task_error_rate: [0.0; MAX_TASKS],
                u: [0.0; MAX_TASKS],
                contact_force: [0.0; 6],
                qdd: DVector::zeros(nv),
            },
            prepared: false,
            model: model.clone(),
            settings,
        })
    }

    /// The model.
    pub fn model(&self) -> &RobotModel {
        &self.model
    }

    /// The settings.
    pub fn settings(&self) -> &WbosSettings {
        &self.settings
    }

    /// The dynamics of the last tick (A, b + g, CoM, poses…). Its gravity vector `g(q)` is refreshed only
    /// on ticks that take the general route of the projection (the direct route does not need it): compute
    /// it with [`crate::dynamics::gravity_forces`] when needed.
    pub fn dynamics(&self) -> &DynamicsData {
        &self.data
    }

    /// The projection workspace of the last tick (Φ, μ*, p*, F, τ, q̈, contact force).
    pub fn projection(&self) -> &Projection {
        &self.projection
    }

    /// The last output.
    pub fn output(&self) -> &WbosOutput {
        &self.out
    }

    /// Link id of a foot.
    pub fn foot_link(&self, side: Side) -> LinkId {
        match side {
            Side::Left => self.left,
            Side::Right => self.right,
        }
    }

    /// World position of a foot's contact point at the state of the last tick `[m]`.
    pub fn foot_position(&self, side: Side) -> Vector3<f64> {
        point_position(
            &self.model,
            &self.data,
            self.foot_link(side),
            &self.settings.contact_point,
        )
        .unwrap_or_else(|_| Vector3::zeros())
    }

    /// The linear rows of `foot`'s point Jacobian (the contact point's world velocity) into three rows of
    /// `J_c` or `J`. With `whole`, through the full 6 × nv Jacobian in `jfoot`, whose angular z row the yaw
    /// rows read afterwards; otherwise written in place.
    fn linear_rows(&mut self, foot: LinkId, whole: bool, rows: Rows) -> Result<(), DynamicsError> {
        let cp = self.settings.contact_point;
        let (dst, row0) = match rows {
            Rows::Contact(r) => (&mut self.jc, r),
            Rows::Task(r) => (&mut self.jt, r),
        };
        if !whole {
            return point_jacobian_linear_into(&self.model, &self.data, foot, &cp, dst, row0);
        }
        point_jacobian(&self.model, &self.data, foot, &cp, &mut self.jfoot)?;
        let ld = dst.nrows();
        let (d, jf) = (dst.as_mut_slice(), self.jfoot.as_slice());
        for (c, col) in jf.chunks_exact(6).enumerate() {
            d[c * ld + row0..c * ld + row0 + 3].copy_from_slice(&col[..3]);
        }
        Ok(())
    }

    /// `J_task[m] · v`.
    fn row_dot_v(&self, m: usize, v: &DVector<f64>) -> f64 {
        // Row m of the column-major J: every ld-th entry from m.
        let ld = self.jt.nrows();
        self.jt.as_slice()[m..]
            .iter()
            .step_by(ld)
            .zip(v.as_slice())
            .map(|(&j, &x)| j * x)
            .sum()
    }

    /// Stores task `m`'s drift, errors and feedback `u = ẍ_des + K_p e + K_d ė` (Eq. 44).
    fn set_task(&mut self, m: usize, jdv: f64, e: f64, e_dot: f64, acc: f64, pd: crate::tasks::Pd) {
        self.jt_dot_v[m] = jdv;
        let u = acc + pd.feedback(e, e_dot);
        self.u[m] = u;
        self.out.task_error[m] = e;
        self.out.task_error_rate[m] = e_dot;
        self.out.u[m] = u;
    }

    fn fail(&mut self, reason: FailReason, stance: Support) -> &WbosOutput {
        self.out.status = WbosStatus {
            solve: SolveStatus::Failed(reason),
            torque_clamped: false,
        };
        self.out.stance = stance;
        &self.out
    }

    /// One tick: torques for the actuated joints that realise the task accelerations `u` (Eq. 41–44) under
    /// the contact constraints of `stance`. Never panics; on failure keeps the last torques and says why.
    pub fn compute(
        &mut self,
        q: &DVector<f64>,
        v: &DVector<f64>,
        stance: Support,
        targets: &TaskTargets,
    ) -> &WbosOutput {
        if let Err(reason) = self.prepare(q, v) {
            return self.fail(reason, stance);
        }
        self.compute_prepared(v, stance, targets)
    }

    /// The first half of [`Self::compute`]: checks (q, v) and computes their kinematics and dynamics (poses, A,
    /// b + g, CoM and its Jacobian) into the controller's data. Afterwards [`Self::dynamics`] and
    /// [`Self::foot_position`] describe (q, v) — a caller that needs the CoM or the feet to build its targets
    /// reads them there instead of computing them again — and [`Self::compute_prepared`] finishes the tick.
    pub fn prepare(
        &mut self,
        q: &DVector<f64>,
        v: &DVector<f64>,
    ) -> Result<&DynamicsData, FailReason> {
        self.prepared = false;
        if q.len() != self.model.nq()
            || v.len() != self.model.nv()
            || !q
                .as_slice()
                .iter()
                .chain(v.as_slice())
                .all(|x| x.is_finite())
        {
            return Err(FailReason::NonFinite);
        }
        if compute_tick_terms(&self.model, &mut self.data, q, v).is_err() {
            return Err(FailReason::NonFinite);
        }
        self.prepared = true;
        Ok(&self.data)
    }

    /// The second half of [`Self::compute`], on the state of the last [`Self::prepare`]; `v` must be the
    /// velocity given to it. Without a successful `prepare` since the last tick it fails with
    /// [`FailReason::NotPrepared`] and keeps the last torques.
    pub fn compute_prepared(
        &mut self,
        v: &DVector<f64>,
        stance: Support,
        targets: &TaskTargets,
    ) -> &WbosOutput {
        if !std::mem::take(&mut self.prepared) || v.len() != self.model.nv() {
            return self.fail(FailReason::NotPrepared, stance);
        }
        let nv = self.model.nv();
        let cp = self.settings.contact_point;
        // Contact Jacobian J_c: linear rows of the stance feet's contact points (world axes).
        let feet: &[LinkId] = match stance {
            Support::Left => &[self.left],
            Support::Right => &[self.right],
            Support::Double => &[self.left, self.right],
        };
        let (fl, fr) = (self.left, self.right);
        let feet_arr = [
            feet.first().copied().unwrap_or(fl),
            feet.get(1).copied().unwrap_or(fr),
        ];
        let n_lin = 3 * feet.len();
        let yaw_rows = self.settings.yaw_tasks || (self.settings.yaw_contact && feet.len() == 1);
        let k = if yaw_rows { 4 * feet.len() } else { n_lin };
        for (n, &foot) in feet_arr.iter().take(feet.len()).enumerate() {
            // Rows 3n..3n + 3 of J_c: the linear rows of the foot's point Jacobian, and with the yaw rows
            // the whole Jacobian (its angular z row too) through `jfoot`.
            if self
                .linear_rows(foot, yaw_rows, Rows::Contact(3 * n))
                .is_err()
            {
                return self.fail(FailReason::NonFinite, stance);
            }
            let jdv = point_jacobian_dot_v(&self.model, &self.data, foot, &cp).unwrap_or_default();
            for r in 0..3 {
                self.jc_dot_v[3 * n + r] = jdv[r];
            }
            if yaw_rows {
                self.hold_foot_yaw(n_lin + n, jdv[5]);
            }
        }
        // Tasks (Eq. 43–44).
        let gains = self.settings.gains;
        let r_torso = self.data.base_pose().rot;
        let (_, _, yaw) = roll_pitch_yaw(&r_torso);
        let rz = yaw_rotation(yaw);
        let r_h = rz.transpose() * r_torso; // heading-frame rows of the torso angular Jacobian (columns 3..6)
        let omega_w = r_torso * Vector3::new(v[3], v[4], v[5]);
        let omega_h = rz.transpose() * omega_w;
        let e_h = rz.transpose()
            * torso_orientation_error(&r_torso, targets.torso_roll.pos, targets.torso_pitch.pos);
        let com = self.data.com();
        let mut m = 0;
        // CoM height: row z of the CoM Jacobian.
        let ldt = self.jt.nrows();
        {
            let (jt, jcom) = (self.jt.as_mut_slice(), self.data.com_jacobian().as_slice());
            for c in 0..nv {
                jt[c * ldt + m] = jcom[3 * c + 2];
            }
        }
        let zdot = self.row_dot_v(m, v);
        let t = targets.com_height;
        self.set_task(
            m,
            self.data.com_drift().z,
            t.pos - com.z,
            t.vel - zdot,
            t.acc,
            gains.com_height,
        );
        m += 1;
        // Torso pitch (heading y) and roll (heading x): heading-frame rows of the torso's angular Jacobian.
        for (axis, t, pd) in [
            (1usize, targets.torso_pitch, gains.torso_pitch),
            (0, targets.torso_roll, gains.torso_roll),
        ] {
            let jt = self.jt.as_mut_slice();
            for c in 0..nv {
                jt[c * ldt + m] = 0.0;
            }
            for c in 3..6 {
                jt[c * ldt + m] = r_h[(axis, c - 3)];
            }
            self.set_task(m, 0.0, e_h[axis], t.vel - omega_h[axis], t.acc, pd);
            m += 1;
        }
        match stance {
            Support::Left | Support::Right => {
                // Swing-foot position x, y, z.
                let swing = if stance == Support::Left {
                    self.right
                } else {
                    self.left
                };
                let whole = self.settings.yaw_tasks;
                if self.linear_rows(swing, whole, Rows::Task(m)).is_err() {
                    return self.fail(FailReason::NonFinite, stance);
                }
                let jdv =
                    point_jacobian_dot_v(&self.model, &self.data, swing, &cp).unwrap_or_default();
                let p = point_position(&self.model, &self.data, swing, &cp).unwrap_or_default();
                let t = targets.swing_foot;
                for i in 0..3 {
                    let pv = self.row_dot_v(m, v);
                    self.set_task(
                        m,
                        jdv[i],
                        t.pos[i] - p[i],
                        t.vel[i] - pv,
                        t.acc[i],
                        gains.swing_foot,
                    );
                    m += 1;
                }
                if self.settings.yaw_tasks {
                    m = self.yaw_tasks(m, v, swing, jdv[5], targets, yaw, omega_w.z);
                }
            }
            Support::Double => {
                // Torso yaw: world z angular velocity.
                self.torso_yaw_task(m, targets, yaw, omega_w.z);
                m += 1;
                // CoM lateral: heading-frame y row of the CoM Jacobian.
                for c in 0..nv {
                    let jcom = self.data.com_jacobian();
                    self.jt[(m, c)] = rz[(0, 1)] * jcom[(0, c)]
                        + rz[(1, 1)] * jcom[(1, c)]
                        + rz[(2, 1)] * jcom[(2, c)];
                }
                let y_h = (rz.transpose() * com).y;
                let yd = self.row_dot_v(m, v);
                let drift = (rz.transpose() * self.data.com_drift()).y;
                let t = targets.com_lateral;
                self.set_task(m, drift, t.pos - y_h, t.vel - yd, t.acc, gains.com_lateral);
                m += 1;
            }
        }
        self.out.n_tasks = m;
        macro_rules! input {
            () => {
                ProjectionInput {
                    mass_matrix: self.data.mass_matrix(),
                    bias: self.data.bias(),
                    gravity: self.data.gravity(),
                    jc: &self.jc,
                    jc_dot_v: &self.jc_dot_v,
                    k,
                    jt: &self.jt,
                    jt_dot_v: &self.jt_dot_v,
                    u: &self.u,
                    m,
                }
            };
        }
        // The direct route does not read g(q) (stale here); the general route gets it first.
        let status = match self.projection.solve_direct(&input!()) {
            Some(status) => status,
            None => {
                refresh_gravity(&self.model, &mut self.data);
                self.projection.solve_general(&input!())
            }
        };
        self.out.stance = stance;
        if let SolveStatus::Failed(_) = status {
            self.out.status = WbosStatus {
                solve: status,
                torque_clamped: false,
            };
            return &self.out;
        }
        let mut clamped = false;
        for (i, &t) in self.projection.tau.iter().enumerate() {
            let lim = self.effort[i];
            let t2 = if self.settings.clamp_to_effort {
                t.clamp(-lim, lim)
            } else {
                t
            };
            clamped |= t2 != t;
            self.out.tau[i] = t2;
        }
        self.out.joint_torques.fill(0.0);
        for (i, &dof) in self.actuated_dofs.iter().enumerate() {
            self.out.joint_torques[dof - 6] = self.out.tau[i];
        }
        self.out.contact_force = [0.0; 6];
        for i in 0..n_lin {
            self.out.contact_force[i] = self.projection.contact_force[i];
        }
        self.out.qdd.copy_from(&self.projection.qdd);
        self.out.status = WbosStatus {
            solve: status,
            torque_clamped: clamped,
        };
        &self.out
    }
}

/// Wraps an angle into (−π, π] `[rad]`.
pub fn wrap_angle(a: f64) -> f64 {
    let two_pi = std::f64::consts::TAU;
    let mut x = a % two_pi;
    if x > std::f64::consts::PI {
        x -= two_pi;
    } else if x <= -std::f64::consts::PI {
        x += two_pi;
    }
    x
}
