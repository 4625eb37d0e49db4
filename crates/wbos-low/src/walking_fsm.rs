//! The walking state machine: phases change on contact events, not on a clock.
//!
//! `DoubleSupport → Swing(side)` after `double_support_time` (when walking is requested);
//! `Swing(side) → touchdown` when the swing foot's contact is made, the swing has lasted at least
//! `min_swing_time` and the foot is descending — or, as a safeguard, at `max_swing_time`. After touchdown the
//! robot goes to double support (if `double_support_time > 0`) or straight into the next swing of the other foot.

use crate::controller::Stance;
use crate::foot_placement::Side;

/// Settings of the state machine.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FsmSettings {
    /// Swing time before a contact may end the swing [s]. Range [0, max_swing_time); default 0.15.
    pub min_swing_time: f64,
    /// Swing time after which touchdown is forced [s]. Range (0, 5]; default 0.6.
    pub max_swing_time: f64,
    /// Double-support duration between steps [s]; 0 for none. Range [0, 5]; default 0.
    pub double_support_time: f64,
    /// The first foot to swing. Default left.
    pub first_swing: Side,
}

impl Default for FsmSettings {
    fn default() -> Self {
        Self {
            min_swing_time: 0.15,
            max_swing_time: 0.6,
            double_support_time: 0.0,
            first_swing: Side::Left,
        }
    }
}

impl FsmSettings {
    /// Checks the documented ranges.
    pub fn validate(&self) -> Result<(), String> {
        if !(self.max_swing_time.is_finite()
            && self.max_swing_time > 0.0
            && self.max_swing_time <= 5.0)
        {
            return Err(format!(
                "max_swing_time {} outside (0, 5]",
                self.max_swing_time
            ));
        }
        if !(self.min_swing_time >= 0.0 && self.min_swing_time < self.max_swing_time) {
            return Err(format!(
                "min_swing_time {} outside [0, max_swing_time)",
                self.min_swing_time
            ));
        }
        if !(self.double_support_time.is_finite()
            && (0.0..=5.0).contains(&self.double_support_time))
        {
            return Err(format!(
                "double_support_time {} outside [0, 5]",
                self.double_support_time
            ));
        }
        Ok(())
    }
}

/// Contact sensing of the feet.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct FootContacts {
    /// Left foot touches the ground.
    pub left: bool,
    /// Right foot touches the ground.
    pub right: bool,
}

impl FootContacts {
    /// Contact of one side.
    pub fn of(&self, side: Side) -> bool {
        match side {
            Side::Left => self.left,
            Side::Right => self.right,
        }
    }
}

/// A walking phase.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Phase {
    /// Both feet down since `since` [s].
    DoubleSupport {
        /// Entry time [s].
        since: f64,
    },
    /// One foot swinging since `since` [s]; the other is the stance foot.
    Swing {
        /// The swinging foot.
        side: Side,
        /// Lift-off time [s].
        since: f64,
    },
}

/// What happened at an update.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FsmEvent {
    /// Nothing changed.
    None,
    /// A swing started.
    LiftOff {
        /// The swinging foot.
        side: Side,
    },
    /// The swing foot touched down (contact event).
    Touchdown {
        /// The foot that landed.
        side: Side,
        /// Duration of the swing [s].
        swing_time: f64,
    },
    /// The swing reached `max_swing_time` without contact; touchdown was forced.
    SwingTimeout {
        /// The foot that was swinging.
        side: Side,
    },
}

/// The contact-event walking state machine.
#[derive(Debug, Clone)]
pub struct WalkingStateMachine {
    settings: FsmSettings,
    phase: Phase,
    next_swing: Side,
    walking: bool,
    steps: usize,
}

impl WalkingStateMachine {
    /// Starts in double support at time `t0` [s], not walking.
    pub fn new(settings: FsmSettings, t0: f64) -> Self {
        Self {
            settings,
            phase: Phase::DoubleSupport { since: t0 },
            next_swing: settings.first_swing,
            walking: false,
            steps: 0,
        }
    }

    /// Requests walking (true) or stopping at the next touchdown (false).
    pub fn set_walking(&mut self, walking: bool) {
        self.walking = walking;
    }

    /// The current phase.
    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// Number of completed steps.
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// The stance of the current phase.
    pub fn stance(&self) -> Stance {
        match self.phase {
            Phase::DoubleSupport { .. } => Stance::Double,
            Phase::Swing {
                side: Side::Left, ..
            } => Stance::Right,
            Phase::Swing {
                side: Side::Right, ..
            } => Stance::Left,
        }
    }

    /// Advances to time `t` [s] with the sensed contacts and whether the swing foot is descending
    /// (its vertical velocity < 0).
    pub fn update(&mut self, t: f64, contacts: FootContacts, swing_descending: bool) -> FsmEvent {
        match self.phase {
            Phase::DoubleSupport { since } => {
                if self.walking && t - since >= self.settings.double_support_time {
                    let side = self.next_swing;
                    self.phase = Phase::Swing { side, since: t };
                    FsmEvent::LiftOff { side }
                } else {
                    FsmEvent::None
                }
            }
            Phase::Swing { side, since } => {
                let elapsed = t - since;
                let landed = contacts.of(side)
                    && elapsed >= self.settings.min_swing_time
                    && swing_descending;
                let timeout = elapsed >= self.settings.max_swing_time;
                if !(landed || timeout) {
                    return FsmEvent::None;
                }
                self.steps += 1;
                self.next_swing = side.other();
                if self.walking && self.settings.double_support_time <= 0.0 {
                    self.phase = Phase::Swing {
                        side: side.other(),
                        since: t,
                    };
                } else {
                    self.phase = Phase::DoubleSupport { since: t };
                }
                if landed {
                    FsmEvent::Touchdown {
                        side,
                        swing_time: elapsed,
                    }
                } else {
                    FsmEvent::SwingTimeout { side }
                }
            }
        }
    }
}
