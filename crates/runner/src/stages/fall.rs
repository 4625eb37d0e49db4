//! When a run stops early: the fall criteria on the sensed state, and the other reasons to stop.

use biped_sim::Sensed;
use nalgebra::Vector3;

pub use crate::scenario::FallLimits;

/// Why a run ended before its duration.
#[derive(Debug, Clone, PartialEq)]
pub enum Stop {
    /// The torso fell below the limit.
    TooLow(f64),
    /// The torso tilted beyond the limit `[rad]`.
    Tilted(f64),
    /// A link other than a foot touched the world.
    BodyContact,
    /// The simulator reported a fault.
    SimFault(String),
}

impl std::fmt::Display for Stop {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::TooLow(z) => write!(f, "torso too low (z = {z:.3} m)"),
            Self::Tilted(a) => write!(f, "torso tilted {a:.3} rad"),
            Self::BodyContact => write!(f, "a link other than a foot touched the ground"),
            Self::SimFault(m) => write!(f, "simulator fault: {m}"),
        }
    }
}

/// The fall criteria on the sensed state: torso too low (or not finite), tilted too far, or a body contact.
pub fn fall_check(s: &Sensed, lim: &FallLimits) -> Option<Stop> {
    let z = s.p_world_torso.z;
    if !z.is_finite() || z < lim.min_torso_height_m {
        return Some(Stop::TooLow(z));
    }
    let up = s.q_world_torso * Vector3::z();
    let tilt = up.z.clamp(-1.0, 1.0).acos();
    if tilt > lim.max_tilt_rad {
        return Some(Stop::Tilted(tilt));
    }
    if s.body_contact {
        return Some(Stop::BodyContact);
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use biped_sim::Plant;
    use nalgebra::UnitQuaternion;

    /// The sensed state of the standing robot after one step.
    fn standing() -> Sensed {
        let mut p = biped_sim::RapierBiped::from_urdf_path(
            &crate::workspace_root().join("robots/biped.urdf"),
            biped_sim::SimSettings::default(),
            &biped_sim::World {
                ground_height: Some(0.0),
                obstacles: Vec::new(),
            },
            &biped_sim::InitialState::biped_standing(),
        )
        .expect("biped builds");
        p.step().expect("steps");
        p.sensed().clone()
    }

    /// Each criterion alone stops the run, on the right side of its limit; the standing robot does not.
    #[test]
    fn each_fall_criterion_stops_the_run_at_its_limit() {
        let lim = FallLimits::default();
        let s = standing();
        assert_eq!(fall_check(&s, &lim), None);
        let mut low = s.clone();
        low.p_world_torso.z = lim.min_torso_height_m - 1e-3;
        assert!(matches!(fall_check(&low, &lim), Some(Stop::TooLow(_))));
        low.p_world_torso.z = f64::NAN;
        assert!(matches!(fall_check(&low, &lim), Some(Stop::TooLow(_))));
        let mut tilted = s.clone();
        tilted.q_world_torso = UnitQuaternion::from_euler_angles(lim.max_tilt_rad + 0.01, 0.0, 0.0);
        assert!(matches!(fall_check(&tilted, &lim), Some(Stop::Tilted(a)) if a > lim.max_tilt_rad));
        tilted.q_world_torso = UnitQuaternion::from_euler_angles(lim.max_tilt_rad - 0.01, 0.0, 0.0);
        assert_eq!(fall_check(&tilted, &lim), None);
        let mut touch = s;
        touch.body_contact = true;
        assert_eq!(fall_check(&touch, &lim), Some(Stop::BodyContact));
    }
}
