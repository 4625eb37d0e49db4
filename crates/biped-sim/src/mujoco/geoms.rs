//! The contact geometry the MuJoCo plant gives each link: the same shapes as the rapier plant
//! (`rapier_biped::collider_shape`), written as MuJoCo geoms, and the lowest point of the feet.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

use crate::robot::{RobotSpec, ShapeSpec};
use crate::settings::{FootShape, SimSettings};

/// A MuJoCo geom shape in its own frame (MuJoCo's capsules and cylinders run along the geom's z).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GeomShape {
    /// A box with half edge lengths `[m]`.
    Box {
        /// Half edge lengths along the geom's x, y, z `[m]`.
        half: Vector3<f64>,
    },
    /// A capsule along the geom's z.
    Capsule {
        /// Radius `[m]`.
        radius: f64,
        /// Half length of the segment between the two sphere centres `[m]`.
        half_length: f64,
    },
    /// A cylinder along the geom's z.
    Cylinder {
        /// Radius `[m]`.
        radius: f64,
        /// Half length `[m]`.
        half_length: f64,
    },
    /// A sphere.
    Sphere {
        /// Radius `[m]`.
        radius: f64,
    },
}

/// One contact geom of the robot.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotGeom {
    /// MuJoCo geom name (unique).
    pub name: String,
    /// Index of the link it is attached to.
    pub link: usize,
    /// Index into [`SimSettings::foot_links`] for a foot geom, `None` for a body geom.
    pub foot: Option<usize>,
    /// Pose of the geom frame in the link's URDF frame.
    pub iso_link_geom: Isometry3<f64>,
    /// The shape.
    pub shape: GeomShape,
}

/// Rotation taking ẑ to the unit vector `axis`.
fn z_to(axis: &Vector3<f64>) -> UnitQuaternion<f64> {
    UnitQuaternion::rotation_between(&Vector3::z(), axis).unwrap_or_else(|| {
        // axis = −z: a half turn about x.
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
    })
}

/// The MuJoCo geom for a URDF shape and its pose in the URDF shape frame: a foot box becomes the
/// chosen contact shape exactly as in the rapier plant (the sole line is the capsule inscribed in
/// the box along its longest edge with the radius half its shortest edge; the sole point the ball
/// of that radius at the box centre).
fn geom_shape(shape: &ShapeSpec, foot_shape: Option<FootShape>) -> (GeomShape, Isometry3<f64>) {
    let id = Isometry3::identity();
    match *shape {
        ShapeSpec::Box { size } => match foot_shape {
            None | Some(FootShape::UrdfBox) => (GeomShape::Box { half: size / 2.0 }, id),
            Some(FootShape::SoleLine) => {
                let long = size.imax();
                let radius = size.min() / 2.0;
                let mut axis = Vector3::zeros();
                axis[long] = 1.0;
                (
                    GeomShape::Capsule {
                        radius,
                        half_length: size[long] / 2.0 - radius,
                    },
                    Isometry3::from_parts(Translation3::identity(), z_to(&axis)),
                )
            }
            Some(FootShape::SolePoint) => (
                GeomShape::Sphere {
                    radius: size.min() / 2.0,
                },
                id,
            ),
        },
        ShapeSpec::Sphere { radius } => (GeomShape::Sphere { radius }, id),
        // URDF cylinders run along z, like MuJoCo's.
        ShapeSpec::Cylinder { radius, length } => (
            GeomShape::Cylinder {
                radius,
                half_length: length / 2.0,
            },
            id,
        ),
    }
}

/// The robot's contact geoms: every foot's shapes, and the other links' shapes when
/// [`SimSettings::body_collisions`] is on. `feet[f]` is the link index of foot `f`.
pub fn robot_geoms(spec: &RobotSpec, settings: &SimSettings, feet: &[usize]) -> Vec<RobotGeom> {
    let mut out = Vec::new();
    for (i, link) in spec.links.iter().enumerate() {
        let foot = feet.iter().position(|&f| f == i);
        if foot.is_none() && !settings.body_collisions {
            continue;
        }
        for (k, c) in link.collisions.iter().enumerate() {
            let (shape, iso_shape_geom) = geom_shape(&c.shape, foot.map(|_| settings.foot_shape));
            let name = match foot {
                Some(f) => format!("foot{f}_{k}"),
                None => format!("body{i}_{k}"),
            };
            out.push(RobotGeom {
                name,
                link: i,
                foot,
                iso_link_geom: c.iso_link_shape * iso_shape_geom,
                shape,
            });
        }
    }
    out
}

