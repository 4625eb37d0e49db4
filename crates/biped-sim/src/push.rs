//! External pushes: a force at a point of a link for a duration.

use nalgebra::Vector3;

use crate::error::SimError;
use crate::robot::RobotSpec;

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

/// Checks a push request against the robot: a known link, finite force and point, duration > 0.
pub(crate) fn validate(spec: &RobotSpec, push: &Push) -> Result<ActivePush, SimError> {
    let link = spec
        .link_index(&push.link)
        .ok_or_else(|| SimError::UnknownLink {
            name: push.link.clone(),
        })?;
    let finite = push
        .f_world
        .iter()
        .chain(push.p_link_point.iter())
        .all(|v| v.is_finite());
    if !(finite && push.duration.is_finite() && push.duration > 0.0) {
        return Err(SimError::BadPush {
            link: push.link.clone(),
            problem: format!(
                "force {:?}, point {:?}, duration {} s: need finite values and duration > 0",
                push.f_world, push.p_link_point, push.duration
            ),
        });
    }
    Ok(ActivePush {
        link,
        p_link_point: push.p_link_point,
        f_world: push.f_world,
        remaining: push.duration,
    })
}
