//! Walking and planning parameters, with units, ranges and `validate()`.

use biped_core::Range;
use serde::{Deserialize, Serialize};

use crate::error::SettingsError;
use crate::mpc::MpcSettings;

/// Parameters of the high-level planner. Every field has a unit and a range checked by [`Self::validate`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PlannerSettings {
    /// Nominal step length ℓ along the path (CoP to next CoP) `[m]`, in [0.02, 1].
    pub step_length: f64,
    /// Nominal step width W (lateral distance between consecutive CoPs) `[m]`, in [0.05, 0.6].
    pub step_width: f64,
    /// Duration of one step (single support) `[s]`, in [0.1, 2].
    pub step_time: f64,
    /// CoM height z_c of the LIPM `[m]`, in [0.05, 5].
    pub com_height: f64,
    /// Gravity `[m/s²]`, in [0.1, 100].
    pub gravity: f64,
    /// Inflation radius: the robot's footprint radius (hips ±0.1 m plus swing clearance) `[m]`, in [0, 2].
    /// Footholds keep this distance from obstacles; the path keeps `inflation_radius + step_width/2`.
    pub inflation_radius: f64,
    /// Whether unknown cells are obstacles.
    pub unknown_is_occupied: bool,
    /// Arc construction length L = |A_iB_i| = |B_iC_i| of Fig. 4b `[m]`, in [0.05, 5].
    pub arc_length: f64,
    /// Number of ramp steps at the start (from standstill) and at the end, in [0, 20]: the step length grows
    /// as ℓ·k/(ramp+1) (the reference run fell when started at full speed).
    pub ramp_steps: usize,
    /// Double support before the first swing from standstill (weight shift) `[s]`, in [0, 5].
    pub initial_shift_time: f64,
    /// Time after the last step for the CoM to settle between the feet `[s]`, in [0, 10].
    pub final_hold: f64,
    /// Largest forward step (Eq. 6 constraint) `[m]`, in [step_length, 1.5].
    pub max_step_length: f64,
    /// Smallest lateral distance between consecutive CoPs (Eq. 6 constraint; no leg crossing) `[m]`,
    /// in [0.01, step_width].
    pub min_step_width: f64,
    /// Largest lateral distance between consecutive CoPs (Eq. 6 constraint) `[m]`, in [step_width, 1].
    pub max_step_width: f64,
    /// Eq. 6 weight on the midpoints staying on the path (Eq. 5) `[1/m²]`, in [0, 1e6].
    pub turn_weight_midpoint: f64,
    /// Eq. 6 weight on each step matching the straight gait in the frame of the midpoint direction `[1/m²]`,
    /// in [1e-6, 1e6].
    pub turn_weight_step: f64,
    /// MPC sampling period T `[s]`, in [1e-4, 1]; the step time should be a multiple of it.
    pub mpc_period: f64,
    /// MPC horizon N `[samples]`, in [2, 2000].
    pub mpc_horizon: usize,
    /// MPC weight Q on the CoP error (Eq. 3) `[1/m²]`, in [1e-12, 1e12].
    pub mpc_q: f64,
    /// MPC weight R on the jerk (Eq. 3) `[s⁶/m²]`, in [1e-15, 1e12].
    pub mpc_r: f64,
}

impl Default for PlannerSettings {
    fn default() -> Self {
        Self {
            step_length: 0.2,
            step_width: 0.2,
            step_time: 0.35,
            com_height: 0.79,
            gravity: biped_core::GRAVITY,
            inflation_radius: 0.3,
            unknown_is_occupied: true,
            arc_length: 0.6,
            ramp_steps: 3,
            initial_shift_time: 0.7,
            final_hold: 1.5,
            max_step_length: 0.35,
            min_step_width: 0.1,
            max_step_width: 0.35,
            turn_weight_midpoint: 1.0,
            turn_weight_step: 1.0,
            mpc_period: 0.025,
            mpc_horizon: 64,
            mpc_q: 1.0,
            mpc_r: 1e-6,
        }
    }
}

impl PlannerSettings {
    /// The MPC settings these parameters imply.
    pub fn mpc(&self) -> MpcSettings {
        MpcSettings {
            period: self.mpc_period,
            horizon: self.mpc_horizon,
            q: self.mpc_q,
            r: self.mpc_r,
            com_height: self.com_height,
            gravity: self.gravity,
        }
    }

