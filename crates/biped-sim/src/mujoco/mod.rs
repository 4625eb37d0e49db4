//! The MuJoCo plant: the same robot, world and [`crate::Plant`] interface as [`crate::RapierBiped`]
//! in MuJoCo 3.17.
//!
//! [`write_mjcf`] turns a [`crate::RobotSpec`] and a [`crate::World`] into MJCF text (pure Rust,
//! always compiled and unit-tested); `MujocoBiped` (feature `mujoco`) loads it with `mujoco-rs`,
//! linked dynamically against `libmujoco.so.3.17.0` (the PyPI wheel `mujoco==3.17.0` ships it; see
//! the crate README).

mod geoms;
mod mjcf;
#[cfg(feature = "mujoco")]
mod plant;

pub use geoms::{GeomShape, RobotGeom, lowest_foot_point, lowest_z, robot_geoms};
pub use mjcf::{Mjcf, combined_friction, resolve_feet, write_mjcf};
#[cfg(feature = "mujoco")]
pub use plant::MujocoBiped;
