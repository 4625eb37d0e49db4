//! Foot placement, Eq. 45: `ρ = ξ + λ ξ̇`, clamped to the reachable set `Ω`.
//!
//! In our implementation `ξ` is the horizontal CoM position and `λ = 1/ω`, `ω = √(g / (z_com − z_stance))` the
//! inverse time constant of the linear inverted pendulum on the stance point `p`: `ρ₀ = ξ + ξ̇/ω` is the
//! instantaneous capture point. It is predicted to the end of the step, `ξ_end = p + (ρ₀ − p) e^{ω t_rem}`,
//! and offset by the periodic-gait terms so that an undisturbed robot lands on the planned foothold:
//! `δ_x = ℓ / (e^{ωT} − 1)` behind along the heading (ℓ = step length) and `δ_y = 2d / (e^{ωT} + 1)` toward
//! the swing side (d = half step width). For a periodic LIPM gait with step time `T` those offsets are exact:
//! the foot lands ℓ ahead of and 2d beside the stance foot.
//!
//! `Ω`: `‖r_foot − r_torso‖ < l` with the foot on the ground (a disk of radius `√(l² − Δz²)` around the torso
//! origin), and no leg crossing: in the heading frame the swing foot stays at least `min_width` to the swing
//! side of the stance foot. When both cannot hold, no crossing wins (and both clamps are reported).

use nalgebra::{Vector2, Vector3};

/// A side of the robot.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Side {
    /// Left (+y in the heading frame).
    Left,
    /// Right (−y in the heading frame).
    Right,
}

impl Side {
    /// The other side.
    pub fn other(self) -> Side {
        match self {
            Side::Left => Side::Right,
            Side::Right => Side::Left,
        }
    }

    /// +1 for left, −1 for right.
    pub fn sign(self) -> f64 {
        match self {
            Side::Left => 1.0,
            Side::Right => -1.0,
        }
    }
}

/// Settings of the foot-placement rule.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FootPlacementSettings {
    /// Reach `l`: maximal distance torso origin – foot contact point [m]. Range (0, 5]; default 0.85
    /// (docs/robot.md).
    pub reach: f64,
    /// Minimal lateral distance of the swing foot to the swing side of the stance foot, heading frame [m].
    /// Range [0, 1]; default 0.08.
    pub min_width: f64,
    /// Gravity [m/s²]. Range (0, 100]; default 9.81.
    pub gravity: f64,
    /// Smallest pendulum height used for ω [m]. Range (0, 10]; default 0.3.
    pub min_height: f64,
}

impl Default for FootPlacementSettings {
    fn default() -> Self {
        Self {
            reach: 0.85,
            min_width: 0.08,
            gravity: 9.81,
            min_height: 0.3,
        }
    }
}

impl FootPlacementSettings {
    /// Checks the documented ranges.
    pub fn validate(&self) -> Result<(), String> {
        let in_range = |x: f64, lo: f64, hi: f64, open: bool| {
            x.is_finite() && x <= hi && if open { x > lo } else { x >= lo }
        };
        if !in_range(self.reach, 0.0, 5.0, true) {
            return Err(format!("reach {} outside (0, 5]", self.reach));
        }
        if !in_range(self.min_width, 0.0, 1.0, false) {
            return Err(format!("min_width {} outside [0, 1]", self.min_width));
        }
        if !in_range(self.gravity, 0.0, 100.0, true) {
            return Err(format!("gravity {} outside (0, 100]", self.gravity));
        }
        if !in_range(self.min_height, 0.0, 10.0, true) {
            return Err(format!("min_height {} outside (0, 10]", self.min_height));
        }
        Ok(())
    }
}

/// Inputs of one placement (world frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FootPlacementInput {
    /// Stance foot contact point `p` [m].
    pub p_stance: Vector3<f64>,
    /// CoM position [m].
    pub com: Vector3<f64>,
    /// CoM velocity [m/s].
    pub com_vel: Vector3<f64>,
    /// Torso origin `r_torso` [m].
    pub p_torso: Vector3<f64>,
    /// Heading (torso yaw) [rad].
    pub heading: f64,
    /// The swinging side.
    pub swing_side: Side,
    /// Time left in the step, `t_rem ≥ 0` [s].
    pub t_remaining: f64,
    /// Nominal step time `T` [s].
    pub step_time: f64,
    /// Planned step length ℓ along the heading (stance foot to next foot) [m].
    pub step_length: f64,
    /// Planned half step width `d` [m].
    pub half_width: f64,
    /// Height of the landing contact point (ground height + ankle height) [m].
    pub landing_z: f64,
}

