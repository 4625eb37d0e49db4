#![doc = include_str!("../README.md")]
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
