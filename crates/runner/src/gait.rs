//! The stepping glue between the levels: walking phases driven by contact events, the swing-foot
//! trajectory, and the capture-point foot placement of Eq. (45) with the periodic-gait offsets of
//! DESIGN.md ("The closed loop, as we expect it to work").
//!
//! Frames: world x forward, y left, z up; the *heading frame* of a step is the world frame turned by the
//! step's heading about z. Points are those of the wbos-low tasks: the foot link origin on the ankle axis,
//! `ANKLE_HEIGHT` above the sole.

use nalgebra::{Vector2, Vector3};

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

/// Foot placement, Eq. (45) with the capture point predicted to the end of the step: ξ = c + ċ/ω,
/// ξ_end = p + (ξ − p) e^(ω t_rem); the landing point is ξ_end shifted by the periodic-gait offsets
/// δ_x = ℓ/(e^(ωT) − 1) backward and δ_y = 2d/(e^(ωT) + 1) toward the swing side (heading frame), then
/// clamped to the step limits relative to the stance foot and to the reach l from the torso.
///
/// `p_stance` and `p_torso` are world positions; `c`, `c_dot` the CoM's horizontal state; `heading` the step's
/// heading [rad]; `next_length` the planned length ℓ of the step after this one [m]. Returns the world
/// landing point (x, y).
#[allow(clippy::too_many_arguments)]
pub fn place_foot(
    g: &GaitSettings,
    swing: Foot,
    p_stance: &Vector2<f64>,
    p_torso: &Vector3<f64>,
    c: &Vector2<f64>,
    c_dot: &Vector2<f64>,
    t_rem: f64,
    heading: f64,
    next_length: f64,
) -> Vector2<f64> {
    let w = g.omega();
    let xi = c + c_dot / w;
    let xi_end = p_stance + (xi - p_stance) * (w * t_rem.max(0.0)).exp();
    let e = (w * g.step_time).exp();
    let (ch, sh) = (heading.cos(), heading.sin());
    let fwd = Vector2::new(ch, sh);
    let left = Vector2::new(-sh, ch);
    let target = xi_end - fwd * (next_length / (e - 1.0))
        + left * (swing.sign() * 2.0 * g.half_width / (e + 1.0));
    // Clamp in the heading frame relative to the stance foot.
    let rel = target - p_stance;
    let mut along = rel.dot(&fwd).clamp(-g.max_step, g.max_step);
    let across = (rel.dot(&left) * swing.sign()).clamp(g.min_width, g.max_width) * swing.sign();
    // Reach: ‖r_foot − r_torso‖ < l with the foot on the ground at the ankle height.
    let dz = p_torso.z - ANKLE_HEIGHT;
    let horiz_max = (g.reach * g.reach - dz * dz).max(0.0).sqrt();
    let mut p = p_stance + fwd * along + left * across;
    let torso_xy = Vector2::new(p_torso.x, p_torso.y);
    let from_torso = p - torso_xy;
    if from_torso.norm() > horiz_max {
        // Pull the point back toward the torso along the heading (keeps the lateral placement).
        let lat = (p - torso_xy).dot(&left);
        let max_along = (horiz_max * horiz_max - lat * lat).max(0.0).sqrt();
        let cur = (p - torso_xy).dot(&fwd);
        let new = cur.clamp(-max_along, max_along);
        along += new - cur;
        p = p_stance + fwd * along + left * across;
    }
    p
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

    /// On the periodic lateral LIPM orbit, placement returns the mirror foothold: the stance foot at +d, the
    /// CoM starting at the midline with ẏ₀ = ω d tanh(ωT/2) toward it (com-mid's periodic orbit); at the start
    /// of the step (t_rem = T) the rule must aim at −d. Tolerance: rounding of exp/tanh.
    #[test]
    fn periodic_orbit_lands_on_the_mirror_foothold() {
        let g = settings();
        let w = g.omega();
        let ydot0 = w * g.half_width * (0.5 * w * g.step_time).tanh();
        let p = place_foot(
            &g,
            Foot::Right,
            &Vector2::new(0.0, 0.1),
            &Vector3::new(0.0, 0.0, 0.76),
            &Vector2::new(0.0, 0.0),
            &Vector2::new(0.0, ydot0),
            g.step_time,
            0.0,
            0.0,
        );
        assert!(
            (p.y + 0.1).abs() < 1e-9 && p.x.abs() < 1e-12,
            "landing {p:?}, expected (0, -0.1)"
        );
    }

    /// Walking at ℓ per step on the periodic sagittal orbit: the capture point starts ℓ/(e^{ωT} − 1) ahead of
    /// the stance foot, so the rule lands exactly ℓ ahead.
    #[test]
    fn periodic_sagittal_orbit_lands_one_step_ahead() {
        let g = settings();
        let w = g.omega();
        let l = 0.1;
        let a = l / ((w * g.step_time).exp() - 1.0);
        // CoM at the stance foot with velocity w·a puts the capture point a ahead.
        let p = place_foot(
            &g,
            Foot::Left,
            &Vector2::new(0.0, -0.1),
            &Vector3::new(0.0, 0.0, 0.76),
            &Vector2::new(0.0, 0.0),
            &Vector2::new(w * a, 0.0),
            g.step_time,
            0.0,
            l,
        );
        let ydot = 0.0;
        let _ = ydot;
        assert!((p.x - l).abs() < 1e-9, "landing x {} expected {l}", p.x);
    }

    #[test]
    fn placement_never_crosses_the_legs_and_respects_reach() {
        let g = settings();
        // A CoM rushing toward the swing side would call for a crossing step: clamped to min_width.
        let p = place_foot(
            &g,
            Foot::Right,
            &Vector2::new(0.0, 0.1),
            &Vector3::new(0.0, 0.0, 0.76),
            &Vector2::new(0.0, 0.05),
            &Vector2::new(0.0, 1.0),
            0.3,
            0.0,
            0.0,
        );
        assert!(
            (0.1 - p.y - g.min_width).abs() < 1e-12,
            "lateral gap {} expected {}",
            0.1 - p.y,
            g.min_width
        );
        // A huge forward capture point is pulled back inside the reach.
        let torso = Vector3::new(0.0, 0.0, 0.76);
        let p = place_foot(
            &g,
            Foot::Right,
            &Vector2::new(0.0, 0.1),
            &torso,
            &Vector2::new(0.0, 0.0),
            &Vector2::new(3.0, 0.0),
            0.3,
            0.0,
            0.0,
        );
        let r =
            ((p.x - torso.x).powi(2) + (p.y - torso.y).powi(2) + (torso.z - ANKLE_HEIGHT).powi(2))
                .sqrt();
        assert!(r <= g.reach + 1e-9, "reach {r} > {}", g.reach);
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
