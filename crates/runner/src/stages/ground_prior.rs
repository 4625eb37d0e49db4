//! The flat-ground prior on a new foot anchor's height (the kinematic-inertial estimator's vertical fix,
//! docs/estimation.md, "The flat-ground prior").
//!
//! Without it each new anchor's height is the torso's estimated height plus the leg's kinematic lever, so it
//! inherits the torso's vertical error, and the contact's sinking during a stance (the sole settling into
//! the plant's soft contact by several millimetres, which the rigid kinematic model does not see) adds to
//! that error step after step: the estimate ratchets upward. The prior states what walking on flat ground
//! means — consecutive footholds are at the same height — as a one-dimensional measurement of the new
//! anchor's height by the last one's, gated so that a real step up or down (a box, a stair) keeps its
//! kinematic height.

/// The fused height `[m]` of a new anchor: its kinematic height `z_kin` `[m]` (variance `s` `[m²]`, the
/// torso's position variance plus σ_k²) and the last anchor's height `z_prev` `[m]`, taken to measure it
/// with standard deviation `sigma_g` `[m]` (σ_g, how level the ground and the contact are from one foothold to
/// the next):
///
/// ```text
/// d = z_prev − z_kin,   w = s / (s + σ_g²),   z = z_kin + w d    if d² ≤ γ² (s + σ_g²),   else z_kin.
/// ```
///
/// A scalar Kalman update with a χ² gate of `gate` = γ standard deviations of the innovation d: a foothold
/// further than the gate from the last one is a real step and keeps its kinematic height.
pub(crate) fn anchor_height(z_kin: f64, s: f64, z_prev: f64, sigma_g: f64, gate: f64) -> f64 {
    let d = z_prev - z_kin;
    let total = s + sigma_g * sigma_g;
    if d * d > gate * gate * total {
        return z_kin;
    }
    z_kin + s / total * d
}

#[cfg(test)]
mod tests {
    use super::anchor_height;

    /// On level ground the prior pulls the new anchor toward the last one by w = s / (s + σ_g²) (here the
    /// default σ_k = 5 mm and σ_g = 0.5 mm, w ≈ 0.99); a foothold past the gate (unknown_obstacle's 8 cm
    /// box, 16 σ away) keeps its kinematic height; σ_g = 0 with an infinite gate is the hard constraint
    /// z = z_prev.
    #[test]
    fn the_prior_pulls_within_its_gate_only() {
        let (s, sg) = (25e-6, 5e-4);
        let w = s / (s + sg * sg);
        let z = anchor_height(0.008, s, 0.0, sg, 3.0);
        assert!((z - 0.008 * (1.0 - w)).abs() < 1e-12, "{z}");
        assert_eq!(anchor_height(0.08, s, 0.0, sg, 3.0), 0.08);
        assert_eq!(anchor_height(0.08, s, 0.0, 0.0, f64::INFINITY), 0.0);
        // Just inside and just outside the gate (3 σ of the innovation).
        let edge = 3.0 * (s + sg * sg).sqrt();
        assert_ne!(anchor_height(0.99 * edge, s, 0.0, sg, 3.0), 0.99 * edge);
        assert_eq!(anchor_height(1.01 * edge, s, 0.0, sg, 3.0), 1.01 * edge);
    }
}
