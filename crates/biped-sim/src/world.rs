//! The world the robot lives in: a ground plane and box obstacles the controller is not told about.

use nalgebra::{Isometry3, Vector3};

use crate::error::BuildError;

/// A fixed box obstacle.
#[derive(Debug, Clone, PartialEq)]
pub struct BoxObstacle {
    /// Pose of the box centre in the world.
    pub iso_world_box: Isometry3<f64>,
    /// Full edge lengths along the box's own axes `[m]`, each > 0.
    pub size: Vector3<f64>,
}

/// The world description.
#[derive(Debug, Clone, PartialEq)]
pub struct World {
    /// Height of the ground plane `z = ground_height` `[m]`; `None` for no ground.
    pub ground_height: Option<f64>,
    /// Box obstacles.
    pub obstacles: Vec<BoxObstacle>,
}

impl Default for World {
    /// Flat ground at z = 0, no obstacle.
    fn default() -> Self {
        Self {
            ground_height: Some(0.0),
            obstacles: Vec::new(),
        }
    }
}

impl World {
    /// Nothing at all (for tests in the air).
    pub fn empty() -> Self {
        Self {
            ground_height: None,
            obstacles: Vec::new(),
        }
    }

    /// Checks the ground height and every obstacle.
    pub fn validate(&self) -> Result<(), BuildError> {
        if let Some(h) = self.ground_height {
            biped_core::Range::open(f64::NEG_INFINITY, f64::INFINITY)
                .check("world.ground_height", h)?;
        }
        for (index, o) in self.obstacles.iter().enumerate() {
            let t = o.iso_world_box.translation.vector;
            let q = o.iso_world_box.rotation.coords;
            if !(t.iter().chain(q.iter()).all(|v| v.is_finite())) {
                return Err(BuildError::BadObstacle {
                    index,
                    problem: format!("non-finite pose {t:?}"),
                });
            }
            if !o.size.iter().all(|v| v.is_finite() && *v > 0.0) {
                return Err(BuildError::BadObstacle {
                    index,
                    problem: format!("size {:?} must be finite and > 0", o.size),
                });
            }
        }
        Ok(())
    }
}
