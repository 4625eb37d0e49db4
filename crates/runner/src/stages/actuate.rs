//! Actuate: the torques that reach the plant. The controller's command goes through a pure delay of whole
//! control periods (latency), a first-order lag (the actuator's torque bandwidth) and the joints' torque
//! limits (the URDF's `effort`). The defaults (no latency, no lag) pass the command through unchanged; a tick
//! whose WBOS solve failed keeps the last good command.

use std::collections::VecDeque;

use biped_core::Range;
use biped_sim::{IndexMask, Plant};
use serde::{Deserialize, Serialize};

/// The scenario table `[actuation]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ActuationSettings {
    /// Delay between the controller's command and the torque it asks for reaching the joints `[s]`, in
    /// [0, 0.1]; rounded to whole control periods. Default 0.
    pub latency_s: f64,
    /// Torque bandwidth of the actuators, the corner frequency of a first-order lag `[Hz]`, in (0, ∞]; ∞ (the
    /// default, `inf` in TOML) is no lag. The lag is discretised exactly for a command held over each period:
    /// `τ ← τ + (1 − e^{−2π f dt}) (τ_cmd − τ)`.
    pub bandwidth_hz: f64,
}

impl Default for ActuationSettings {
    fn default() -> Self {
        Self {
            latency_s: 0.0,
            bandwidth_hz: f64::INFINITY,
        }
    }
}

impl ActuationSettings {
    /// Checks the documented ranges.
    ///
    /// # Errors
    /// [`biped_core::OutOfRange`] naming the field.
    pub fn validate(&self) -> Result<(), biped_core::OutOfRange> {
        Range::closed(0.0, 0.1).check("latency_s", self.latency_s)?;
        Range::open_closed(0.0, f64::INFINITY).check("bandwidth_hz", self.bandwidth_hz)?;
        Ok(())
    }
}

/// The actuators of the actuated joints.
#[derive(Debug, Clone)]
pub struct Actuator {
    /// The command of each tick, oldest first; the front reaches the lag after `latency` ticks.
    queue: VecDeque<[f64; 6]>,
    /// The last good command of the controller.
    command: [f64; 6],
    /// The lag's output, limited: what the plant gets.
    tau: [f64; 6],
    /// Fraction of the gap to the delayed command closed per tick (1: no lag).
    alpha: f64,
    /// Torque limits `[N·m]` of the actuated joints, plant order.
    effort: [f64; 6],
}

impl Default for Actuator {
    /// No latency, no lag, no limits.
    fn default() -> Self {
        Self::new(&ActuationSettings::default(), 1e-3, [f64::INFINITY; 6])
    }
}

impl Actuator {
    /// Actuators with `settings` for a loop of control period `dt` `[s]`, and the torque limits `effort`
    /// `[N·m]` of the actuated joints in plant order.
    pub fn new(settings: &ActuationSettings, dt: f64, effort: [f64; 6]) -> Self {
        let latency = (settings.latency_s / dt).round() as usize;
        let alpha = if settings.bandwidth_hz.is_finite() {
            1.0 - (-2.0 * std::f64::consts::PI * settings.bandwidth_hz * dt).exp()
        } else {
            1.0
        };
        Self {
            queue: std::iter::repeat_n([0.0; 6], latency).collect(),
            command: [0.0; 6],
            tau: [0.0; 6],
            alpha,
            effort,
        }
    }

    /// The torque limits of a plant's actuated joints, plant order (∞ past the sixth).
    pub fn efforts<P: Plant>(plant: &P) -> [f64; 6] {
        let mut e = [f64::INFINITY; 6];
        for (slot, j) in e
            .iter_mut()
            .zip(plant.joint_info().iter().filter(|j| j.actuated))
        {
            *slot = j.effort;
        }
        e
    }

    /// Takes the controller's torques of this tick (actuated joints, plant order) `[N·m]`; `None` keeps the
    /// last good command (a tick whose WBOS solve failed). Advances the delay and the lag by one tick.
    pub fn command(&mut self, tau: Option<&[f64]>) {
        if let Some(tau) = tau {
            for (slot, t) in self.command.iter_mut().zip(tau) {
                *slot = *t;
            }
        }
        let delayed = if self.queue.is_empty() {
            self.command
        } else {
            // Allocation-free: the queue's length is fixed at the latency.
            self.queue.push_back(self.command);
            self.queue.pop_front().unwrap_or(self.command)
        };
        for ((t, d), e) in self.tau.iter_mut().zip(delayed).zip(self.effort) {
            let lagged = if self.alpha == 1.0 {
                d
            } else {
                *t + self.alpha * (d - *t)
            };
            *t = lagged.clamp(-e, e);
        }
    }

