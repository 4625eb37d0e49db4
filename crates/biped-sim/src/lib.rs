//! # biped-sim — the plant
//!
//! The paper's point-foot biped as one torque-driven rapier3d multibody built from `robots/biped.urdf`,
//! on a ground plane with obstacles the controller is not told about, and with pushes.
//!
//! Status: skeleton. The public trait below is the contract; its implementation is tracked in the
//! biped-sim issue.
#![deny(missing_docs)]

/// A simulated robot driven only by joint torques.
pub trait Plant {
    /// What the plant senses (base pose and twist, joint positions and velocities, contacts, time).
    type Sensed;
    /// Events of one step (contacts made or broken, clamped joints).
    type Events;
    /// A simulation fault.
    type Error: std::error::Error;

    /// The sensed state.
    fn sense(&self) -> Self::Sensed;
    /// Sets the actuated joint torques `[N·m]` for the next step.
    fn set_torques(&mut self, tau: &[f64]) -> Result<(), Self::Error>;
    /// Advances one time step.
    fn step(&mut self) -> Result<Self::Events, Self::Error>;
    /// Simulated time `[s]`.
    fn time(&self) -> f64;
}
