//! # com-mid — the middle level of the hierarchy (paper, Section 4)
//!
//! CoM-height control of a variable-height point mass (Eq. 7–17) so that the lateral CoM motion returns to
//! its nominal orbit: the orbital-energy manifold s (Eq. 18–21), the oscillation controller (Eq. 23–32,
//! Algorithm 1), the smoothing controller (Eq. 33–37, Algorithm 2) and their hybrid (Eq. 38–39).
//!
//! Status: skeleton. The public trait below is the contract; its implementation is tracked in the com-mid
//! issue.
#![deny(missing_docs)]

/// The lateral phase state relative to the stance CoP.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LateralState {
    /// y − y_CoP `[m]`.
    pub y_rel: f64,
    /// ẏ `[m/s]`.
    pub ydot: f64,
}

/// The desired CoM height and its derivatives, and the equivalent λ = (z̈ + g)/z (Eq. 13).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct HeightCommand {
    /// z `[m]`.
    pub z: f64,
    /// ż `[m/s]`.
    pub zdot: f64,
    /// z̈ `[m/s²]`.
    pub zddot: f64,
    /// λ `[1/s²]`.
    pub lambda: f64,
}

/// A CoM-height controller.
pub trait HeightController {
    /// Returns the height command for the current lateral state at time `t` `[s]`.
    fn update(&mut self, state: LateralState, t: f64) -> HeightCommand;
}