/// Result of one placement.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FootPlacement {
    /// Target of the swing foot's contact point (world; z = `landing_z`) [m].
    pub target: Vector3<f64>,
    /// Instantaneous capture point `ρ₀ = ξ + ξ̇/ω` [m].
    pub capture_point: Vector2<f64>,
    /// Capture point predicted to the end of the step `ξ_end` [m].
    pub predicted: Vector2<f64>,
    /// `λ = 1/ω` [s].
    pub lambda: f64,
    /// The reach clamp acted.
    pub clamped_reach: bool,
    /// The no-crossing clamp acted.
    pub clamped_crossing: bool,
}

/// Eq. 45 with the capture-point interpretation and the clamps to `Ω` (see the module docs).
pub fn place_foot(s: &FootPlacementSettings, inp: &FootPlacementInput) -> FootPlacement {
    let h = (inp.com.z - inp.p_stance.z).max(s.min_height);
    let omega = (s.gravity / h).sqrt();
    let lambda = 1.0 / omega;
    let xi = inp.com.xy();
    let xi_dot = inp.com_vel.xy();
    let p = inp.p_stance.xy();
    let rho0 = xi + lambda * xi_dot;
    let t_rem = inp.t_remaining.clamp(0.0, 10.0);
    let predicted = p + (rho0 - p) * (omega * t_rem).exp();
    let e = (omega * inp.step_time.max(1e-3)).exp();
    let (c, sn) = (inp.heading.cos(), inp.heading.sin());
    let x_h = Vector2::new(c, sn);
    let y_h = Vector2::new(-sn, c);
    let side = inp.swing_side.sign();
    let dx = inp.step_length / (e - 1.0);
    let dy = 2.0 * inp.half_width / (e + 1.0);
    let mut target = predicted - x_h * dx + y_h * (side * dy);
    let (target_c, reach_c, cross_c) = clamp_to_omega(s, inp, target, x_h, y_h, side);
    target = target_c;
    FootPlacement {
        target: Vector3::new(target.x, target.y, inp.landing_z),
        capture_point: rho0,
        predicted,
        lambda,
        clamped_reach: reach_c,
        clamped_crossing: cross_c,
    }
}

fn clamp_to_omega(
    s: &FootPlacementSettings,
    inp: &FootPlacementInput,
    mut t: Vector2<f64>,
    x_h: Vector2<f64>,
    y_h: Vector2<f64>,
    side: f64,
) -> (Vector2<f64>, bool, bool) {
    let p = inp.p_stance.xy();
    let center = inp.p_torso.xy();
    let dz = inp.p_torso.z - inp.landing_z;
    // Strictly inside: shrink by 1 mm so that ‖r_foot − r_torso‖ < l holds after rounding.
    let radius = (s.reach * s.reach - dz * dz).max(0.0).sqrt() - 1e-3;
    let radius = radius.max(0.0);
    let mut reach_c = false;
    let mut cross_c = false;
    // 1. No crossing: lateral offset (heading frame) from the stance foot ≥ min_width toward the swing side.
    let lateral = side * (t - p).dot(&y_h);
    if lateral < s.min_width {
        t += y_h * (side * (s.min_width - lateral));
        cross_c = true;
    }
    // 2. Reach: project into the disk.
    let r = t - center;
    if r.norm() > radius {
        t = center
            + if r.norm() > 0.0 {
                r * (radius / r.norm())
            } else {
                r
            };
        reach_c = true;
        // 3. If the projection crossed the line, take the point of the line inside the disk nearest to t.
        let lateral = side * (t - p).dot(&y_h);
        if lateral < s.min_width - 1e-12 {
            cross_c = true;
            let base = p + y_h * (side * s.min_width); // a point on the line; direction x_h
            let b = (base - center).dot(&x_h);
            let cc = (base - center).norm_squared() - radius * radius;
            let disc = b * b - cc;
            let along = (t - base).dot(&x_h);
            if disc >= 0.0 {
                let (lo, hi) = (-b - disc.sqrt(), -b + disc.sqrt());
                t = base + x_h * along.clamp(lo, hi);
            } else {
                // The line misses the disk: no crossing wins, closest point of the line to the torso.
                t = base + x_h * (-b);
            }
        }
    }
    (t, reach_c, cross_c)
}
