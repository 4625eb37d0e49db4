//! The immutable floating-base kinematic tree loaded from URDF ([`RobotModel`]).
//!
//! Links joined by fixed joints are merged into one rigid *body* (their masses included); every revolute,
//! continuous or prismatic joint is a moving joint and moves one body. Body 0 is the floating base (the root
//! link and everything fixed to it); body `i + 1` is moved by joint `i`. Joints are numbered in depth-first
//! pre-order from the root, children visited in the order their joints appear in the file.
//!
//! Every link stays addressable by name ([`RobotModel::link_id`]) after merging: a massless frame link on a
//! fixed joint (a camera's optical frame) becomes a frame of its parent body. How strictly the inertias and
//! masses are checked is set by [`crate::LoadOptions`]: the `from_urdf_*` constructors are strict (every habit
//! is an error); the `load_urdf_*` ones take the options and return warnings naming each link.

use std::collections::HashMap;
use std::path::Path;

use nalgebra::{DVector, Matrix3, Rotation3, SymmetricEigen, Vector3};

use crate::error::ModelError;
use crate::load::{
    LoadOptions, LoadWarning, LoadedModel, NEGATIVE_MOMENT_TOLERANCE_KGM2, TRIANGLE_ROUNDING_REL,
    WarningKind, patch_missing_filenames,
};
use crate::spatial::{Pose, SpatialInertia};

/// Index of a link in [`RobotModel::link_names`] order (file order).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct LinkId(pub usize);

/// The kind of a moving joint.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about the axis, within limits `[rad]`.
    Revolute,
    /// Rotation about the axis without limits `[rad]` (one angle in q, not cos/sin).
    Continuous,
    /// Translation along the axis `[m]`.
    Prismatic,
}

/// A moving joint of the model.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// Name in the URDF.
    pub name: String,
    /// Kind.
    pub kind: JointKind,
    /// Parent link name.
    pub parent_link: String,
    /// Child link name.
    pub child_link: String,
    /// Unit axis in the child link frame (= joint frame).
    pub axis: Vector3<f64>,
    /// Lower position limit [rad or m] (−∞ for continuous joints).
    pub lower: f64,
    /// Upper position limit [rad or m] (+∞ for continuous joints).
    pub upper: f64,
    /// Effort limit [N·m or N]; 0 marks a passive (unactuated) joint.
    pub effort: f64,
    /// Velocity limit [rad/s or m/s].
    pub velocity: f64,
}

impl Joint {
    /// True when the joint has an actuator (effort limit > 0).
    pub fn is_actuated(&self) -> bool {
        self.effort > 0.0
    }
}

/// One rigid body of the tree (links merged across fixed joints). Internal to the dynamics.
#[derive(Debug, Clone)]
pub(crate) struct Body {
    /// Parent body (None for the base).
    pub parent: Option<usize>,
    /// `X_parent_joint`: placement of the joint frame in the parent body frame at zero joint position.
    pub placement: Pose,
    /// `placement.rot` is exactly the identity (a joint origin without rotation, the common case): the
    /// forward kinematics then skips its product.
    pub unrotated: bool,
    /// The joint's axis as `(coordinate, sign)` when it is exactly `±e_coordinate` (every joint of the
    /// workspace's robots): with `unrotated`, the recursions then use the rotation's cheap form
    /// ([`crate::axis_rotation`]).
    pub coord_axis: Option<(usize, f64)>,
    /// Spatial inertia in the body frame.
    pub inertia: SpatialInertia,
}

/// A link of the URDF and where it sits in the tree.
#[derive(Debug, Clone)]
pub(crate) struct LinkInfo {
    /// The body the link belongs to.
    pub body: usize,
    /// `X_body_link`: the link frame in its body frame.
    pub offset: Pose,
    /// Mass of the link alone `[kg]`.
    pub mass: f64,
}

/// The immutable robot model: a floating base and a tree of moving joints. See the crate docs for the layout
/// of `q` and `v`.
#[derive(Debug, Clone)]
pub struct RobotModel {
    name: String,
    root_link: String,
    joints: Vec<Joint>,
    joint_names: Vec<String>,
    link_names: Vec<String>,
    pub(crate) links: Vec<LinkInfo>,
    pub(crate) bodies: Vec<Body>,
    /// For each body, its children bodies (only used to size things; recursions use `parent`).
    total_mass: f64,
    gravity: Vector3<f64>,
    actuated: Vec<usize>,
}

