//! How the closed loop couples com-mid's height controller to the 3D robot: which orbit it regulates, how its
//! command is made continuous across stance switches, and how far its height band may reach.

use biped_core::{OutOfRange, Range};
use com_mid::ControllerKind;
use serde::{Deserialize, Serialize};

/// Which nominal orbit com-mid regulates each step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum OrbitSource {
    /// The periodic orbit of the footholds the placement chose: half the lateral distance between the feet
    /// at the stance switch (heading frame): the orbit the closed loop actually walks (its distance from the
    /// robot's state stepping in place is ≈ 4 mm against ≈ 17 mm for the planned one).
    Footholds,
    /// The periodic orbit of the plan's nominal step width (`[walking] step_width_m / 2`), com-mid's own
    /// assumption.
    Planned,
}

impl OrbitSource {
    /// The default for a controller kind, chosen by the closed-loop runs of docs/robustness.md: `footholds`
    /// for the oscillation (its switching law uses only signs), `planned` for the laws that integrate s
    /// (smoothing, hybrid): with the footholds orbit, a widening step widens the orbit, λ_b follows it and the
    /// steps widen further (walk_forward and push_recovery fell).
    pub fn default_for(kind: ControllerKind) -> Self {
        match kind {
            ControllerKind::Oscillation => Self::Footholds,
            _ => Self::Planned,
        }
    }
}

/// `[height_controller.coupling]`: the coupling of the middle level to the closed loop.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HeightCoupling {
    /// The orbit com-mid regulates (default: [`OrbitSource::default_for`] the controller's kind).
    pub orbit: Option<OrbitSource>,
    /// Duration τ `[s]` of the blend that makes the commanded height continuous (z, ż) across stance switches
    /// ([`super::HeightBlend`]), in [0, 1]; 0 turns it off (com-mid's per-step command as is). Default 0.15.
    pub blend_time_s: f64,
    /// Largest half-width of com-mid's height band `[m]`, in (0, 0.1]: every `band` of the controller's
    /// settings above it is lowered to it (and the oscillation amplitude with it). Default 0.02: the band
    /// must leave the stance knee bent (see docs/robustness.md for the band sweep).
    pub max_band_m: f64,
    /// Time constant `[s]` of the low-pass on the ground height the command is relative to (the stance sole's
    /// height), in [0, 1]; 0: the stance sole's height as is. Default 0.1: a landing foot settles by ≈ 8 mm in
    /// the first 0.1–0.15 s of its stance, which the raw reference would pass on to the CoM.
    pub ground_time_constant_s: f64,
}

impl Default for HeightCoupling {
    fn default() -> Self {
        Self {
            orbit: None,
            blend_time_s: 0.15,
            max_band_m: 0.02,
            ground_time_constant_s: 0.1,
        }
    }
}

impl HeightCoupling {
    /// The orbit com-mid regulates for a controller of `kind`.
    pub fn orbit_for(&self, kind: ControllerKind) -> OrbitSource {
        self.orbit.unwrap_or(OrbitSource::default_for(kind))
    }

    /// Checks the ranges.
    ///
    /// # Errors
    /// The first setting out of its range, by name.
    pub fn validate(&self) -> Result<(), OutOfRange> {
        Range::closed(0.0, 1.0)
            .check("height_controller.coupling.blend_time_s", self.blend_time_s)?;
        Range::open_closed(0.0, 0.1)
            .check("height_controller.coupling.max_band_m", self.max_band_m)?;
        Range::closed(0.0, 1.0).check(
            "height_controller.coupling.ground_time_constant_s",
            self.ground_time_constant_s,
        )?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coupling_rejects_out_of_range_settings() {
        assert_eq!(HeightCoupling::default().validate(), Ok(()));
        for (blend, band, name) in [
            (-0.1, 0.02, "height_controller.coupling.blend_time_s"),
            (f64::NAN, 0.02, "height_controller.coupling.blend_time_s"),
            (0.1, 0.0, "height_controller.coupling.max_band_m"),
            (0.1, 0.2, "height_controller.coupling.max_band_m"),
        ] {
            let c = HeightCoupling {
                blend_time_s: blend,
                max_band_m: band,
                ..HeightCoupling::default()
            };
            assert_eq!(c.validate().map_err(|e| e.name), Err(name), "{c:?}");
        }
    }
}