    /// The torques sent to the plant `[N·m]`.
    pub fn torques(&self) -> &[f64; 6] {
        &self.tau
    }

    /// Sends the torques to the plant (held over its next step). Returns the joints the plant clamped.
    ///
    /// # Errors
    /// The plant's error (a fault, or a torque vector it rejects).
    pub fn apply<P: Plant>(&self, plant: &mut P) -> Result<IndexMask, P::Error> {
        plant.set_torques(&self.tau)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DT: f64 = 1e-3;

    fn step_input(a: &mut Actuator, n: usize) -> Vec<f64> {
        (0..n)
            .map(|_| {
                a.command(Some(&[1.0; 6]));
                a.torques()[0]
            })
            .collect()
    }

    #[test]
    fn torques_pass_through_and_a_fault_keeps_the_last_good_command() {
        let mut a = Actuator::default();
        a.command(Some(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 99.0]));
        assert_eq!(
            a.torques(),
            &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0],
            "the passive joints' entry is dropped"
        );
        a.command(None);
        assert_eq!(a.torques(), &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
    }

    /// A latency of L seconds delays the command by exactly round(L/dt) ticks.
    #[test]
    fn latency_delays_by_whole_ticks() {
        for (latency, ticks) in [(0.0, 0), (0.001, 1), (0.0024, 2), (0.0026, 3), (0.01, 10)] {
            let s = ActuationSettings {
                latency_s: latency,
                ..ActuationSettings::default()
            };
            let out = step_input(&mut Actuator::new(&s, DT, [f64::INFINITY; 6]), 20);
            let first = out.iter().position(|&t| t == 1.0).expect("arrives");
            assert_eq!(first, ticks, "latency {latency} s: {out:?}");
            assert!(out[..ticks].iter().all(|&t| t == 0.0));
        }
    }

    /// The lag's step response is the sampled first-order response 1 − e^{−2π f k dt}, to rounding; after one
    /// time constant it has reached 1 − 1/e.
    #[test]
    fn bandwidth_is_a_first_order_lag() {
        // A time constant of exactly 10 ticks: 1/(2π f) = 0.01 s.
        let f = 1.0 / (2.0 * std::f64::consts::PI * 0.01);
        let s = ActuationSettings {
            bandwidth_hz: f,
            ..ActuationSettings::default()
        };
        let out = step_input(&mut Actuator::new(&s, DT, [f64::INFINITY; 6]), 100);
        for (k, y) in out.iter().enumerate() {
            let want = 1.0 - (-2.0 * std::f64::consts::PI * f * (k + 1) as f64 * DT).exp();
            assert!((y - want).abs() < 1e-12, "tick {k}: {y} vs {want}");
        }
        let one_tau = 1.0 - (-1.0f64).exp();
        assert!(
            (out[9] - one_tau).abs() < 1e-12,
            "{} after one time constant, expected {one_tau}",
            out[9]
        );
    }

    /// Torques are held inside the joints' limits, on both sides.
    #[test]
    fn limits_clamp_both_ways() {
        let mut a = Actuator::new(&ActuationSettings::default(), DT, [50.0; 6]);
        a.command(Some(&[80.0, -80.0, 10.0, 0.0, 50.0, -50.0]));
        assert_eq!(a.torques(), &[50.0, -50.0, 10.0, 0.0, 50.0, -50.0]);
    }

    #[test]
    fn settings_out_of_range_are_named() {
        let bad = ActuationSettings {
            latency_s: -0.001,
            ..ActuationSettings::default()
        };
        assert_eq!(bad.validate().expect_err("negative").name, "latency_s");
        let bad = ActuationSettings {
            bandwidth_hz: 0.0,
            ..ActuationSettings::default()
        };
        assert_eq!(bad.validate().expect_err("zero").name, "bandwidth_hz");
        assert!(ActuationSettings::default().validate().is_ok());
    }
}
