//! Setup errors of the middle level: invalid settings or an invalid nominal orbit.

/// A settings struct or a nominal orbit that cannot be used. Each variant names the field and carries the number.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SettingsError {
    /// A field is NaN or infinite.
    #[error("{name} = {value} is not finite")]
    NotFinite {
        /// Field name.
        name: &'static str,
        /// Offending value.
        value: f64,
    },
    /// A field that must be strictly positive is not.
    #[error("{name} = {value} must be > 0")]
    NotPositive {
        /// Field name.
        name: &'static str,
        /// Offending value.
        value: f64,
    },
    /// A field that must be non-negative is negative.
    #[error("{name} = {value} must be >= 0")]
    Negative {
        /// Field name.
        name: &'static str,
        /// Offending value.
        value: f64,
    },
    /// A field is outside its documented range.
    #[error("{name} = {value} is outside [{min}, {max}]")]
    OutOfRange {
        /// Field name.
        name: &'static str,
        /// Offending value.
        value: f64,
        /// Lower bound of the range.
        min: f64,
        /// Upper bound of the range.
        max: f64,
    },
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
    if value.is_finite() {
        Ok(value)
    } else {
        Err(SettingsError::NotFinite { name, value })
    }
}

/// `Ok` if `value` is finite and > 0.
pub(crate) fn positive(name: &'static str, value: f64) -> Result<f64, SettingsError> {
    finite(name, value)?;
    if value > 0.0 {
        Ok(value)
    } else {
        Err(SettingsError::NotPositive { name, value })
    }
}

/// `Ok` if `value` is finite and >= 0.
pub(crate) fn non_negative(name: &'static str, value: f64) -> Result<f64, SettingsError> {
    finite(name, value)?;
    if value >= 0.0 {
        Ok(value)
    } else {
        Err(SettingsError::Negative { name, value })
    }
}

/// `Ok` if `value` is finite and in `[min, max]`.
pub(crate) fn in_range(
    name: &'static str,
    value: f64,
    min: f64,
    max: f64,
) -> Result<f64, SettingsError> {
    finite(name, value)?;
    if (min..=max).contains(&value) {
        Ok(value)
    } else {
        Err(SettingsError::OutOfRange {
            name,
            value,
            min,
            max,
        })
    }
}
