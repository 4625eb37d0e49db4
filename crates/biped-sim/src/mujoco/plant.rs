//! [`MujocoBiped`]: the robot of a URDF in MuJoCo 3.17 (through `mujoco-rs`), behind the same
//! [`Plant`] trait as the rapier plant.
//!
//! A step is `mj_step1` (kinematics, collision, the state's forces) → the ankle swing spring and
//! the pushes from that current state → `mj_step2` (the constrained acceleration and MuJoCo's
//! semi-implicit Euler update). After it, `qpos`/`qvel` are the new state, and the contacts and
//! their forces are those that acted during the step (found at its start), as rapier's impulses
//! of a step are.

use mujoco_rs::prelude::*;
use mujoco_rs::wrappers::mj_data::MjtWarning;
use nalgebra::{Isometry3, Matrix3, Point3, Quaternion, Translation3, UnitQuaternion, Vector3};

use super::geoms::lowest_foot_point;
use super::mjcf::{Mjcf, write_mjcf};
use crate::Plant;
use crate::error::{BuildError, SimError};
use crate::initial::InitialState;
use crate::push::{ActivePush, Push};
use crate::robot::RobotSpec;
use crate::sensing::{IndexMask, JointInfo, Sensed, StepEvents};
use crate::settings::SimSettings;
use crate::world::World;

/// MuJoCo warnings that mean the state is lost (MuJoCo then resets `mjData` itself).
const FATAL_WARNINGS: [(MjtWarning, &str); 4] = [
    (
        MjtWarning::mjWARN_BADQACC,
        "bad qacc (NaN or huge acceleration)",
    ),
    (
        MjtWarning::mjWARN_BADQVEL,
        "bad qvel (NaN or huge velocity)",
    ),
    (
        MjtWarning::mjWARN_BADQPOS,
        "bad qpos (NaN or huge position)",
    ),
    (MjtWarning::mjWARN_CNSTRFULL, "constraint buffer full"),
];

/// The biped (any URDF tree of revolute joints) in MuJoCo, driven only by joint torques.
#[derive(Debug)]
pub struct MujocoBiped {
    spec: RobotSpec,
    settings: SimSettings,
    mjcf: Mjcf,
    data: MjData<Box<MjModel>>,
    /// 7 and 6 with a free torso, 0 and 0 with a fixed one: where the joints start in qpos/qvel.
    qpos0: usize,
    dof0: usize,
    /// MuJoCo geom id → foot index (`Some`), body geom (`Some(usize::MAX)`) or world (`None`).
    geom_role: Vec<Option<usize>>,
    /// Per actuated joint (torque-vector index): moving-joint index.
    actuated: Vec<usize>,
    /// Passive joints carrying the swing spring: (moving-joint index, foot index).
    spring_joints: Vec<(usize, usize)>,
    /// Per moving joint: torque applied during the last step `[N·m]`.
    tau_applied: Vec<f64>,
    /// Per actuated joint: the clamped command `[N·m]`.
    ctrl: Vec<f64>,
    clamped: IndexMask,
    pushes: Vec<ActivePush>,
    /// Warning counters at the end of the last good step.
    warnings: [i32; 4],
    truth: Sensed,
    sensed: Sensed,
    joint_info: Vec<JointInfo>,
    fault: Option<SimError>,
    step_count: u64,
}

/// A body geom (not a foot) in `geom_role`.
const BODY_GEOM: usize = usize::MAX;

fn mj_error(e: impl std::fmt::Display) -> BuildError {
    BuildError::Mujoco {
        message: e.to_string(),
    }
}

impl MujocoBiped {
    /// Builds the plant from a URDF file.
    ///
    /// # Errors
    /// A [`BuildError`] naming the problem (URDF, settings, world, initial state, MuJoCo compile).
    pub fn from_urdf_path(
        path: &std::path::Path,
        settings: SimSettings,
        world: &World,
        initial: &InitialState,
    ) -> Result<Self, BuildError> {
        Self::new(RobotSpec::from_urdf_path(path)?, settings, world, initial)
    }

