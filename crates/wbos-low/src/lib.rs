//! # wbos-low — the low level of the hierarchy (paper, Section 5)
//!
//! Floating-base rigid-body dynamics of a robot loaded from URDF, and the whole-body operational-space
//! (WBOS) controller of Eq. 40–44 with the foot-placement rule of Eq. 45.
//!
//! Status: skeleton. The public trait below is the contract; its implementation is tracked in the
//! foundation and wbos-low issues.
#![deny(missing_docs)]

/// A whole-body controller: robot state, contact state and task targets in; joint torques out.
pub trait WholeBodyController {
    /// Robot state (generalized positions and velocities).
    type State;
    /// Task targets (CoM height, torso posture, swing foot).
    type Targets;
    /// Output: torques, status and diagnostics.
    type Output;

    /// One control tick.
    fn compute(&mut self, state: &Self::State, targets: &Self::Targets) -> Self::Output;
}
