//! Stepping [`RapierBiped`]: exact joint torques, the ankle swing spring, pushes, contact forces,
//! fault detection, and the [`Plant`] implementation.

use nalgebra::Vector3;
use rapier3d_f64::dynamics::JointAxesMask;
use rapier3d_f64::utils::OrthonormalBasis;

use crate::Plant;
use crate::error::SimError;
use crate::glam_na::{vec_to_glam, vec_to_na};
use crate::push::Push;
use crate::rapier_biped::RapierBiped;
use crate::sensing::{IndexMask, JointInfo, Sensed, StepEvents};

impl RapierBiped {
    /// Generalized velocity entry `k` of rapier's multibody.
    fn gen_vel(&self, k: usize) -> f64 {
        self.world.multibody_joints[self.mb].generalized_velocity()[k]
    }

    /// Angular velocity of link `i`, world axes `[rad/s]`, from its body Jacobian (rows 3..6) and
    /// the generalized velocity.
    pub(crate) fn w_world_link(&self, i: usize) -> Vector3<f64> {
        let multibody = &self.world.multibody_joints[self.mb];
        let j = multibody.body_jacobian(self.link_id[i]);
        let v = multibody.generalized_velocity();
        let w = j.fixed_rows::<3>(3) * v;
        Vector3::new(w[0], w[1], w[2])
    }

    /// Linear velocity of link `i`'s centre of mass, world axes `[m/s]`.
    fn v_world_link_com(&self, i: usize) -> Vector3<f64> {
        let multibody = &self.world.multibody_joints[self.mb];
        let j = multibody.body_jacobian(self.link_id[i]);
        let v = multibody.generalized_velocity();
        let l = j.fixed_rows::<3>(0) * v;
        Vector3::new(l[0], l[1], l[2])
    }

    /// Linear momentum of the whole robot, world axes `[N·s]` (ground truth, for tests and logs).
    pub fn linear_momentum(&self) -> Vector3<f64> {
        (0..self.spec.links.len())
            .map(|i| self.spec.links[i].mass * self.v_world_link_com(i))
            .sum()
    }

    /// Centre of mass of the whole robot in the world `[m]` (ground truth).
    pub fn p_world_com(&self) -> Vector3<f64> {
        let m = self.total_mass();
        (0..self.spec.links.len())
            .map(|i| {
                let c =
                    self.iso_world_link(i) * nalgebra::Point3::from(self.spec.links[i].p_link_com);
                self.spec.links[i].mass * c.coords
            })
            .sum::<Vector3<f64>>()
            / m
    }

    /// Pose of link `name`'s URDF frame in the world, or `None` for an unknown link.
    pub fn iso_world_link_named(&self, name: &str) -> Option<nalgebra::Isometry3<f64>> {
        self.spec.link_index(name).map(|i| self.iso_world_link(i))
    }

    /// rapier's generalized velocity: `[v_torso_com (world, 3), ω_torso (world, 3)]` for a
    /// floating base, then the moving joints in plant order `[m/s, rad/s]`.
    pub fn rapier_generalized_velocity(&self) -> Vec<f64> {
        let mut out = vec![0.0; self.base_dofs];
        for (k, o) in out.iter_mut().enumerate() {
            *o = self.gen_vel(k);
        }
        out.extend(self.dof.iter().map(|&k| self.gen_vel(k)));
        out
    }

    /// Recomputes the ground-truth state from rapier (no allocation).
    pub(crate) fn update_truth(&mut self) {
        let iso_torso = self.iso_world_link(0);
        let w = self.w_world_link(0);
        let v_com = self.v_world_link_com(0);
        let r_origin = iso_torso.rotation * (-self.spec.links[0].p_link_com);
        let truth = &mut self.truth;
        truth.p_world_torso = iso_torso.translation.vector;
        truth.q_world_torso = iso_torso.rotation;
        // Origin velocity from the centre-of-mass velocity: v_o = v_c + ω × (p_o − p_c).
        truth.v_world_torso = v_com + w.cross(&r_origin);
        truth.w_world_torso = w;
        let multibody = &self.world.multibody_joints[self.mb];
        for (j, &k) in self.dof.iter().enumerate() {
            let link = multibody.link(self.link_id[self.spec.joints[j].child]);
            truth.joint_positions[j] = link.map_or(f64::NAN, |l| l.joint().coords()[3]);
            truth.joint_velocities[j] = multibody.generalized_velocity()[k];
        }
    }

    /// First link whose pose or velocity is not finite.
    fn non_finite_link(&self) -> Option<usize> {
        let multibody = &self.world.multibody_joints[self.mb];
        if !multibody
            .generalized_velocity()
            .iter()
            .all(|v| v.is_finite())
        {
            // Name the first link whose joint velocity is bad (the root for base DoFs).
            for (j, &k) in self.dof.iter().enumerate() {
                if !multibody.generalized_velocity()[k].is_finite() {
                    return Some(self.spec.joints[j].child);
                }
            }
            return Some(0);
        }
        (0..self.spec.links.len()).find(|&i| {
            multibody
                .link(self.link_id[i])
                .is_none_or(|l| !l.local_to_world().is_finite())
        })
    }