    /// Checks every range (each field's doc comment states it) and the relations between fields.
    ///
    /// # Errors
    /// [`SettingsError::OutOfRange`] naming the first offending field (in declaration order), or
    /// [`SettingsError::Inconsistent`] if the step time is not a multiple of the MPC period.
    pub fn validate(&self) -> Result<(), SettingsError> {
        Range::closed(0.02, 1.0).check("step_length", self.step_length)?;
        Range::closed(0.05, 0.6).check("step_width", self.step_width)?;
        Range::closed(0.1, 2.0).check("step_time", self.step_time)?;
        MpcSettings::COM_HEIGHT_RANGE.check("com_height", self.com_height)?;
        MpcSettings::GRAVITY_RANGE.check("gravity", self.gravity)?;
        Range::closed(0.0, 2.0).check("inflation_radius", self.inflation_radius)?;
        Range::closed(0.05, 5.0).check("arc_length", self.arc_length)?;
        Range::closed(0.0, 20.0).check("ramp_steps", self.ramp_steps as f64)?;
        Range::closed(0.0, 5.0).check("initial_shift_time", self.initial_shift_time)?;
        Range::closed(0.0, 10.0).check("final_hold", self.final_hold)?;
        Range::closed(self.step_length, 1.5).check("max_step_length", self.max_step_length)?;
        Range::closed(0.01, self.step_width).check("min_step_width", self.min_step_width)?;
        Range::closed(self.step_width, 1.0).check("max_step_width", self.max_step_width)?;
        Range::closed(0.0, 1e6).check("turn_weight_midpoint", self.turn_weight_midpoint)?;
        Range::closed(1e-6, 1e6).check("turn_weight_step", self.turn_weight_step)?;
        MpcSettings::PERIOD_RANGE.check("mpc_period", self.mpc_period)?;
        MpcSettings::HORIZON_RANGE.check("mpc_horizon", self.mpc_horizon as f64)?;
        MpcSettings::Q_RANGE.check("mpc_q", self.mpc_q)?;
        MpcSettings::R_RANGE.check("mpc_r", self.mpc_r)?;
        let ratio = self.step_time / self.mpc_period;
        if (ratio - ratio.round()).abs() > 1e-6 {
            return Err(SettingsError::Inconsistent {
                what: format!(
                    "step_time {} s is not a multiple of mpc_period {} s",
                    self.step_time, self.mpc_period
                ),
            });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use biped_core::OutOfRange;
    use serde::Serialize;
    use serde::de::DeserializeOwned;

    use super::*;

    /// A numeric field of a settings struct with the range its doc comment states (`in [lo, hi]`; a bound may
    /// name another field).
    #[derive(Debug)]
    struct Documented {
        field: String,
        integer: bool,
        lo: String,
        hi: String,
    }

    /// The documented range of every numeric field of `pub struct name` in the source `src`; panics if a
    /// numeric field documents none.
    fn documented_ranges(src: &str, name: &str) -> Vec<Documented> {
        let start = src
            .find(&format!("pub struct {name} {{"))
            .expect("struct in source");
        let mut doc = String::new();
        let mut out = Vec::new();
        for line in src[start..].lines().skip(1) {
            let line = line.trim();
            if line == "}" {
                break;
            }
            if let Some(d) = line.strip_prefix("///") {
                doc.push_str(d);
                doc.push(' ');
                continue;
            }
            let Some((field, ty)) = line
                .strip_prefix("pub ")
                .and_then(|l| l.trim_end_matches(',').split_once(": "))
            else {
                continue;
            };
            let integer = match ty {
                "f64" => false,
                "usize" => true,
                _ => {
                    doc.clear();
                    continue;
                }
            };
            let range = doc
                .split_once("in [")
                .and_then(|(_, r)| r.split_once(']'))
                .map(|(r, _)| r.to_string())
                .unwrap_or_else(|| panic!("{name}::{field} documents no range: {doc}"));
            let (lo, hi) = range.split_once(", ").expect("`lo, hi`");
            out.push(Documented {
                field: field.to_string(),
                integer,
                lo: lo.to_string(),
                hi: hi.to_string(),
            });
            doc.clear();
        }
        out
    }

    /// Every documented range is the one `validate` checks: both bounds accepted (no range error on that
    /// field; a relation to another field may still fail), values just outside rejected as
    /// [`SettingsError::OutOfRange`] naming the field (`prefix` + its name), the value and the closed range.
    fn check_documented_ranges<T: Serialize + DeserializeOwned>(
        src: &str,
        name: &str,
        prefix: &str,
        default: &T,
        validate: impl Fn(&T) -> Result<(), SettingsError>,
    ) {
        let base = serde_json::to_value(default).expect("serialisable");
        let ranges = documented_ranges(src, name);
        assert!(ranges.len() >= 6, "{name}: only {ranges:?}");
        for d in &ranges {
            let bound = |b: &str| {
                b.parse::<f64>().unwrap_or_else(|_| {
                    base[b]
                        .as_f64()
                        .unwrap_or_else(|| panic!("bound `{b}` of {}", d.field))
                })
            };
            let (lo, hi) = (bound(&d.lo), bound(&d.hi));
            let with = |v: f64| -> T {
                let mut j = base.clone();
                j[d.field.as_str()] = if d.integer {
                    serde_json::json!(v as u64)
                } else {
                    serde_json::json!(v)
                };
                serde_json::from_value(j).expect("deserialisable")
            };
            let full = format!("{prefix}{}", d.field);
            for v in [lo, hi] {
                if let Err(SettingsError::OutOfRange(e)) = validate(&with(v)) {
                    assert_ne!(e.name, full, "{name}: bound {v} of {full} rejected: {e}");
                }
            }
            let step = |b: f64| {
                if d.integer {
                    1.0
                } else {
                    1e-9 * b.abs().max(1.0)
                }
            };
            let mut outside = vec![hi + step(hi)];
            if !(d.integer && lo < 1.0) {
                outside.push(lo - step(lo));
            }
            for v in outside {
                match validate(&with(v)) {
                    Err(SettingsError::OutOfRange(OutOfRange {
                        name: n,
                        value,
                        range,
                    })) => {
                        assert_eq!(n, full, "{name}: {full} = {v}");
                        assert_eq!(value, v, "{full}");
                        assert_eq!(
                            range,
                            Range::closed(lo, hi),
                            "{full}: documented [{lo}, {hi}]"
                        );
                    }
                    other => panic!("{name}: {full} = {v} outside [{lo}, {hi}] gave {other:?}"),
                }
            }
        }
    }

    /// The doc comment of every numeric field of [`PlannerSettings`] states its range, and `validate` checks
    /// exactly that range under the field's own name.
    #[test]
    fn planner_settings_validate_the_documented_ranges() {
        PlannerSettings::default()
            .validate()
            .expect("defaults are valid");
        check_documented_ranges(
            include_str!("settings.rs"),
            "PlannerSettings",
            "",
            &PlannerSettings::default(),
            PlannerSettings::validate,
        );
    }

    /// The same for [`MpcSettings`] (its fields are reported as `mpc.<field>`).
    #[test]
    fn mpc_settings_validate_the_documented_ranges() {
        MpcSettings::default()
            .validate()
            .expect("defaults are valid");
        check_documented_ranges(
            include_str!("mpc.rs"),
            "MpcSettings",
            "mpc.",
            &MpcSettings::default(),
            MpcSettings::validate,
        );
    }

    /// The MPC settings a valid [`PlannerSettings`] implies are valid, and the defaults agree (gravity 9.81).
    #[test]
    fn planner_defaults_imply_the_mpc_defaults() {
        let s = PlannerSettings::default();
        assert_eq!(s.mpc(), MpcSettings::default());
        assert_eq!(s.gravity, 9.81);
        s.mpc().validate().expect("valid");
        let e = PlannerSettings {
            step_time: 0.36,
            ..s
        }
        .validate()
        .expect_err("0.36 s is not a multiple of 0.025 s");
        assert!(matches!(e, SettingsError::Inconsistent { .. }), "{e}");
        assert!(e.to_string().contains("0.36"), "{e}");
    }
}
