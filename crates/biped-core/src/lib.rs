//! # biped-core — the vocabulary of the workspace
//!
//! What the levels (planner-high, com-mid, wbos-low, biped-sim) must agree on without depending on each
//! other: which foot ([`Side`]), which feet carry the robot ([`Support`]), gravity ([`GRAVITY`]), the heading
//! frame of a step ([`Heading`]), the feet's contact events ([`ContactEvents`]) and the one shape of a settings error ([`OutOfRange`]). Every level depends
//! on this crate the way it depends on nalgebra; no level converts foot types by hand.
//!
//! Frames: world x forward, y left, z up (ROS REP-103). SI units, radians.
#![deny(missing_docs)]

mod contact;
mod heading;
mod range;
mod side;

pub use contact::ContactEvents;
pub use heading::Heading;
pub use range::{OutOfRange, Range};
pub use side::{Side, Support};

/// Gravity of the whole workspace `[m/s²]`, pointing along −z of the world frame. 9.81, the value the paper's
/// simulations use (not the standard 9.80665): the planner's LIPM, com-mid's point mass, the robot model and
/// the simulator all use this one number.
pub const GRAVITY: f64 = 9.81;
