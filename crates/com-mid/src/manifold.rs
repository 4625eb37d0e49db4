//! Manifolds and Lyapunov functions of Section 4.3: s (Eq. 18), ṡ (Eq. 20), V and V̇ (Eq. 21), σ (Eq. 33),
//! σ̇ (Eq. 34), V_σ and V̇_σ (Eq. 35), and the distance of a state from the nominal orbit.

use crate::orbit::{LateralState, NominalOrbit};

/// The manifold s(y, ẏ, λ) of Eq. (18) `[m²]`:
/// s = (y − y_CoP)² − ẏ²/λ − (y₀ − y_CoP)² + ẏ₀²/λ. Zero on the LIPM hyperbola at `lambda` through the
/// orbit's start point.
#[inline]
pub fn manifold_s(x: LateralState, orbit: &NominalOrbit, lambda: f64) -> f64 {
    x.y_rel * x.y_rel
        - orbit.y0_rel * orbit.y0_rel
        - (x.ydot * x.ydot - orbit.ydot0 * orbit.ydot0) / lambda
}

/// ṡ of Eq. (20) `[m²/s]`, ṡ = λ̇/λ² (ẏ² − ẏ₀²), valid along ÿ = λ (y − y_CoP).
#[inline]
pub fn manifold_s_dot(x: LateralState, orbit: &NominalOrbit, lambda: f64, lambda_dot: f64) -> f64 {
    lambda_dot / (lambda * lambda) * (x.ydot * x.ydot - orbit.ydot0 * orbit.ydot0)
}

/// V = s²/2 `[m⁴]`, Eq. (21).
#[inline]
pub fn lyapunov_v(s: f64) -> f64 {
    0.5 * s * s
}

/// V̇ = s ṡ `[m⁴/s]`, Eq. (21).
#[inline]
pub fn lyapunov_v_dot(s: f64, s_dot: f64) -> f64 {
    s * s_dot
}

/// σ = α₁ s² + α₂ (λ − λ_n)², Eq. (33). `alpha1` `[1/m⁴]`, `alpha2` `[s⁴]`, so σ is dimensionless.
#[inline]
pub fn manifold_sigma(s: f64, lambda: f64, lambda_n: f64, alpha1: f64, alpha2: f64) -> f64 {
    let dl = lambda - lambda_n;
    alpha1 * s * s + alpha2 * dl * dl
}

/// σ̇ = 2 α₁ s ṡ + 2 α₂ (λ − λ_n) λ̇, Eq. (34) `[1/s]`.
#[inline]
pub fn manifold_sigma_dot(
    s: f64,
    s_dot: f64,
    lambda: f64,
    lambda_n: f64,
    lambda_dot: f64,
    alpha1: f64,
    alpha2: f64,
) -> f64 {
    2.0 * alpha1 * s * s_dot + 2.0 * alpha2 * (lambda - lambda_n) * lambda_dot
}

/// V_σ = σ²/2, Eq. (35).
#[inline]
pub fn lyapunov_v_sigma(sigma: f64) -> f64 {
    0.5 * sigma * sigma
}

/// V̇_σ = σ σ̇, Eq. (35) `[1/s]`.
#[inline]
pub fn lyapunov_v_sigma_dot(sigma: f64, sigma_dot: f64) -> f64 {
    sigma * sigma_dot
}