    /// Contact forces per foot and whether any other robot collider touches the world.
    fn update_contacts(&mut self) {
        let inv_dt = 1.0 / self.settings.dt;
        let narrow = &self.world.narrow_phase;
        for (f, colliders) in self.foot_colliders.iter().enumerate() {
            let mut force = Vector3::zeros();
            let mut normal = 0.0;
            for &c in colliders {
                for pair in narrow.contact_pairs_with(c) {
                    // Impulses are those applied to collider 1's body.
                    let sign = if pair.collider1 == c { 1.0 } else { -1.0 };
                    for m in pair.solver_manifolds() {
                        let dir1 = -m.data.normal;
                        let t1 = dir1.orthonormal_vector();
                        let t2 = dir1.cross(t1);
                        for p in &m.points {
                            let d = &p.data;
                            normal += d.impulse * inv_dt;
                            let imp = dir1 * d.impulse
                                + t1 * d.tangent_impulse[0]
                                + t2 * d.tangent_impulse[1];
                            force += sign * vec_to_na(imp) * inv_dt;
                        }
                    }
                }
            }
            let foot = &mut self.truth.feet[f];
            foot.f_world = force;
            foot.normal_force = normal;
            foot.in_contact = normal > self.settings.contact_force_threshold;
        }
        let mut body_contact = false;
        for &c in &self.body_colliders {
            body_contact |= narrow
                .contact_pairs_with(c)
                .any(|p| p.has_any_active_contact());
        }
        self.truth.body_contact = body_contact;
    }

    /// Ankle swing spring torque for each spring joint, added to `tau_applied`.
    fn add_ankle_springs(&mut self) {
        let s = self.settings.ankle_spring;
        if s.stiffness == 0.0 && s.damping == 0.0 {
            return;
        }
        for k in 0..self.spring_joints.len() {
            let (j, f) = self.spring_joints[k];
            if self.truth.feet[f].in_contact {
                continue; // Stance: the passive ankle gets nothing.
            }
            let foot = self.spec.joints[j].child;
            let rot = self.iso_world_link(foot).rotation;
            let a = rot * self.spec.joints[j].axis.into_inner();
            self.tau_applied[j] += s.torque(&rot, &a, &self.w_world_link(foot));
        }
    }

    /// Applies `tau_applied` as equal and opposite torques on each joint's child and parent.
    fn apply_joint_torques(&mut self) {
        for h in &self.body {
            if let Some(rb) = self.world.bodies.get_mut(*h) {
                rb.reset_forces(false);
                rb.reset_torques(false);
            }
        }
        for j in 0..self.spec.joints.len() {
            let tau = self.tau_applied[j];
            if tau == 0.0 {
                continue;
            }
            let joint = &self.spec.joints[j];
            let axis_world = self.iso_world_link(joint.child).rotation * joint.axis.into_inner();
            let torque = vec_to_glam(&(tau * axis_world));
            if let Some(rb) = self.world.bodies.get_mut(self.body[joint.child]) {
                rb.add_torque(torque, false);
            }
            if let Some(rb) = self.world.bodies.get_mut(self.body[joint.parent]) {
                rb.add_torque(-torque, false);
            }
        }
    }

    /// Puts each joint's position limit into rapier's solver only while the joint is within reach
    /// of it.
    ///
    /// rapier builds one limit constraint per limited DoF in every substep, with an `M⁻¹`
    /// solve for its Jacobian, and gives it non-zero impulse bounds only when the joint is
    /// already past the limit at the start of the substep (`unit_joint_limit_constraint`). A
    /// joint farther than `LIMIT_REACH + 2·|q̇|·dt` from both of its limits cannot get past one
    /// within this step, so its constraint would have bounds [0, 0] and apply nothing: leaving it
    /// out changes no number (tested bit for bit) and saves its cost.
    fn gate_joint_limits(&mut self) {
        const LIMIT_REACH: f64 = 0.1; // [rad]
        let dt = self.settings.dt;
        let gate = self.gate_limits;
        let Some(multibody) = self.world.multibody_joints.get_multibody_mut(self.mb) else {
            return;
        };
        for &(j, lo, hi) in &self.limited_joints {
            let q = self.truth.joint_positions[j];
            let reach = LIMIT_REACH + 2.0 * self.truth.joint_velocities[j].abs() * dt;
            let near = !gate || q - lo < reach || hi - q < reach || !q.is_finite();
            if let Some(link) = multibody.link_mut(self.link_id[self.spec.joints[j].child]) {
                link.joint.data.limit_axes.set(JointAxesMask::ANG_X, near);
            }
        }
    }

