//! Walking and planning parameters, with units, ranges and `validate()`.

use serde::{Deserialize, Serialize};

pub use crate::error::SettingsError;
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
    /// MPC weight Q on the CoP error (Eq. 3) `[1/m²]`.
    pub mpc_q: f64,
    /// MPC weight R on the jerk (Eq. 3) `[s⁶/m²]`.
    pub mpc_r: f64,
}

impl Default for PlannerSettings {
    fn default() -> Self {
        Self {
            step_length: 0.2,
            step_width: 0.2,
            step_time: 0.35,
            com_height: 0.79,
            gravity: 9.81,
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

fn range(name: &'static str, value: f64, lo: f64, hi: f64) -> Result<(), SettingsError> {
    if value.is_finite() && value >= lo && value <= hi {
        Ok(())
    } else {
        Err(SettingsError::OutOfRange {
            name,
            value,
            lo,
            hi,
        })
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

    /// Checks every range and the relations between fields.
    ///
    /// # Errors
    /// [`SettingsError`] naming the first offending field.
    pub fn validate(&self) -> Result<(), SettingsError> {
        range("step_length", self.step_length, 0.02, 1.0)?;
        range("step_width", self.step_width, 0.05, 0.6)?;
        range("step_time", self.step_time, 0.1, 2.0)?;
        range("inflation_radius", self.inflation_radius, 0.0, 2.0)?;
        range("arc_length", self.arc_length, 0.05, 5.0)?;
        range("ramp_steps", self.ramp_steps as f64, 0.0, 20.0)?;
        range("initial_shift_time", self.initial_shift_time, 0.0, 5.0)?;
        range("final_hold", self.final_hold, 0.0, 10.0)?;
        range(
            "max_step_length",
            self.max_step_length,
            self.step_length,
            1.5,
        )?;
        range("min_step_width", self.min_step_width, 0.01, self.step_width)?;
        range("max_step_width", self.max_step_width, self.step_width, 1.0)?;
        range("turn_weight_midpoint", self.turn_weight_midpoint, 0.0, 1e6)?;
        range("turn_weight_step", self.turn_weight_step, 1e-6, 1e6)?;
        self.mpc().validate()?;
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
