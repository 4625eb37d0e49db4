//! The oscillation's amplitude bounded by the load it leaves on the stance foot.
//!
//! Algorithm 1 commands z = z_n + σ A sin θ, θ = ω t + φ, restarted at every step, and flips σ with the sign
//! of Eq. (26)'s product, also mid-step. In the closed loop every restart and every flip is a jump of the
//! commanded height that the continuity blend ([`crate::stages::HeightBlend`], a cubic Hermite correction over
//! τ) absorbs, at the price of an acceleration |c̈(0)| = |6c₀/τ² + 4ċ₀/τ| for a jump (c₀, ċ₀). The stance foot
//! carries m (g + z̈): a command that accelerates the CoM downward at a sizeable fraction of g unloads the foot,
//! and the foot needs its load for the friction that holds the lateral dynamics. With the 2 cm band the blend
//! alone commanded ≈ 0.9 g downward at a restart, and the oscillation's closed-loop gait was not periodic
//! (docs/robustness.md: the amplitude sweep).
//!
//! The bound: per unit amplitude, over the nominal step θ ∈ [φ, φ + ωT],
//! - the sinusoid's own acceleration ω² |sin θ|,
//! - plus the worst blend of a restart with σ repeated (c₀ = sin θ₁ − sin θ₀, ċ₀ = ω (cos θ₁ − cos θ₀)), a
//!   restart with σ flipped (c₀ = sin θ₁ + sin θ₀, ċ₀ = ω (cos θ₁ + cos θ₀)) or a flip mid-step at θ
//!   (c₀ = 2 sin θ, ċ₀ = 2ω cos θ), θ₀ = φ, θ₁ = φ + ωT;
//!
//! their sum, times A, must not exceed (1 − f) g, f the least fraction of the static load the stance foot
//! keeps. It is an upper bound (the two peaks need not coincide), so the amplitude it gives is conservative.

use std::f64::consts::FRAC_PI_2;

/// Samples of θ over a step for the mid-step maxima (the endpoints are added).
const SAMPLES: usize = 256;

/// Upper bound of the downward acceleration `[m/s²]` per metre of amplitude that the oscillation law
/// (Eq. 23) and the continuity blend of duration `blend_time` `[s]` command over a step of `step_time` `[s]`,
/// for angular frequency `omega` `[rad/s]` and phase `phase` `[rad]` (see the module docs). Without a blend
/// (`blend_time` = 0) only the sinusoid counts.
pub fn downward_accel_per_amplitude(
    omega: f64,
    phase: f64,
    step_time: f64,
    blend_time: f64,
) -> f64 {
    let (t0, t1) = (phase, phase + omega * step_time);
    let thetas = (0..=SAMPLES).map(|i| t0 + (t1 - t0) * i as f64 / SAMPLES as f64);
    let peak_sin = thetas
        .clone()
        .map(|t| t.sin().abs())
        .chain(crosses_odd_half_pi(t0, t1).then_some(1.0))
        .fold(0.0, f64::max);
    if blend_time <= 0.0 {
        return omega * omega * peak_sin;
    }
    let blend = |c0: f64, cd0: f64| {
        6.0 * c0.abs() / (blend_time * blend_time) + 4.0 * cd0.abs() / blend_time
    };
    let (s0, c0) = t0.sin_cos();
    let (s1, c1) = t1.sin_cos();
    let restart = blend(s1 - s0, omega * (c1 - c0)).max(blend(s1 + s0, omega * (c1 + c0)));
    let mid_step = thetas
        .map(|t| blend(2.0 * t.sin(), 2.0 * omega * t.cos()))
        .fold(0.0, f64::max);
    omega * omega * peak_sin + restart.max(mid_step)
}

/// Whether an odd multiple of π/2 (where |sin θ| = 1) lies in [t0, t1].
fn crosses_odd_half_pi(t0: f64, t1: f64) -> bool {
    let k = ((t0 - FRAC_PI_2) / std::f64::consts::PI).ceil();
    FRAC_PI_2 + k * std::f64::consts::PI <= t1
}

/// The largest amplitude `[m]` whose commanded downward acceleration stays within (1 − `min_load`) `g`
/// ([`downward_accel_per_amplitude`]); `min_load` in [0, 1).
pub fn max_amplitude(
    omega: f64,
    phase: f64,
    step_time: f64,
    blend_time: f64,
    gravity: f64,
    min_load: f64,
) -> f64 {
    (1.0 - min_load) * gravity / downward_accel_per_amplitude(omega, phase, step_time, blend_time)
}

