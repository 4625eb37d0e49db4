//! The stages of one closed-loop tick, each a small type or function with its own test:
//!
//! ```text
//! plant.sensed ─► estimate ─► kinematics (WBOS prepare) ─► gait state (contact-event FSM)
//!   ─► height command (com-mid) ─► foot placement + swing targets ─► WBOS ─► actuate ─► plant.step ─► record
//! ```
//!
//! `ClosedLoop::tick` ([`crate::closed_loop`]) calls them in this order. Sensing is the plant's
//! ([`biped_sim::Plant::sensed`]); the estimate is the identity on that ground truth today
//! ([`GroundTruth`]); actuation is the identity ([`Actuator`]). Frames: world x forward, y left, z up; the
//! *heading frame* of a step is the world turned by the step's heading ([`biped_core::Heading`]).

mod actuate;
mod estimate;
mod fall;
mod height;
mod height_blend;
mod height_coupling;
mod kinematics;
mod pushes;
mod swing_clock;
mod targets;

pub use actuate::{ActuationSettings, Actuator};

/// The shape of the nominal gait the stages share: what the plan, the height controller's orbit and the
/// placement's periodic offsets assume.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GaitShape {
    /// Nominal step time T `[s]`.
    pub step_time: f64,
    /// Half the step width d `[m]`.
    pub half_width: f64,
    /// Nominal CoM height z_n above the ground `[m]` (ω = √(g / z_n)).
    pub z_nominal: f64,
}
pub use estimate::{Estimate, GroundTruth};
pub use fall::{FallLimits, Stop, fall_check};
pub use height::{HeightOut, HeightStage};
pub use height_blend::HeightBlend;
pub use height_coupling::{HeightCoupling, OrbitSource};
pub use kinematics::Kinematics;
pub use pushes::PushSchedule;
pub use targets::{TargetSettings, TargetStage, TargetsOut};