fn finite3(v: &[f64; 3], element: impl FnOnce() -> String) -> Result<(), ModelError> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(ModelError::NonFiniteValue { element: element() })
    }
}

fn pose_of(p: &urdf_rs::Pose) -> Pose {
    let rot = Rotation3::from_euler_angles(p.rpy[0], p.rpy[1], p.rpy[2]);
    Pose {
        rot: *rot.matrix(),
        trans: Vector3::new(p.xyz[0], p.xyz[1], p.xyz[2]),
    }
}

/// Checks a link's mass and inertia; returns its spatial inertia in the link frame. In permissive mode a
/// singular or slightly negative inertia and a triangle-inequality violation are pushed to `warnings`.
fn link_inertia(
    link: &urdf_rs::Link,
    opts: LoadOptions,
    warnings: &mut Vec<LoadWarning>,
) -> Result<SpatialInertia, ModelError> {
    let inertial = &link.inertial;
    let m = inertial.mass.value;
    let name = || link.name.clone();
    if !m.is_finite() {
        return Err(ModelError::NonFiniteMass {
            link: name(),
            mass: m,
        });
    }
    if m < 0.0 {
        return Err(ModelError::NonPositiveMass {
            link: name(),
            mass: m,
        });
    }
    finite3(&inertial.origin.xyz.0, || {
        format!("link `{}` inertial origin xyz", link.name)
    })?;
    finite3(&inertial.origin.rpy.0, || {
        format!("link `{}` inertial origin rpy", link.name)
    })?;
    let i = &inertial.inertia;
    let i_in = Matrix3::new(
        i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz,
    );
    let all_zero = i_in.iter().all(|x| *x == 0.0);
    if !i_in.iter().all(|x| x.is_finite()) {
        return Err(ModelError::InertiaNotPositiveDefinite {
            link: name(),
            moments: [f64::NAN; 3],
        });
    }
    if m > 0.0 || !all_zero {
        let eig = SymmetricEigen::new(i_in).eigenvalues;
        let mut mo = [eig[0], eig[1], eig[2]];
        mo.sort_by(|a, b| a.total_cmp(b));
        if mo[0] <= 0.0 {
            if opts.strict || mo[0] < -NEGATIVE_MOMENT_TOLERANCE_KGM2 {
                return Err(ModelError::InertiaNotPositiveDefinite {
                    link: name(),
                    moments: mo,
                });
            }
            warnings.push(LoadWarning {
                link: name(),
                kind: WarningKind::SingularInertia { moments: mo },
            });
        }
        // Relative tolerance: URDF inertias are usually printed with ~6 significant digits. Permissive mode
        // accepts any violation (Pinocchio does; M, b, g stay defined) and says whether it is rounding.
        if mo[0] + mo[1] < mo[2] * (1.0 - 1e-6) {
            if opts.strict {
                return Err(ModelError::InertiaTriangleInequality {
                    link: name(),
                    moments: mo,
                });
            }
            warnings.push(LoadWarning {
                link: name(),
                kind: WarningKind::TriangleInequality {
                    moments: mo,
                    rounding: mo[0] + mo[1] >= mo[2] * (1.0 - TRIANGLE_ROUNDING_REL),
                },
            });
        }
    }
    // <inertial><origin>: the inertia is given in a frame rotated by rpy and placed at xyz (the CoM).
    let o = pose_of(&inertial.origin);
    let i_link = o.rot * i_in * o.rot.transpose();
    Ok(SpatialInertia::from_com(m, o.trans, i_link))
}

impl RobotModel {
    /// Loads a model from URDF text, strictly (every habit [`LoadOptions`] lists is an error). For
    /// permissive loading with warnings, see [`Self::load_urdf_str`].
    pub fn from_urdf_str(urdf: &str) -> Result<Self, ModelError> {
        Ok(Self::load_urdf_str(urdf, LoadOptions::strict())?.model)
    }

    /// Loads a model from a URDF file strictly (mesh files it names are not needed).
    pub fn from_urdf_path(path: &Path) -> Result<Self, ModelError> {
        Ok(Self::load_urdf_path(path, LoadOptions::strict())?.model)
    }

