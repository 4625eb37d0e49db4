//! The oscillation controller (Eq. 23–32, Algorithm 1): a sinusoidal CoM height whose sign follows the
//! manifold s, so that V = s²/2 decreases.
//!
//! Switching law (our generalisation of Algorithm 1). With z = z_n + σ A sin θ, θ = ω t + φ, Eq. (27) gives
//! V̇ = σ · s (ẏ₀² − ẏ²) A cos θ · ω (g + ω² z_n) / (z² λ²).
//! The paper assumes ẏ² < ẏ₀² and cos θ < 0 and takes σ = sign(s). We take
//! σ = −sign(s (ẏ₀² − ẏ²) cos θ), which reduces to σ = sign(s) under the paper's assumptions and gives
//! V̇ = −|s (ẏ₀² − ẏ²) A cos θ| ω (g + ω² z_n)/(z² λ²) ≤ 0 whatever the signs.

use crate::controller::{Diagnostics, HeightCommand, HeightController, input_ok};
use crate::error::{SettingsError, finite, positive};
use crate::height::HeightSettings;
use crate::manifold::{distance_to_nominal, lyapunov_v, manifold_s};
use crate::orbit::{LateralState, NominalOrbit};

/// Settings of the oscillation controller.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct OscillationSettings {
    /// Nominal height and band.
    pub height: HeightSettings,
    /// Amplitude A `[m]` of Eq. (23), in (0, band]. Default 0.04 (the whole band).
    pub amplitude: f64,
    /// Angular frequency ω `[rad/s]` of Eq. (23), > 0, with |A| ω² ≤ g (Eq. 32). Default 5.5
    /// (|A| ω² = 1.21 m/s²): with the default phase, cos θ < 0 from t = 0 to 0.46 s (≥ ξT = 0.455 s of the
    /// default simulation), so σ follows s and ẏ₀² − ẏ² only: a flip of cos θ would jump z by 2A.
    pub omega: f64,
    /// Phase φ `[rad]` of Eq. (23), finite. Default π − ω T/2 = π − 0.9625 for T = 0.35 s: z crosses z_n at
    /// mid-step, when the nominal lateral velocity reverses.
    pub phase: f64,
}

impl Default for OscillationSettings {
    fn default() -> Self {
        Self {
            height: HeightSettings::default(),
            amplitude: 0.04,
            omega: 5.5,
            phase: std::f64::consts::PI - 0.9625,
        }
    }
}

impl OscillationSettings {
    /// Checks ranges and Eq. (32), |A| ω² ≤ g (the unilateral condition (14) for every θ).
    pub fn validate(&self) -> Result<(), SettingsError> {
        self.height.validate()?;
        positive("amplitude", self.amplitude)?;
        positive("omega", self.omega)?;
        finite("phase", self.phase)?;
        crate::error::in_range("amplitude", self.amplitude, 0.0, self.height.band)?;
        let a_omega2 = self.amplitude.abs() * self.omega * self.omega;
        if a_omega2 > self.height.gravity {
            return Err(SettingsError::OscillationTooStrong {
                a_omega2,
                g: self.height.gravity,
            });
        }
        Ok(())
    }

    /// The height command of Eq. (23)–(25) for switching sign `sign` (±1) at `t` `[s]`.
    #[inline]
    pub fn command(&self, sign: f64, t: f64) -> HeightCommand {
        let (sn, cs) = (self.omega * t + self.phase).sin_cos();
        self.command_at(sign, sn, cs)
    }

    /// Eq. (23)–(25) from precomputed sin θ and cos θ.
    #[inline]
    pub(crate) fn command_at(&self, sign: f64, sin_theta: f64, cos_theta: f64) -> HeightCommand {
        let a = sign * self.amplitude;
        let z = self.height.z_nominal + a * sin_theta;
        let zdot = a * self.omega * cos_theta;
        let zddot = -a * self.omega * self.omega * sin_theta;
        HeightCommand {
            z,
            zdot,
            zddot,
            lambda: (zddot + self.height.gravity) / z,
        }
    }

    /// λ̇ of Eq. (25), −ż (g + ω² z_n)/z² `[1/s³]`, for the command `c`.
    #[inline]
    pub fn lambda_dot(&self, c: &HeightCommand) -> f64 {
        -c.zdot * (self.height.gravity + self.omega * self.omega * self.height.z_nominal)
            / (c.z * c.z)
    }

    /// The switching sign σ = −sign(s (ẏ₀² − ẏ²) cos θ); `previous` is kept when the product is zero.
    #[inline]
    pub fn switch_sign(s: f64, e: f64, cos_theta: f64, previous: f64) -> f64 {
        let p = s * e * cos_theta;
        if p > 0.0 {
            -1.0
        } else if p < 0.0 {
            1.0
        } else if previous != 0.0 {
            previous
        } else {
            1.0
        }
    }

