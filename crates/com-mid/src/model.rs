//! The point mass with variable height (Eq. 7–17): λ(z̈, z), the unilateral condition, the LIPM closed form.

/// λ(z̈, z) = (z̈ + g)/z `[1/s²]`, Eq. (13): the lateral dynamics is ÿ = λ (y − y_CoP).
///
/// `zddot` `[m/s²]`, `z` `[m]` (height of the CoM above the CoP), `g` `[m/s²]`.
#[inline]
pub fn lambda_of(zddot: f64, z: f64, g: f64) -> f64 {
    (zddot + g) / z
}

/// The unilateral condition (14): z̈ + g ≥ 0 (the ground can only push) and z > 0.
#[inline]
pub fn is_unilateral(zddot: f64, z: f64, g: f64) -> bool {
    zddot + g >= 0.0 && z > 0.0
}

/// The LIPM closed form at constant λ, Eq. (15) and (16): the state `(y(t) − y_CoP, ẏ(t))` reached from
/// `(y_rel0, ydot0)` after `t` `[s]`. `lambda` `[1/s²]` must be > 0.
#[inline]
pub fn lipm_closed_form(y_rel0: f64, ydot0: f64, lambda: f64, t: f64) -> (f64, f64) {
    let w = lambda.sqrt();
    let (sh, ch) = ((w * t).sinh(), (w * t).cosh());
    (y_rel0 * ch + ydot0 / w * sh, w * y_rel0 * sh + ydot0 * ch)
}

/// The LIPM invariant of Eq. (17), (y − y_CoP)² − ẏ²/λ `[m²]`: constant along any LIPM trajectory.
#[inline]
pub fn lipm_invariant(y_rel: f64, ydot: f64, lambda: f64) -> f64 {
    y_rel * y_rel - ydot * ydot / lambda
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn eq13_lambda_of_constant_height_is_g_over_z() {
        let l = lambda_of(0.0, 0.79, 9.81);
        assert!(
            (l - 9.81 / 0.79).abs() < 1e-15,
            "λ = {l}, expected g/z = {}",
            9.81 / 0.79
        );
        // z̈ = −g: free fall, no ground force, λ = 0.
        assert_eq!(lambda_of(-9.81, 0.79, 9.81), 0.0);
    }

    #[test]
    fn eq14_unilateral_condition() {
        assert!(
            is_unilateral(-9.81, 0.79, 9.81),
            "z̈ = −g is the boundary, allowed"
        );
        assert!(
            !is_unilateral(-9.82, 0.79, 9.81),
            "z̈ < −g needs a pulling ground"
        );
        assert!(!is_unilateral(0.0, 0.0, 9.81), "z = 0 is excluded");
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]

        /// Eq. (15)–(16) against their own ODE: the closed form satisfies ÿ = λ y (checked by a central
        /// difference of ẏ; tolerance is the O(h²) truncation, h = 1e-5 s).
        #[test]
        fn eq15_16_closed_form_solves_the_lipm_ode(y0 in -0.2..0.2f64, v0 in -1.0..1.0f64,
                                                    lambda in 5.0..20.0f64, t in 0.0..0.5f64) {
            let h = 1e-5;
            let (y, _) = lipm_closed_form(y0, v0, lambda, t);
            let (_, vp) = lipm_closed_form(y0, v0, lambda, t + h);
            let (_, vm) = lipm_closed_form(y0, v0, lambda, t - h);
            let yddot = (vp - vm) / (2.0 * h);
            prop_assert!((yddot - lambda * y).abs() < 1e-6, "ÿ = {yddot}, λ y = {}", lambda * y);
        }

        /// Eq. (17) along the closed form (15)–(16): the invariant keeps its initial value (rounding only).
        #[test]
        fn eq17_invariant_along_closed_form(y0 in -0.2..0.2f64, v0 in -1.0..1.0f64,
                                            lambda in 5.0..20.0f64, t in 0.0..0.5f64) {
            let (y, v) = lipm_closed_form(y0, v0, lambda, t);
            let i0 = lipm_invariant(y0, v0, lambda);
            let i1 = lipm_invariant(y, v, lambda);
            // cosh ≤ cosh(20^0.5·0.5) ≈ 4.7: the squares are ≤ ~1, so 1e-12 is many ulps of margin.
            prop_assert!((i1 - i0).abs() < 1e-12, "invariant {i1} vs initial {i0}");
        }
    }
}
