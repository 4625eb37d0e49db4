//! The hybrid controller (Eq. 38–39): λ = η λ_a + (1 − η) λ_b, the oscillation controller's λ_a and the
//! smoothing integrator's λ_b, weighted by η linear in the distance from the nominal orbit.
//!
//! Reading of Eq. (39): λ_a is the oscillation controller's λ of Eq. (25) (Eq. 39 prints its derivative);
//! λ_b is the integral of Eq. (37) in which s and λ are those of the applied, blended λ. The distance is
//! [`crate::distance_to_nominal`] `[m]`, and η = clamp((d − d_on)/(d_full − d_on), 0, 1). The blended λ is
//! realised by z̈ = λ z − g from (z_n, 0) at each step start (as in Algorithm 2), inside the height band.

use crate::controller::{Diagnostics, HeightCommand, HeightController, TickStatus, input_ok};
use crate::error::{SettingsError, non_negative, positive};
use crate::height::HeightIntegrator;
use crate::manifold::{distance_to_nominal, lyapunov_v, manifold_s, manifold_sigma};
use crate::orbit::{LateralState, NominalOrbit};
use crate::oscillation::OscillationSettings;
use crate::smoothing::SmoothingSettings;

/// Settings of the hybrid controller.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct HybridSettings {
    /// The oscillation half (λ_a).
    pub oscillation: OscillationSettings,
    /// The smoothing half (λ_b). Its height settings must equal the oscillation's.
    pub smoothing: SmoothingSettings,
    /// Distance `[m]` below which η = 0 (pure smoothing), ≥ 0. Default 0.003 (inside the 5 mm tube).
    pub eta_distance_on: f64,
    /// Distance `[m]` from which η = 1 (pure oscillation), > `eta_distance_on`. Default 0.006.
    pub eta_distance_full: f64,
}

impl Default for HybridSettings {
    fn default() -> Self {
        Self {
            oscillation: OscillationSettings::default(),
            smoothing: SmoothingSettings::default(),
            eta_distance_on: 0.003,
            eta_distance_full: 0.006,
        }
    }
}

impl HybridSettings {
    /// Checks both halves, that they share the height settings, and 0 ≤ d_on < d_full.
    pub fn validate(&self) -> Result<(), SettingsError> {
        self.oscillation.validate()?;
        self.smoothing.validate()?;
        let (a, b) = (self.oscillation.height, self.smoothing.height);
        for (name, x, y) in [
            ("gravity", a.gravity, b.gravity),
            ("z_nominal", a.z_nominal, b.z_nominal),
            ("band", a.band, b.band),
        ] {
            if x != y {
                return Err(SettingsError::Mismatch { name, a: x, b: y });
            }
        }
        non_negative("eta_distance_on", self.eta_distance_on)?;
        positive("eta_distance_full", self.eta_distance_full)?;
        if self.eta_distance_full <= self.eta_distance_on {
            return Err(biped_core::OutOfRange {
                name: "eta_distance_full",
                value: self.eta_distance_full,
                range: biped_core::Range::open(self.eta_distance_on, f64::INFINITY),
            }
            .into());
        }
        Ok(())
    }

    /// The weight η of Eq. (38) for distance `d` `[m]`: linear, saturated to [0, 1].
    #[inline]
    pub fn eta(&self, d: f64) -> f64 {
        ((d - self.eta_distance_on) / (self.eta_distance_full - self.eta_distance_on))
            .clamp(0.0, 1.0)
    }
}

/// The hybrid controller of Eq. (38)–(39).
#[derive(Debug, Clone)]
pub struct HybridController {
    settings: HybridSettings,
    sign: f64,
    lambda_b: f64,
    height: HeightIntegrator,
    lambda_applied: f64,
    t_prev: f64,
    last: HeightCommand,
    diag: Diagnostics,
}

impl HybridController {
    /// A controller with validated settings.
    pub fn new(settings: HybridSettings) -> Result<Self, SettingsError> {
        settings.validate()?;
        let h = settings.oscillation.height;
        let l = h.lambda_nominal();
        let last = HeightCommand::constant(h.z_nominal, h.gravity);
        Ok(Self {
            settings,
            sign: 1.0,
            lambda_b: l,
            height: HeightIntegrator::at_nominal(&h, l),
            lambda_applied: l,
            t_prev: 0.0,
            last,
            diag: Diagnostics::default(),
        })
    }

    /// The settings.
    pub fn settings(&self) -> &HybridSettings {
        &self.settings
    }
}

impl HeightController for HybridController {
    fn start_step(&mut self, _orbit: &NominalOrbit) {
        self.t_prev = 0.0;
        self.height =
            HeightIntegrator::at_nominal(&self.settings.oscillation.height, self.lambda_applied);
        // Bumpless transfer: λ_b (Eq. 39) integrates Eq. (37) at every tick but is not applied while η = 1,
        // so it winds away from the applied λ; the stance switch moves the state relative to the new CoP and
        // can drop η from 1 to 0 at once. Restarting λ_b at the applied λ keeps λ continuous there (a wound-up
        // λ_b of 19.9 against 12.6 lifted the robot off a 1 cm step: docs/robustness.md).
        let (lo, hi) = self.settings.smoothing.lambda_bounds();
        self.lambda_b = self.lambda_applied.clamp(lo, hi);
    }