    /// Builds and validates the model from a parsed URDF, strictly.
    pub fn from_urdf_robot(robot: &urdf_rs::Robot) -> Result<Self, ModelError> {
        Ok(Self::load_urdf_robot(robot, LoadOptions::strict())?.model)
    }

    /// Loads a model from URDF text with `opts`; the warnings name each link whose habit was accepted.
    pub fn load_urdf_str(urdf: &str, opts: LoadOptions) -> Result<LoadedModel, ModelError> {
        let (text, mut warnings) = if opts.strict {
            (std::borrow::Cow::Borrowed(urdf), Vec::new())
        } else {
            let (t, w) = patch_missing_filenames(urdf);
            (std::borrow::Cow::Owned(t), w)
        };
        let robot = urdf_rs::read_from_string(&text)
            .map_err(|e| ModelError::Parse(e.to_string().replace('\n', " ")))?;
        let mut loaded = Self::load_urdf_robot(&robot, opts)?;
        warnings.append(&mut loaded.warnings);
        loaded.warnings = warnings;
        Ok(loaded)
    }

    /// Loads a model from a URDF file with `opts` (mesh files it names are not needed).
    pub fn load_urdf_path(path: &Path, opts: LoadOptions) -> Result<LoadedModel, ModelError> {
        let text = std::fs::read_to_string(path).map_err(|e| ModelError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Self::load_urdf_str(&text, opts)
    }

    /// Builds and validates the model from a parsed URDF with `opts`.
    pub fn load_urdf_robot(
        robot: &urdf_rs::Robot,
        opts: LoadOptions,
    ) -> Result<LoadedModel, ModelError> {
        let mut warnings = Vec::new();
        if robot.links.is_empty() {
            return Err(ModelError::NoLinks);
        }
        let mut link_index: HashMap<&str, usize> = HashMap::new();
        for (i, l) in robot.links.iter().enumerate() {
            if link_index.insert(l.name.as_str(), i).is_some() {
                return Err(ModelError::DuplicateLink {
                    link: l.name.clone(),
                });
            }
        }
        let mut joint_seen: HashMap<&str, usize> = HashMap::new();
        for (i, j) in robot.joints.iter().enumerate() {
            if joint_seen.insert(j.name.as_str(), i).is_some() {
                return Err(ModelError::DuplicateJoint {
                    joint: j.name.clone(),
                });
            }
        }
        // Parent/child existence, one parent per link.
        let mut parent_joint: Vec<Option<usize>> = vec![None; robot.links.len()];
        let mut children: Vec<Vec<usize>> = vec![Vec::new(); robot.links.len()];
        for (ji, j) in robot.joints.iter().enumerate() {
            let p = *link_index.get(j.parent.link.as_str()).ok_or_else(|| {
                ModelError::MissingParentLink {
                    joint: j.name.clone(),
                    link: j.parent.link.clone(),
                }
            })?;
            let c = *link_index.get(j.child.link.as_str()).ok_or_else(|| {
                ModelError::MissingChildLink {
                    joint: j.name.clone(),
                    link: j.child.link.clone(),
                }
            })?;
            if parent_joint[c].is_some() || p == c {
                return Err(ModelError::Loop {
                    link: j.child.link.clone(),
                });
            }
            parent_joint[c] = Some(ji);
            children[p].push(ji);
        }
        let roots: Vec<usize> = (0..robot.links.len())
            .filter(|&i| parent_joint[i].is_none())
            .collect();
        if roots.len() > 1 {
            return Err(ModelError::MultipleRoots {
                roots: roots.iter().map(|&i| robot.links[i].name.clone()).collect(),
            });
        }
        let Some(&root) = roots.first() else {
            return Err(ModelError::Loop {
                link: robot.links[0].name.clone(),
            });
        };
        // Per-link inertias (validated) and joint checks.
        let inertias: Vec<SpatialInertia> = robot
            .links
            .iter()
            .map(|l| link_inertia(l, opts, &mut warnings))
            .collect::<Result<_, _>>()?;
        for j in &robot.joints {
            finite3(&j.origin.xyz.0, || format!("joint `{}` origin xyz", j.name))?;
            finite3(&j.origin.rpy.0, || format!("joint `{}` origin rpy", j.name))?;
            match j.joint_type {
                urdf_rs::JointType::Fixed => {}
                urdf_rs::JointType::Revolute
                | urdf_rs::JointType::Continuous
                | urdf_rs::JointType::Prismatic => {
                    let a = j.axis.xyz.0;
                    let n = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
                    if !(n.is_finite() && n > 1e-12) {
                        return Err(ModelError::ZeroAxis {
                            joint: j.name.clone(),
                            axis: a,
                        });
                    }
                    if j.joint_type != urdf_rs::JointType::Continuous {
                        let (lo, up) = (j.limit.lower, j.limit.upper);
                        if lo.is_nan() || up.is_nan() {
                            return Err(ModelError::NonFiniteValue {
                                element: format!("joint `{}` limit", j.name),
                            });
                        }
                        if lo > up {
                            return Err(ModelError::LimitOrder {
                                joint: j.name.clone(),
                                lower: lo,
                                upper: up,
                            });
                        }
                    }
                }
                ref other => {
                    return Err(ModelError::UnsupportedJoint {
                        joint: j.name.clone(),
                        kind: format!("{other:?}").to_lowercase(),
                    });
                }
            }
        }

        // Depth-first pre-order traversal from the root; fixed joints merge into the parent body.
        let mut bodies = vec![Body {
            parent: None,
            placement: Pose::identity(),
            unrotated: true,
            coord_axis: None,
            inertia: SpatialInertia::zero(),
        }];
        let mut links: Vec<Option<LinkInfo>> = vec![None; robot.links.len()];
        let mut joints = Vec::new();
        links[root] = Some(LinkInfo {
            body: 0,
            offset: Pose::identity(),
            mass: robot.links[root].inertial.mass.value,
        });
        // Explicit stack of (joint index) in reverse so that pop() gives file order.
        let mut stack: Vec<usize> = children[root].iter().rev().copied().collect();
        let mut visited = 1usize;
        while let Some(ji) = stack.pop() {
            let j = &robot.joints[ji];
            let p = link_index[j.parent.link.as_str()];
            let c = link_index[j.child.link.as_str()];
            let parent_info = links[p]
                .clone()
                .expect("parent visited before child in pre-order");
            let origin = pose_of(&j.origin);
            let info = if j.joint_type == urdf_rs::JointType::Fixed {
                LinkInfo {
                    body: parent_info.body,
                    offset: parent_info.offset.compose(&origin),
                    mass: 0.0,
                }
            } else {
                let a = Vector3::from(j.axis.xyz.0).normalize();
                let (kind, lower, upper) = match j.joint_type {
                    urdf_rs::JointType::Revolute => {
                        (JointKind::Revolute, j.limit.lower, j.limit.upper)
                    }
                    urdf_rs::JointType::Prismatic => {
                        (JointKind::Prismatic, j.limit.lower, j.limit.upper)
                    }
                    _ => (JointKind::Continuous, f64::NEG_INFINITY, f64::INFINITY),
                };
                joints.push(Joint {
                    name: j.name.clone(),
                    kind,
                    parent_link: j.parent.link.clone(),
                    child_link: j.child.link.clone(),
                    axis: a,
                    lower,
                    upper,
                    effort: j.limit.effort,
                    velocity: j.limit.velocity,
                });
                let placement = parent_info.offset.compose(&origin);
                bodies.push(Body {
                    parent: Some(parent_info.body),
                    unrotated: placement.rot == Matrix3::identity(),
                    coord_axis: crate::axis_rotation::AxisRotation::coordinate_axis(&a),
                    placement,
                    inertia: SpatialInertia::zero(),
                });
                LinkInfo {
                    body: bodies.len() - 1,
                    offset: Pose::identity(),
                    mass: 0.0,
                }
            };
            links[c] = Some(LinkInfo {
                mass: robot.links[c].inertial.mass.value,
                ..info
            });
            visited += 1;
            stack.extend(children[c].iter().rev().copied());
        }
        if visited != robot.links.len() {
            let lost = links.iter().position(Option::is_none).unwrap_or(0);
            return Err(ModelError::Loop {
                link: robot.links[lost].name.clone(),
            });
        }
        let links: Vec<LinkInfo> = links
            .into_iter()
            .map(|l| l.expect("all links visited"))
            .collect();
        for (li, info) in links.iter().enumerate() {
            let contrib = inertias[li].child_to_parent(&info.offset);
            let b = &mut bodies[info.body];
            b.inertia = b.inertia.add(&contrib);
        }
        for (ji, j) in joints.iter().enumerate() {
            let m = bodies[ji + 1].inertia.mass;
            if m <= 0.0 {
                if opts.strict {
                    return Err(ModelError::NonPositiveMass {
                        link: j.child_link.clone(),
                        mass: m,
                    });
                }
                warnings.push(LoadWarning {
                    link: j.child_link.clone(),
                    kind: WarningKind::MasslessMovingLink {
                        joint: j.name.clone(),
                    },
                });
            }
        }
        let total_mass = bodies.iter().map(|b| b.inertia.mass).sum();
        let actuated = joints
            .iter()
            .enumerate()
            .filter(|(_, j)| j.is_actuated())
            .map(|(i, _)| i)
            .collect();
        let model = Self {
            name: robot.name.clone(),
            root_link: robot.links[root].name.clone(),
            joint_names: joints.iter().map(|j| j.name.clone()).collect(),
            joints,
            link_names: robot.links.iter().map(|l| l.name.clone()).collect(),
            links,
            bodies,
            total_mass,
            gravity: Vector3::new(0.0, 0.0, -biped_core::GRAVITY),
            actuated,
        };
        if !opts.strict {
            warnings.extend(crate::load::singular_joints(&model));
        }
        Ok(LoadedModel { model, warnings })
    }

    /// Replaces the gravity vector (world frame) [m/s²]; the default is (0, 0, −9.81).
    pub fn with_gravity(mut self, g_world: Vector3<f64>) -> Self {
        self.gravity = g_world;
        self
    }

    /// Gravity acceleration in the world frame [m/s²].
    pub fn gravity(&self) -> Vector3<f64> {
        self.gravity
    }

    /// The robot's name in the URDF.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Name of the root link (the floating base).
    pub fn root_link(&self) -> &str {
        &self.root_link
    }

    /// Number of position coordinates: 7 + number of moving joints.
    pub fn nq(&self) -> usize {
        7 + self.joints.len()
    }

    /// Number of velocity coordinates: 6 + number of moving joints.
    pub fn nv(&self) -> usize {
        6 + self.joints.len()
    }

    /// Number of moving joints.
    pub fn n_joints(&self) -> usize {
        self.joints.len()
    }

    /// Number of rigid bodies (base + one per moving joint).
    pub fn n_bodies(&self) -> usize {
        self.bodies.len()
    }

    /// Names of the moving joints in joint order.
    pub fn joint_names(&self) -> &[String] {
        &self.joint_names
    }

    /// The moving joints in joint order.
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }

