//! [`RapierBiped`]: the robot of a URDF as one rapier3d-f64 multibody, and its construction.
//!
//! Every rapier body frame sits at its link's centre of mass, with the link's axes. (rapier
//! integrates the free root joint's position with the root body's centre-of-mass velocity, so a
//! root whose frame is not at its centre of mass would move inconsistently.) Link frames are
//! recovered as `iso_world_body · T(−p_link_com)`.

use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};
use rapier3d_f64::dynamics::{
    GenericJointBuilder, JointAxesMask, JointAxis, MassProperties, MultibodyIndex,
    RigidBodyBuilder, RigidBodyHandle,
};
use rapier3d_f64::geometry::{ColliderBuilder, ColliderHandle, Group, InteractionGroups};
use rapier3d_f64::math::Vector;
use rapier3d_f64::pipeline::PhysicsWorld;

use crate::error::BuildError;
use crate::glam_na::{iso_to_glam, iso_to_na, mat_to_glam};
use crate::initial::InitialState;
use crate::push::ActivePush;
use crate::robot::{RobotSpec, ShapeSpec};
use crate::sensing::{IndexMask, JointInfo, Sensed};
use crate::settings::{FootShape, SimSettings};
use crate::world::World;

/// The robot's colliders are in group 1 and meet only group 2 (the world): no self-collision.
const ROBOT_GROUPS: InteractionGroups = InteractionGroups::new(
    Group::GROUP_1,
    Group::GROUP_2,
    rapier3d_f64::geometry::InteractionTestMode::And,
);
const WORLD_GROUPS: InteractionGroups = InteractionGroups::new(
    Group::GROUP_2,
    Group::GROUP_1,
    rapier3d_f64::geometry::InteractionTestMode::And,
);

/// The biped (any URDF tree of revolute joints) in rapier3d-f64, driven only by joint torques.
pub struct RapierBiped {
    pub(crate) spec: RobotSpec,
    pub(crate) settings: SimSettings,
    pub(crate) world: PhysicsWorld,
    /// Per link: its rigid body.
    pub(crate) body: Vec<RigidBodyHandle>,
    /// Per link: its rapier multibody link id.
    pub(crate) link_id: Vec<usize>,
    /// Per moving joint: its index in rapier's generalized velocity.
    pub(crate) dof: Vec<usize>,
    pub(crate) mb: MultibodyIndex,
    /// Number of base DoFs in rapier's generalized velocity (6 floating, 0 fixed).
    pub(crate) base_dofs: usize,
    /// Per foot: its colliders.
    pub(crate) foot_colliders: Vec<Vec<ColliderHandle>>,
    /// Per foot: its link (index into the spec's links).
    pub(crate) foot_link: Vec<usize>,
    /// Robot colliders that are not on a foot.
    pub(crate) body_colliders: Vec<ColliderHandle>,
    /// Per actuated joint (torque-vector index): moving-joint index.
    pub(crate) actuated: Vec<usize>,
    /// Passive joints carrying the swing spring: (moving-joint index, foot index).
    pub(crate) spring_joints: Vec<(usize, usize)>,
    /// Moving joints with position limits: (moving-joint index, lower, upper `[rad]`).
    pub(crate) limited_joints: Vec<(usize, f64, f64)>,
    /// Put a joint's limit constraint into rapier's solver only near the limit (see
    /// `step::gate_joint_limits`). Always true outside the test that shows it changes nothing.
    pub(crate) gate_limits: bool,
    /// Per moving joint: torque for the next step `[N·m]` (clamped command; springs added at step).
    pub(crate) tau: Vec<f64>,
    /// Per moving joint: torque applied during the last step `[N·m]`.
    pub(crate) tau_applied: Vec<f64>,
    pub(crate) clamped: IndexMask,
    pub(crate) pushes: Vec<ActivePush>,
    pub(crate) truth: Sensed,
    pub(crate) sensed: Sensed,
    pub(crate) joint_info: Vec<JointInfo>,
    pub(crate) fault: Option<crate::SimError>,
    pub(crate) step_count: u64,
}

