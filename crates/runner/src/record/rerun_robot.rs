//! The robot as the rerun recording draws it: each link's `<visual>` boxes, cylinders and spheres (read from
//! the URDF with `urdf-rs`), and the world pose of each link frame from the sensed state by forward kinematics
//! over the plant's tree ([`RobotSpec`]: moving joint `j` is the parent joint of link `j + 1`).

use std::path::Path;

use biped_sim::{RobotSpec, Sensed};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

use crate::error::RunError;

/// A visual shape, in its own frame (`<visual><origin>` in the link frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum VisualShape {
    /// Full edge lengths (x, y, z) `[m]`.
    Box([f64; 3]),
    /// A cylinder along its frame's z axis (URDF and rerun agree): radius and full length `[m]`.
    Cylinder {
        /// Radius `[m]`.
        radius: f64,
        /// Full length `[m]`.
        length: f64,
    },
    /// A sphere of this radius `[m]`.
    Sphere(f64),
}

/// One `<visual>` element of a link.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Visual {
    /// Pose of the shape frame in the link frame.
    pub iso_link_shape: Isometry3<f64>,
    /// The shape.
    pub shape: VisualShape,
    /// RGBA colour of the URDF's `<material><color>`, if any.
    pub rgba: Option<[f64; 4]>,
}

/// The links of the plant's tree with their visuals, and the kinematics to pose them.
#[derive(Debug, Clone)]
pub struct RobotVisuals {
    /// Link names, in the plant's order (index 0 the floating base).
    pub link_names: Vec<String>,
    /// The visuals of each link, same order (a link without `<visual>` has none; meshes are skipped).
    pub visuals: Vec<Vec<Visual>>,
    spec: RobotSpec,
}

/// The pose of a URDF `<origin>`: translation `xyz` `[m]`, fixed-axis roll-pitch-yaw `rpy` `[rad]`.
fn urdf_pose(xyz: [f64; 3], rpy: [f64; 3]) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::from(Vector3::from(xyz)),
        UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]),
    )
}

impl RobotVisuals {
    /// Reads the visuals of `urdf_path` for the links of `spec` (the plant's tree of the same file).
    ///
    /// # Errors
    /// [`RunError::Output`] naming the file when the URDF cannot be read.
    pub fn load(urdf_path: &Path, spec: &RobotSpec) -> Result<Self, RunError> {
        let urdf = urdf_rs::read_file(urdf_path).map_err(|e| RunError::Output {
            path: urdf_path.to_path_buf(),
            message: format!("rerun: reading the robot's visuals: {e}"),
        })?;
        let visuals = spec
            .links
            .iter()
            .map(|l| {
                urdf.links
                    .iter()
                    .find(|u| u.name == l.name)
                    .map(|u| u.visual.iter().filter_map(visual_of).collect())
                    .unwrap_or_default()
            })
            .collect();
        Ok(Self {
            link_names: spec.links.iter().map(|l| l.name.clone()).collect(),
            visuals,
            spec: spec.clone(),
        })
    }

    /// World pose of every link frame (plant order) for the sensed torso pose and joint positions `[rad]`
    /// ([`biped_sim::RobotSpec::link_poses`]).
    pub fn link_poses(&self, sensed: &Sensed) -> Vec<Isometry3<f64>> {
        let root = Isometry3::from_parts(
            Translation3::from(sensed.p_world_torso),
            sensed.q_world_torso,
        );
        self.spec.link_poses(&root, &sensed.joint_positions)
    }
}

/// The shape of a `<visual>`, `None` for a mesh or a capsule (not drawn).
fn visual_of(v: &urdf_rs::Visual) -> Option<Visual> {
    let shape = match &v.geometry {
        urdf_rs::Geometry::Box { size } => VisualShape::Box(**size),
        urdf_rs::Geometry::Cylinder { radius, length } => VisualShape::Cylinder {
            radius: *radius,
            length: *length,
        },
        urdf_rs::Geometry::Sphere { radius } => VisualShape::Sphere(*radius),
        _ => return None,
    };
    Some(Visual {
        iso_link_shape: urdf_pose(*v.origin.xyz, *v.origin.rpy),
        shape,
        rgba: v
            .material
            .as_ref()
            .and_then(|m| m.color.as_ref())
            .map(|c| *c.rgba),
    })
}
