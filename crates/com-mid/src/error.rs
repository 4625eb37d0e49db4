//! Setup errors of the middle level: invalid settings or an invalid nominal orbit.

use biped_core::Range;

/// A settings struct or a nominal orbit that cannot be used. Each variant names the field and carries the number.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SettingsError {
    /// A value outside its documented range, or not finite.
    #[error(transparent)]
    OutOfRange(#[from] biped_core::OutOfRange),
    /// The oscillation would pull the foot off the ground: |A| ω² > g, Eq. (32).
    #[error("|A| omega^2 = {a_omega2} m/s^2 exceeds g = {g} m/s^2 (Eq. 32: unilateral contact)")]
    OscillationTooStrong {
        /// |A| ω² `[m/s²]`.
        a_omega2: f64,
        /// Gravity `[m/s²]`.
        g: f64,
    },
    /// Two settings structs that must agree (e.g. the two halves of the hybrid) do not.
    #[error("{name} differs between sub-controllers: {a} vs {b}")]
    Mismatch {
        /// Field name.
        name: &'static str,
        /// First value.
        a: f64,
        /// Second value.
        b: f64,
    },
}

/// `Ok` if `value` is finite, else [`SettingsError::NotFinite`].
pub(crate) fn finite(name: &'static str, value: f64) -> Result<f64, SettingsError> {
    Range::open(f64::NEG_INFINITY, f64::INFINITY).check(name, value)?;
    Ok(value)
}

pub(crate) fn positive(name: &'static str, value: f64) -> Result<f64, SettingsError> {
    Range::open(0.0, f64::INFINITY).check(name, value)?;
    Ok(value)
}

pub(crate) fn non_negative(name: &'static str, value: f64) -> Result<f64, SettingsError> {
    Range::closed_open(0.0, f64::INFINITY).check(name, value)?;
    Ok(value)
}

pub(crate) fn in_range(
    name: &'static str,
    value: f64,
    min: f64,
    max: f64,
) -> Result<f64, SettingsError> {
    Range::closed(min, max).check(name, value)?;
    Ok(value)
}
