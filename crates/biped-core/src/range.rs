//! The one shape of a settings error: a value outside its documented range.

use std::fmt;

/// A closed, open or half-open interval of valid values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    /// Lower bound.
    pub lo: f64,
    /// Upper bound.
    pub hi: f64,
    /// Whether `lo` itself is excluded.
    pub lo_open: bool,
    /// Whether `hi` itself is excluded.
    pub hi_open: bool,
}

impl Range {
    /// `[lo, hi]`.
    pub const fn closed(lo: f64, hi: f64) -> Self {
        Self {
            lo,
            hi,
            lo_open: false,
            hi_open: false,
        }
    }

    /// `(lo, hi]`.
    pub const fn open_closed(lo: f64, hi: f64) -> Self {
        Self {
            lo,
            hi,
            lo_open: true,
            hi_open: false,
        }
    }

    /// `[lo, hi)`.
    pub const fn closed_open(lo: f64, hi: f64) -> Self {
        Self {
            lo,
            hi,
            lo_open: false,
            hi_open: true,
        }
    }

    /// `(lo, hi)`.
    pub const fn open(lo: f64, hi: f64) -> Self {
        Self {
            lo,
            hi,
            lo_open: true,
            hi_open: true,
        }
    }

    /// Whether `value` is inside the interval (never NaN; ±∞ only where a closed infinite bound admits it,
    /// as in `(0, ∞]`).
    pub fn contains(&self, value: f64) -> bool {
        let above = if self.lo_open {
            value > self.lo
        } else {
            value >= self.lo
        };
        let below = if self.hi_open {
            value < self.hi
        } else {
            value <= self.hi
        };
        !value.is_nan() && above && below
    }

    /// `Ok` when `value` lies inside, otherwise the [`OutOfRange`] error naming the setting `name`.
    pub fn check(self, name: &'static str, value: f64) -> Result<(), OutOfRange> {
        if self.contains(value) {
            Ok(())
        } else {
            Err(OutOfRange {
                name,
                value,
                range: self,
            })
        }
    }
}

impl fmt::Display for Range {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let open = if self.lo_open { '(' } else { '[' };
        let close = if self.hi_open { ')' } else { ']' };
        write!(f, "{open}{}, {}{close}", self.lo, self.hi)
    }
}

/// A setting outside its documented range, or not finite: the one settings error of every level.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("setting `{name}` = {value} is outside {range}")]
pub struct OutOfRange {
    /// The field, as its settings struct names it.
    pub name: &'static str,
    /// Its value.
    pub value: f64,
    /// Where it must lie.
    pub range: Range,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bounds_are_open_or_closed_as_said_and_nan_is_never_inside() {
        assert!(Range::closed(0.0, 1.0).contains(0.0) && Range::closed(0.0, 1.0).contains(1.0));
        assert!(!Range::open_closed(0.0, 1.0).contains(0.0));
        assert!(!Range::closed_open(0.0, 1.0).contains(1.0));
        assert!(Range::open(0.0, 1.0).contains(0.5));
        assert!(!Range::closed(f64::NEG_INFINITY, f64::INFINITY).contains(f64::NAN));
        assert!(Range::open_closed(0.0, f64::INFINITY).contains(f64::INFINITY));
        assert!(!Range::closed_open(0.0, f64::INFINITY).contains(f64::INFINITY));
        assert!(!Range::closed(0.0, 1.0).contains(f64::INFINITY));
    }

    #[test]
    fn the_error_names_the_setting_its_value_and_range() {
        let e = Range::open_closed(0.0, 5.0)
            .check("max_swing_time", 7.5)
            .expect_err("7.5 is outside");
        assert_eq!(
            e.to_string(),
            "setting `max_swing_time` = 7.5 is outside (0, 5]"
        );
        assert_eq!(e.name, "max_swing_time");
    }
}