impl std::fmt::Debug for RapierBiped {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RapierBiped")
            .field("robot", &self.spec.name)
            .field("time", &self.truth.time)
            .field("settings", &self.settings)
            .field("fault", &self.fault)
            .finish_non_exhaustive()
    }
}

/// Rotation taking x̂ to `axis` (rapier's revolute multibody joints turn about their frame's x).
fn x_to_axis(axis: &Unit<Vector3<f64>>) -> UnitQuaternion<f64> {
    UnitQuaternion::rotation_between(&Vector3::x(), axis).unwrap_or_else(|| {
        // axis = −x: any half-turn about an axis orthogonal to x.
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI)
    })
}

fn t(v: Vector3<f64>) -> Isometry3<f64> {
    Isometry3::from_parts(Translation3::from(v), UnitQuaternion::identity())
}

/// rapier collider for a URDF collision shape, and the pose of rapier's shape in the URDF shape
/// frame. `foot_shape` is `Some` for a foot's shapes: a foot box becomes the chosen contact shape.
fn collider_shape(
    shape: &ShapeSpec,
    foot_shape: Option<FootShape>,
) -> (ColliderBuilder, Isometry3<f64>) {
    match *shape {
        ShapeSpec::Box { size } => match foot_shape {
            None | Some(FootShape::UrdfBox) => (
                ColliderBuilder::cuboid(size.x / 2.0, size.y / 2.0, size.z / 2.0),
                Isometry3::identity(),
            ),
            Some(FootShape::SoleLine) => {
                // Along the longest edge, radius half the shortest, spanning the box.
                let long = size.imax();
                let radius = size.min() / 2.0;
                let mut half = Vector::ZERO;
                half[long] = size[long] / 2.0 - radius;
                (
                    ColliderBuilder::capsule_from_endpoints(-half, half, radius),
                    Isometry3::identity(),
                )
            }
            Some(FootShape::SolePoint) => (
                ColliderBuilder::ball(size.min() / 2.0),
                Isometry3::identity(),
            ),
        },
        ShapeSpec::Sphere { radius } => (ColliderBuilder::ball(radius), Isometry3::identity()),
        // rapier's cylinders run along y, URDF's along z: a quarter turn about x.
        ShapeSpec::Cylinder { radius, length } => (
            ColliderBuilder::cylinder(length / 2.0, radius),
            Isometry3::from_parts(
                Translation3::identity(),
                UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2),
            ),
        ),
    }
}

impl RapierBiped {
    /// Builds the plant from a URDF file.
    pub fn from_urdf_path(
        path: &std::path::Path,
        settings: SimSettings,
        world: &World,
        initial: &InitialState,
    ) -> Result<Self, BuildError> {
        Self::new(RobotSpec::from_urdf_path(path)?, settings, world, initial)
    }

    /// Builds the plant from a URDF string.
    pub fn from_urdf_str(
        urdf: &str,
        settings: SimSettings,
        world: &World,
        initial: &InitialState,
    ) -> Result<Self, BuildError> {
        Self::new(RobotSpec::from_urdf_str(urdf)?, settings, world, initial)
    }

