//! The robot as the plant needs it, read from URDF with `urdf-rs` and validated.
//!
//! Links are stored in depth-first pre-order of the tree from the root, children in the order their
//! joints appear in the URDF; moving joint `i` is the parent joint of link `i + 1`. This is the joint
//! order of the sensed state and of the controller's model.

use nalgebra::{Isometry3, Matrix3, Translation3, Unit, UnitQuaternion, Vector3};

use crate::error::BuildError;

/// Collision shape of a link, in the link frame.
#[derive(Debug, Clone, PartialEq)]
pub enum ShapeSpec {
    /// A box with full edge lengths `[m]`.
    Box {
        /// Full edge lengths (x, y, z) `[m]`.
        size: Vector3<f64>,
    },
    /// A cylinder along the shape frame's z axis.
    Cylinder {
        /// Radius `[m]`.
        radius: f64,
        /// Full length `[m]`.
        length: f64,
    },
    /// A sphere.
    Sphere {
        /// Radius `[m]`.
        radius: f64,
    },
}

/// One `<collision>` element.
#[derive(Debug, Clone, PartialEq)]
pub struct CollisionSpec {
    /// Pose of the shape frame in the link frame.
    pub iso_link_shape: Isometry3<f64>,
    /// The shape.
    pub shape: ShapeSpec,
}

/// One link.
#[derive(Debug, Clone, PartialEq)]
pub struct LinkSpec {
    /// URDF name.
    pub name: String,
    /// Mass `[kg]`.
    pub mass: f64,
    /// Centre of mass in the link frame `[m]`.
    pub p_link_com: Vector3<f64>,
    /// Rotational inertia about the centre of mass, in link axes `[kg·m²]` (the URDF
    /// `<inertial><origin rpy>` rotation applied).
    pub inertia_link: Matrix3<f64>,
    /// Collision geometry.
    pub collisions: Vec<CollisionSpec>,
    /// Index of the parent link (`None` for the root).
    pub parent: Option<usize>,
}

/// One moving (revolute or continuous) joint.
#[derive(Debug, Clone, PartialEq)]
pub struct JointSpec {
    /// URDF name.
    pub name: String,
    /// Index of the parent link.
    pub parent: usize,
    /// Index of the child link.
    pub child: usize,
    /// Pose of the child link frame at q = 0 in the parent link frame (`<origin>`).
    pub iso_parent_child0: Isometry3<f64>,
    /// Rotation axis, unit, in the child (= joint) frame.
    pub axis: Unit<Vector3<f64>>,
    /// Position limits `[rad]` (`None` for a continuous joint).
    pub limits: Option<(f64, f64)>,
    /// Torque limit `[N·m]`; 0 means passive (no actuator).
    pub effort: f64,
    /// Viscous damping from `<dynamics damping>` `[N·m·s/rad]`.
    pub damping: f64,
    /// Dry friction from `<dynamics friction>` `[N·m]`.
    pub friction: f64,
}

impl JointSpec {
    /// Is the joint driven by an actuator (effort > 0)?
    pub fn is_actuated(&self) -> bool {
        self.effort > 0.0
    }
}

/// The validated robot.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotSpec {
    /// Robot name.
    pub name: String,
    /// Links, depth-first pre-order; index 0 is the root (floating base).
    pub links: Vec<LinkSpec>,
    /// Moving joints; `joints[i].child == i + 1`.
    pub joints: Vec<JointSpec>,
}

impl RobotSpec {
    /// Reads and validates a URDF file.
    pub fn from_urdf_path(path: &std::path::Path) -> Result<Self, BuildError> {
        let text = std::fs::read_to_string(path).map_err(|e| BuildError::Urdf {
            source_name: path.display().to_string(),
            message: e.to_string(),
        })?;
        Self::parse(&text, &path.display().to_string())
    }

    /// Reads and validates a URDF string.
    pub fn from_urdf_str(text: &str) -> Result<Self, BuildError> {
        Self::parse(text, "<string>")
    }

    /// Index of the link called `name`.
    pub fn link_index(&self, name: &str) -> Option<usize> {
        self.links.iter().position(|l| l.name == name)
    }

