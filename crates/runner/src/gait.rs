//! The stepping glue between the levels: the settings of the walking phases driven by contact events.
//! Foot placement (Eq. 45, tracking the plan's footholds) is wbos-low's [`wbos_low::place_foot_on_plan`], the
//! swing reference wbos-low's [`wbos_low::swing_target`].
//!
//! Frames: world x forward, y left, z up; the *heading frame* of a step is the world frame turned by the
//! step's heading about z. Points are those of the wbos-low tasks: the foot link origin on the ankle axis,
//! `ANKLE_HEIGHT` above the sole.

/// Height of the ankle axis (the task and contact point) above the sole [m] (docs/robot.md).
pub const ANKLE_HEIGHT: f64 = 0.01;

/// Settings of the stepping glue.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GaitSettings {
    /// Nominal step time T [s].
    pub step_time: f64,
    /// Half the step width d [m].
    pub half_width: f64,
    /// Swing apex above the lift-off height [m].
    pub swing_height: f64,
    /// Depth below the ground the swing target ends at [m].
    pub touchdown_depth: f64,
    /// Nominal CoM height z_n [m] (sets ω = √(g/z_n)).
    pub com_height: f64,
    /// Gravity [m/s²].
    pub gravity: f64,
    /// Fraction of T before which a contact of the swing foot is not taken as touchdown (lift-off scuffs).
    pub min_swing_fraction: f64,
    /// Fraction of T after which the landing target is frozen.
    pub freeze_fraction: f64,
}

impl GaitSettings {
    /// ω = √(g / z_n) [1/s].
    pub fn omega(&self) -> f64 {
        (self.gravity / self.com_height).sqrt()
    }

    /// The swing reference's settings (wbos-low's [`wbos_low::swing_target`]).
    pub fn swing(&self) -> wbos_low::SwingSettings {
        wbos_low::SwingSettings {
            apex_height: self.swing_height,
            end_depth: self.touchdown_depth,
        }
    }
}

/// Which foot stands.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Foot {
    /// Left foot.
    Left,
    /// Right foot.
    Right,
}

impl Foot {
    /// The other foot.
    pub fn other(self) -> Self {
        match self {
            Self::Left => Self::Right,
            Self::Right => Self::Left,
        }
    }
    /// +1 left, −1 right.
    pub fn sign(self) -> f64 {
        match self {
            Self::Left => 1.0,
            Self::Right => -1.0,
        }
    }
    /// Index into per-foot arrays (left 0, right 1).
    pub fn index(self) -> usize {
        match self {
            Self::Left => 0,
            Self::Right => 1,
        }
    }
}
