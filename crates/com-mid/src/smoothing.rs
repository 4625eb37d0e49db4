//! The smoothing controller (Eq. 33–37, Algorithm 2): λ̇ = −β tanh(α₁ s (ẏ² − ẏ₀²)/λ² + α₂ (λ − λ_n)),
//! so that V_σ = σ²/2 never increases; the height realises λ by z̈ = λ z − g.

use crate::controller::{Diagnostics, HeightCommand, HeightController, TickStatus, input_ok};
use crate::error::{SettingsError, in_range, non_negative, positive};
use crate::height::{HeightIntegrator, HeightSettings};
use crate::manifold::{
    distance_to_nominal, lyapunov_v, lyapunov_v_sigma_dot, manifold_s, manifold_s_dot,
    manifold_sigma, manifold_sigma_dot,
};
use crate::orbit::{LateralState, NominalOrbit};

/// Settings of the smoothing controller.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SmoothingSettings {
    /// Nominal height and band.
    pub height: HeightSettings,
    /// α₁ of Eq. (33) `[1/m⁴]`, ≥ 0. Default 2e5 (s is of order 1e-3 m² for centimetre errors).
    pub alpha1: f64,
    /// α₂ of Eq. (33) `[s⁴]`, ≥ 0. Default 0.05.
    pub alpha2: f64,
    /// β of Eq. (37) `[1/s³]`, > 0: the largest |λ̇|. Default 100.
    pub beta: f64,
    /// Lower bound of λ_b as a fraction of g/z_n, in (0, 1]. Default 0.6 (keeps λ > 0, Eq. 14).
    pub lambda_ratio_min: f64,
    /// Upper bound of λ_b as a fraction of g/z_n, in [1, 4]. Default 1.6.
    pub lambda_ratio_max: f64,
    /// Longest tick `[s]` integrated at once (a longer gap between calls is cut to it), in (0, 0.1].
    /// Default 0.01.
    pub dt_max: f64,
}

impl Default for SmoothingSettings {
    fn default() -> Self {
        Self {
            height: HeightSettings::default(),
            alpha1: 2e5,
            alpha2: 0.05,
            beta: 100.0,
            lambda_ratio_min: 0.6,
            lambda_ratio_max: 1.6,
            dt_max: 0.01,
        }
    }
}

impl SmoothingSettings {
    /// Checks ranges (non-negative α's, positive β, a positive λ range around g/z_n).
    pub fn validate(&self) -> Result<(), SettingsError> {
        self.height.validate()?;
        non_negative("alpha1", self.alpha1)?;
        non_negative("alpha2", self.alpha2)?;
        positive("beta", self.beta)?;
        positive("lambda_ratio_min", self.lambda_ratio_min)?;
        in_range("lambda_ratio_min", self.lambda_ratio_min, 0.0, 1.0)?;
        in_range("lambda_ratio_max", self.lambda_ratio_max, 1.0, 4.0)?;
        positive("dt_max", self.dt_max)?;
        in_range("dt_max", self.dt_max, 0.0, 0.1)?;
        Ok(())
    }

    /// The argument of tanh in Eq. (37): α₁ s (ẏ² − ẏ₀²)/λ² + α₂ (λ − λ_n).
    #[inline]
    pub fn tanh_argument(
        &self,
        s: f64,
        ydot2_minus_ydot02: f64,
        lambda: f64,
        lambda_n: f64,
    ) -> f64 {
        self.alpha1 * s * ydot2_minus_ydot02 / (lambda * lambda) + self.alpha2 * (lambda - lambda_n)
    }

    /// λ̇ of Eq. (37) `[1/s³]`.
    #[inline]
    pub fn lambda_dot(&self, s: f64, ydot2_minus_ydot02: f64, lambda: f64, lambda_n: f64) -> f64 {
        -self.beta
            * self
                .tanh_argument(s, ydot2_minus_ydot02, lambda, lambda_n)
                .tanh()
    }

    /// V̇_σ of Eq. (35) `[1/s]` at state `x` and λ, with λ̇ from (37), ṡ from (20), σ̇ from (34).
    pub fn v_sigma_dot(&self, x: LateralState, orbit: &NominalOrbit, lambda: f64) -> f64 {
        let s = manifold_s(x, orbit, lambda);
        let e2 = x.ydot * x.ydot - orbit.ydot0 * orbit.ydot0;
        let ld = self.lambda_dot(s, e2, lambda, orbit.lambda_n);
        let sd = manifold_s_dot(x, orbit, lambda, ld);
        let sigma = manifold_sigma(s, lambda, orbit.lambda_n, self.alpha1, self.alpha2);
        let sigma_dot =
            manifold_sigma_dot(s, sd, lambda, orbit.lambda_n, ld, self.alpha1, self.alpha2);
        lyapunov_v_sigma_dot(sigma, sigma_dot)
    }

    /// The bounds of λ_b `[1/s²]`.
    pub fn lambda_bounds(&self) -> (f64, f64) {
        let l = self.height.lambda_nominal();
        (self.lambda_ratio_min * l, self.lambda_ratio_max * l)
    }
}

/// The smoothing controller of Algorithm 2. λ_b is carried over from step to step (it is the integrator of
/// Eq. 37); the height integrator restarts from (z_n, ż = 0) at every step, so z stays bounded.
#[derive(Debug, Clone)]
pub struct SmoothingController {
    settings: SmoothingSettings,
    lambda_b: f64,
    height: HeightIntegrator,
    lambda_applied: f64,
    t_prev: f64,
    last: HeightCommand,
    diag: Diagnostics,
}