    /// Builds the plant from an already validated robot description.
    pub fn new(
        spec: RobotSpec,
        settings: SimSettings,
        world_desc: &World,
        initial: &InitialState,
    ) -> Result<Self, BuildError> {
        settings.validate()?;
        world_desc.validate()?;
        let n_joints = spec.joints.len();
        let feet: Vec<usize> = settings
            .foot_links
            .iter()
            .map(|name| {
                spec.link_index(name)
                    .ok_or_else(|| BuildError::UnknownLink { name: name.clone() })
            })
            .collect::<Result<_, _>>()?;
        for &f in &feet {
            if spec.links[f].collisions.is_empty() {
                return Err(BuildError::FootWithoutCollision {
                    link: spec.links[f].name.clone(),
                });
            }
        }
        let actuated: Vec<usize> = (0..n_joints)
            .filter(|&j| spec.joints[j].is_actuated())
            .collect();
        if actuated.len() > 64 {
            return Err(BuildError::TooMany {
                what: "actuated joints",
                count: actuated.len(),
            });
        }
        if feet.len() > 64 {
            return Err(BuildError::TooMany {
                what: "feet",
                count: feet.len(),
            });
        }
        validate_initial(&spec, initial)?;

        let mut world = PhysicsWorld::new();
        world.gravity = Vector::new(0.0, 0.0, settings.gravity_z);
        world.integration_parameters.dt = settings.dt;
        world.integration_parameters.num_solver_iterations = settings.solver_iterations;
        // No CCD anywhere: at 1 ms and walking speeds nothing moves a collider's size per step,
        // and 0 also skips rapier's per-body "moving fast" test against fixed colliders.
        world.integration_parameters.max_ccd_substeps = 0;

        // Bodies at their initial forward-kinematics poses (the multibody re-derives them anyway).
        let link_poses = spec.link_poses(&initial.iso_world_torso, &initial.joint_positions);
        let mut body = Vec::with_capacity(spec.links.len());
        let mut body_colliders = Vec::new();
        let mut foot_colliders = vec![Vec::new(); feet.len()];
        for (i, link) in spec.links.iter().enumerate() {
            let iso_world_body = link_poses[i] * t(link.p_link_com);
            let builder = if i == 0 && initial.fixed_base {
                RigidBodyBuilder::fixed()
            } else {
                RigidBodyBuilder::dynamic()
            };
            let rb = builder
                .pose(iso_to_glam(&iso_world_body))
                .additional_mass_properties(MassProperties::with_inertia_matrix(
                    Vector::ZERO,
                    link.mass,
                    mat_to_glam(&link.inertia_link),
                ))
                .can_sleep(false)
                .linear_damping(0.0)
                .angular_damping(0.0)
                .ccd_enabled(false);
            let h = world.insert_body(rb);
            body.push(h);
            let foot_index = feet.iter().position(|&f| f == i);
            if foot_index.is_none() && !settings.body_collisions {
                continue;
            }
            for c in &link.collisions {
                let foot_shape = foot_index.map(|_| settings.foot_shape);
                let (builder, iso_shape_rapier) = collider_shape(&c.shape, foot_shape);
                let iso_body_shape = t(-link.p_link_com) * c.iso_link_shape * iso_shape_rapier;
                let collider = builder
                    .position(iso_to_glam(&iso_body_shape))
                    .density(0.0)
                    .friction(1.0)
                    .restitution(0.0)
                    .collision_groups(ROBOT_GROUPS)
                    .solver_groups(ROBOT_GROUPS);
                let ch = world.insert_collider(collider, Some(h));
                match foot_index {
                    Some(f) => foot_colliders[f].push(ch),
                    None => body_colliders.push(ch),
                }
            }
        }

        if let Some(h) = world_desc.ground_height {
            let ground = ColliderBuilder::halfspace(Unit::new_unchecked(Vector::Z))
                .translation(Vector::new(0.0, 0.0, h))
                .friction(settings.ground_friction)
                .collision_groups(WORLD_GROUPS)
                .solver_groups(WORLD_GROUPS);
            world.insert_collider(ground, None);
        }
        for o in &world_desc.obstacles {
            let b = ColliderBuilder::cuboid(o.size.x / 2.0, o.size.y / 2.0, o.size.z / 2.0)
                .position(iso_to_glam(&o.iso_world_box))
                .friction(settings.ground_friction)
                .collision_groups(WORLD_GROUPS)
                .solver_groups(WORLD_GROUPS);
            world.insert_collider(b, None);
        }

        // Multibody joints, inserted in depth-first pre-order so rapier's link order is ours.
        for joint in &spec.joints {
            let a = x_to_axis(&joint.axis);
            let c_parent = spec.links[joint.parent].p_link_com;
            let c_child = spec.links[joint.child].p_link_com;
            let frame1 = t(-c_parent) * joint.iso_parent_child0 * a;
            let frame2 = t(-c_child) * a;
            let mut builder = GenericJointBuilder::new(JointAxesMask::LOCKED_REVOLUTE_AXES)
                .local_frame1(iso_to_glam(&frame1))
                .local_frame2(iso_to_glam(&frame2))
                .contacts_enabled(false);
            if let Some((lo, hi)) = joint.limits {
                builder = builder.limits(JointAxis::AngX, [lo, hi]);
            }
            world
                .multibody_joints
                .insert(body[joint.parent], body[joint.child], builder.build(), true)
                .ok_or_else(|| BuildError::RapierJoint {
                    joint: joint.name.clone(),
                })?;
        }

        let root_link = world
            .multibody_joints
            .rigid_body_link(body[0])
            .copied()
            .ok_or_else(|| BuildError::RapierJoint {
                joint: spec
                    .joints
                    .first()
                    .map_or_else(|| "<none>".into(), |j| j.name.clone()),
            })?;
        let mb = root_link.multibody;
        let mut link_id = Vec::with_capacity(body.len());
        for (i, h) in body.iter().enumerate() {
            let l = world.multibody_joints.rigid_body_link(*h).copied();
            match l {
                Some(l) if l.multibody == mb => link_id.push(l.id),
                _ => {
                    return Err(BuildError::RapierJoint {
                        joint: spec.links[i].name.clone(),
                    });
                }
            }
        }

        let base_dofs = if initial.fixed_base { 0 } else { 6 };
        let mut dof = Vec::with_capacity(n_joints);
        {
            let multibody = world
                .multibody_joints
                .get_multibody_mut(mb)
                .ok_or_else(|| BuildError::RapierJoint {
                    joint: "<root>".into(),
                })?;
            // Resolve the root type (free or fixed) so the DoF layout is final.
            multibody.forward_kinematics(&world.bodies, true);
            multibody.set_self_contacts_enabled(false);
            for joint in &spec.joints {
                let l = multibody.link(link_id[joint.child]).ok_or_else(|| {
                    BuildError::RapierJoint {
                        joint: joint.name.clone(),
                    }
                })?;
                dof.push(l.assembly_id());
            }
            let ndofs = multibody.ndofs();
            if ndofs != base_dofs + n_joints {
                return Err(BuildError::RapierJoint {
                    joint: format!(
                        "<multibody has {ndofs} DoFs, expected {}>",
                        base_dofs + n_joints
                    ),
                });
            }
            // Replace rapier's hidden default damping (0.1 on every free angular DoF, base
            // included): the base gets 0, each joint its URDF damping plus the extra setting.
            multibody.damping_mut().fill(0.0);
            multibody.frictions_mut().fill(0.0);
            for (j, joint) in spec.joints.iter().enumerate() {
                multibody.damping_mut()[dof[j]] = joint.damping + settings.extra_joint_damping;
                multibody.frictions_mut()[dof[j]] = joint.friction;
            }
            let mut disp = vec![0.0; ndofs];
            for (j, &q) in initial.joint_positions.iter().enumerate() {
                disp[dof[j]] = q;
            }
            multibody.apply_displacements(&disp);
            multibody.forward_kinematics(&world.bodies, true);
            multibody.update_rigid_bodies(&mut world.bodies, true);
            // Initial velocities. rapier's free root takes the root body's centre-of-mass
            // velocity: v_com = v_origin + ω × (R·p_link_com).
            let mut vel = multibody.generalized_velocity_mut();
            if base_dofs == 6 {
                let r_com = initial.iso_world_torso.rotation * spec.links[0].p_link_com;
                let w = initial.w_world_torso;
                let v_com = initial.v_world_torso + w.cross(&r_com);
                for k in 0..3 {
                    vel[k] = v_com[k];
                    vel[3 + k] = w[k];
                }
            }
            for (j, &qd) in initial.joint_velocities.iter().enumerate() {
                vel[dof[j]] = qd;
            }
        }

        let spring_joints: Vec<(usize, usize)> = (0..n_joints)
            .filter(|&j| !spec.joints[j].is_actuated())
            .filter_map(|j| {
                feet.iter()
                    .position(|&f| f == spec.joints[j].child)
                    .map(|f| (j, f))
            })
            .collect();
        let limited_joints: Vec<(usize, f64, f64)> = spec
            .joints
            .iter()
            .enumerate()
            .filter_map(|(j, joint)| joint.limits.map(|(lo, hi)| (j, lo, hi)))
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
        let n_feet = feet.len();
        let mut plant = Self {
            spec,
            settings,
            world,
            body,
            link_id,
            dof,
            mb,
            base_dofs,
            foot_colliders,
            foot_link: feet,
            body_colliders,
            actuated,
            spring_joints,
            limited_joints,
            gate_limits: true,
            tau: vec![0.0; n_joints],
            tau_applied: vec![0.0; n_joints],
            clamped: IndexMask::default(),
            pushes: Vec::with_capacity(4),
            truth: Sensed::zeroed(n_joints, n_feet),
            sensed: Sensed::zeroed(n_joints, n_feet),
            joint_info,
            fault: None,
            step_count: 0,
        };
        if initial.feet_on_ground
            && let Some(h) = world_desc.ground_height
        {
            let dz = h - plant.lowest_foot_point();
            plant.shift_base(dz);
        }
        plant.update_truth();
        crate::sensing::measure(&plant.truth, &mut plant.sensed);
        Ok(plant)
    }