    /// Builds the plant from an already validated robot description.
    ///
    /// # Errors
    /// A [`BuildError`] naming the problem (settings, world, initial state, MuJoCo compile).
    pub fn new(
        spec: RobotSpec,
        settings: SimSettings,
        world: &World,
        initial: &InitialState,
    ) -> Result<Self, BuildError> {
        crate::rapier_biped::validate_initial(&spec, initial)?;
        let n_joints = spec.joints.len();
        let actuated: Vec<usize> = (0..n_joints)
            .filter(|&j| spec.joints[j].is_actuated())
            .collect();
        let mjcf = write_mjcf(&spec, &settings, world, initial.fixed_base)?;
        if actuated.len() > 64 || mjcf.feet.len() > 64 {
            return Err(BuildError::TooMany {
                what: "actuated joints or feet",
                count: actuated.len().max(mjcf.feet.len()),
            });
        }
        let model = MjModel::from_xml_string(&mjcf.xml).map_err(mj_error)?;
        let (qpos0, dof0) = if initial.fixed_base { (0, 0) } else { (7, 6) };
        let (nq, nv) = (model.ffi().nq as usize, model.ffi().nv as usize);
        if nq != qpos0 + n_joints || nv != dof0 + n_joints {
            return Err(mj_error(format!(
                "the MuJoCo model has nq = {nq}, nv = {nv}; expected {} and {}",
                qpos0 + n_joints,
                dof0 + n_joints
            )));
        }
        for (i, link) in spec.links.iter().enumerate() {
            let id = model.name_to_id(MjtObjBase::mjOBJ_BODY, &link.name);
            if id != Some(i + 1) {
                return Err(mj_error(format!(
                    "body '{}' has MuJoCo id {id:?}, expected {}",
                    link.name,
                    i + 1
                )));
            }
        }
        let ngeom = model.ffi().ngeom as usize;
        let mut geom_role = vec![None; ngeom];
        for g in &mjcf.geoms {
            let id = model
                .name_to_id(MjtObjBase::mjOBJ_GEOM, &g.name)
                .ok_or_else(|| mj_error(format!("geom '{}' missing", g.name)))?;
            geom_role[id] = Some(g.foot.unwrap_or(BODY_GEOM));
        }
        let spring_joints: Vec<(usize, usize)> = (0..n_joints)
            .filter(|&j| !spec.joints[j].is_actuated())
            .filter_map(|j| {
                mjcf.feet
                    .iter()
                    .position(|&f| f == spec.joints[j].child)
                    .map(|f| (j, f))
            })
            .collect();
        let joint_info = spec
            .joints
            .iter()
            .map(|j| JointInfo {
                name: j.name.clone(),
                actuated: j.is_actuated(),
                effort: j.effort,
                limits: j.limits,
            })
            .collect();

        // Initial state: the torso pose (lowered onto the ground if asked), joints, velocities.
        let mut iso_torso = initial.iso_world_torso;
        if initial.feet_on_ground
            && let Some(h) = world.ground_height
        {
            let z = lowest_foot_point(&spec, &mjcf.geoms, &iso_torso, &initial.joint_positions);
            iso_torso.translation.vector.z += h - z;
        }
        if initial.fixed_base && iso_torso != Isometry3::identity() {
            // The welded torso sits where the MJCF puts it: at the world origin.
            return Err(BuildError::BadInitial {
                problem: "the MuJoCo plant holds a fixed base at the world origin only".into(),
            });
        }
        let mut data = MjData::new(Box::new(model));
        {
            let qpos = data.qpos_mut();
            if qpos0 == 7 {
                let t = iso_torso.translation.vector;
                let q = iso_torso.rotation;
                qpos[..7].copy_from_slice(&[t.x, t.y, t.z, q.w, q.i, q.j, q.k]);
            }
            qpos[qpos0..].copy_from_slice(&initial.joint_positions);
        }
        {
            let qvel = data.qvel_mut();
            if dof0 == 6 {
                // Free joint: linear velocity of the body origin in world axes, angular velocity
                // in body axes.
                let w_body = iso_torso.rotation.inverse() * initial.w_world_torso;
                qvel[..3].copy_from_slice(initial.v_world_torso.as_slice());
                qvel[3..6].copy_from_slice(w_body.as_slice());
            }
            if !initial.joint_velocities.is_empty() {
                qvel[dof0..].copy_from_slice(&initial.joint_velocities);
            }
        }
        data.forward();
        let n_feet = mjcf.feet.len();
        let mut plant = Self {
            spec,
            settings,
            mjcf,
            data,
            qpos0,
            dof0,
            geom_role,
            ctrl: vec![0.0; actuated.len()],
            actuated,
            spring_joints,
            tau_applied: vec![0.0; n_joints],
            clamped: IndexMask::default(),
            pushes: Vec::with_capacity(4),
            warnings: [0; 4],
            truth: Sensed::zeroed(n_joints, n_feet),
            sensed: Sensed::zeroed(n_joints, n_feet),
            joint_info,
            fault: None,
            step_count: 0,
        };
        plant.warnings = plant.warning_counts();
        plant.update_truth();
        // Like the rapier plant, no contact is sensed before the first step (so the first step
        // reports the standing feet's touchdowns).
        plant
            .truth
            .feet
            .fill(crate::sensing::FootContact::default());
        plant.truth.body_contact = false;
        crate::sensing::measure(&plant.truth, &mut plant.sensed);
        Ok(plant)
    }