/// Lowest world z of a geom at world pose `iso` `[m]`: its support point towards −z.
pub fn lowest_z(shape: &GeomShape, iso: &Isometry3<f64>) -> f64 {
    let c = iso.translation.vector.z;
    let r = iso.rotation.to_rotation_matrix();
    // Row 2 of R: the z components of the geom's axes in the world.
    let rz = Vector3::new(r[(2, 0)], r[(2, 1)], r[(2, 2)]);
    match *shape {
        GeomShape::Box { half } => c - rz.abs().dot(&half),
        GeomShape::Capsule {
            radius,
            half_length,
        } => c - rz.z.abs() * half_length - radius,
        GeomShape::Cylinder {
            radius,
            half_length,
        } => c - rz.z.abs() * half_length - radius * (1.0 - rz.z * rz.z).max(0.0).sqrt(),
        GeomShape::Sphere { radius } => c - radius,
    }
}

/// Lowest world z of all foot geoms with the torso at `iso_world_torso` and the joints at `q`
/// `[m]`, by forward kinematics of the URDF tree.
pub fn lowest_foot_point(
    spec: &RobotSpec,
    geoms: &[RobotGeom],
    iso_world_torso: &Isometry3<f64>,
    q: &[f64],
) -> f64 {
    let poses = spec.link_poses(iso_world_torso, q);
    geoms
        .iter()
        .filter(|g| g.foot.is_some())
        .map(|g| lowest_z(&g.shape, &(poses[g.link] * g.iso_link_geom)))
        .fold(f64::INFINITY, f64::min)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_sole_line_capsule_spans_the_foot_box_along_its_length_and_touches_its_sole() {
        // The URDF foot: a 6 × 2 × 1 cm box, 5 mm below the ankle. The capsule must run along x
        // (the longest edge), with radius 5 mm (half the 1 cm thickness) and segment half length
        // 3 cm − 5 mm, so its ends reach the box's toe and heel and its bottom the sole.
        let (shape, iso) = geom_shape(
            &ShapeSpec::Box {
                size: Vector3::new(0.06, 0.02, 0.01),
            },
            Some(FootShape::SoleLine),
        );
        match shape {
            GeomShape::Capsule {
                radius,
                half_length,
            } => {
                assert!((radius - 0.005).abs() < 1e-15, "radius {radius}");
                assert!((half_length - 0.025).abs() < 1e-15, "half {half_length}");
            }
            other => panic!("expected a capsule, got {other:?}"),
        }
        let z_world = iso.rotation * Vector3::z();
        assert!((z_world - Vector3::x()).norm() < 1e-12, "axis {z_world:?}");
        assert!((lowest_z(&shape, &iso) + 0.005).abs() < 1e-15);
    }

    #[test]
    fn lowest_point_of_tilted_shapes() {
        // A box of half extents (1, 2, 3) turned a quarter about x: its y half extent (2) points
        // along z, so its lowest point is 2 below its centre. A capsule lying flat reaches one
        // radius down, standing up its half length more.
        let turn = Isometry3::from_parts(
            Translation3::new(0.0, 0.0, 10.0),
            UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2),
        );
        let b = GeomShape::Box {
            half: Vector3::new(1.0, 2.0, 3.0),
        };
        assert!((lowest_z(&b, &turn) - 8.0).abs() < 1e-12);
        let c = GeomShape::Capsule {
            radius: 0.5,
            half_length: 1.0,
        };
        assert!((lowest_z(&c, &turn) - 9.5).abs() < 1e-12);
        let upright = Isometry3::translation(0.0, 0.0, 10.0);
        assert!((lowest_z(&c, &upright) - 8.5).abs() < 1e-12);
        let cyl = GeomShape::Cylinder {
            radius: 0.5,
            half_length: 1.0,
        };
        assert!((lowest_z(&cyl, &turn) - 9.5).abs() < 1e-12);
        assert!((lowest_z(&cyl, &upright) - 9.0).abs() < 1e-12);
    }
}
