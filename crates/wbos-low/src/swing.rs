//! Swing-foot trajectory: horizontal path from lift-off to the (updated every tick) foot-placement target,
//! height by a sine aiming a few centimetres below the ground at the end of the swing, so that contact — not
//! the clock — ends the swing at about the nominal time ("landing on time").
//!
//! With phase `φ = t / T_ref`: horizontal minimum-jerk blend `s(φ) = 10φ³ − 15φ⁴ + 6φ⁵` (zero velocity and
//! acceleration at both ends) from the lift-off point to the target; vertical
//! `z(φ) = z₀ + (z_end − z₀) φ + h sin(πφ)` with `z_end = target.z − end_depth` (h = apex height). Past `φ = 1`
//! the foot keeps descending at the final vertical speed until contact ends the swing. To make the foot reach
//! the landing height at the nominal step time `T` on flat ground, give the reference the duration
//! [`SwingSettings::reference_duration`] `T / φ_c`, where `φ_c` solves `h sin(πφ) = end_depth · φ`.
//!
//! A swing that runs into an unknown obstacle's face switches to the step-over reference of
//! [`crate::step_over`] (settings [`SwingSettings::step_over`]; [`crate::swing_contact`] tells landings from
//! obstructions).

use biped_core::Range;
use nalgebra::Vector3;

use crate::error::SettingsError;
use crate::step_over::StepOverSettings;
use crate::tasks::PointTarget;

/// Settings of the swing trajectory (the scenario table `[swing]`).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SwingSettings {
    /// Apex height of the sine above the straight lift-off → landing line `[m]`. Range [0, 0.5]; default 0.06.
    pub apex_height: f64,
    /// Depth below the landing height aimed at when the phase reaches 1 `[m]`. Range [0, 0.2]; default 0.03.
    pub end_depth: f64,
    /// The step-over reflex after an obstruction of the swing (the table `[swing.step_over]`).
    pub step_over: StepOverSettings,
}

impl Default for SwingSettings {
    fn default() -> Self {
        Self {
            apex_height: 0.06,
            end_depth: 0.03,
            step_over: StepOverSettings::default(),
        }
    }
}

impl SwingSettings {
    /// Checks the documented ranges.
    ///
    /// # Errors
    /// [`SettingsError::OutOfRange`] naming the first field outside its range.
    pub fn validate(&self) -> Result<(), SettingsError> {
        Range::closed(0.0, 0.5).check("apex_height", self.apex_height)?;
        Range::closed(0.0, 0.2).check("end_depth", self.end_depth)?;
        self.step_over.validate()
    }

    /// Duration `[s]` to give [`swing_target`] so that, on flat ground (lift-off and landing at the same height),
    /// the descending foot reaches the landing height at `step_time` `[s]`: the reference crosses it at the phase
    /// `φ_c ∈ (½, 1)` where `h sin(πφ) = end_depth · φ` (bisection to machine precision), so the reference is
    /// stretched to `step_time / φ_c`. Without an end depth (or apex) it is `step_time`.
    pub fn reference_duration(&self, step_time: f64) -> f64 {
        if self.end_depth <= 0.0 || self.apex_height <= 0.0 {
            return step_time;
        }
        let f =
            |phi: f64| self.apex_height * (std::f64::consts::PI * phi).sin() - self.end_depth * phi;
        let (mut lo, mut hi) = (0.5, 1.0);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if f(mid) > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        step_time / (0.5 * (lo + hi))
    }
}

