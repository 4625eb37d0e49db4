//! External pushes: a force at a point of a link for a duration.

use nalgebra::Vector3;

/// A push request.
#[derive(Debug, Clone, PartialEq)]
pub struct Push {
    /// Name of the pushed link.
    pub link: String,
    /// Point of application in the link's URDF frame `[m]`.
    pub p_link_point: Vector3<f64>,
    /// Force, world axes, held constant in the world `[N]`.
    pub f_world: Vector3<f64>,
    /// Duration `[s]`, > 0. The impulse delivered is exactly `f_world · duration`: a step only
    /// partly covered gets the force scaled by the covered fraction.
    pub duration: f64,
}

/// A push being applied.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct ActivePush {
    pub link: usize,
    pub p_link_point: Vector3<f64>,
    pub f_world: Vector3<f64>,
    pub remaining: f64,
}