impl SmoothingController {
    /// A controller with validated settings, starting at λ_b = g/z_n.
    pub fn new(settings: SmoothingSettings) -> Result<Self, SettingsError> {
        settings.validate()?;
        let l = settings.height.lambda_nominal();
        let last = HeightCommand::constant(settings.height.z_nominal, settings.height.gravity);
        Ok(Self {
            settings,
            lambda_b: l,
            height: HeightIntegrator::at_nominal(&settings.height, l),
            lambda_applied: l,
            t_prev: 0.0,
            last,
            diag: Diagnostics::default(),
        })
    }

    /// The settings.
    pub fn settings(&self) -> &SmoothingSettings {
        &self.settings
    }

    /// λ_b, the integrator state of Eq. (37) `[1/s²]`.
    pub fn lambda_b(&self) -> f64 {
        self.lambda_b
    }
}

impl HeightController for SmoothingController {
    fn start_step(&mut self, _orbit: &NominalOrbit) {
        self.t_prev = 0.0;
        self.height = HeightIntegrator::at_nominal(&self.settings.height, self.lambda_b);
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
        let dt = (t - self.t_prev).clamp(0.0, self.settings.dt_max);
        self.t_prev = t;
        let mut status = TickStatus::default();
        // Algorithm 2: s at the applied λ, then λ̇_b (37), λ_b integrated, height realising λ_b.
        let s = manifold_s(state, orbit, self.lambda_applied);
        let e2 = state.ydot * state.ydot - orbit.ydot0 * orbit.ydot0;
        let ld = self
            .settings
            .lambda_dot(s, e2, self.lambda_applied, orbit.lambda_n);
        let (lo, hi) = self.settings.lambda_bounds();
        let lb = self.lambda_b + ld * dt;
        self.lambda_b = lb.clamp(lo, hi);
        status.lambda_clamped = lb != self.lambda_b;
        let (cmd, clamped) = self.height.step(&self.settings.height, self.lambda_b, dt);
        if clamped {
            // Anti-windup: the integrator follows what the held height realises.
            self.lambda_b = cmd.lambda.clamp(lo, hi);
            status.height_clamped = true;
        }
        self.lambda_applied = cmd.lambda;
        self.last = cmd;
        let sigma = manifold_sigma(
            s,
            cmd.lambda,
            orbit.lambda_n,
            self.settings.alpha1,
            self.settings.alpha2,
        );
        self.diag = Diagnostics {
            s,
            v: lyapunov_v(s),
            distance: distance_to_nominal(state, orbit),
            eta: 0.0,
            sigma,
            switch_sign: 0.0,
            status,
        };
        cmd
    }

    fn diagnostics(&self) -> Diagnostics {
        self.diag
    }

    fn name(&self) -> &'static str {
        "smoothing"
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use biped_core::Side;
    use proptest::prelude::*;

    fn orbit() -> NominalOrbit {
        NominalOrbit::periodic(9.81, 0.79, 0.35, 0.1, Side::Left).expect("valid orbit")
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]

        /// The smoothing law (37) gives V̇_σ ≤ 0 (Eq. 35–36) for any state and λ. Route 2: the closed form
        /// V̇_σ = −2 σ β X tanh X (X the tanh argument) must agree with the composition of (20), (34), (35).
        #[test]
        fn eq37_gives_nonpositive_v_sigma_dot(y in -0.3..0.3f64, v in -1.0..1.0f64, l in 5.0..25.0f64,
                                              a1 in 0.0..1e7f64, a2 in 0.0..1.0f64, beta in 0.1..100.0f64) {
            let s = SmoothingSettings { alpha1: a1, alpha2: a2, beta, ..Default::default() };
            let o = orbit();
            let x = LateralState::new(y, v);
            let vd = s.v_sigma_dot(x, &o, l);
            let sv = manifold_s(x, &o, l);
            let sig = manifold_sigma(sv, l, o.lambda_n, a1, a2);
            let xarg = s.tanh_argument(sv, v * v - o.ydot0 * o.ydot0, l, o.lambda_n);
            let closed = -2.0 * sig * beta * xarg * xarg.tanh();
            prop_assert!(vd <= 1e-12 * closed.abs().max(1e-300), "V̇_σ = {vd:e} > 0");
            prop_assert!((vd - closed).abs() <= 1e-9 * closed.abs() + 1e-300, "composed {vd:e}, closed form {closed:e}");
        }
    }

    #[test]
    fn smoothing_rejects_negative_gains() {
        let s = SmoothingSettings {
            beta: -1.0,
            ..Default::default()
        };
        assert_eq!(
            s.validate(),
            Err(SettingsError::OutOfRange(biped_core::OutOfRange {
                name: "beta",
                value: -1.0,
                range: biped_core::Range::open(0.0, f64::INFINITY),
            }))
        );
        let s = SmoothingSettings {
            alpha1: -1.0,
            ..Default::default()
        };
        assert_eq!(
            s.validate(),
            Err(SettingsError::OutOfRange(biped_core::OutOfRange {
                name: "alpha1",
                value: -1.0,
                range: biped_core::Range::closed_open(0.0, f64::INFINITY),
            }))
        );
    }
}
