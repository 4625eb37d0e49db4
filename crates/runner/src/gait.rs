//! The stepping glue between the levels: the settings of the walking phases driven by contact events and
//! the swing-foot trajectory. Foot placement (Eq. 45, tracking the plan's footholds) is wbos-low's
//! [`wbos_low::place_foot_on_plan`].
//!
//! Frames: world x forward, y left, z up; the *heading frame* of a step is the world frame turned by the
//! step's heading about z. Points are those of the wbos-low tasks: the foot link origin on the ankle axis,
//! `ANKLE_HEIGHT` above the sole.

use nalgebra::Vector3;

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
    /// Reach limit l of Eq. (45): ‖r_foot − r_torso‖ < l [m].
    pub reach: f64,
    /// Smallest lateral distance between the feet at touchdown [m] (no leg crossing).
    pub min_width: f64,
    /// Largest lateral distance between the feet at touchdown [m].
    pub max_width: f64,
    /// Largest forward or backward step from the stance foot [m].
    pub max_step: f64,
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

    /// Duration [s] to give [`swing_reference`] so that, on flat ground, the descending foot reaches the
    /// ground at the nominal step time T: the reference aims `touchdown_depth` below the ground at its own
    /// end, so it crosses the ground at the phase φ_c < 1 where h sin(πφ) = depth·φ (bisection), and the
    /// reference is stretched to T / φ_c ("landing on time", DESIGN.md).
    pub fn reference_duration(&self) -> f64 {
        let f = |phi: f64| {
            self.swing_height * (std::f64::consts::PI * phi).sin() - self.touchdown_depth * phi
        };
        if self.touchdown_depth <= 0.0 {
            return self.step_time;
        }
        let (mut lo, mut hi) = (0.5, 1.0);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if f(mid) > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        self.step_time / (0.5 * (lo + hi))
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

/// Desired position, velocity and acceleration of the swing foot, world frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SwingTarget {
    /// Position [m].
    pub pos: Vector3<f64>,
    /// Velocity [m/s].
    pub vel: Vector3<f64>,
    /// Acceleration [m/s²].
    pub acc: Vector3<f64>,
}

/// Minimum-jerk blend s(φ) = 10φ³ − 15φ⁴ + 6φ⁵ on [0, 1] and its first two derivatives in φ.
fn min_jerk(phi: f64) -> (f64, f64, f64) {
    if phi >= 1.0 {
        return (1.0, 0.0, 0.0);
    }
    let p = phi.max(0.0);
    let (p2, p3) = (p * p, p * p * p);
    (
        10.0 * p3 - 15.0 * p3 * p + 6.0 * p3 * p2,
        30.0 * p2 - 60.0 * p3 + 30.0 * p2 * p2,
        60.0 * p - 180.0 * p2 + 120.0 * p3,
    )
}

/// The swing-foot reference at `t` [s] into a swing of nominal duration `duration` [s] from `start` to the
/// ground point `land` (its z is the ground height there, [m]): horizontal minimum-jerk blend; height
/// z₀ + (z_end − z₀)φ + h sin(πφ) with z_end = land.z + ankle height − depth, so the foot meets the ground
/// shortly before φ = 1; past φ = 1 it keeps descending at the final vertical speed until contact.
pub fn swing_reference(
    g: &GaitSettings,
    start: &Vector3<f64>,
    land: &Vector3<f64>,
    t: f64,
    duration: f64,
) -> SwingTarget {
    let phi = t / duration;
    let (s, ds, dds) = min_jerk(phi);
    let (k1, k2) = (1.0 / duration, 1.0 / (duration * duration));
    let mut pos = start + (land - start) * s;
    let mut vel = (land - start) * (ds * k1);
    let mut acc = (land - start) * (dds * k2);
    let z0 = start.z;
    let z_end = land.z + ANKLE_HEIGHT - g.touchdown_depth;
    let h = g.swing_height;
    let pi = std::f64::consts::PI;
    if phi <= 1.0 {
        let p = phi.max(0.0);
        pos.z = z0 + (z_end - z0) * p + h * (pi * p).sin();
        vel.z = ((z_end - z0) + h * pi * (pi * p).cos()) * k1;
        acc.z = -h * pi * pi * (pi * p).sin() * k2;
    } else {
        let vz = ((z_end - z0) - h * pi) * k1;
        pos.z = z_end + vz * (t - duration);
        vel.z = vz;
        acc.z = 0.0;
    }
    SwingTarget { pos, vel, acc }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn settings() -> GaitSettings {
        GaitSettings {
            step_time: 0.33,
            half_width: 0.1,
            swing_height: 0.06,
            touchdown_depth: 0.03,
            com_height: 0.78,
            gravity: 9.81,
            reach: 0.85,
            min_width: 0.08,
            max_width: 0.45,
            max_step: 0.4,
            min_swing_fraction: 0.4,
            freeze_fraction: 0.85,
        }
    }

    /// Velocity and acceleration of the swing reference are the derivatives of its position (central
    /// differences, h = 1e-5 s; tolerance 1e-4 covers the O(h²) error of the differences).
    #[test]
    fn swing_reference_derivatives_match_finite_differences() {
        let g = settings();
        let (a, b) = (Vector3::new(0.0, -0.1, 0.01), Vector3::new(0.2, -0.12, 0.0));
        for &t in &[0.02, 0.1, 0.2, 0.3, 0.4] {
            let h = 1e-5;
            let (m, c, p) = (
                swing_reference(&g, &a, &b, t - h, 0.33),
                swing_reference(&g, &a, &b, t, 0.33),
                swing_reference(&g, &a, &b, t + h, 0.33),
            );
            let v_fd = (p.pos - m.pos) / (2.0 * h);
            let a_fd = (p.vel - m.vel) / (2.0 * h);
            assert!(
                (v_fd - c.vel).norm() < 1e-4,
                "t={t}: v {:?} vs fd {:?}",
                c.vel,
                v_fd
            );
            assert!(
                (a_fd - c.acc).norm() < 1e-3,
                "t={t}: a {:?} vs fd {:?}",
                c.acc,
                a_fd
            );
        }
        // The stretched reference reaches the ground (ankle height) at T exactly (bisection to 1e-15).
        let tr = g.reference_duration();
        let at_t = swing_reference(
            &g,
            &Vector3::new(0.0, 0.0, ANKLE_HEIGHT),
            &Vector3::zeros(),
            g.step_time,
            tr,
        );
        assert!(
            tr > g.step_time && (at_t.pos.z - ANKLE_HEIGHT).abs() < 1e-9,
            "z(T) = {} with duration {tr}",
            at_t.pos.z
        );
        let end = swing_reference(&g, &a, &b, 0.33, 0.33);
        assert!(
            (end.pos.z - (ANKLE_HEIGHT - g.touchdown_depth)).abs() < 1e-12,
            "ends below ground: {}",
            end.pos.z
        );
        assert!((end.pos.x - 0.2).abs() < 1e-12);
    }
}