/// Lowers the `amplitude` of every oscillation table (a table with `amplitude`, `omega` and `phase` keys) in a
/// settings tree to [`max_amplitude`] for its own ω and φ.
pub fn cap_amplitude(
    v: &mut toml::Value,
    step_time: f64,
    blend_time: f64,
    gravity: f64,
    min_load: f64,
) {
    let toml::Value::Table(t) = v else {
        return;
    };
    let float = |k: &str| t.get(k).and_then(toml::Value::as_float);
    if let (Some(a), Some(omega), Some(phase)) =
        (float("amplitude"), float("omega"), float("phase"))
    {
        let cap = max_amplitude(omega, phase, step_time, blend_time, gravity, min_load);
        if cap.is_finite() && a > cap {
            t.insert("amplitude".into(), toml::Value::Float(cap));
        }
    }
    for (_, x) in t.iter_mut() {
        cap_amplitude(x, step_time, blend_time, gravity, min_load);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stages::HeightBlend;
    use com_mid::OscillationSettings;
    use wbos_low::ScalarTarget;

    const G: f64 = 9.81;
    const T: f64 = 0.33;
    const TAU: f64 = 0.15;

    /// The largest downward acceleration actually commanded at amplitude `a`, by a second route: the
    /// oscillation's own command (com-mid) at each tick of a step, and the blend (the runner's) of every
    /// jump a restart or a flip makes, evaluated at its start, each tick's sinusoid added.
    fn commanded_peak(a: f64) -> f64 {
        let s = OscillationSettings {
            amplitude: a,
            ..Default::default()
        };
        let ticks: Vec<f64> = (0..=330).map(|i| T * i as f64 / 330.0).collect();
        let target = |sign: f64, t: f64| {
            let c = s.command(sign, t);
            ScalarTarget {
                pos: c.z,
                vel: c.zdot,
                acc: c.zddot,
            }
        };
        let blend_acc = |prev: ScalarTarget, new: ScalarTarget| {
            HeightBlend::new(prev, new, 0.0, TAU).apply(new, 0.0).acc - new.acc
        };
        let mut peak: f64 = 0.0;
        for &t in &ticks {
            let own = target(1.0, t).acc.abs();
            peak = peak.max(own);
            // A flip mid-step at t, and a restart (σ kept or flipped) after a step that ended.
            let jumps = [
                blend_acc(target(1.0, t), target(-1.0, t)),
                blend_acc(target(1.0, T), target(1.0, 0.0)),
                blend_acc(target(1.0, T), target(-1.0, 0.0)),
            ];
            for j in jumps {
                peak = peak.max(own + j.abs());
            }
        }
        peak
    }

    #[test]
    fn the_capped_amplitude_commands_at_most_the_allowed_downward_acceleration() {
        let s = OscillationSettings::default();
        for min_load in [0.0, 0.25, 0.5, 0.75] {
            let a = max_amplitude(s.omega, s.phase, T, TAU, G, min_load);
            let peak = commanded_peak(a);
            // The bound adds two peaks that need not coincide: the commanded peak is at most the bound
            // (1e-9 for rounding) and, since the blend dominates and its worst case is sampled on the same
            // grid, within 10 % of it.
            let allowed = (1.0 - min_load) * G;
            assert!(peak <= allowed + 1e-9, "{min_load}: {peak} > {allowed}");
            assert!(peak >= 0.9 * allowed, "{min_load}: {peak} ≪ {allowed}");
        }
    }

    #[test]
    fn the_default_band_exceeds_half_the_load() {
        // Negative control: today's 2 cm amplitude (the band) commands more than g/2 downward, which is why
        // the cap acts.
        let peak = commanded_peak(0.02);
        assert!(peak > 0.5 * G, "peak {peak}");
    }

    #[test]
    fn cap_lowers_only_oscillation_tables_and_only_downward() {
        let mut v: toml::Value = toml::from_str(
            "[oscillation]\namplitude = 0.02\nomega = 5.5\nphase = 2.179\n\
             [hybrid.oscillation]\namplitude = 0.001\nomega = 5.5\nphase = 2.179\n\
             [constant]\nband = 0.02\n",
        )
        .expect("toml");
        cap_amplitude(&mut v, T, TAU, G, 0.5);
        let cap = max_amplitude(5.5, 2.179, T, TAU, G, 0.5);
        assert!(cap > 0.001 && cap < 0.02, "cap {cap}");
        assert_eq!(v["oscillation"]["amplitude"].as_float(), Some(cap));
        assert_eq!(
            v["hybrid"]["oscillation"]["amplitude"].as_float(),
            Some(0.001)
        );
        assert_eq!(v["constant"]["band"].as_float(), Some(0.02));
    }

    #[test]
    fn the_sinusoid_peak_counts_a_crest_inside_the_step() {
        // θ from 0 to 2 rad passes π/2: the peak is ω², not the endpoints' |sin|.
        let w: f64 = 6.0;
        let per_a = downward_accel_per_amplitude(w, 0.0, 2.0 / w, 0.0);
        assert!((per_a - w * w).abs() < 1e-12, "{per_a}");
    }
}