    /// Adds the torsional friction moment about world z to each foot in contact at the end of the last step
    /// ([`crate::settings::torsional_friction_torque`] of its normal force and yaw rate); nothing at the
    /// default μ_t = 0.
    fn apply_torsional_friction(&mut self) {
        let mu_t = self.settings.torsional_friction_m;
        if mu_t == 0.0 {
            return;
        }
        for f in 0..self.foot_link.len() {
            let contact = &self.truth.feet[f];
            if !contact.in_contact {
                continue;
            }
            let link = self.foot_link[f];
            let t_z = crate::settings::torsional_friction_torque(
                mu_t,
                contact.normal_force,
                self.w_world_link(link).z,
            );
            if let Some(rb) = self.world.bodies.get_mut(self.body[link]) {
                rb.add_torque(vec_to_glam(&Vector3::new(0.0, 0.0, t_z)), false);
            }
        }
    }

    /// Adds the active pushes' forces (at their points) and ages them.
    fn apply_pushes(&mut self) {
        let dt = self.settings.dt;
        for k in 0..self.pushes.len() {
            let p = self.pushes[k].clone();
            let fraction = (p.remaining.min(dt) / dt).clamp(0.0, 1.0);
            let iso_link = self.iso_world_link(p.link);
            let point = iso_link * nalgebra::Point3::from(p.p_link_point);
            let com = iso_link * nalgebra::Point3::from(self.spec.links[p.link].p_link_com);
            let force = fraction * p.f_world;
            let torque = (point - com).cross(&force);
            if let Some(rb) = self.world.bodies.get_mut(self.body[p.link]) {
                rb.add_force(vec_to_glam(&force), false);
                rb.add_torque(vec_to_glam(&torque), false);
            }
            self.pushes[k].remaining -= dt;
        }
        // A push whose remaining time is below a nanosecond is done (rounding of dt sums).
        self.pushes.retain(|p| p.remaining > 1e-9);
    }

    fn fail(&mut self, err: SimError) -> SimError {
        self.fault = Some(err.clone());
        err
    }

    fn body_name(&self, h: rapier3d_f64::dynamics::RigidBodyHandle) -> String {
        self.body.iter().position(|b| *b == h).map_or_else(
            || format!("<rapier body {h:?}>"),
            |i| self.spec.links[i].name.clone(),
        )
    }

    /// The rapier world (read-only), for diagnostics.
    pub fn rapier_world(&self) -> &rapier3d_f64::pipeline::PhysicsWorld {
        &self.world
    }

    /// Number of steps taken.
    pub fn step_count(&self) -> u64 {
        self.step_count
    }

    /// Pose of the torso frame, from the sensed state.
    pub fn iso_world_torso(&self) -> nalgebra::Isometry3<f64> {
        nalgebra::Isometry3::from_parts(self.sensed.p_world_torso.into(), self.sensed.q_world_torso)
    }

    #[cfg(test)]
    pub(crate) fn corrupt_velocity_for_test(&mut self) {
        if let Some(mb) = self.world.multibody_joints.get_multibody_mut(self.mb) {
            mb.generalized_velocity_mut()[self.dof[0]] = f64::NAN;
        }
    }
}

impl Plant for RapierBiped {
    type Error = SimError;

    fn sensed(&self) -> &Sensed {
        &self.sensed
    }

    fn joint_info(&self) -> &[JointInfo] {
        &self.joint_info
    }

    fn set_torques(&mut self, tau: &[f64]) -> Result<IndexMask, SimError> {
        let out = &mut self.tau;
        let clamped =
            crate::torque::clamp_to_effort(&self.spec, &self.actuated, tau, |_, j, c| out[j] = c)?;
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
        self.tau_applied.copy_from_slice(&self.tau);
        self.add_ankle_springs();
        self.apply_joint_torques();
        self.apply_pushes();
        self.apply_torsional_friction();
        self.gate_joint_limits();
        let was_in_contact = IndexMask::in_contact(&self.truth.feet);

        self.world.step();
        self.step_count += 1;

        if let Some(&h) = self.world.quarantine().bodies().first() {
            let body = self.body_name(h);
            return Err(self.fail(SimError::Quarantined { body, time }));
        }
        if let Some(i) = self.non_finite_link() {
            let body = self.spec.links[i].name.clone();
            return Err(self.fail(SimError::NonFinite { body, time }));
        }
        self.truth.time = time + self.settings.dt;
        self.update_truth();
        self.update_contacts();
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
    use crate::{InitialState, SimSettings, World};

    #[test]
    fn non_finite_state_stops_the_plant_naming_the_body_and_keeps_the_last_good_state() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/biped.urdf");
        let mut p = RapierBiped::from_urdf_path(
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
            SimError::Quarantined { body, .. } | SimError::NonFinite { body, .. } => {
                assert!(
                    p.robot().link_index(body).is_some(),
                    "error names '{body}', not a link"
                )
            }
            other => panic!("expected a fault naming a body, got {other:?}"),
        }
        assert_eq!(p.sensed(), &good, "the last good state must stay readable");
        assert!(matches!(p.step(), Err(SimError::Stopped { .. })));
    }

