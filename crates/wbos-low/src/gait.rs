//! The walking state machine: support phases that change on the plant's contact events and the standing
//! timer, never on the plan's clock (Sec. 5: the swing ends when its foot touches down).
//!
//! `Stand` (double support, the CoM shifts over the first stance foot) lasts `stand_time`; then step 0
//! starts in single support on `first_stance` at mid-stance (nominal duration `T/2`, step time offset
//! `T/2`, so that the height controller sees the second half of a nominal step). Step `k` on stance foot
//! `s` ends at the tick where the swing foot `s.other()` is in contact and the swing has lasted more than
//! `min_swing_fraction · duration` (contacts before that are lift-off scuffs); step `k + 1` then starts on
//! the foot that landed, with the nominal duration `T`. There is no double support between steps, and no
//! time-out: a swing foot that never lands keeps swinging (the loop's fall check ends such a run).
//!
//! The contact state is built from [`ContactEvents`] alone (touchdown / lift-off per foot, as the plant
//! reports them after each step), starting from the contacts the plant reports before its first step.

use biped_core::{ContactEvents, Range, Side, Support};

use crate::error::SettingsError;
use crate::step_timing::StepTimingSettings;

/// Settings of the walking state machine (the scenario table `[gait]`). The step time and the first stance
/// foot come from the plan ([`GaitStateMachine::new`]).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GaitSettings {
    /// Double support before the first step `[s]`, in [0, 10]. Default 0.5.
    pub stand_time: f64,
    /// Fraction of the step's nominal duration before which a contact of the swing foot is not taken as
    /// touchdown (lift-off scuffs), in [0, 1]. Default 0.4.
    pub min_swing_fraction: f64,
    /// Step-timing adaptation of the touchdown (the table `[gait.timing]`, [`crate::step_timing`]).
    pub timing: StepTimingSettings,
}

impl Default for GaitSettings {
    fn default() -> Self {
        Self {
            stand_time: 0.5,
            min_swing_fraction: 0.4,
            timing: StepTimingSettings::default(),
        }
    }
}

impl GaitSettings {
    /// Checks the documented ranges.
    ///
    /// # Errors
    /// [`SettingsError::OutOfRange`] naming the first field outside its range.
    pub fn validate(&self) -> Result<(), SettingsError> {
        Range::closed(0.0, 10.0).check("stand_time", self.stand_time)?;
        Range::closed(0.0, 1.0).check("min_swing_fraction", self.min_swing_fraction)?;
        self.timing.validate()?;
        Ok(())
    }
}

/// A walking phase.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GaitPhase {
    /// Double support until `until` `[s]`.
    Stand {
        /// End of the standing phase `[s]`.
        until: f64,
    },
    /// Single support on `stance`: step `k` of the plan being followed.
    Single {
        /// The stance foot.
        stance: Side,
        /// Start of the step (lift-off of the swing foot) `[s]`.
        t0: f64,
        /// Nominal duration of this step `[s]` (`T`, or `T/2` for the first step).
        duration: f64,
        /// Added to the time in the step for the height controller's step clock `[s]` (`T/2` for the first
        /// step, which starts at mid-stance; 0 otherwise).
        t_offset: f64,
        /// Index of the step in the plan being followed (stands on foothold `k`, lands on `k + 1`).
        k: usize,
    },
}

/// What an update did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GaitEvent {
    /// Nothing changed.
    None,
    /// The standing phase ended: step 0 started on `stance`.
    FirstStep {
        /// The stance foot of step 0.
        stance: Side,
    },
    /// The swing foot touched down: step `k` ended and step `k + 1` started on the foot that landed.
    Touchdown {
        /// The foot that landed (the new stance foot).
        side: Side,
        /// Index of the step that ended.
        k: usize,
        /// Start of the step that ended `[s]`.
        t_start: f64,
        /// Touchdown time `[s]`.
        t_end: f64,
    },
}

/// The contact-event walking state machine (one per robot; used by the closed loop).
#[derive(Debug, Clone)]
pub struct GaitStateMachine {
    settings: GaitSettings,
    step_time: f64,
    first_stance: Side,
    phase: GaitPhase,
    contact: [bool; 2],
}

impl GaitStateMachine {
    /// Starts standing until `settings.stand_time`, for steps of nominal duration `step_time` `T` `[s]` (in
    /// [0.05, 5]) whose first stands on `first_stance`, with the feet's contacts `contact` (per foot,
    /// [`Side::index`]) as the plant reports them before its first step.
    ///
    /// # Errors
    /// [`SettingsError::OutOfRange`] for settings or a step time outside their ranges.
    pub fn new(
        settings: GaitSettings,
        step_time: f64,
        first_stance: Side,
        contact: [bool; 2],
    ) -> Result<Self, SettingsError> {
        settings.validate()?;
        Range::closed(0.05, 5.0).check("step_time", step_time)?;
        Ok(Self {
            phase: GaitPhase::Stand {
                until: settings.stand_time,
            },
            settings,
            step_time,
            first_stance,
            contact,
        })
    }

    /// The settings.
    pub fn settings(&self) -> &GaitSettings {
        &self.settings
    }

    /// The current phase.
    pub fn phase(&self) -> GaitPhase {
        self.phase
    }

    /// The support of the current phase.
    pub fn support(&self) -> Support {
        match self.phase {
            GaitPhase::Stand { .. } => Support::Double,
            GaitPhase::Single { stance, .. } => Support::single(stance),
        }
    }

    /// The contact state of the feet built from the events so far (per foot, [`Side::index`]).
    pub fn contact(&self) -> [bool; 2] {
        self.contact
    }

    /// Index of the current step in the plan being followed (0 while standing).
    pub fn step_index(&self) -> usize {
        match self.phase {
            GaitPhase::Stand { .. } => 0,
            GaitPhase::Single { k, .. } => k,
        }
    }

    /// Renumbers the current step as step `k` of a new plan (after a replan); the phase is unchanged.
    pub fn rebase_step_index(&mut self, k: usize) {
        if let GaitPhase::Single { k: current, .. } = &mut self.phase {
            *current = k;
        }
    }

    /// Applies the contact events of the last plant step, then advances the phase to time `t` `[s]`.
    pub fn update(&mut self, t: f64, events: &ContactEvents) -> GaitEvent {
        self.contact = events.apply(self.contact);
        match self.phase {
            GaitPhase::Stand { until } if t >= until => {
                let half = 0.5 * self.step_time;
                let stance = self.first_stance;
                self.phase = GaitPhase::Single {
                    stance,
                    t0: t,
                    duration: half,
                    t_offset: half,
                    k: 0,
                };
                GaitEvent::FirstStep { stance }
            }
            GaitPhase::Single {
                stance,
                t0,
                duration,
                k,
                ..
            } => {
                let swing = stance.other();
                if self.contact[swing.index()]
                    && t - t0 > self.settings.min_swing_fraction * duration
                {
                    self.phase = GaitPhase::Single {
                        stance: swing,
                        t0: t,
                        duration: self.step_time,
                        t_offset: 0.0,
                        k: k + 1,
                    };
                    GaitEvent::Touchdown {
                        side: swing,
                        k,
                        t_start: t0,
                        t_end: t,
                    }
                } else {
                    GaitEvent::None
                }
            }
            GaitPhase::Stand { .. } => GaitEvent::None,
        }
    }
}