/// Minimum-jerk blend `s(φ) = 10φ³ − 15φ⁴ + 6φ⁵` on [0, 1] and its first two derivatives in φ (1, 0, 0 past 1).
pub(crate) fn min_jerk(phi: f64) -> (f64, f64, f64) {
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

/// Desired swing-foot point at time `t` `[s]` after lift-off, for a reference of duration `duration` `[s]` (see
/// [`SwingSettings::reference_duration`]), from `p_lift` to `target` (target z = landing height of the task
/// point) `[m]`; the module docs give the profile.
pub fn swing_target(
    s: &SwingSettings,
    p_lift: &Vector3<f64>,
    target: &Vector3<f64>,
    t: f64,
    duration: f64,
) -> PointTarget {
    let tt = duration.max(1e-3);
    let phi = t / tt;
    let (b, bd, bdd) = min_jerk(phi);
    let (k1, k2) = (1.0 / tt, 1.0 / (tt * tt));
    let d = target - p_lift;
    let mut pos = p_lift + d * b;
    let mut vel = d * (bd * k1);
    let mut acc = d * (bdd * k2);
    let z0 = p_lift.z;
    let z_end = target.z - s.end_depth;
    let h = s.apex_height;
    let pi = std::f64::consts::PI;
    if phi <= 1.0 {
        let p = phi.max(0.0);
        pos.z = z0 + (z_end - z0) * p + h * (pi * p).sin();
        vel.z = ((z_end - z0) + h * pi * (pi * p).cos()) * k1;
        acc.z = -h * pi * pi * (pi * p).sin() * k2;
    } else {
        let vz = ((z_end - z0) - h * pi) * k1;
        pos.z = z_end + vz * (t - tt);
        vel.z = vz;
        acc.z = 0.0;
    }
    PointTarget { pos, vel, acc }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Velocity and acceleration are the derivatives of the position (central differences, h = 1e-5 s; the
    /// tolerances cover their O(h²) error), before and after φ = 1.
    #[test]
    fn derivatives_match_finite_differences() {
        let s = SwingSettings::default();
        let (a, b) = (
            Vector3::new(0.0, -0.1, 0.01),
            Vector3::new(0.2, -0.12, 0.01),
        );
        for &t in &[0.02, 0.1, 0.2, 0.3, 0.4] {
            let h = 1e-5;
            let (m, c, p) = (
                swing_target(&s, &a, &b, t - h, 0.33),
                swing_target(&s, &a, &b, t, 0.33),
                swing_target(&s, &a, &b, t + h, 0.33),
            );
            let v_fd = (p.pos - m.pos) / (2.0 * h);
            let a_fd = (p.vel - m.vel) / (2.0 * h);
            assert!(
                (v_fd - c.vel).norm() < 1e-4,
                "t={t}: v {} vs fd {v_fd}",
                c.vel
            );
            assert!(
                (a_fd - c.acc).norm() < 1e-3,
                "t={t}: a {} vs fd {a_fd}",
                c.acc
            );
        }
    }

    /// The stretched reference reaches the landing height at the step time exactly (bisection to 1e-15), ends
    /// `end_depth` below it at its own end, and keeps descending after.
    #[test]
    fn stretched_reference_lands_at_the_step_time() {
        let s = SwingSettings::default();
        let (t_step, z) = (0.33, 0.01);
        let tr = s.reference_duration(t_step);
        let lift = Vector3::new(0.0, 0.0, z);
        let land = Vector3::new(0.15, 0.0, z);
        let at_t = swing_target(&s, &lift, &land, t_step, tr);
        assert!(
            tr > t_step && (at_t.pos.z - z).abs() < 1e-9,
            "z(T) = {} with duration {tr}",
            at_t.pos.z
        );
        let end = swing_target(&s, &lift, &land, tr, tr);
        assert!(
            (end.pos.z - (z - s.end_depth)).abs() < 1e-12,
            "end z {}",
            end.pos.z
        );
        assert!((end.pos.x - 0.15).abs() < 1e-12);
        let later = swing_target(&s, &lift, &land, tr + 0.05, tr);
        assert!(later.pos.z < end.pos.z && later.vel.z < 0.0, "{later:?}");
        let flat = SwingSettings {
            end_depth: 0.0,
            ..s
        };
        assert_eq!(flat.reference_duration(t_step), t_step);
    }
}