    /// The analytic V̇ of Eq. (27)–(28) `[m⁴/s]` at state `x`, time `t`, with switching sign `sign`, s taken at
    /// the λ of Eq. (25).
    pub fn v_dot(&self, x: LateralState, orbit: &NominalOrbit, t: f64, sign: f64) -> f64 {
        let c = self.command(sign, t);
        let s = manifold_s(x, orbit, c.lambda);
        let e = orbit.ydot0 * orbit.ydot0 - x.ydot * x.ydot;
        let k = self.height.gravity + self.omega * self.omega * self.height.z_nominal;
        // Eq. (28): V̇ = s A_eff ω cos θ (ẏ₀² − ẏ²)(g + ω² z_n) / (z² λ²), A_eff ω cos θ = ż.
        s * c.zdot * e * k / (c.z * c.z * c.lambda * c.lambda)
    }

    /// Condition (29), generalised to either sign of ẏ₀² − ẏ²: σ s A cos θ · sign(ẏ₀² − ẏ²) ≤ −|ε| `[m³]`,
    /// together with |ẏ₀² − ẏ²| ≥ δ `[m²/s²]` (the bound that makes ρ finite and positive).
    pub fn condition_29(
        &self,
        x: LateralState,
        orbit: &NominalOrbit,
        t: f64,
        sign: f64,
        eps: f64,
        delta: f64,
    ) -> bool {
        let c = self.command(sign, t);
        let s = manifold_s(x, orbit, c.lambda);
        let e = orbit.ydot0 * orbit.ydot0 - x.ydot * x.ydot;
        let cos_theta = (self.omega * t + self.phase).cos();
        e.abs() >= delta && sign * s * self.amplitude * cos_theta * e.signum() <= -eps.abs()
    }

    /// The ρ of Eq. (30) that condition (29) with margin `eps` `[m³]` and |ẏ₀² − ẏ²| ≥ `delta` guarantees:
    /// ρ = |ε| δ ω (g + ω² z_n) / (z_max² λ_max²), with z_max = z_n + A and λ_max = (g + A ω²)/(z_n − A).
    /// Derivation: V̇ = (σ s A cos θ sign e) |e| ω K/(z² λ²) ≤ −|ε| δ ω K/(z² λ²), and z ≤ z_max, λ ≤ λ_max.
    pub fn rho(&self, eps: f64, delta: f64) -> f64 {
        let (g, zn, a, w) = (
            self.height.gravity,
            self.height.z_nominal,
            self.amplitude,
            self.omega,
        );
        let z_max = zn + a;
        let l_max = (g + a * w * w) / (zn - a);
        eps.abs() * delta * w * (g + w * w * zn) / (z_max * z_max * l_max * l_max)
    }
}

/// The oscillation controller of Algorithm 1 (see the module doc for the switching law).
#[derive(Debug, Clone)]
pub struct OscillationController {
    settings: OscillationSettings,
    sign: f64,
    lambda_applied: f64,
    t_prev: f64,
    last: HeightCommand,
    diag: Diagnostics,
}

impl OscillationController {
    /// A controller with validated settings.
    pub fn new(settings: OscillationSettings) -> Result<Self, SettingsError> {
        settings.validate()?;
        let last = HeightCommand::constant(settings.height.z_nominal, settings.height.gravity);
        Ok(Self {
            settings,
            sign: 1.0,
            lambda_applied: last.lambda,
            t_prev: 0.0,
            last,
            diag: Diagnostics::default(),
        })
    }

    /// The settings.
    pub fn settings(&self) -> &OscillationSettings {
        &self.settings
    }
}

impl HeightController for OscillationController {
    fn start_step(&mut self, _orbit: &NominalOrbit) {
        self.t_prev = 0.0;
    }

    fn update(&mut self, state: LateralState, orbit: &NominalOrbit, t: f64) -> HeightCommand {
        if !input_ok(state, orbit, t) {
            self.diag.status = crate::TickStatus::rejected();
            return self.last;
        }
        let t = t.max(0.0);
        if t < self.t_prev {
            self.start_step(orbit);
        }
        self.t_prev = t;
        // Algorithm 1: s with the λ applied over the last tick, then the sinusoid with sign σ.
        let s = manifold_s(state, orbit, self.lambda_applied);
        let e = orbit.ydot0 * orbit.ydot0 - state.ydot * state.ydot;
        let (sn, cs) = (self.settings.omega * t + self.settings.phase).sin_cos();
        self.sign = OscillationSettings::switch_sign(s, e, cs, self.sign);
        let cmd = self.settings.command_at(self.sign, sn, cs);
        self.lambda_applied = cmd.lambda;
        self.last = cmd;
        self.diag = Diagnostics {
            s,
            v: lyapunov_v(s),
            distance: distance_to_nominal(state, orbit),
            eta: 1.0,
            sigma: 0.0,
            switch_sign: self.sign,
            status: Default::default(),
        };
        cmd
    }

