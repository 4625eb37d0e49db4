//! How the closed loop couples com-mid's height controller to the 3D robot: which orbit it regulates, how its
//! command is made continuous across stance switches, and how far its height band may reach.

use biped_core::{OutOfRange, Range};
use com_mid::ControllerKind;
use serde::{Deserialize, Serialize};

/// The hybrid's default handover band `[m]` ([`HeightCoupling::handover_m`]).
pub const HYBRID_HANDOVER_M: [f64; 2] = [0.022, 0.035];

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

/// The height a step handed over to the placement ([`HeightCoupling::handover_m`]) is walked at.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HandoverHeight {
    /// The commanded height above the ground when the step started (or when it was handed over mid-step),
    /// held: wherever the oscillation (Eq. 23) happened to be, up to its amplitude (7.8 mm) off z_n.
    #[default]
    Held,
    /// The nominal height z_n (the jump from the held height is blended like a stance switch): the height
    /// of the LIPM the foot placement assumes, ω = √(g / z_n), so a handed-over step is a constant-height
    /// step, the `constant` controller's.
    Nominal,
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
    /// The handover band `[start, end]` `[m]` of distances from the nominal orbit
    /// ([`com_mid::distance_to_nominal`], at a step's first tick): up to `start` the height controller has
    /// full authority over the step, from `end` the step is walked at constant height (the height the step
    /// started at, held: the foot placement alone recovers), linear in between; a step whose distance passes
    /// `end` mid-step (a push) is handed over at once. 0 ≤ start ≤ end ≤ 1. Default: [0.022, 0.035] for the
    /// hybrid (the robot's steady distance stepping in place is 15–20 mm, as the 3D gait's orbit is not
    /// com-mid's; a 4.2 N·s push takes it to ≈ 70 mm), none for the other kinds. After a large push the
    /// hybrid is pure oscillation, designed for millimetre errors on fixed footholds, and works against the
    /// placement (docs/robustness.md); this is the hybrid's η blending toward the placement's orbit.
    pub handover_m: Option<[f64; 2]>,
    /// The height a handed-over step is walked at (its share 1 − w of the command): `held` (default: the
    /// height when the step started or was handed over) or `nominal` (z_n). `nominal` closes the hole of the
    /// push sweep's 315°/0.17 cell (20–20.5 N·s) but makes the hybrid after a push the constant controller,
    /// and the full ensemble sweep loses more than it gains (docs/robustness.md, "The handover walks at
    /// z_n?"), so it is not the default.
    pub handover_height: HandoverHeight,
    /// The least fraction f of its static load the stance foot keeps under the commanded height, in [0, 1):
    /// every oscillation amplitude (the oscillation's and the hybrid's) is lowered until Algorithm 1's
    /// sinusoid plus the continuity blend of its restarts and flips command at most (1 − f) g downward
    /// ([`crate::stance_load`]). Default 0.5: the stance foot's friction must carry the lateral force
    /// m g |y − p| / z_n, up to ≈ 0.26 m g after a 4.2 N·s push (|y − p| ≈ 0.2 m, z_n = 0.78 m), which at the
    /// friction coefficient 0.5 (the low end of the Monte-Carlo's range) needs half the static load. With the
    /// default ω, φ, T = 0.33 s and τ = 0.15 s the cap is 7.8 mm (f = 0: 15.6 mm); the 2 cm band's amplitude
    /// could command up to 1.26 g, i.e. lift the foot off.
    pub min_stance_load: f64,
}

impl Default for HeightCoupling {
    fn default() -> Self {
        Self {
            orbit: None,
            blend_time_s: 0.15,
            max_band_m: 0.02,
            ground_time_constant_s: 0.1,
            handover_m: None,
            handover_height: HandoverHeight::Held,
            min_stance_load: 0.5,
        }
    }
}

impl HeightCoupling {
    /// The handover band of a controller of `kind` (see [`Self::handover_m`]).
    pub fn handover_for(&self, kind: ControllerKind) -> Option<[f64; 2]> {
        self.handover_m.or(match kind {
            ControllerKind::Hybrid => Some(HYBRID_HANDOVER_M),
            _ => None,
        })
    }

    /// The authority of the height controller over a step that starts at distance `d` `[m]` from the nominal
    /// orbit, for the handover band `[a, b]`: 1 up to a, 0 from b, linear in between.
    pub fn authority([a, b]: [f64; 2], d: f64) -> f64 {
        if d <= a {
            1.0
        } else if d >= b {
            0.0
        } else {
            (b - d) / (b - a)
        }
    }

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
        Range::closed_open(0.0, 1.0).check(
            "height_controller.coupling.min_stance_load",
            self.min_stance_load,
        )?;
        if let Some([a, b]) = self.handover_m {
            Range::closed(0.0, 1.0).check("height_controller.coupling.handover_m[0]", a)?;
            Range::closed(a, 1.0).check("height_controller.coupling.handover_m[1]", b)?;
        }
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

    /// `handover_height` defaults to `held`, reads `nominal` from a scenario's table, and an unknown value is
    /// an error naming the value and the choices.
    #[test]
    fn handover_height_defaults_to_held_and_parses() {
        assert_eq!(
            HeightCoupling::default().handover_height,
            HandoverHeight::Held
        );
        let c: HeightCoupling = toml::from_str("handover_height = \"nominal\"").expect("parses");
        assert_eq!(c.handover_height, HandoverHeight::Nominal);
        let e = toml::from_str::<HeightCoupling>("handover_height = \"sideways\"")
            .expect_err("unknown value")
            .to_string();
        assert!(e.contains("sideways") && e.contains("nominal"), "{e}");
    }

    #[test]
    fn authority_is_full_near_the_orbit_and_none_far_from_it() {
        let c = HeightCoupling::default();
        let band = c
            .handover_for(ControllerKind::Hybrid)
            .expect("the hybrid hands over");
        let w = |d| HeightCoupling::authority(band, d);
        assert_eq!((w(0.0), w(0.022)), (1.0, 1.0));
        assert!((w(0.0285) - 0.5).abs() < 1e-12);
        assert_eq!((w(0.035), w(0.5)), (0.0, 0.0));
        assert_eq!(c.handover_for(ControllerKind::Oscillation), None);
        let bad = HeightCoupling {
            handover_m: Some([0.03, 0.02]),
            ..c
        };
        assert_eq!(
            bad.validate().map_err(|e| e.name),
            Err("height_controller.coupling.handover_m[1]")
        );
    }
}