    /// Bit pattern of the sensed state, for exact comparisons.
    fn bits(s: &Sensed) -> Vec<u64> {
        let mut out: Vec<u64> = Vec::new();
        out.extend(s.p_world_torso.iter().map(|v| v.to_bits()));
        out.extend(s.q_world_torso.coords.iter().map(|v| v.to_bits()));
        out.extend(s.v_world_torso.iter().map(|v| v.to_bits()));
        out.extend(s.w_world_torso.iter().map(|v| v.to_bits()));
        out.extend(s.joint_positions.iter().map(|v| v.to_bits()));
        out.extend(s.joint_velocities.iter().map(|v| v.to_bits()));
        for f in &s.feet {
            out.extend(f.f_world.iter().map(|v| v.to_bits()));
        }
        out
    }

    /// The torsional friction acts on feet in contact only, and it brakes a spin about the vertical.
    /// - In the air (no contact) the histories with and without it are the same bit for bit.
    /// - Standing, with an initial yaw rate of 2 rad/s and zero torques, it turns the robot less over 0.1 s
    ///   than the soles' sliding friction alone. Its cap, 0.05 m × ≈ 290 N ≈ 15 N·m, is of the order of that
    ///   friction's couple (≈ 29 N·m for feet 0.2 m apart), so the difference is far above rounding.
    #[test]
    fn torsional_friction_brakes_a_spin_on_the_ground_and_does_nothing_in_the_air() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/biped.urdf");
        let run = |mu_t: f64, init: &InitialState| {
            let settings = SimSettings {
                torsional_friction_m: mu_t,
                ..SimSettings::default()
            };
            let mut p = RapierBiped::from_urdf_path(&path, settings, &World::default(), init)
                .expect("builds");
            let mut history = Vec::new();
            for _ in 0..100 {
                p.set_torques(&[0.0; 6]).expect("torques");
                p.step().expect("steps");
                history.extend(bits(p.sensed()));
            }
            (history, p.sensed().q_world_torso.euler_angles().2)
        };
        let air = InitialState {
            w_world_torso: nalgebra::Vector3::new(0.0, 0.0, 2.0),
            ..InitialState::biped_in_air(1.5)
        };
        assert_eq!(run(0.0, &air).0, run(0.05, &air).0, "in the air");
        let spinning = InitialState {
            w_world_torso: nalgebra::Vector3::new(0.0, 0.0, 2.0),
            ..InitialState::biped_standing()
        };
        let (_, yaw_sliding) = run(0.0, &spinning);
        let (_, yaw_torsion) = run(0.05, &spinning);
        assert!(
            yaw_sliding > 0.0 && yaw_torsion < yaw_sliding - 1e-3,
            "yaw after 0.1 s: {yaw_torsion} with torsional friction, {yaw_sliding} without"
        );
    }

    #[test]
    fn gating_joint_limits_changes_no_number_also_when_a_joint_hits_its_limit() {
        // Standing on the ground, the knees driven hard towards their upper limit (2.4 rad) and
        // the hip rolls towards theirs: over 600 steps the gated and the always-on limit
        // constraints must give bit-identical histories, and the knees must really reach the
        // limit (else the test would show nothing about the gate opening).
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/biped.urdf");
        let run = |gate: bool| {
            let mut p = RapierBiped::from_urdf_path(
                &path,
                SimSettings::default(),
                &World::default(),
                &InitialState::biped_standing(),
            )
            .expect("builds");
            p.gate_limits = gate;
            let mut history = Vec::new();
            let mut knee_max = f64::NEG_INFINITY;
            for _ in 0..600 {
                let q = &p.sensed().joint_positions;
                knee_max = knee_max.max(q[2]);
                let tau = [40.0, -30.0, 60.0, -40.0, -30.0, 60.0];
                p.set_torques(&tau).expect("torques");
                p.step().expect("steps");
                history.extend(bits(p.sensed()));
            }
            (history, knee_max)
        };
        let (gated, knee_max) = run(true);
        let (always, _) = run(false);
        assert!(
            knee_max > 2.4 - 0.02,
            "the left knee reached {knee_max} rad, expected its limit 2.4 rad"
        );
        let first_diff = gated.iter().zip(&always).position(|(x, y)| x != y);
        assert_eq!(
            first_diff, None,
            "gated and always-on limits differ at entry {first_diff:?}"
        );
    }
}
