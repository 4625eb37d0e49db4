//! The swing's phase clock of the step-timing lever ([`wbos_low::step_timing`]): the swing reference runs at a
//! rate that lands it at the adapted touchdown time, continuous when that time changes.

/// The swing's phase clock under step-timing adaptation: the phase `φ` of the swing reference (landing height
/// at `φ_land = 1 / swing_stretch`) advances at a rate chosen so that it reaches `φ_land` at the adapted
/// touchdown time; a new touchdown time changes the rate from the current phase on, never the phase itself
/// (the swing target stays continuous).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct SwingClock {
    /// Start of the step this clock belongs to `[s]`.
    pub t0: f64,
    /// The adapted touchdown time from lift-off `τ` `[s]`.
    pub duration: f64,
    /// Time in the step and phase at the last change of rate `[s]`, `[-]`.
    t_change: f64,
    phase_change: f64,
    /// Phase per second `[1/s]`.
    pub rate: f64,
}

impl SwingClock {
    pub fn new(t0: f64, duration: f64, stretch: f64) -> Self {
        Self {
            t0,
            duration,
            t_change: 0.0,
            phase_change: 0.0,
            rate: 1.0 / (duration * stretch).max(1e-6),
        }
    }

    pub fn phase(&self, t_in: f64) -> f64 {
        self.phase_change + (t_in - self.t_change) * self.rate
    }

    /// The touchdown moves to `duration` at time `t_in` in the step: the phase goes on from where it is and
    /// reaches `phase_land` at `duration` (unchanged once the foot is past its landing phase).
    pub fn retime(&mut self, t_in: f64, duration: f64, phase_land: f64) {
        if (duration - self.duration).abs() <= 1e-12 {
            return;
        }
        let now = self.phase(t_in);
        self.duration = duration;
        if now < phase_land {
            self.t_change = t_in;
            self.phase_change = now;
            self.rate = (phase_land - now) / (duration - t_in).max(1e-3);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use wbos_low::SwingSettings;

    const T: f64 = 0.33;

    /// Retiming the swing keeps its phase continuous and makes it reach the landing phase at the new touchdown
    /// time (1e-12: rounding); without a retime the phase at that time is short of it (the negative control).
    #[test]
    fn the_swing_clock_retimes_continuously_to_the_new_touchdown() {
        let stretch = SwingSettings::default().reference_duration(1.0);
        let land = 1.0 / stretch;
        let fixed = SwingClock::new(1.0, T, stretch);
        let mut c = fixed;
        assert!((c.phase(T) - land).abs() < 1e-12, "nominal: {}", c.phase(T));
        let before = c.phase(0.05);
        c.retime(0.05, 0.15, land);
        assert!((c.phase(0.05) - before).abs() < 1e-15, "continuous");
        assert!(
            (c.phase(0.15) - land).abs() < 1e-12,
            "{} vs {land}",
            c.phase(0.15)
        );
        assert!(fixed.phase(0.15) < land - 0.3, "{}", fixed.phase(0.15));
        assert_eq!(c.duration, 0.15);
    }
}
