//! Swing-foot trajectory: horizontal path from lift-off to the (updated every tick) foot-placement target,
//! height by a sine aiming a few centimetres below the ground at the end of the swing, so that contact — not
//! the clock — ends the swing at about the nominal time.

use nalgebra::Vector3;

use crate::tasks::PointTarget;

/// Settings of the swing trajectory.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SwingSettings {
    /// Apex height of the sine above the straight lift-off → landing line [m]. Range [0, 0.5]; default 0.06.
    pub apex_height: f64,
    /// Depth below the landing height aimed at when the phase reaches 1 [m]. Range [0, 0.2]; default 0.03.
    pub end_depth: f64,
}

impl Default for SwingSettings {
    fn default() -> Self {
        Self {
            apex_height: 0.06,
            end_depth: 0.03,
        }
    }
}

impl SwingSettings {
    /// Checks the documented ranges.
    pub fn validate(&self) -> Result<(), String> {
        if !(self.apex_height.is_finite() && (0.0..=0.5).contains(&self.apex_height)) {
            return Err(format!("apex_height {} outside [0, 0.5]", self.apex_height));
        }
        if !(self.end_depth.is_finite() && (0.0..=0.2).contains(&self.end_depth)) {
            return Err(format!("end_depth {} outside [0, 0.2]", self.end_depth));
        }
        Ok(())
    }
}

/// Desired swing-foot point at time `t` [s] after lift-off, for a step of nominal duration `step_time` [s],
/// from `p_lift` to `target` (target z = landing height) [m]. Horizontal: cycloid blend
/// `s(φ) = φ − sin(2πφ)/2π` (zero velocity at both ends); vertical: the same blend toward
/// `target.z − end_depth` plus `apex_height · sin(πφ)`. After `φ = 1` the target is held.
pub fn swing_target(
    s: &SwingSettings,
    p_lift: &Vector3<f64>,
    target: &Vector3<f64>,
    t: f64,
    step_time: f64,
) -> PointTarget {
    let tt = step_time.max(1e-3);
    let phi = (t / tt).clamp(0.0, 1.0);
    let moving = t < tt;
    let two_pi = std::f64::consts::TAU;
    let pi = std::f64::consts::PI;
    let (b, bd, bdd) = if moving {
        (
            phi - (two_pi * phi).sin() / two_pi,
            (1.0 - (two_pi * phi).cos()) / tt,
            two_pi * (two_pi * phi).sin() / (tt * tt),
        )
    } else {
        (1.0, 0.0, 0.0)
    };
    let end = Vector3::new(target.x, target.y, target.z - s.end_depth);
    let d = end - p_lift;
    let mut pos = p_lift + d * b;
    let mut vel = d * bd;
    let mut acc = d * bdd;
    if moving {
        pos.z += s.apex_height * (pi * phi).sin();
        vel.z += s.apex_height * pi / tt * (pi * phi).cos();
        acc.z -= s.apex_height * (pi / tt).powi(2) * (pi * phi).sin();
    }
    PointTarget { pos, vel, acc }
}