/// Distance `[m]` of a state from the nominal orbit's hyperbola, in the phase plane scaled to metres,
/// (y − y_CoP, ẏ/√λ_n).
///
/// In that plane the orbit is the curve f = q² − w² − p² = 0 (p² the orbit's invariant (17)); the distance is
/// its first-order (Sampson) estimate |f| / |∇f| = |f| / (2 √(q² + w²)), exact to first order near the
/// curve and cheap enough to evaluate every tick; f equals s of Eq. (18) at λ = λ_n.
#[inline]
pub fn distance_to_nominal(x: LateralState, orbit: &NominalOrbit) -> f64 {
    let w2 = x.ydot * x.ydot / orbit.lambda_n;
    let f = manifold_s(x, orbit, orbit.lambda_n);
    let g = 2.0 * (x.y_rel * x.y_rel + w2).sqrt();
    if g > 1e-12 {
        f.abs() / g
    } else {
        f.abs().sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn orbit() -> NominalOrbit {
        NominalOrbit {
            y0_rel: -0.1,
            ydot0: 0.19,
            lambda_n: 9.81 / 0.79,
        }
    }

    #[test]
    fn eq18_s_is_zero_at_the_orbit_start_and_on_its_mirror() {
        let o = orbit();
        for lambda in [5.0, o.lambda_n, 20.0] {
            let s0 = manifold_s(LateralState::new(o.y0_rel, o.ydot0), &o, lambda);
            let s1 = manifold_s(LateralState::new(o.y0_rel, -o.ydot0), &o, lambda);
            assert!(
                s0.abs() < 1e-15 && s1.abs() < 1e-15,
                "s = {s0}, {s1} at λ = {lambda}, expected 0"
            );
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]

        /// Eq. (20) against a finite difference of Eq. (18) along ÿ = λ y with λ(t) = λ₀ + λ̇ t.
        /// Route 1: ṡ from (20). Route 2: (s(t+h) − s(t−h))/2h with the state moved by its exact derivatives
        /// to second order. Tolerance: O(h²) with h = 1e-6 s on values of order 1e-2.
        #[test]
        fn eq20_s_dot_matches_finite_difference_of_eq18(y in -0.2..0.2f64, v in -0.6..0.6f64,
                                                          l0 in 6.0..20.0f64, ld in -30.0..30.0f64) {
            let o = orbit();
            let h = 1e-6;
            let moved = |dt: f64| {
                let l = l0 + ld * dt;
                let yddot = l0 * y;
                let x = LateralState::new(y + v * dt + 0.5 * yddot * dt * dt, v + yddot * dt);
                manifold_s(x, &o, l)
            };
            let fd = (moved(h) - moved(-h)) / (2.0 * h);
            let an = manifold_s_dot(LateralState::new(y, v), &o, l0, ld);
            prop_assert!((fd - an).abs() < 1e-6, "finite difference {fd}, Eq. (20) {an}");
        }

        /// Eq. (34) against a finite difference of Eq. (33) with s and λ moving linearly.
        #[test]
        fn eq34_sigma_dot_matches_finite_difference_of_eq33(s in -0.01..0.01f64, sd in -0.1..0.1f64,
                                                              l in 6.0..20.0f64, ld in -30.0..30.0f64) {
            let (a1, a2, ln) = (1e4, 0.1, 12.4);
            let h = 1e-6;
            let f = |dt: f64| manifold_sigma(s + sd * dt, l + ld * dt, ln, a1, a2);
            let fd = (f(h) - f(-h)) / (2.0 * h);
            let an = manifold_sigma_dot(s, sd, l, ln, ld, a1, a2);
            prop_assert!((fd - an).abs() < 1e-5 * (1.0 + an.abs()), "finite difference {fd}, Eq. (34) {an}");
        }

        /// The Sampson distance is the true Euclidean distance to first order: check against a brute-force
        /// search over the hyperbola branch for states within 5 mm of it (the tube radius). The neglected
        /// second-order term is ≈ off/(2 ρ_c) relative, ρ_c ≥ p ≈ 0.08 m the radius of curvature: ≤ 3 %; we
        /// allow 5 %.
        #[test]
        fn distance_matches_brute_force_near_the_orbit(u in -1.0..1.0f64, off in -0.005..0.005f64) {
            let o = orbit();
            let p = o.invariant().sqrt();
            let w = o.lambda_n.sqrt();
            // A point on the left branch, q = −p cosh u, ω-scaled velocity −p sinh u, pushed along the normal.
            let (q, r) = (-p * u.cosh(), -p * u.sinh());
            let n = (q * q + r * r).sqrt();
            let (qn, rn) = (q + off * q / n, r - off * r / n);
            let d = distance_to_nominal(LateralState::new(qn, rn * w), &o);
            let mut best = f64::INFINITY;
            for k in 0..=40000 {
                let uu = -3.0 + 6.0 * k as f64 / 40000.0;
                let (a, b) = (-p * uu.cosh() - qn, -p * uu.sinh() - rn);
                best = best.min((a * a + b * b).sqrt());
            }
            prop_assert!((d - best).abs() <= 0.05 * best + 1e-5, "Sampson {d}, brute force {best}");
        }
    }
}
