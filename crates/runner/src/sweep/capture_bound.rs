//! The point-foot capture bound of a push cell: the largest impulse one step could still catch.
//!
//! Linear inverted pendulum of height `z_n`, `ω = √(g / z_n)`, on the stance point `p`; mass `m`. An impulsive
//! push `J` (direction `u`) at time `t_p` in the swing, the CoM at rest over the stance point (the orbit's few
//! cm/s are neglected), makes `x(0) = p`, `ẋ(0) = (J/m) u`. Then `x(t) = p + u (J/(mω)) sinh ωt`,
//! `ẋ(t) = u (J/m) cosh ωt`, and the instantaneous capture point `ξ = x + ẋ/ω` lies
//!
//! `‖ξ(t) − x(t)‖ = ‖ẋ(t)‖/ω = (J/(mω)) cosh ωt`
//!
//! from the CoM. The robot is caught in one step if, at the touchdown, `ξ` is inside the reachable placement
//! region: a disk of radius `l_h = √(l² − h²)` about the hip line under the torso (the placement's reach `l`,
//! Eq. 45, at the torso origin's height `h` above the ground), which moves with the CoM. The earliest touchdown
//! is `Δt = max(t_min − t_p, 0)` after the push, `t_min` = the gait's `min_swing_fraction · T` (the state machine
//! takes no earlier contact). Hence
//!
//! `J_bound = m ω l_h / cosh(ω Δt)`.
//!
//! It ignores the no-crossing rule (toward the stance side one step cannot reach `ξ` at all: the bound is an
//! upper limit, not a promise), the leg's swing speed and the height the CoM may change; it is the same with
//! and without the levers of the placement (it uses the state machine's limit, not the timing lever's).

use serde::{Deserialize, Serialize};

/// The parameters of the bound (a field of `push_sweep.json`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CaptureBound {
    /// Mass `m` `[kg]`.
    pub mass_kg: f64,
    /// `ω = √(g / z_n)` `[1/s]`.
    pub omega_per_s: f64,
    /// Horizontal reach `l_h = √(l² − h²)` `[m]`.
    pub reach_horizontal_m: f64,
    /// The earliest touchdown after lift-off `t_min` `[s]`.
    pub earliest_touchdown_s: f64,
}

impl CaptureBound {
    /// The bound for mass `mass_kg` `[kg]`, pendulum height `z_n` `[m]` (g = 9.81 m/s²), reach `l` `[m]` at the
    /// torso origin's height `h` `[m]`, and earliest touchdown `t_min` `[s]`. `None` unless every input is
    /// finite and positive and `h < l`.
    pub fn new(mass_kg: f64, z_n: f64, reach: f64, h: f64, t_min: f64) -> Option<Self> {
        let ok = |v: f64| v.is_finite() && v > 0.0;
        if !(ok(mass_kg) && ok(z_n) && ok(reach) && ok(h) && t_min.is_finite() && t_min >= 0.0)
            || h >= reach
        {
            return None;
        }
        Some(Self {
            mass_kg,
            omega_per_s: (biped_core::GRAVITY / z_n).sqrt(),
            reach_horizontal_m: (reach * reach - h * h).sqrt(),
            earliest_touchdown_s: t_min,
        })
    }

    /// `J_bound = m ω l_h / cosh(ω max(t_min − t_p, 0))` [N·s] for a push `t_push_in_swing` `[s]` after lift-off.
    pub fn impulse_ns(&self, t_push_in_swing: f64) -> f64 {
        let dt = (self.earliest_touchdown_s - t_push_in_swing).max(0.0);
        self.mass_kg * self.omega_per_s * self.reach_horizontal_m / (self.omega_per_s * dt).cosh()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The closed form against the pendulum integrated numerically (semi-implicit Euler, 1 µs): the push of
    /// `J_bound` puts the capture point exactly `l_h` from the CoM at `Δt`. Tolerance 1e-4 m: the integration
    /// error over 0.1 s at 1 µs steps.
    #[test]
    fn the_bound_puts_the_capture_point_at_the_reach_at_the_earliest_touchdown() {
        let b = CaptureBound::new(29.3, 0.78, 0.85, 0.7615, 0.132).expect("valid");
        let t_p = 0.03;
        let j = b.impulse_ns(t_p);
        let (w, dt) = (b.omega_per_s, b.earliest_touchdown_s - t_p);
        let (mut x, mut v) = (0.0, j / b.mass_kg);
        let h = 1e-6;
        for _ in 0..(dt / h).round() as usize {
            v += w * w * x * h;
            x += v * h;
        }
        let gap = v / w;
        assert!(
            (gap - b.reach_horizontal_m).abs() < 1e-4,
            "capture point {gap} m from the CoM, reach {} m",
            b.reach_horizontal_m
        );
    }

    /// After the earliest touchdown the bound is flat (Δt = 0: m ω l_h), before it it decreases toward lift-off;
    /// bad inputs give None.
    #[test]
    fn the_bound_is_flat_after_the_earliest_touchdown_and_rejects_bad_inputs() {
        let b = CaptureBound::new(29.3, 0.78, 0.85, 0.7615, 0.132).expect("valid");
        let flat = b.mass_kg * b.omega_per_s * b.reach_horizontal_m;
        assert_eq!(b.impulse_ns(0.2), flat);
        assert_eq!(b.impulse_ns(0.132), flat);
        assert!(b.impulse_ns(0.0) < b.impulse_ns(0.05) && b.impulse_ns(0.05) < flat);
        assert!(CaptureBound::new(29.3, 0.78, 0.7, 0.7615, 0.132).is_none());
        assert!(CaptureBound::new(f64::NAN, 0.78, 0.85, 0.7615, 0.132).is_none());
        assert!(CaptureBound::new(29.3, 0.78, 0.85, 0.7615, -1.0).is_none());
    }
}