    fn update(&mut self, state: LateralState, orbit: &NominalOrbit, t: f64) -> HeightCommand {
        if !input_ok(state, orbit, t) {
            self.diag.status = TickStatus::rejected();
            return self.last;
        }
        let t = t.max(0.0);
        if t < self.t_prev {
            self.start_step(orbit);
        }
        let (osc, smo) = (&self.settings.oscillation, &self.settings.smoothing);
        let dt = (t - self.t_prev).clamp(0.0, smo.dt_max);
        self.t_prev = t;
        let mut status = TickStatus::default();
        let s = manifold_s(state, orbit, self.lambda_applied);
        let e = orbit.ydot0 * orbit.ydot0 - state.ydot * state.ydot;
        let d = distance_to_nominal(state, orbit);
        let eta = self.settings.eta(d);
        // λ_a: the oscillation controller's λ, Eq. (25), with the switching law of `oscillation`.
        let (sn, cs) = (osc.omega * t + osc.phase).sin_cos();
        self.sign = OscillationSettings::switch_sign(s, e, cs, self.sign);
        let lambda_a = osc.command_at(self.sign, sn, cs).lambda;
        // λ_b: Eq. (39), the integral of Eq. (37) at the applied λ.
        let (lo, hi) = smo.lambda_bounds();
        let lb = self.lambda_b + smo.lambda_dot(s, -e, self.lambda_applied, orbit.lambda_n) * dt;
        self.lambda_b = lb.clamp(lo, hi);
        status.lambda_clamped = lb != self.lambda_b;
        // Eq. (38).
        let lambda = eta * lambda_a + (1.0 - eta) * self.lambda_b;
        let (cmd, clamped) = self.height.step(&osc.height, lambda, dt);
        if clamped {
            status.height_clamped = true;
            self.lambda_b = cmd.lambda.clamp(lo, hi);
        }
        self.lambda_applied = cmd.lambda;
        self.last = cmd;
        self.diag = Diagnostics {
            s,
            v: lyapunov_v(s),
            distance: d,
            eta,
            sigma: manifold_sigma(s, cmd.lambda, orbit.lambda_n, smo.alpha1, smo.alpha2),
            switch_sign: self.sign,
            status,
        };
        cmd
    }

    fn diagnostics(&self) -> Diagnostics {
        self.diag
    }

    fn name(&self) -> &'static str {
        "hybrid"
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use biped_core::Side;

    /// Bumpless transfer at a stance switch: λ_b, which integrates Eq. (37) at every tick but is not applied
    /// while η = 1, restarts each step at the λ last applied. A step driven far from the orbit (η = 1 for
    /// 0.3 s) winds λ_b away from the applied λ by more than 1 1/s² (the jump the next step would have
    /// started with, had it begun on the orbit, η = 0: the negative control, checked on the private state);
    /// with the restart, the next step's first λ is the applied one plus one tick of Eq. (37), exactly (the
    /// height integrator restarts at rest, so z̈ = zλ − g gives λ back to rounding: 1e-9).
    #[test]
    fn lambda_b_restarts_each_step_at_the_applied_lambda() {
        let mut c = HybridController::new(HybridSettings::default()).expect("defaults");
        let orbit = NominalOrbit::periodic(9.81, 0.79, 0.33, 0.1, Side::Left).expect("orbit");
        let far = LateralState::new(orbit.y0_rel + 0.02, orbit.ydot0 + 0.1);
        for k in 1..=300 {
            c.update(far, &orbit, k as f64 * 1e-3);
            assert_eq!(c.diagnostics().eta, 1.0, "far from the orbit");
        }
        let gap = (c.lambda_b - c.lambda_applied).abs();
        assert!(gap > 1.0, "λ_b wound up by {gap} only");

        let on = LateralState::new(orbit.y0_rel, orbit.ydot0);
        let applied = c.lambda_applied;
        let smo = &c.settings.smoothing;
        let s = manifold_s(on, &orbit, applied);
        let e = orbit.ydot0 * orbit.ydot0 - on.ydot * on.ydot;
        let (lo, hi) = smo.lambda_bounds();
        let expected = (applied.clamp(lo, hi)
            + smo.lambda_dot(s, -e, applied, orbit.lambda_n) * 1e-3)
            .clamp(lo, hi);
        let cmd = c.update(on, &orbit, 1e-3);
        assert_eq!(c.diagnostics().eta, 0.0, "on the orbit");
        assert!(
            (cmd.lambda - expected).abs() < 1e-9,
            "{} vs {expected}",
            cmd.lambda
        );
    }
}
