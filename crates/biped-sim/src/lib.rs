#![doc = include_str!("../README.md")]
#![deny(missing_docs)]

mod error;
mod glam_na;
mod initial;
pub mod mujoco;
mod push;
mod rapier_biped;
mod robot;
mod sensing;
mod settings;
mod step;
mod torque;
mod world;

pub use error::{BuildError, SimError};
pub use initial::InitialState;
#[cfg(feature = "mujoco")]
pub use mujoco::MujocoBiped;
pub use push::Push;
pub use rapier_biped::RapierBiped;
pub use robot::{CollisionSpec, JointSpec, LinkSpec, RobotSpec, ShapeSpec};
pub use sensing::{FootContact, IndexMask, JointInfo, Sensed, StepEvents};
pub use settings::{
    AnkleSpring, FootShape, SimSettings, TORSION_SLIP_RAD_S, torsional_friction_torque,
};
pub use world::{BoxObstacle, World};

/// A simulated robot driven only by joint torques.
pub trait Plant {
    /// A simulation fault or a rejected input.
    type Error: std::error::Error;

    /// The sensed state after the last step (the last good state after a fault).
    fn sensed(&self) -> &Sensed;
    /// The moving joints, in the order of the sensed joint vectors; `actuated` marks those that
    /// take a torque in [`Plant::set_torques`].
    fn joint_info(&self) -> &[JointInfo];
    /// Sets the actuated joint torques `[N·m]` (one per actuated joint, in joint order) held during
    /// the following steps; each is clamped to its effort limit. Returns the clamped joints.
    fn set_torques(&mut self, tau: &[f64]) -> Result<IndexMask, Self::Error>;
    /// Advances one time step and returns its events.
    fn step(&mut self) -> Result<StepEvents, Self::Error>;
    /// Starts a push: a force at a point of a link for a duration.
    fn push(&mut self, push: &Push) -> Result<(), Self::Error>;
    /// Simulated time `[s]`.
    fn time(&self) -> f64;
    /// Duration of one [`Plant::step`] `[s]`: the control period of a loop that steps once per tick.
    fn dt(&self) -> f64;
}