    fn warning_counts(&self) -> [i32; 4] {
        let w = self.data.warning();
        FATAL_WARNINGS.map(|(k, _)| w[k as usize].number)
    }

    /// Pose of link `i`'s URDF frame in the world, from the last `mj_step1`/`mj_forward`.
    fn iso_world_link_xpos(&self, i: usize) -> Isometry3<f64> {
        let p = self.data.xpos()[i + 1];
        let q = self.data.xquat()[i + 1];
        Isometry3::from_parts(
            Translation3::new(p[0], p[1], p[2]),
            UnitQuaternion::from_quaternion(Quaternion::new(q[0], q[1], q[2], q[3])),
        )
    }

    /// Angular velocity of link `i`, world axes, from the last `mj_step1` `[rad/s]`.
    fn w_world_link(&self, i: usize) -> Vector3<f64> {
        let c = self.data.cvel()[i + 1];
        Vector3::new(c[0], c[1], c[2])
    }

    /// Recomputes the ground-truth state from `qpos`/`qvel` and the step's contacts.
    fn update_truth(&mut self) {
        let qpos = self.data.qpos();
        let qvel = self.data.qvel();
        let truth = &mut self.truth;
        truth.time = self.data.time();
        if self.qpos0 == 7 {
            let r = UnitQuaternion::from_quaternion(Quaternion::new(
                qpos[3], qpos[4], qpos[5], qpos[6],
            ));
            truth.p_world_torso = Vector3::new(qpos[0], qpos[1], qpos[2]);
            truth.q_world_torso = r;
            truth.v_world_torso = Vector3::new(qvel[0], qvel[1], qvel[2]);
            truth.w_world_torso = r * Vector3::new(qvel[3], qvel[4], qvel[5]);
        }
        truth.joint_positions.copy_from_slice(&qpos[self.qpos0..]);
        truth.joint_velocities.copy_from_slice(&qvel[self.dof0..]);
        for f in truth.feet.iter_mut() {
            f.f_world = Vector3::zeros();
            f.normal_force = 0.0;
        }
        truth.body_contact = false;
        for (k, c) in self.data.contact().iter().enumerate() {
            let roles = [
                self.geom_role[c.geom[0] as usize],
                self.geom_role[c.geom[1] as usize],
            ];
            // Force geom 1 applies on geom 2 in the contact frame (rows of `frame`: the normal
            // from geom 1 to geom 2, then the two tangents).
            let f = self.data.contact_force(k);
            let fr = Matrix3::from_row_slice(&c.frame);
            let f_on_2 = fr.transpose() * Vector3::new(f[0], f[1], f[2]);
            for (side, role) in roles.iter().enumerate() {
                match *role {
                    Some(BODY_GEOM) => truth.body_contact = true,
                    Some(foot) => {
                        let sign = if side == 1 { 1.0 } else { -1.0 };
                        truth.feet[foot].f_world += sign * f_on_2;
                        truth.feet[foot].normal_force += f[0];
                    }
                    None => {}
                }
            }
        }
        let threshold = self.settings.contact_force_threshold;
        for f in truth.feet.iter_mut() {
            f.in_contact = f.normal_force > threshold;
        }
    }