    /// Total mass `[kg]`.
    pub fn total_mass(&self) -> f64 {
        self.links.iter().map(|l| l.mass).sum()
    }

    /// World pose of every link frame (index as [`RobotSpec::links`]) by forward kinematics of the tree:
    /// `T_world_child = T_world_parent · T_parent_child(q = 0) · R(axis, q_j)`, from the root's world pose and
    /// one position per moving joint `[rad]` (a joint beyond `q`'s length is taken at 0).
    pub fn link_poses(&self, iso_world_root: &Isometry3<f64>, q: &[f64]) -> Vec<Isometry3<f64>> {
        let mut poses = vec![*iso_world_root; self.links.len()];
        for (j, joint) in self.joints.iter().enumerate() {
            let angle = q.get(j).copied().unwrap_or(0.0);
            let rot = UnitQuaternion::from_axis_angle(&joint.axis, angle);
            poses[joint.child] = poses[joint.parent] * joint.iso_parent_child0 * rot;
        }
        poses
    }

    fn parse(text: &str, source_name: &str) -> Result<Self, BuildError> {
        let robot = urdf_rs::read_from_string(text).map_err(|e| BuildError::Urdf {
            source_name: source_name.to_owned(),
            message: e.to_string(),
        })?;
        build_spec(&robot)
    }
}

fn iso_from_urdf(pose: &urdf_rs::Pose) -> Option<Isometry3<f64>> {
    let [x, y, z] = pose.xyz.0;
    let [r, p, yaw] = pose.rpy.0;
    if ![x, y, z, r, p, yaw].iter().all(|v| v.is_finite()) {
        return None;
    }
    // URDF rpy: R = Rz(yaw) Ry(pitch) Rx(roll), which is nalgebra's from_euler_angles.
    Some(Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_euler_angles(r, p, yaw),
    ))
}

fn bad_link(link: &str, problem: String) -> BuildError {
    BuildError::BadLink {
        link: link.to_owned(),
        problem,
    }
}

fn bad_joint(joint: &str, problem: String) -> BuildError {
    BuildError::BadJoint {
        joint: joint.to_owned(),
        problem,
    }
}

fn link_data(link: &urdf_rs::Link) -> Result<LinkSpec, BuildError> {
    let name = &link.name;
    let mass = link.inertial.mass.value;
    if !(mass.is_finite() && mass > 0.0) {
        return Err(bad_link(
            name,
            format!("mass {mass} kg must be finite and > 0"),
        ));
    }
    let iso = iso_from_urdf(&link.inertial.origin)
        .ok_or_else(|| bad_link(name, "non-finite <inertial><origin>".into()))?;
    let i = &link.inertial.inertia;
    let inertia_frame = Matrix3::new(
        i.ixx, i.ixy, i.ixz, //
        i.ixy, i.iyy, i.iyz, //
        i.ixz, i.iyz, i.izz,
    );
    if !inertia_frame.iter().all(|v| v.is_finite()) {
        return Err(bad_link(name, "non-finite inertia".into()));
    }
    let eig = inertia_frame.symmetric_eigenvalues();
    let hi = eig.max();
    if eig.min() <= 0.0 {
        return Err(bad_link(
            name,
            format!("inertia is not positive definite (eigenvalues {eig:?})"),
        ));
    }
    // Principal moments of a physical body satisfy the triangle inequality; allow rounding.
    let sum = eig.sum();
    if 2.0 * hi > sum * (1.0 + 1e-6) {
        return Err(bad_link(
            name,
            format!("inertia violates the triangle inequality (eigenvalues {eig:?}, max {hi})"),
        ));
    }
    let r = iso.rotation.to_rotation_matrix();
    let inertia_link = r.matrix() * inertia_frame * r.matrix().transpose();
    let mut collisions = Vec::with_capacity(link.collision.len());
    for c in &link.collision {
        let iso_link_shape = iso_from_urdf(&c.origin)
            .ok_or_else(|| bad_link(name, "non-finite <collision><origin>".into()))?;
        let positive = |v: f64| v.is_finite() && v > 0.0;
        let shape = match &c.geometry {
            urdf_rs::Geometry::Box { size } => {
                let s = Vector3::from(size.0);
                if !s.iter().all(|&v| positive(v)) {
                    return Err(bad_link(
                        name,
                        format!("collision box size {:?} must be > 0", size.0),
                    ));
                }
                ShapeSpec::Box { size: s }
            }
            urdf_rs::Geometry::Cylinder { radius, length } => {
                if !(positive(*radius) && positive(*length)) {
                    return Err(bad_link(
                        name,
                        format!("collision cylinder radius {radius}, length {length} must be > 0"),
                    ));
                }
                ShapeSpec::Cylinder {
                    radius: *radius,
                    length: *length,
                }
            }
            urdf_rs::Geometry::Sphere { radius } => {
                if !positive(*radius) {
                    return Err(bad_link(
                        name,
                        format!("collision sphere radius {radius} must be > 0"),
                    ));
                }
                ShapeSpec::Sphere { radius: *radius }
            }
            other => {
                return Err(bad_link(
                    name,
                    format!(
                        "unsupported collision geometry {other:?} (box, cylinder, sphere only)"
                    ),
                ));
            }
        };
        collisions.push(CollisionSpec {
            iso_link_shape,
            shape,
        });
    }
    Ok(LinkSpec {
        name: name.clone(),
        mass,
        p_link_com: iso.translation.vector,
        inertia_link,
        collisions,
        parent: None,
    })
}

