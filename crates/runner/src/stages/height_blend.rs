//! Continuity of the commanded CoM height across stance switches.
//!
//! com-mid's controllers command the height above the *stance* CoP from a per-step state (Algorithm 1 restarts
//! its sinusoid, Algorithm 2 its integrator at z_n), so at a stance switch the world-frame target jumps: by the
//! height difference of the two feet's contact points (mm) and by the controller's own restart (up to 2A sin φ
//! for the oscillation, ≈ 3.3 cm with A = 2 cm). The WBOS would turn such a step into a spike of vertical force.
//!
//! The height stage starts a blend at every stance switch and wherever com-mid's command is not the one-tick
//! continuation of the last one (a sign flip of Algorithm 1, the band clamp zeroing ż).
//!
//! The blend adds to the new step's target a correction c(t) that starts at the jump and fades out:
//! c(0) = z_prev − z_new(0), ċ(0) = ż_prev − ż_new(0), c(τ) = ċ(τ) = 0, by the cubic Hermite basis
//! c(u) = c₀ (1 − 3u² + 2u³) + ċ₀ τ (u − 2u² + u³), u = t/τ ∈ [0, 1]. The commanded z and ż are then
//! continuous at the switch (z̈ is not: it jumps by c̈(0) = −6c₀/τ² − 4ċ₀/τ, bounded by the settings).

use wbos_low::ScalarTarget;

/// The correction of one stance switch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeightBlend {
    c0: f64,
    cd0: f64,
    t0: f64,
    tau: f64,
}

impl HeightBlend {
    /// A blend over `tau` `[s]` (> 0) starting at `t0` `[s]`, taking the target from `new` (the new step's first
    /// target) to the last commanded `prev`, world frame `[m, m/s, m/s²]`.
    pub fn new(prev: ScalarTarget, new: ScalarTarget, t0: f64, tau: f64) -> Self {
        Self {
            c0: prev.pos - new.pos,
            cd0: prev.vel - new.vel,
            t0,
            tau,
        }
    }

    /// No correction.
    pub fn none() -> Self {
        Self {
            c0: 0.0,
            cd0: 0.0,
            t0: 0.0,
            tau: 1.0,
        }
    }

    /// `target` plus the correction at `t` `[s]` (none before `t0` or after `t0 + tau`).
    pub fn apply(&self, target: ScalarTarget, t: f64) -> ScalarTarget {
        let u = (t - self.t0) / self.tau;
        if !(0.0..1.0).contains(&u) {
            return target;
        }
        let (u2, u3, tau) = (u * u, u * u * u, self.tau);
        let c = self.c0 * (1.0 - 3.0 * u2 + 2.0 * u3) + self.cd0 * tau * (u - 2.0 * u2 + u3);
        let cd = self.c0 * (-6.0 * u + 6.0 * u2) / tau + self.cd0 * (1.0 - 4.0 * u + 3.0 * u2);
        let cdd = self.c0 * (-6.0 + 12.0 * u) / (tau * tau) + self.cd0 * (-4.0 + 6.0 * u) / tau;
        ScalarTarget {
            pos: target.pos + c,
            vel: target.vel + cd,
            acc: target.acc + cdd,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const PREV: ScalarTarget = ScalarTarget {
        pos: 0.80,
        vel: -0.1,
        acc: 1.0,
    };
    const NEW: ScalarTarget = ScalarTarget {
        pos: 0.77,
        vel: 0.2,
        acc: -0.5,
    };

    /// At the switch the blended target has the previous z and ż; at τ it is the new target again, with a
    /// continuous z and ż there too.
    #[test]
    fn the_blend_starts_at_the_previous_target_and_ends_on_the_new_one() {
        let b = HeightBlend::new(PREV, NEW, 2.0, 0.2);
        let at0 = b.apply(NEW, 2.0);
        assert!((at0.pos - PREV.pos).abs() < 1e-15 && (at0.vel - PREV.vel).abs() < 1e-15);
        // Just before τ: the correction is O(ε²) in z and O(ε) in ż (Hermite end conditions c = ċ = 0).
        let eps = 1e-6;
        let end = b.apply(NEW, 2.2 - eps);
        assert!((end.pos - NEW.pos).abs() < 1e-9, "{end:?}");
        assert!((end.vel - NEW.vel).abs() < 1e-5, "{end:?}");
        assert_eq!(b.apply(NEW, 2.2), NEW);
        assert_eq!(b.apply(NEW, 1.9), NEW);
    }

    /// ċ and c̈ are the derivatives of c: central differences agree to O(h²).
    #[test]
    fn the_blend_derivatives_match_differences() {
        let b = HeightBlend::new(PREV, NEW, 0.0, 0.3);
        let zero = ScalarTarget::hold(0.0);
        let h = 1e-5;
        for i in 1..30 {
            let t = f64::from(i) * 0.01;
            let (m, c, p) = (b.apply(zero, t - h), b.apply(zero, t), b.apply(zero, t + h));
            let v = (p.pos - m.pos) / (2.0 * h);
            let a = (p.vel - m.vel) / (2.0 * h);
            // Truncation error h²/6 · c‴ with |c‴| ≤ 12|c₀|/τ³ + 6|ċ₀|/τ² ≈ 20: ≈ 3e-9; rounding 1e-16/h ≈ 1e-11.
            assert!((v - c.vel).abs() < 1e-7, "t {t}: ċ {} vs {v}", c.vel);
            assert!((a - c.acc).abs() < 1e-6, "t {t}: c̈ {} vs {a}", c.acc);
        }
    }
}
