//! The stages of one closed-loop tick, each a small type or function with its own test:
//!
//! ```text
//! plant.sensed ─► sense ─► estimate ─► kinematics (WBOS prepare) ─► gait state (contact-event FSM)
//!   ─► height command (com-mid) ─► foot placement + swing targets ─► WBOS ─► actuate ─► plant.step ─► record
//! ```
//!
//! `ClosedLoop::tick` ([`crate::closed_loop`]) calls them in this order. The sensors ([`SensorModel`],
//! `[sensing]`) measure the plant's true state ([`biped_sim::Plant::sensed`]); the estimator
//! ([`Estimator`], `estimator = ...`) turns the measurements into the controller's state; actuation adds
//! latency and a lag ([`Actuator`]). Only logging and the fall check read the plant's true state. Frames: world x forward, y left, z up; the
//! *heading frame* of a step is the world turned by the step's heading ([`biped_core::Heading`]).

mod actuate;
mod attitude;
mod base_filter;
mod estimate;
mod fall;
mod ground_prior;
mod height;
mod height_blend;
mod height_coupling;
mod kinematic_inertial;
mod kinematics;
pub(crate) mod noise;
mod pushes;
mod sense;
mod swing_clock;
mod targets;
mod yaw_target;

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
pub use attitude::{Attitude, AttitudeGains};
pub use base_filter::{AxisFilter, BaseFilter};
pub use estimate::{Estimate, EstimateError, Estimator, EstimatorKind, GroundTruth};
pub use fall::{FallLimits, Stop, fall_check};
pub use height::{HeightOut, HeightStage};
pub use height_blend::HeightBlend;
pub use height_coupling::{HandoverHeight, HeightCoupling, OrbitSource};
pub use kinematic_inertial::{KinematicInertial, KinematicInertialSettings};
pub use kinematics::Kinematics;
pub use noise::Gaussian;
pub use pushes::PushSchedule;
pub use sense::{ContactSource, Measurements, SensingSettings, SensorModel};
pub use targets::{TargetSettings, TargetStage, TargetsOut};
pub use yaw_target::heading_ramp;