fn build_spec(robot: &urdf_rs::Robot) -> Result<RobotSpec, BuildError> {
    // Unique link names.
    for (i, l) in robot.links.iter().enumerate() {
        if robot.links[..i].iter().any(|o| o.name == l.name) {
            return Err(BuildError::BadTree {
                problem: format!("link '{}' is defined twice", l.name),
            });
        }
    }
    if robot.links.is_empty() {
        return Err(BuildError::BadTree {
            problem: "the robot has no link".into(),
        });
    }
    let link_pos = |name: &str| robot.links.iter().position(|l| l.name == name);
    // Per URDF link: its parent joint (index into robot.joints).
    let mut parent_joint: Vec<Option<usize>> = vec![None; robot.links.len()];
    for (j, joint) in robot.joints.iter().enumerate() {
        if robot.joints[..j].iter().any(|o| o.name == joint.name) {
            return Err(BuildError::BadTree {
                problem: format!("joint '{}' is defined twice", joint.name),
            });
        }
        let parent = link_pos(&joint.parent.link).ok_or_else(|| BuildError::BadTree {
            problem: format!(
                "joint '{}' names unknown parent link '{}'",
                joint.name, joint.parent.link
            ),
        })?;
        let child = link_pos(&joint.child.link).ok_or_else(|| BuildError::BadTree {
            problem: format!(
                "joint '{}' names unknown child link '{}'",
                joint.name, joint.child.link
            ),
        })?;
        if parent == child {
            return Err(BuildError::BadTree {
                problem: format!(
                    "joint '{}' connects link '{}' to itself",
                    joint.name, joint.parent.link
                ),
            });
        }
        if let Some(other) = parent_joint[child] {
            return Err(BuildError::BadTree {
                problem: format!(
                    "link '{}' has two parent joints, '{}' and '{}'",
                    joint.child.link, robot.joints[other].name, joint.name
                ),
            });
        }
        parent_joint[child] = Some(j);
    }
    let roots: Vec<usize> = (0..robot.links.len())
        .filter(|&i| parent_joint[i].is_none())
        .collect();
    if roots.len() != 1 {
        let names: Vec<&str> = roots
            .iter()
            .map(|&i| robot.links[i].name.as_str())
            .collect();
        return Err(BuildError::BadTree {
            problem: format!("expected exactly one root link, found {names:?} (or a cycle)"),
        });
    }
    // Depth-first pre-order from the root; children in URDF joint order.
    let mut order: Vec<usize> = Vec::with_capacity(robot.links.len());
    let mut stack = vec![roots[0]];
    while let Some(l) = stack.pop() {
        order.push(l);
        let children: Vec<usize> = robot
            .joints
            .iter()
            .filter(|j| j.parent.link == robot.links[l].name)
            .filter_map(|j| link_pos(&j.child.link))
            .collect();
        stack.extend(children.into_iter().rev());
    }
    if order.len() != robot.links.len() {
        let unreached: Vec<&str> = (0..robot.links.len())
            .filter(|i| !order.contains(i))
            .map(|i| robot.links[i].name.as_str())
            .collect();
        return Err(BuildError::BadTree {
            problem: format!("links {unreached:?} are not reachable from the root (cycle)"),
        });
    }
    let mut new_index = vec![0usize; robot.links.len()];
    for (k, &l) in order.iter().enumerate() {
        new_index[l] = k;
    }
    let mut links = Vec::with_capacity(order.len());
    let mut joints = Vec::with_capacity(order.len() - 1);
    for &l in &order {
        let mut link = link_data(&robot.links[l])?;
        if let Some(j) = parent_joint[l] {
            let uj = &robot.joints[j];
            let name = &uj.name;
            let limits = match uj.joint_type {
                urdf_rs::JointType::Revolute => {
                    let (lo, hi) = (uj.limit.lower, uj.limit.upper);
                    if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                        return Err(bad_joint(
                            name,
                            format!(
                                "limits lower {lo}, upper {hi} must be finite with lower < upper (is <limit> missing?)"
                            ),
                        ));
                    }
                    Some((lo, hi))
                }
                urdf_rs::JointType::Continuous => None,
                ref other => {
                    return Err(bad_joint(
                        name,
                        format!("unsupported joint type {other:?} (revolute and continuous only)"),
                    ));
                }
            };
            let effort = uj.limit.effort;
            if !(effort.is_finite() && effort >= 0.0) {
                return Err(bad_joint(
                    name,
                    format!("effort {effort} N·m must be finite and >= 0"),
                ));
            }
            let axis = Vector3::from(uj.axis.xyz.0);
            if !(axis.iter().all(|v| v.is_finite()) && axis.norm() > 1e-9) {
                return Err(bad_joint(
                    name,
                    format!("axis {:?} must be finite and non-zero", uj.axis.xyz.0),
                ));
            }
            let iso = iso_from_urdf(&uj.origin)
                .ok_or_else(|| bad_joint(name, "non-finite <origin>".into()))?;
            let (damping, friction) = uj
                .dynamics
                .as_ref()
                .map_or((0.0, 0.0), |d| (d.damping, d.friction));
            if !(damping.is_finite() && damping >= 0.0 && friction.is_finite() && friction >= 0.0) {
                return Err(bad_joint(
                    name,
                    format!(
                        "dynamics damping {damping}, friction {friction} must be finite and >= 0"
                    ),
                ));
            }
            let parent = new_index[link_pos(&uj.parent.link).unwrap_or(0)];
            link.parent = Some(parent);
            joints.push(JointSpec {
                name: name.clone(),
                parent,
                child: links.len(),
                iso_parent_child0: iso,
                axis: Unit::new_normalize(axis),
                limits,
                effort,
                damping,
                friction,
            });
        }
        links.push(link);
    }
    Ok(RobotSpec {
        name: robot.name.clone(),
        links,
        joints,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn biped() -> RobotSpec {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/biped.urdf");
        RobotSpec::from_urdf_path(&path).expect("biped.urdf parses")
    }

    #[test]
    fn biped_joint_order_is_depth_first_preorder() {
        let spec = biped();
        let names: Vec<&str> = spec.joints.iter().map(|j| j.name.as_str()).collect();
        assert_eq!(
            names,
            [
                "left_hip_roll",
                "left_hip_pitch",
                "left_knee",
                "left_ankle",
                "right_hip_roll",
                "right_hip_pitch",
                "right_knee",
                "right_ankle"
            ]
        );
        let actuated: Vec<bool> = spec.joints.iter().map(JointSpec::is_actuated).collect();
        assert_eq!(actuated, [true, true, true, false, true, true, true, false]);
        for (i, j) in spec.joints.iter().enumerate() {
            assert_eq!(j.child, i + 1, "joint {} child index", j.name);
            assert!(j.parent < j.child, "joint {}: parent after child", j.name);
        }
    }

    #[test]
    fn biped_mass_is_the_sum_of_the_documented_links() {
        // docs/robot.md: 15.1 + 2 × (2.3 + 3.5 + 1.1 + 0.2) = 29.3 kg.
        let m = biped().total_mass();
        assert!((m - 29.3).abs() < 1e-9, "total mass {m}, expected 29.3 kg");
    }

    const ONE_LINK: &str = r#"<robot name="r">
      <link name="a"><inertial><mass value="MASS"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
      <link name="b"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
      <joint name="j" type="TYPE"><parent link="a"/><child link="CHILD"/><axis xyz="AXIS"/>
        <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
    </robot>"#;

    fn variant(mass: &str, ty: &str, child: &str, axis: &str) -> Result<RobotSpec, BuildError> {
        RobotSpec::from_urdf_str(
            &ONE_LINK
                .replace("MASS", mass)
                .replace("TYPE", ty)
                .replace("CHILD", child)
                .replace("AXIS", axis),
        )
    }

    #[test]
    fn bad_urdfs_give_errors_naming_the_link_or_joint() {
        assert!(variant("1", "revolute", "b", "0 1 0").is_ok());
        match variant("NaN", "revolute", "b", "0 1 0") {
            Err(BuildError::BadLink { link, .. }) => assert_eq!(link, "a"),
            other => panic!("NaN mass: expected BadLink(a), got {other:?}"),
        }
        match variant("-2", "revolute", "b", "0 1 0") {
            Err(BuildError::BadLink { link, .. }) => assert_eq!(link, "a"),
            other => panic!("negative mass: expected BadLink(a), got {other:?}"),
        }
        match variant("1", "prismatic", "b", "0 1 0") {
            Err(BuildError::BadJoint { joint, .. }) => assert_eq!(joint, "j"),
            other => panic!("prismatic: expected BadJoint(j), got {other:?}"),
        }
        match variant("1", "revolute", "b", "0 0 0") {
            Err(BuildError::BadJoint { joint, .. }) => assert_eq!(joint, "j"),
            other => panic!("zero axis: expected BadJoint(j), got {other:?}"),
        }
        match variant("1", "revolute", "nowhere", "0 1 0") {
            Err(BuildError::BadTree { problem }) => {
                assert!(problem.contains("nowhere"), "{problem}")
            }
            other => panic!("unknown child: expected BadTree, got {other:?}"),
        }
        assert!(matches!(
            RobotSpec::from_urdf_str("<robot"),
            Err(BuildError::Urdf { .. })
        ));
    }

    #[test]
    fn missing_limit_on_a_revolute_joint_is_an_error() {
        let text = ONE_LINK
            .replace("MASS", "1")
            .replace("TYPE", "revolute")
            .replace("CHILD", "b")
            .replace("AXIS", "0 1 0")
            .replace(
                r#"<limit lower="-1" upper="1" effort="1" velocity="1"/>"#,
                "",
            );
        match RobotSpec::from_urdf_str(&text) {
            Err(BuildError::BadJoint { joint, problem }) => {
                assert_eq!(joint, "j");
                assert!(problem.contains("limit"), "{problem}");
            }
            other => panic!("expected BadJoint(j), got {other:?}"),
        }
    }

    #[test]
    fn inertial_rotation_is_applied() {
        // A body with principal moments (1, 2, 2) whose inertial frame is yawed by 90°: in link
        // axes, the small moment is about y.
        let text = r#"<robot name="r"><link name="a"><inertial><origin xyz="0 0 0" rpy="0 0 1.5707963267948966"/>
          <mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="2" iyz="0" izz="2"/></inertial></link></robot>"#;
        let spec = RobotSpec::from_urdf_str(text).expect("parses");
        let i = spec.links[0].inertia_link;
        assert!(
            (i[(0, 0)] - 2.0).abs() < 1e-12 && (i[(1, 1)] - 1.0).abs() < 1e-12,
            "{i}"
        );
    }
}