    /// Lowest z of any foot collider `[m]` (the support point of its shape towards −z).
    fn lowest_foot_point(&self) -> f64 {
        let mut z_min = f64::INFINITY;
        for colliders in &self.foot_colliders {
            for &ch in colliders {
                let Some(collider) = self.world.colliders.get(ch) else {
                    continue;
                };
                let Some(rb) = collider.parent().and_then(|h| self.world.bodies.get(h)) else {
                    continue;
                };
                let pose =
                    *rb.position() * collider.position_wrt_parent().copied().unwrap_or_default();
                if let Some(shape) = collider.shape().as_support_map() {
                    z_min = z_min.min(shape.support_point(&pose, -Vector::Z).z);
                }
            }
        }
        z_min
    }

    /// Moves the whole robot up by `dz` `[m]`.
    fn shift_base(&mut self, dz: f64) {
        let h = self.body[0];
        if let Some(rb) = self.world.bodies.get_mut(h) {
            let mut pose = *rb.position();
            pose.translation.z += dz;
            rb.set_position(pose, true);
        }
        if let Some(multibody) = self.world.multibody_joints.get_multibody_mut(self.mb) {
            multibody.forward_kinematics(&self.world.bodies, true);
            multibody.update_rigid_bodies(&mut self.world.bodies, true);
        }
    }