    /// Joint `i` (panics if `i ≥ n_joints()`; use [`Self::joints`] for a checked `get`).
    pub fn joint(&self, i: usize) -> &Joint {
        &self.joints[i]
    }

    /// Index of a moving joint by name (its velocity index is `6 + i`, its position index `7 + i`).
    pub fn joint_id(&self, name: &str) -> Option<usize> {
        self.joint_names.iter().position(|n| n == name)
    }

    /// Names of all links (file order), fixed ones included.
    pub fn link_names(&self) -> &[String] {
        &self.link_names
    }

    /// Id of a link by name.
    pub fn link_id(&self, name: &str) -> Option<LinkId> {
        self.link_names.iter().position(|n| n == name).map(LinkId)
    }

    /// Mass of one URDF link alone `[kg]`.
    pub fn link_mass(&self, link: LinkId) -> Option<f64> {
        self.links.get(link.0).map(|l| l.mass)
    }

    /// Total mass `[kg]`.
    pub fn total_mass(&self) -> f64 {
        self.total_mass
    }

    /// Indices of the actuated joints (effort > 0), in joint order.
    pub fn actuated_joints(&self) -> &[usize] {
        &self.actuated
    }

    /// Neutral configuration: base at the origin, identity orientation, every joint at 0 (clamped into its
    /// limits).
    pub fn neutral_q(&self) -> DVector<f64> {
        let mut q = DVector::zeros(self.nq());
        q[6] = 1.0;
        for (i, j) in self.joints.iter().enumerate() {
            q[7 + i] = 0.0f64.clamp(j.lower, j.upper);
        }
        q
    }
}