    /// The ankle swing spring of [`crate::AnkleSpring`] on each spring joint (the same law as the
    /// rapier plant's), from the current state after `mj_step1`, added to `tau_applied`.
    fn add_ankle_springs(&mut self) {
        let s = self.settings.ankle_spring;
        if s.stiffness == 0.0 && s.damping == 0.0 {
            return;
        }
        for k in 0..self.spring_joints.len() {
            let (j, f) = self.spring_joints[k];
            if self.truth.feet[f].in_contact {
                continue;
            }
            let foot = self.spec.joints[j].child;
            let rot = self.iso_world_link_xpos(foot).rotation;
            let a = rot * self.spec.joints[j].axis.into_inner();
            self.tau_applied[j] += s.torque(&rot, &a, &self.w_world_link(foot));
        }
    }

    /// The active pushes as body wrenches at the centres of mass (`xfrc_applied`), aged by dt.
    fn apply_pushes(&mut self) {
        let dt = self.settings.dt;
        for row in self.data.xfrc_applied_mut().iter_mut() {
            *row = [0.0; 6];
        }
        for k in 0..self.pushes.len() {
            let p = self.pushes[k].clone();
            let fraction = (p.remaining.min(dt) / dt).clamp(0.0, 1.0);
            let point = self.iso_world_link_xpos(p.link) * Point3::from(p.p_link_point);
            let c = self.data.xipos()[p.link + 1];
            let com = Point3::new(c[0], c[1], c[2]);
            let force = fraction * p.f_world;
            let torque = (point - com).cross(&force);
            let row = &mut self.data.xfrc_applied_mut()[p.link + 1];
            for a in 0..3 {
                row[a] += force[a];
                row[3 + a] += torque[a];
            }
            self.pushes[k].remaining -= dt;
        }
        self.pushes.retain(|p| p.remaining > 1e-9);
    }

    fn fail(&mut self, err: SimError) -> SimError {
        self.fault = Some(err.clone());
        err
    }

    /// The robot description the plant was built from.
    pub fn robot(&self) -> &RobotSpec {
        &self.spec
    }

    /// The settings the plant was built with.
    pub fn settings(&self) -> &SimSettings {
        &self.settings
    }

    /// The MJCF the plant was built from.
    pub fn mjcf(&self) -> &str {
        &self.mjcf.xml
    }

    /// Total mass of the robot `[kg]`.
    pub fn total_mass(&self) -> f64 {
        self.spec.total_mass()
    }

    /// MuJoCo's data (read-only), for diagnostics and tests.
    pub fn mj_data(&self) -> &MjData<Box<MjModel>> {
        &self.data
    }

    /// Number of steps taken.
    pub fn step_count(&self) -> u64 {
        self.step_count
    }

    /// Torque applied on each moving joint during the last step (actuator command after clamping,
    /// plus the ankle swing spring), plant joint order `[N·m]`.
    pub fn applied_joint_torques(&self) -> &[f64] {
        &self.tau_applied
    }

    #[cfg(test)]
    pub(crate) fn corrupt_velocity_for_test(&mut self) {
        self.data.qvel_mut()[self.dof0] = f64::NAN;
    }
}

