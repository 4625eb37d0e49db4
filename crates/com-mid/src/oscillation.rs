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
    use crate::tally::Tally;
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
    }

    /// Under condition (29) (with |ẏ₀² − ẏ²| ≥ δ), the analytic V̇ of Eq. (28) is ≤ −ρ of Eq. (30) with the
    /// ρ of [`OscillationSettings::rho`], whatever the sign of ẏ₀² − ẏ². A case where (29) holds for neither
    /// sign is outside the claim and discarded (counted; at most 10 %).
    #[test]
    fn eq29_30_vdot_below_minus_rho() {
        let s = OscillationSettings::default();
        let o = orbit();
        let (eps, delta) = (1e-6, 1e-3);
        let rho = s.rho(eps, delta);
        assert!(rho > 0.0, "ρ = {rho:e}");
        let mut tally = Tally::new("eq29_30_vdot_below_minus_rho");
        let mut least = f64::INFINITY;
        for _ in 0..256 {
            let (y, v, t) = tally.draw(&(-0.16..-0.04f64, -0.5..0.5f64, 0.0..0.525f64));
            let x = LateralState::new(y, v);
            let e = o.ydot0 * o.ydot0 - v * v;
            let Some(sign) = [1.0, -1.0]
                .into_iter()
                .find(|&sg| s.condition_29(x, &o, t, sg, eps, delta))
            else {
                tally.discard(if e.abs() < delta {
                    "|ẏ₀² − ẏ²| < δ"
                } else {
                    "(29) holds for neither sign"
                });
                continue;
            };
            let vd = s.v_dot(x, &o, t, sign);
            least = least.min(-vd / rho);
            assert!(
                vd <= -rho,
                "V̇ = {vd:e} should be ≤ −ρ = {:e} at (y, ẏ, t) = ({y}, {v}, {t})",
                -rho
            );
        }
        tally.note(format!("smallest −V̇/ρ = {least:.3e} (claim: ≥ 1)"));
        tally.finish();
    }

    /// The switching law gives V̇ ≤ 0 for every state and time (the sign of ẏ₀² − ẏ² included), with s taken
    /// at the λ the law produces (a fixed point over the two signs). A case with no fixed point (s changes sign
    /// between the two λ's: the state is within the jump band of the manifold) is discarded (counted; at most
    /// 10 %); [`switching_law_as_implemented_gives_nonpositive_vdot_off_the_jump_band`] covers every case.
    #[test]
    fn switching_law_gives_nonpositive_vdot() {
        let s = OscillationSettings::default();
        let o = orbit();
        let mut tally = Tally::new("switching_law_gives_nonpositive_vdot");
        let mut largest = f64::NEG_INFINITY;
        for _ in 0..256 {
            let (y, v, t) = tally.draw(&(-0.2..0.0f64, -0.6..0.6f64, 0.0..0.525f64));
            let x = LateralState::new(y, v);
            let e = o.ydot0 * o.ydot0 - v * v;
            let cs = (s.omega * t + s.phase).cos();
            let fixed: Vec<f64> = [1.0, -1.0]
                .into_iter()
                .filter(|&sg| {
                    let sv = manifold_s(x, &o, s.command(sg, t).lambda);
                    OscillationSettings::switch_sign(sv, e, cs, sg) == sg
                })
                .collect();
            if fixed.is_empty() {
                tally.discard("no fixed point of the switching law");
                continue;
            }
            for sign in fixed {
                let vd = s.v_dot(x, &o, t, sign);
                largest = largest.max(vd);
                assert!(
                    vd <= 0.0,
                    "V̇ = {vd:e} > 0 at (y, ẏ, t, σ) = ({y}, {v}, {t}, {sign})"
                );
            }
        }
        tally.note(format!("largest V̇ = {largest:e} m⁴/s (claim: ≤ 0)"));
        tally.finish();
    }

    /// The switching law as Algorithm 1 applies it: σ from s at the λ applied over the last tick (drawn with
    /// either previous sign, at t − dt), then V̇ of Eq. (28) at the new λ. No case is discarded. V̇ ≤ 0 unless
    /// the state is inside the jump band: s at the new λ has the other sign than s at the old one, which needs
    /// |s| ≤ |ẏ² − ẏ₀²| · |1/λ_new − 1/λ_old| (Eq. 18: s moves by that when λ jumps at fixed state); that
    /// band is one tick's λ-move wide, and there V = s²/2 is bounded by half its square.
    #[test]
    fn switching_law_as_implemented_gives_nonpositive_vdot_off_the_jump_band() {
        let s = OscillationSettings::default();
        let o = orbit();
        let dt = LateralSimSettings::default().dt;
        let mut tally =
            Tally::new("switching_law_as_implemented_gives_nonpositive_vdot_off_the_jump_band");
        let (mut in_band, mut widest, mut largest_off) = (0, 0.0f64, f64::NEG_INFINITY);
        for _ in 0..512 {
            let (y, v, t, prev_neg) = tally.draw(&(
                -0.2..0.0f64,
                -0.6..0.6f64,
                dt..0.525f64,
                proptest::bool::ANY,
            ));
            let x = LateralState::new(y, v);
            let prev = if prev_neg { -1.0 } else { 1.0 };
            let l_old = s.command(prev, t - dt).lambda;
            let s_old = manifold_s(x, &o, l_old);
            let e = o.ydot0 * o.ydot0 - v * v;
            let cs = (s.omega * t + s.phase).cos();
            let sign = OscillationSettings::switch_sign(s_old, e, cs, prev);
            let l_new = s.command(sign, t).lambda;
            let s_new = manifold_s(x, &o, l_new);
            // The band a priori, from t and ẏ alone: |1/λ_new − 1/λ_old| ≤ the gap between the two signs' λ
            // at t plus one sign's change over dt.
            let band = e.abs() * lambda_move(&s, t, dt);
            let vd = s.v_dot(x, &o, t, sign);
            if s_new * s_old < 0.0 {
                in_band += 1;
                widest = widest.max(band);
                assert!(
                    s_new.abs() <= band * (1.0 + 1e-9),
                    "s changed sign outside the jump band: |s| = {:e} > {band:e} at (y, ẏ, t, σ_prev) = \
                     ({y}, {v}, {t}, {prev})",
                    s_new.abs()
                );
            } else {
                largest_off = largest_off.max(vd);
                assert!(
                    vd <= 0.0,
                    "V̇ = {vd:e} > 0 off the jump band at (y, ẏ, t, σ_prev) = ({y}, {v}, {t}, {prev})"
                );
            }
        }
        tally.note(format!(
            "{in_band} cases in the jump band (widest {widest:.3e} m²); largest V̇ off it {largest_off:e} m⁴/s (claim: ≤ 0)"
        ));
        tally.finish();
    }

    /// The largest change of 1/λ `[s²]` Algorithm 1 can make in one tick ending at `t`: the gap between the
    /// two signs' λ of Eq. (25) at t (a flip of σ) plus one sign's own change over dt (the sinusoid).
    fn lambda_move(set: &OscillationSettings, t: f64, dt: f64) -> f64 {
        let inv = |sg: f64, t: f64| 1.0 / set.command(sg, t).lambda;
        let gap = (inv(1.0, t) - inv(-1.0, t)).abs();
        let own = (inv(1.0, t) - inv(1.0, t - dt))
            .abs()
            .max((inv(-1.0, t) - inv(-1.0, t - dt)).abs());
        gap + own
    }

    /// One tick's a-priori move `[m²]` of the controller's s (Eq. 18) at tick time `t` and state `x`, with `h`
    /// the plant's substep: s(x, λ) moves by |ẏ² − ẏ₀²| |Δ(1/λ)| when λ changes at fixed state
    /// ([`lambda_move`]), plus the integrator's [`drift`] over the held tick.
    fn tick_move(
        set: &OscillationSettings,
        o: &NominalOrbit,
        x: LateralState,
        lambda: f64,
        t: f64,
        dt: f64,
        h: f64,
    ) -> f64 {
        let e2 = (x.ydot * x.ydot - o.ydot0 * o.ydot0).abs();
        e2 * lambda_move(set, t, dt) + drift(x, lambda, dt, h)
    }

    /// Bound on the change of s over one held tick from the plant's integrator: symplectic Euler with substep h
    /// conserves q² − ẏ²/λ − h q ẏ exactly (q = y − y_CoP) at constant λ, so s (Eq. 18) moves by h Δ(q ẏ), and
    /// d(q ẏ)/dt = ẏ² + λ q², which varies by ≤ 2√λ dt ≈ 0.7 % over a tick: 1.05 h dt (ẏ² + λ q²).
    fn drift(x: LateralState, lambda: f64, dt: f64, h: f64) -> f64 {
        1.05 * h * dt * (x.ydot * x.ydot + lambda * x.y_rel * x.y_rel)
    }

    /// Along the simulated trajectory of one step (Algorithm 1 with the crate's plant), with s the controller's
    /// own (at the λ applied over the last tick):
    /// - before s first reaches the manifold (changes sign), V = s²/2 never increases beyond the plant's drift
    ///   ([`drift`]) and, at a sign flip of σ caused by ẏ² crossing ẏ₀², the jump |ẏ² − ẏ₀²| · |Δ(1/λ)| (zero
    ///   in continuous time, where the flip happens exactly at ẏ² = ẏ₀²);
    /// - after it (the sliding regime, where σ chatters), |s| stays within twice the largest a-priori tick move
    ///   ([`tick_move`]) since the crossing: a crossing lands within one move of 0, the flip it causes adds at
    ///   most one more, and in between s moves toward 0;
    /// - V at the end of the step is not above V at the start (or, once reached, not above the band's V).
    ///
    /// "Start" is the first tick after the step's first command: at the stance switch the height restarts on
    /// the sinusoid, λ jumps and so does s (Eq. 18 depends on λ); that jump is not part of the continuous-time
    /// claim. No case is discarded: states on or near the manifold reach it at once and are held to the band.
    #[test]
    fn v_decreases_along_the_simulated_step() {
        let o = orbit();
        let set = OscillationSettings::default();
        let sim = LateralSimSettings {
            substeps: 50,
            ..Default::default()
        };
        let h = sim.dt / sim.substeps as f64;
        let mut tally = Tally::new("v_decreases_along_the_simulated_step");
        let (mut reached_runs, mut band_ticks) = (0, 0);
        let (mut worst_pre, mut worst_band, mut worst_end) = (0.0f64, 0.0f64, 0.0f64);
        for _ in 0..64 {
            let (dy, dv) = tally.draw(&(-0.02..0.02f64, -0.1..0.1f64));
            let mut c = OscillationController::new(set).expect("valid");
            let x0 = LateralState::new(o.y0_rel + dy, o.ydot0 + dv);
            let mut rec: Vec<Sample> = Vec::new();
            simulate(&mut c, &sim, x0, 1, &mut rec).expect("valid sim");
            // ẏ ≥ ẏ₀ − 0.1 > 0 at the start: the step ends only after ẏ has reversed, ≫ 10 ticks later.
            assert!(
                rec.len() > 10,
                "step of {} ticks from ({dy}, {dv})",
                rec.len()
            );
            let rec = &rec[1..];
            let sgn0 = rec[0].diag.s.signum();
            let mut reach: Option<usize> = None;
            let mut band: f64 = 0.0;
            for i in 2..rec.len() {
                let (before, cur, next) = (&rec[i - 2], &rec[i - 1], &rec[i]);
                if reach.is_none() && next.diag.s.signum() != sgn0 {
                    reach = Some(i);
                }
                if reach.is_some() {
                    band = band.max(
                        2.0 * tick_move(&set, &o, cur.state, cur.cmd.lambda, cur.t_step, sim.dt, h),
                    );
                    band_ticks += 1;
                    worst_band = worst_band.max(next.diag.s.abs() / band);
                    assert!(
                        next.diag.s.abs() <= band,
                        "sliding regime: |s| = {:e} left the band {band:e} at t = {} (from ({dy}, {dv}))",
                        next.diag.s.abs(),
                        next.t
                    );
                    continue;
                }
                let d = drift(cur.state, cur.cmd.lambda, sim.dt, h);
                let mut tol = cur.diag.s.abs() * d + 0.5 * d * d;
                if cur.diag.switch_sign != before.diag.switch_sign {
                    let e = (cur.state.ydot * cur.state.ydot - o.ydot0 * o.ydot0).abs();
                    let jump = e * (1.0 / cur.cmd.lambda - 1.0 / before.cmd.lambda).abs();
                    tol += 2.0 * cur.diag.s.abs() * jump + jump * jump;
                }
                worst_pre = worst_pre.max((next.diag.v - cur.diag.v) / tol);
                assert!(
                    next.diag.v <= cur.diag.v + tol,
                    "V rose from {:e} to {:e} at t = {} (tolerance {tol:e}, from ({dy}, {dv}))",
                    cur.diag.v,
                    next.diag.v,
                    next.t
                );
            }
            reached_runs += usize::from(reach.is_some());
            let (v_first, v_last) = (rec[0].diag.v, rec[rec.len() - 1].diag.v);
            // The drift of s over the step is h Δ(q ẏ), |q ẏ| ≤ 0.12 · 0.3 here: ≤ h · 0.1 m² (as before).
            let allowed = (v_first + rec[0].diag.s.abs() * h * 0.1).max(0.5 * band * band);
            worst_end = worst_end.max(v_last / allowed);
            assert!(
                v_last <= allowed,
                "V(end) = {v_last:e} above V(start) = {v_first:e} and the band's V (allowed {allowed:e}, from ({dy}, {dv}))"
            );
        }
        tally.note(format!(
            "{reached_runs} runs reached the manifold ({band_ticks} ticks checked in the band); largest rise / \
             tolerance before reaching {worst_pre:.3}, largest |s| / band after {worst_band:.3}, largest V(end) / \
             allowed {worst_end:.3} (claims: ≤ 1)"
        ));
        tally.finish();
    }
}
