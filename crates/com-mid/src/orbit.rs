//! The lateral phase state and the nominal orbit of one step.

use biped_core::Side;

use crate::error::{SettingsError, finite, positive};

/// The lateral phase state relative to the stance CoP.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct LateralState {
    /// y − y_CoP `[m]` (world y, left positive, minus the stance CoP's y).
    pub y_rel: f64,
    /// ẏ `[m/s]` (world frame).
    pub ydot: f64,
}

impl LateralState {
    /// A state from its two coordinates.
    pub fn new(y_rel: f64, ydot: f64) -> Self {
        Self { y_rel, ydot }
    }

    /// Both coordinates are finite.
    pub fn is_finite(&self) -> bool {
        self.y_rel.is_finite() && self.ydot.is_finite()
    }
}

/// The nominal orbit of the current step: the point (y₀ − y_CoP, ẏ₀) it starts from and the λ_n of the
/// constant-height LIPM that generates it. The nominal manifold is s = 0 of Eq. (18) at λ = λ_n.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct NominalOrbit {
    /// y₀ − y_CoP `[m]` at the start of the step.
    pub y0_rel: f64,
    /// ẏ₀ `[m/s]` at the start of the step.
    pub ydot0: f64,
    /// λ_n = g / z_n `[1/s²]`, > 0.
    pub lambda_n: f64,
}

impl NominalOrbit {
    /// The symmetric periodic orbit of stepping in place with a constant height: stance CoP at `side · d`,
    /// the CoM crossing the midline y = 0 at every stance switch, after `step_time` `[s]`.
    ///
    /// From Eq. (15)–(16) with y(T) − y_CoP = y(0) − y_CoP = −side·d and ẏ(T) = −ẏ(0):
    /// ẏ₀ = side · √λ_n · d · tanh(√λ_n T / 2).
    pub fn periodic(
        gravity: f64,
        z_nominal: f64,
        step_time: f64,
        half_width: f64,
        side: Side,
    ) -> Result<Self, SettingsError> {
        positive("gravity", gravity)?;
        positive("z_nominal", z_nominal)?;
        positive("step_time", step_time)?;
        positive("half_width", half_width)?;
        let lambda_n = gravity / z_nominal;
        let w = lambda_n.sqrt();
        let ydot0 = side.sign() * w * half_width * (0.5 * w * step_time).tanh();
        Ok(Self {
            y0_rel: -side.sign() * half_width,
            ydot0,
            lambda_n,
        })
    }

    /// Checks that every field is finite and λ_n > 0 (what a controller needs).
    pub fn validate(&self) -> Result<(), SettingsError> {
        finite("orbit.y0_rel", self.y0_rel)?;
        finite("orbit.ydot0", self.ydot0)?;
        positive("orbit.lambda_n", self.lambda_n)?;
        Ok(())
    }

    /// Same as [`Self::validate`], as a cheap boolean for the control tick.
    #[inline]
    pub fn is_usable(&self) -> bool {
        self.y0_rel.is_finite()
            && self.ydot0.is_finite()
            && self.lambda_n.is_finite()
            && self.lambda_n > 0.0
    }

    /// The orbit's LIPM invariant (17), p² = (y₀ − y_CoP)² − ẏ₀²/λ_n `[m²]` (the squared distance of closest
    /// approach to the CoP when positive).
    pub fn invariant(&self) -> f64 {
        crate::model::lipm_invariant(self.y0_rel, self.ydot0, self.lambda_n)
    }

    /// The same orbit for the other stance foot (mirror image y → −y).
    pub fn mirrored(&self) -> Self {
        Self {
            y0_rel: -self.y0_rel,
            ydot0: -self.ydot0,
            lambda_n: self.lambda_n,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::lipm_closed_form;

    /// The periodic orbit returns to the mirrored start point after one step time: route 1 is the formula for
    /// ẏ₀, route 2 the closed form (15)–(16) integrated over T. Tolerance: rounding of cosh/sinh.
    #[test]
    fn periodic_orbit_mirrors_after_one_step_time() {
        let o = NominalOrbit::periodic(9.81, 0.79, 0.35, 0.1, Side::Left).expect("valid orbit");
        let (y, v) = lipm_closed_form(o.y0_rel, o.ydot0, o.lambda_n, 0.35);
        assert!(
            (y - o.y0_rel).abs() < 1e-12,
            "y(T) = {y}, expected {}",
            o.y0_rel
        );
        assert!(
            (v + o.ydot0).abs() < 1e-12,
            "ẏ(T) = {v}, expected {}",
            -o.ydot0
        );
        assert!(
            o.ydot0 > 0.0 && o.y0_rel < 0.0,
            "left stance starts right of the foot moving left: {o:?}"
        );
    }

    #[test]
    fn periodic_orbit_rejects_bad_numbers() {
        let e = NominalOrbit::periodic(9.81, 0.0, 0.35, 0.1, Side::Left).unwrap_err();
        assert_eq!(
            e,
            SettingsError::OutOfRange(biped_core::OutOfRange {
                name: "z_nominal",
                value: 0.0,
                range: biped_core::Range::open(0.0, f64::INFINITY),
            })
        );
        assert!(NominalOrbit::periodic(9.81, 0.79, f64::NAN, 0.1, Side::Left).is_err());
    }
}