    /// Pose of link `i`'s URDF frame in the world (from the multibody's current kinematics).
    pub(crate) fn iso_world_link(&self, i: usize) -> Isometry3<f64> {
        let multibody = &self.world.multibody_joints[self.mb];
        let pose = multibody
            .link(self.link_id[i])
            .map(|l| *l.local_to_world())
            .unwrap_or_default();
        iso_to_na(&pose) * t(-self.spec.links[i].p_link_com)
    }

    /// The robot description the plant was built from.
    pub fn robot(&self) -> &RobotSpec {
        &self.spec
    }

    /// The settings the plant was built with.
    pub fn settings(&self) -> &SimSettings {
        &self.settings
    }

    /// Total mass of the robot `[kg]`.
    pub fn total_mass(&self) -> f64 {
        self.spec.total_mass()
    }

    /// Torque applied on each moving joint during the last step (actuator command after clamping,
    /// plus the ankle swing spring), plant joint order `[N·m]`.
    pub fn applied_joint_torques(&self) -> &[f64] {
        &self.tau_applied
    }
}

pub(crate) fn validate_initial(spec: &RobotSpec, initial: &InitialState) -> Result<(), BuildError> {
    let n = spec.joints.len();
    if initial.joint_positions.len() != n {
        return Err(BuildError::InitialLength {
            expected: n,
            got: initial.joint_positions.len(),
        });
    }
    let t = initial.iso_world_torso.translation.vector;
    let q = initial.iso_world_torso.rotation.coords;
    if !t.iter().chain(q.iter()).all(|v| v.is_finite()) {
        return Err(BuildError::BadInitial {
            problem: format!("non-finite torso pose {t:?}"),
        });
    }
    if !initial.joint_velocities.is_empty() && initial.joint_velocities.len() != n {
        return Err(BuildError::BadInitial {
            problem: format!(
                "{} joint velocities given, the robot has {n} moving joints",
                initial.joint_velocities.len()
            ),
        });
    }
    let twist = initial
        .v_world_torso
        .iter()
        .chain(initial.w_world_torso.iter());
    if !twist
        .chain(initial.joint_velocities.iter())
        .all(|v| v.is_finite())
    {
        return Err(BuildError::BadInitial {
            problem: "non-finite initial velocity".into(),
        });
    }
    for (j, &qj) in initial.joint_positions.iter().enumerate() {
        let joint = &spec.joints[j];
        if !qj.is_finite() {
            return Err(BuildError::BadInitial {
                problem: format!("joint '{}' position {qj} is not finite", joint.name),
            });
        }
        if let Some((lo, hi)) = joint.limits
            && !(lo..=hi).contains(&qj)
        {
            return Err(BuildError::BadInitial {
                problem: format!("joint '{}' position {qj} outside [{lo}, {hi}]", joint.name),
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Plant;

    /// Contact points of each foot with the world in the solver's manifolds.
    fn contact_points_per_foot(p: &RapierBiped) -> Vec<usize> {
        p.foot_colliders
            .iter()
            .map(|colliders| {
                colliders
                    .iter()
                    .flat_map(|&c| p.world.narrow_phase.contact_pairs_with(c))
                    .flat_map(|pair| pair.solver_manifolds())
                    .map(|m| m.points.len())
                    .sum()
            })
            .collect()
    }

    #[test]
    fn foot_shapes_share_the_sole_and_touch_flat_ground_at_4_2_and_1_points() {
        // Standing on flat ground with level feet: the box gives its 4 sole corners, the sole
        // line its 2 ends, the sole point 1; all three are lowered onto the ground by the same
        // amount (their lowest point is the URDF sole, 1 cm below the ankle axis), so the torso
        // starts at the same height (to rounding: the support points are computed per shape).
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/biped.urdf");
        let mut z_torso = Vec::new();
        for (shape, points) in [
            (FootShape::UrdfBox, 4),
            (FootShape::SoleLine, 2),
            (FootShape::SolePoint, 1),
        ] {
            let settings = SimSettings {
                foot_shape: shape,
                ..Default::default()
            };
            let mut p = RapierBiped::from_urdf_path(
                &path,
                settings,
                &World::default(),
                &InitialState::biped_standing(),
            )
            .expect("builds");
            z_torso.push(p.sensed().p_world_torso.z);
            for _ in 0..3 {
                p.step().expect("steps");
            }
            assert_eq!(
                contact_points_per_foot(&p),
                vec![points; 2],
                "{shape:?}: contact points per foot"
            );
        }
        for z in &z_torso {
            assert!(
                (z - z_torso[0]).abs() < 1e-12,
                "torso heights {z_torso:?} differ"
            );
        }
        // Nominal stance: hip 0.80·cos 0.35 + 0.01 above the sole (docs/robot.md).
        let expected = 0.80 * 0.35f64.cos() + 0.01;
        assert!(
            (z_torso[0] - expected).abs() < 1e-9,
            "torso at {} m, expected {expected} m",
            z_torso[0]
        );
    }
}