    fn diagnostics(&self) -> Diagnostics {
        self.diag
    }

    fn name(&self) -> &'static str {
        "oscillation"
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::{LateralSimSettings, Sample, simulate};
    use biped_core::Side;
    use proptest::prelude::*;

    fn orbit() -> NominalOrbit {
        NominalOrbit::periodic(9.81, 0.79, 0.35, 0.1, Side::Left).expect("valid orbit")
    }

    #[test]
    fn eq32_rejects_amplitude_times_omega_squared_above_g() {
        let s = OscillationSettings {
            amplitude: 0.04,
            omega: 16.0,
            phase: 0.0,
            ..Default::default()
        };
        // 0.04 · 256 = 10.24 > 9.81.
        assert!(
            matches!(s.validate(), Err(SettingsError::OscillationTooStrong { a_omega2, .. }) if (a_omega2 - 10.24).abs() < 1e-12),
            "got {:?}",
            s.validate()
        );
        let ok = OscillationSettings {
            amplitude: 0.04,
            omega: 15.0,
            ..Default::default()
        };
        assert_eq!(ok.validate(), Ok(()), "0.04 · 225 = 9.0 ≤ g");
    }

    #[test]
    fn eq24_25_command_is_consistent() {
        let s = OscillationSettings::default();
        for k in 0..50 {
            let t = k as f64 * 0.01;
            for sign in [-1.0, 1.0] {
                let c = s.command(sign, t);
                // Eq. (24): z̈ = −ω² (z − z_n).
                let r = c.zddot + s.omega * s.omega * (c.z - s.height.z_nominal);
                assert!(r.abs() < 1e-12, "z̈ + ω²(z − z_n) = {r}, expected 0");
                // Eq. (25), first line, is Eq. (13) for this z.
                assert!((c.lambda - (c.zddot + 9.81) / c.z).abs() < 1e-12);
                // Eq. (25), second line, against a central difference of λ(t): O(h²), h = 1e-6.
                let h = 1e-6;
                let fd =
                    (s.command(sign, t + h).lambda - s.command(sign, t - h).lambda) / (2.0 * h);
                assert!(
                    (fd - s.lambda_dot(&c)).abs() < 1e-5,
                    "λ̇: difference {fd}, Eq. (25) {}",
                    s.lambda_dot(&c)
                );
            }
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]

        /// Under condition (29) (with |ẏ₀² − ẏ²| ≥ δ), the analytic V̇ of Eq. (28) is ≤ −ρ of Eq. (30) with the
        /// ρ of [`OscillationSettings::rho`], whatever the sign of ẏ₀² − ẏ².
        #[test]
        fn eq29_30_vdot_below_minus_rho(y in -0.16..-0.04f64, v in -0.5..0.5f64, t in 0.0..0.525f64) {
            let s = OscillationSettings::default();
            let o = orbit();
            let x = LateralState::new(y, v);
            let (eps, delta) = (1e-6, 1e-3);
            let sign = [1.0, -1.0].into_iter().find(|&sg| s.condition_29(x, &o, t, sg, eps, delta));
            prop_assume!(sign.is_some());
            let sign = sign.unwrap_or(1.0);
            let vd = s.v_dot(x, &o, t, sign);
            let rho = s.rho(eps, delta);
            prop_assert!(rho > 0.0);
            prop_assert!(vd <= -rho, "V̇ = {vd:e} should be ≤ −ρ = {:e}", -rho);
        }

        /// The switching law gives V̇ ≤ 0 for every state and time (the sign of ẏ₀² − ẏ² included).
        #[test]
        fn switching_law_gives_nonpositive_vdot(y in -0.2..0.0f64, v in -0.6..0.6f64, t in 0.0..0.525f64) {
            let s = OscillationSettings::default();
            let o = orbit();
            let x = LateralState::new(y, v);
            // The law is evaluated with s at the λ it produces (fixed point over the two signs).
            let mut best = None;
            for sg in [1.0, -1.0] {
                let c = s.command(sg, t);
                let sv = manifold_s(x, &o, c.lambda);
                let e = o.ydot0 * o.ydot0 - v * v;
                let cs = (s.omega * t + s.phase).cos();
                if OscillationSettings::switch_sign(sv, e, cs, sg) == sg {
                    best = Some(sg);
                }
            }
            prop_assume!(best.is_some());
            let vd = s.v_dot(x, &o, t, best.unwrap_or(1.0));
            prop_assert!(vd <= 0.0, "V̇ = {vd:e} > 0");
        }

        /// Eq. (28) against Eq. (21) with ṡ of Eq. (20) and a finite-difference λ̇: two routes, O(h²).
        #[test]
        fn eq28_matches_eq21_with_numeric_lambda_dot(y in -0.2..0.0f64, v in -0.6..0.6f64, t in 0.0..0.5f64,
                                                     neg in proptest::bool::ANY) {
            let s = OscillationSettings::default();
            let o = orbit();
            let x = LateralState::new(y, v);
            let sign = if neg { -1.0 } else { 1.0 };
            let c = s.command(sign, t);
            let h = 1e-6;
            let ld = (s.command(sign, t + h).lambda - s.command(sign, t - h).lambda) / (2.0 * h);
            let sv = manifold_s(x, &o, c.lambda);
            let route2 = crate::manifold::lyapunov_v_dot(sv, crate::manifold::manifold_s_dot(x, &o, c.lambda, ld));
            let route1 = s.v_dot(x, &o, t, sign);
            prop_assert!((route1 - route2).abs() <= 1e-6 * route1.abs() + 1e-14, "Eq. 28 {route1:e}, Eq. 21 {route2:e}");
        }

        /// Along the simulated trajectory of one step (Algorithm 1 with the crate's plant), V never increases
        /// before s first reaches the manifold (changes sign), and V at the end of the step is not above V at
        /// the start. "Start" is the first tick after the step's first command: at the stance switch the height
        /// restarts on the sinusoid, λ jumps and so does s (Eq. 18 depends on λ); that jump is not part of
        /// the continuous-time claim. Tolerances come from the plant's integrator: symplectic Euler conserves
        /// s only up to its modified invariant, s + h y ẏ, h = dt/N. With N = 50 (h = 2e-5 s) that term
        /// changes by ≤ h (ẏ² + λ y²) dt ≈ 6e-9 m² per tick (we allow |s|·1e-7 of V) and by ≤ 2 h max|y ẏ|
        /// ≤ h · 0.1 m² over the step (we allow |s| h 0.1).
        #[test]
        fn v_decreases_along_the_simulated_step(dy in -0.02..0.02f64, dv in -0.1..0.1f64) {
            let o = orbit();
            let mut c = OscillationController::new(OscillationSettings::default()).expect("valid");
            let sim = LateralSimSettings { substeps: 50, ..Default::default() };
            let h = sim.dt / sim.substeps as f64;
            let x0 = LateralState::new(o.y0_rel + dy, o.ydot0 + dv);
            let s0 = manifold_s(x0, &o, o.lambda_n);
            prop_assume!(s0.abs() > 2e-4);
            let mut rec: Vec<Sample> = Vec::new();
            simulate(&mut c, &sim, x0, 1, &mut rec).expect("valid sim");
            prop_assume!(rec.len() > 10);
            let rec = &rec[1..];
            let sgn0 = rec[0].diag.s.signum();
            let mut reached = false;
            for i in 2..rec.len() {
                let (before, cur, next) = (&rec[i - 2], &rec[i - 1], &rec[i]);
                if next.diag.s.signum() != sgn0 {
                    reached = true;
                }
                if reached {
                    break;
                }
                // Discrete switching: when σ flips at the tick where ẏ² crosses ẏ₀², λ jumps and s moves by
                // |ẏ² − ẏ₀²| · |Δ(1/λ)| (zero in continuous time, where the flip happens exactly at ẏ² = ẏ₀²).
                let mut tol = cur.diag.s.abs() * 1e-7;
                if cur.diag.switch_sign != before.diag.switch_sign {
                    let e = (cur.state.ydot * cur.state.ydot - o.ydot0 * o.ydot0).abs();
                    let jump = e * (1.0 / cur.cmd.lambda - 1.0 / before.cmd.lambda).abs();
                    tol += 2.0 * cur.diag.s.abs() * jump + jump * jump;
                }
                prop_assert!(next.diag.v <= cur.diag.v + tol,
                    "V rose from {:e} to {:e} at t = {} (tolerance {tol:e})", cur.diag.v, next.diag.v, next.t);
            }
            let (v_first, v_last) = (rec[0].diag.v, rec[rec.len() - 1].diag.v);
            let tol = rec[0].diag.s.abs() * h * 0.1;
            prop_assert!(v_last <= v_first + tol, "V(end) = {v_last:e} not below V(start) = {v_first:e} + {tol:e}");
        }
    }
}
