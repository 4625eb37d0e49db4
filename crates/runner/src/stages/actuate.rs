//! Actuate: the torques that reach the plant. The controller's command goes through a pure delay of whole
//! control periods (latency), a first-order lag (the actuator's torque bandwidth) and the joints' torque
//! limits (the URDF's `effort`). The defaults (no latency, no lag) pass the command through unchanged; a tick
//! whose WBOS solve failed keeps the last good command.

use std::collections::VecDeque;

use biped_core::Range;
use biped_sim::{IndexMask, Plant};
use serde::{Deserialize, Serialize};

use crate::joint_values::JointValues;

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

/// The actuators of the actuated joints (as many as the plant has, up to
/// [`crate::joint_values::MAX_ACTUATED`]; every buffer is sized at construction).
#[derive(Debug, Clone)]
pub struct Actuator {
    /// The command of each tick, oldest first; the front reaches the lag after `latency` ticks.
    queue: VecDeque<JointValues>,
    /// The last good command of the controller.
    command: JointValues,
    /// The lag's output, limited: what the plant gets.
    tau: JointValues,
    /// Fraction of the gap to the delayed command closed per tick (1: no lag).
    alpha: f64,
    /// Torque limits `[N·m]` of the actuated joints, plant order.
    effort: JointValues,
}

impl Default for Actuator {
    /// Six joints (the paper's robot): no latency, no lag, no limits.
    fn default() -> Self {
        Self::new(
            &ActuationSettings::default(),
            1e-3,
            JointValues::filled(6, f64::INFINITY),
        )
    }
}

impl Actuator {
    /// Actuators with `settings` for a loop of control period `dt` `[s]`, and the torque limits `effort`
    /// `[N·m]` of the actuated joints in plant order (their number is the actuator's).
    pub fn new(settings: &ActuationSettings, dt: f64, effort: JointValues) -> Self {
        let latency = (settings.latency_s / dt).round() as usize;
        let alpha = if settings.bandwidth_hz.is_finite() {
            1.0 - (-2.0 * std::f64::consts::PI * settings.bandwidth_hz * dt).exp()
        } else {
            1.0
        };
        let zero = JointValues::filled(effort.len(), 0.0);
        Self {
            queue: std::iter::repeat_n(zero, latency).collect(),
            command: zero,
            tau: zero,
            alpha,
            effort,
        }
    }

    /// The torque limits of a plant's actuated joints, plant order; `None` when the plant has more than
    /// [`crate::joint_values::MAX_ACTUATED`] of them.
    pub fn efforts<P: Plant>(plant: &P) -> Option<JointValues> {
        let actuated = plant.joint_info().iter().filter(|j| j.actuated);
        let n = actuated.clone().count();
        if n > crate::joint_values::MAX_ACTUATED {
            return None;
        }
        let mut e = JointValues::filled(n, f64::INFINITY);
        for (slot, j) in e.as_mut_slice().iter_mut().zip(actuated) {
            *slot = j.effort;
        }
        Some(e)
    }

    /// Takes the controller's torques of this tick (actuated joints, plant order) `[N·m]`; `None` keeps the
    /// last good command (a tick whose WBOS solve failed). Advances the delay and the lag by one tick.
    pub fn command(&mut self, tau: Option<&[f64]>) {
        if let Some(tau) = tau {
            for (slot, t) in self.command.as_mut_slice().iter_mut().zip(tau) {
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
        for ((t, d), e) in self
            .tau
            .as_mut_slice()
            .iter_mut()
            .zip(delayed.iter())
            .zip(self.effort.iter())
        {
            let (d, e) = (*d, *e);
            let lagged = if self.alpha == 1.0 {
                d
            } else {
                *t + self.alpha * (d - *t)
            };
            *t = lagged.clamp(-e, e);
        }
    }

    /// The torques sent to the plant `[N·m]`, plant order.
    pub fn torques(&self) -> &JointValues {
        &self.tau
    }

    /// Sends the torques to the plant (held over its next step). Returns the joints the plant clamped.
    ///
    /// # Errors
    /// The plant's error (a fault, or a torque vector it rejects).
    pub fn apply<P: Plant>(&self, plant: &mut P) -> Result<IndexMask, P::Error> {
        plant.set_torques(self.tau.as_slice())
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
            let out = step_input(
                &mut Actuator::new(&s, DT, JointValues::filled(6, f64::INFINITY)),
                20,
            );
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
        let out = step_input(
            &mut Actuator::new(&s, DT, JointValues::filled(6, f64::INFINITY)),
            100,
        );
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
        let mut a = Actuator::new(
            &ActuationSettings::default(),
            DT,
            JointValues::filled(6, 50.0),
        );
        a.command(Some(&[80.0, -80.0, 10.0, 0.0, 50.0, -50.0]));
        assert_eq!(a.torques(), &[50.0, -50.0, 10.0, 0.0, 50.0, -50.0]);
    }

    /// Any number of joints: an eight-joint robot (the hip-yaw variant) has each joint clamped to its own
    /// limit, and its last two joints are not dropped.
    #[test]
    fn eight_joints_each_with_its_own_limit() {
        let limits = [10.0, 20.0, 30.0, 40.0, 50.0, 60.0, 70.0, 80.0];
        let effort = JointValues::from_slice(&limits).expect("fits");
        let mut a = Actuator::new(&ActuationSettings::default(), DT, effort);
        a.command(Some(&[100.0; 8]));
        assert_eq!(a.torques(), &limits);
        a.command(Some(&[
            -1.0, -2.0, -3.0, -4.0, -5.0, -6.0, -7.0, -8.0, 99.0,
        ]));
        assert_eq!(
            a.torques(),
            &[-1.0, -2.0, -3.0, -4.0, -5.0, -6.0, -7.0, -8.0]
        );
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