impl Plant for MujocoBiped {
    type Error = SimError;

    fn sensed(&self) -> &Sensed {
        &self.sensed
    }

    fn joint_info(&self) -> &[JointInfo] {
        &self.joint_info
    }

    fn set_torques(&mut self, tau: &[f64]) -> Result<IndexMask, SimError> {
        let out = &mut self.ctrl;
        let clamped =
            crate::torque::clamp_to_effort(&self.spec, &self.actuated, tau, |k, _, c| out[k] = c)?;
        self.clamped = clamped;
        Ok(clamped)
    }

    fn step(&mut self) -> Result<StepEvents, SimError> {
        if let Some(first) = &self.fault {
            return Err(SimError::Stopped {
                first: Box::new(first.clone()),
            });
        }
        let time = self.truth.time;
        let was_in_contact = IndexMask::in_contact(&self.truth.feet);
        self.data.step1();
        self.tau_applied.fill(0.0);
        for (k, &j) in self.actuated.iter().enumerate() {
            self.tau_applied[j] = self.ctrl[k];
        }
        self.add_ankle_springs();
        self.apply_pushes();
        self.data.ctrl_mut().copy_from_slice(&self.ctrl);
        let dof0 = self.dof0;
        for (j, &t) in self.tau_applied.iter().enumerate() {
            // The actuated joints get their torque through their motor; the rest here.
            let spring = if self.spec.joints[j].is_actuated() {
                0.0
            } else {
                t
            };
            self.data.qfrc_applied_mut()[dof0 + j] = spring;
        }
        self.data.step2();
        self.step_count += 1;

        let counts = self.warning_counts();
        for (k, &(_, what)) in FATAL_WARNINGS.iter().enumerate() {
            if counts[k] > self.warnings[k] {
                return Err(self.fail(SimError::Engine {
                    problem: format!("MuJoCo: {what}"),
                    time,
                }));
            }
        }
        let finite = self.data.qpos().iter().all(|v| v.is_finite())
            && self.data.qvel().iter().all(|v| v.is_finite());
        if !finite {
            let bad = (0..self.spec.joints.len())
                .find(|&j| !self.data.qvel()[dof0 + j].is_finite())
                .map_or(0, |j| self.spec.joints[j].child);
            let body = self.spec.links[bad].name.clone();
            return Err(self.fail(SimError::NonFinite { body, time }));
        }
        self.update_truth();
        crate::sensing::measure(&self.truth, &mut self.sensed);

        Ok(StepEvents::of_step(
            was_in_contact,
            &self.truth.feet,
            self.clamped,
        ))
    }

    fn push(&mut self, push: &Push) -> Result<(), SimError> {
        self.pushes.push(crate::push::validate(&self.spec, push)?);
        Ok(())
    }

    fn time(&self) -> f64 {
        self.truth.time
    }

    fn dt(&self) -> f64 {
        self.settings.dt
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_non_finite_state_stops_the_plant_naming_the_fault_and_keeps_the_last_good_state() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/biped.urdf");
        let mut p = MujocoBiped::from_urdf_path(
            &path,
            SimSettings::default(),
            &World::default(),
            &InitialState::biped_standing(),
        )
        .expect("builds");
        p.step().expect("first step is fine");
        let good = p.sensed().clone();
        p.corrupt_velocity_for_test();
        let err = p.step().expect_err("a NaN velocity must fail the step");
        match &err {
            SimError::Engine { problem, .. } => {
                assert!(problem.contains("MuJoCo: bad q"), "{problem}")
            }
            SimError::NonFinite { body, .. } => {
                assert!(p.robot().link_index(body).is_some(), "names '{body}'")
            }
            other => panic!("expected a named fault, got {other:?}"),
        }
        assert_eq!(p.sensed(), &good, "the last good state must stay readable");
        assert!(matches!(p.step(), Err(SimError::Stopped { .. })));
    }
}
