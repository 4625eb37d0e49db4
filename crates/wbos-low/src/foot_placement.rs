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
//! `Ω`: the step box (in the heading frame, at most `max_step_length` ahead of or behind the stance foot and at
//! most `max_width` beside it), `‖r_foot − r_torso‖ < l` with the foot on the ground (a disk of radius
//! `√(l² − Δz²)` around the torso origin), and no leg crossing: in the heading frame the swing foot stays at
//! least `min_width` to the swing side of the stance foot. When reach and no crossing cannot both hold, no
//! crossing wins (and both clamps are reported). The box is applied first, so reach and no crossing always hold.
//!
//! ## Tracking a plan of footholds ([`place_foot_on_plan`])
//! The rule above corrects the velocity of the CoM but not its position: shifting the CoM and all footholds
//! by the same vector is a neutral mode of the linear inverted pendulum, so the robot drifts from a plan of
//! footholds. To track planned footholds `p*_k` we use the step-to-step dynamics of the capture point. With
//! `E = e^{ωT}`, the capture point at the end of step `k` (stance `p_k`) is `ξ_k = p_k + E (ξ_{k−1} − p_k)`.
//! The plan implies the nominal end-of-step capture points `ξ*_k` by the backward recursion
//! (planner-high's `end_of_step_capture_points`)
//!
//! `ξ*_k = p*_{k+1} + E⁻¹ (ξ*_{k+1} − p*_{k+1})`, ending with `ξ*` at the midpoint of the last two footholds
//! (the robot comes to rest between its feet).
//!
//! For the errors `Δξ_k = ξ_k − ξ*_k` and `Δp_{k+1} = p_{k+1} − p*_{k+1}` the recursion gives
//! `Δξ_{k+1} = E Δξ_k − (E − 1) Δp_{k+1}`. The landing rule
//!
//! `p_{k+1} = p*_{k+1} + g (ξ_k − ξ*_k)`,  `g = (E − r) / (E − 1)`
//!
//! makes `Δξ_{k+1} = r Δξ_k`: the capture-point error, and with it the foothold error `g Δξ_k` and the CoM's
//! distance from the plan, shrink by the factor `r` ([`FootPlacementSettings::position_decay`]) per step. `r = 1`
//! (`g = 1`) is the plain capture-point rule above (which is why that rule only holds the velocity); `r = 0`
//! is dead-beat. `ξ_k` is the capture point predicted to the end of the step, as above. The result is clamped
//! to `Ω` like the plain rule. The index `k` counts steps, not time: a robot that lags the plan's clock still
//! aims at the foothold of its own step.
//!
//! ## Limited return to the plan ([`FootPlacementSettings::max_return_shift`])
//! Write the landing rule as `p_{k+1} = p*_{k+1} + Δξ_k + (g − 1) Δξ_k`: the first two terms are the plain
//! capture-point rule (they stop the CoM's velocity error), the last, `(1 − r)/(E − 1) Δξ_k`, pushes the CoM
//! back toward the plan. After a large push `Δξ_k` is tens of centimetres and that term lands the foot well
//! inside the CoM's path, which throws the CoM back with a velocity the next step — on the other foot, behind
//! the no-crossing line — cannot stop (measured: `docs/robustness.md`, push envelope). The lever bounds the
//! norm of the return term by `c` = `max_return_shift`:
//!
//! `p_{k+1} = p*_{k+1} + Δξ_k + sat_c((g − 1) Δξ_k)`,  `sat_c(v) = v min(1, c/‖v‖)`,
//!
//! so that `Δξ_{k+1} = Δξ_k − (E − 1) sat_c((g − 1) Δξ_k)`: unchanged (`r Δξ_k`) while `‖(g − 1)Δξ_k‖ ≤ c`,
//! and beyond it the error shrinks by the fixed length `(E − 1) c` per step instead of a fraction of itself.

use biped_core::{Range, Side};

use crate::error::SettingsError;
use nalgebra::{Vector2, Vector3};

/// Settings of the foot-placement rule (the scenario table `[placement]`).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FootPlacementSettings {
    /// Reach `l`: maximal distance torso origin – foot contact point `[m]`. Range (0, 5]; default 0.85
    /// (docs/robot.md).
    pub reach: f64,
    /// Minimal lateral distance of the swing foot to the swing side of the stance foot, heading frame `[m]`.
    /// Range [0, 1]; default 0.08.
    pub min_width: f64,
    /// Gravity [m/s²]. Range (0, 100]; default [`biped_core::GRAVITY`].
    pub gravity: f64,
    /// Smallest pendulum height used for ω `[m]`. Range (0, 10]; default 0.3.
    pub min_height: f64,
    /// Largest step along the heading, forward or backward, from the stance foot `[m]`. Range (0, ∞] (∞: no
    /// limit); default 0.4.
    pub max_step_length: f64,
    /// Largest lateral distance of the swing foot from the stance foot, heading frame `[m]`. Range
    /// [[`min_width`](Self::min_width), ∞]; default 0.65: the paper robot's hip spacing 0.2 m plus what its
    /// hip-roll limit allows, 0.8 m × sin 0.6 rad = 0.45 m (docs/robot.md); `reach` still applies on top.
    pub max_width: f64,
    /// [`place_foot_on_plan`]: the fraction `r` of the capture-point error left after one step (see the module
    /// docs). Range [0, 1]; default 0.3 (1 = the plain capture-point rule, which holds the velocity but lets
    /// the position drift; 0 = dead-beat).
    pub position_decay: f64,
    /// [`place_foot_on_plan`]: the largest return term `‖(g − 1) Δξ‖` (module docs, "Limited return to the
    /// plan") `[m]`. Range [0, ∞] (∞: the unlimited rule; 0: the plain capture-point rule on the plan's
    /// footholds); default 0.03 m, which leaves the undisturbed gait (millimetres of error) and pushes up to
    /// ≈ 0.1 m of capture-point error unchanged and returns ≈ 7 cm per step beyond.
    pub max_return_shift: f64,
}

impl Default for FootPlacementSettings {
    fn default() -> Self {
        Self {
            reach: 0.85,
            min_width: 0.08,
            gravity: biped_core::GRAVITY,
            min_height: 0.3,
            max_step_length: 0.4,
            max_width: 0.65,
            position_decay: 0.3,
            max_return_shift: 0.03,
        }
    }
}

impl FootPlacementSettings {
    /// Checks the documented ranges.
    ///
    /// # Errors
    /// [`SettingsError::OutOfRange`] naming the first field outside its range.
    pub fn validate(&self) -> Result<(), SettingsError> {
        Range::open_closed(0.0, 5.0).check("reach", self.reach)?;
        Range::closed(0.0, 1.0).check("min_width", self.min_width)?;
        Range::open_closed(0.0, 100.0).check("gravity", self.gravity)?;
        Range::open_closed(0.0, 10.0).check("min_height", self.min_height)?;
        Range::open_closed(0.0, f64::INFINITY).check("max_step_length", self.max_step_length)?;
        Range::closed(self.min_width, f64::INFINITY).check("max_width", self.max_width)?;
        Range::closed(0.0, 1.0).check("position_decay", self.position_decay)?;
        Range::closed(0.0, f64::INFINITY).check("max_return_shift", self.max_return_shift)?;
        Ok(())
    }
}

/// Inputs of one placement (world frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FootPlacementInput {
    /// Stance foot contact point `p` `[m]`.
    pub p_stance: Vector3<f64>,
    /// CoM position `[m]`.
    pub com: Vector3<f64>,
    /// CoM velocity [m/s].
    pub com_vel: Vector3<f64>,
    /// Torso origin `r_torso` `[m]`.
    pub p_torso: Vector3<f64>,
    /// Heading (torso yaw) `[rad]`.
    pub heading: f64,
    /// The swinging side.
    pub swing_side: Side,
    /// Time left in the step, `t_rem ≥ 0` `[s]`.
    pub t_remaining: f64,
    /// Nominal step time `T` `[s]`.
    pub step_time: f64,
    /// Planned step length ℓ along the heading (stance foot to next foot) `[m]`.
    pub step_length: f64,
    /// Planned half step width `d` `[m]`.
    pub half_width: f64,
    /// Height of the landing contact point (ground height + ankle height) `[m]`.
    pub landing_z: f64,
}

/// Result of one placement.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FootPlacement {
    /// Target of the swing foot's contact point (world; z = `landing_z`) `[m]`.
    pub target: Vector3<f64>,
    /// The rule's foothold before the clamps to `Ω` (world, horizontal) `[m]`; its distance from `target` is
    /// the shortfall [`crate::step_timing`] minimises.
    pub unclamped: Vector2<f64>,
    /// Instantaneous capture point `ρ₀ = ξ + ξ̇/ω` `[m]`.
    pub capture_point: Vector2<f64>,
    /// Capture point predicted to the end of the step `ξ_end` `[m]`.
    pub predicted: Vector2<f64>,
    /// `λ = 1/ω` `[s]`.
    pub lambda: f64,
    /// The reach clamp acted.
    pub clamped_reach: bool,
    /// The no-crossing clamp acted.
    pub clamped_crossing: bool,
    /// The step box (`max_step_length`, `max_width`) acted.
    pub clamped_step: bool,
}

/// The step of a plan that [`place_foot_on_plan`] tracks (world frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanTarget {
    /// The planned landing foothold `p*_{k+1}` of this swing `[m]`.
    pub p_world_foothold: Vector2<f64>,
    /// The capture point the plan implies at the end of this step, `ξ*_k` (planner-high's `end_of_step_capture_points`) `[m]`.
    pub xi_end_nominal: Vector2<f64>,
}

/// `ω`, the instantaneous capture point `ρ₀` and its prediction to the end of the step `ξ_end`.
fn predict(
    s: &FootPlacementSettings,
    inp: &FootPlacementInput,
) -> (f64, Vector2<f64>, Vector2<f64>) {
    let (omega, rho0) = omega_and_capture_point(s, inp);
    (omega, rho0, predict_to(inp, omega, rho0, inp.t_remaining))
}

/// `ω = √(g/h)` and the instantaneous capture point `ρ₀ = ξ + ξ̇/ω`.
fn omega_and_capture_point(
    s: &FootPlacementSettings,
    inp: &FootPlacementInput,
) -> (f64, Vector2<f64>) {
    let h = (inp.com.z - inp.p_stance.z).max(s.min_height);
    let omega = (s.gravity / h).sqrt();
    (omega, inp.com.xy() + inp.com_vel.xy() / omega)
}

/// The capture point predicted `t_remaining` ahead (clamped to [0, 10] s): `ξ_end = p + (ρ₀ − p) e^{ω t}`.
fn predict_to(
    inp: &FootPlacementInput,
    omega: f64,
    rho0: Vector2<f64>,
    t_remaining: f64,
) -> Vector2<f64> {
    let p = inp.p_stance.xy();
    let t_rem = t_remaining.clamp(0.0, 10.0);
    p + (rho0 - p) * (omega * t_rem).exp()
}

/// Heading frame: forward and left unit vectors.
fn heading_axes(heading: f64) -> (Vector2<f64>, Vector2<f64>) {
    let (c, sn) = (heading.cos(), heading.sin());
    (Vector2::new(c, sn), Vector2::new(-sn, c))
}

fn finish(
    s: &FootPlacementSettings,
    inp: &FootPlacementInput,
    raw: Vector2<f64>,
    omega: f64,
    rho0: Vector2<f64>,
    predicted: Vector2<f64>,
) -> FootPlacement {
    let (x_h, y_h) = heading_axes(inp.heading);
    finish_on_axes(s, inp, raw, omega, rho0, predicted, (x_h, y_h))
}

/// [`finish`] with the heading axes already computed.
fn finish_on_axes(
    s: &FootPlacementSettings,
    inp: &FootPlacementInput,
    raw: Vector2<f64>,
    omega: f64,
    rho0: Vector2<f64>,
    predicted: Vector2<f64>,
    (x_h, y_h): (Vector2<f64>, Vector2<f64>),
) -> FootPlacement {
    let (t, c) = clamp_to_omega(s, inp, raw, x_h, y_h, inp.swing_side.sign());
    FootPlacement {
        target: Vector3::new(t.x, t.y, inp.landing_z),
        unclamped: raw,
        capture_point: rho0,
        predicted,
        lambda: 1.0 / omega,
        clamped_reach: c.reach,
        clamped_crossing: c.crossing,
        clamped_step: c.step,
    }
}

/// Eq. 45 with the capture-point interpretation and the clamps to `Ω` (see the module docs).
pub fn place_foot(s: &FootPlacementSettings, inp: &FootPlacementInput) -> FootPlacement {
    let (omega, rho0, predicted) = predict(s, inp);
    let e = (omega * inp.step_time.max(1e-3)).exp();
    let (x_h, y_h) = heading_axes(inp.heading);
    let dx = inp.step_length / (e - 1.0);
    let dy = 2.0 * inp.half_width / (e + 1.0);
    let raw = predicted - x_h * dx + y_h * (inp.swing_side.sign() * dy);
    finish(s, inp, raw, omega, rho0, predicted)
}

/// Plan tracking (module docs): `p = p*_{k+1} + Δξ + sat_c((g − 1) Δξ)` with `Δξ = ξ_end − ξ*_k`,
/// `g = (E − r)/(E − 1)`, `E = e^{ωT}`, `r` = [`FootPlacementSettings::position_decay`], `c` =
/// [`FootPlacementSettings::max_return_shift`], clamped to `Ω`. `inp.step_length` and `inp.half_width` are not
/// used (the plan's footholds carry them).
pub fn place_foot_on_plan(
    s: &FootPlacementSettings,
    inp: &FootPlacementInput,
    plan: &PlanTarget,
) -> FootPlacement {
    PlanPlacement::new(s, inp, plan).at(inp.t_remaining)
}

/// [`place_foot_on_plan`] for one input at several remaining times (the candidates of
/// [`crate::step_timing`]): what does not depend on `t_remaining` — `ω`, `ρ₀`, `E = e^{ωT}`, the heading
/// axes — is computed once. `at(t)` is `place_foot_on_plan` with `inp.t_remaining = t`, bit for bit (the
/// same expressions).
#[derive(Debug, Clone, Copy)]
pub(crate) struct PlanPlacement<'a> {
    s: &'a FootPlacementSettings,
    inp: &'a FootPlacementInput,
    plan: &'a PlanTarget,
    omega: f64,
    rho0: Vector2<f64>,
    e: f64,
    axes: (Vector2<f64>, Vector2<f64>),
}

impl<'a> PlanPlacement<'a> {
    /// The time-independent part of the rule for `inp` and `plan`.
    pub(crate) fn new(
        s: &'a FootPlacementSettings,
        inp: &'a FootPlacementInput,
        plan: &'a PlanTarget,
    ) -> Self {
        let (omega, rho0) = omega_and_capture_point(s, inp);
        Self {
            s,
            inp,
            plan,
            omega,
            rho0,
            e: (omega * inp.step_time.max(1e-3)).exp(),
            axes: heading_axes(inp.heading),
        }
    }

    /// The placement for a touchdown `t_remaining` `[s]` from now.
    pub(crate) fn at(&self, t_remaining: f64) -> FootPlacement {
        let predicted = predict_to(self.inp, self.omega, self.rho0, t_remaining);
        let err = predicted - self.plan.xi_end_nominal;
        let raw = self.plan.p_world_foothold + err + return_term(self.s, err, self.e);
        finish_on_axes(
            self.s, self.inp, raw, self.omega, self.rho0, predicted, self.axes,
        )
    }
}

/// The return term `sat_c((g − 1) Δξ)` of the tracking rule, `g − 1 = (1 − r)/(E − 1)` (module docs).
fn return_term(s: &FootPlacementSettings, err: Vector2<f64>, e: f64) -> Vector2<f64> {
    let v = err * ((1.0 - s.position_decay) / (e - 1.0));
    let n = v.norm();
    if n > s.max_return_shift {
        v * (s.max_return_shift / n)
    } else {
        v
    }
}

/// Which clamps of `Ω` acted.
#[derive(Debug, Clone, Copy, Default)]
struct Clamps {
    reach: bool,
    crossing: bool,
    step: bool,
}

fn clamp_to_omega(
    s: &FootPlacementSettings,
    inp: &FootPlacementInput,
    mut t: Vector2<f64>,
    x_h: Vector2<f64>,
    y_h: Vector2<f64>,
    side: f64,
) -> (Vector2<f64>, Clamps) {
    let p = inp.p_stance.xy();
    let mut step_c = false;
    // 0. The step box in the heading frame, relative to the stance foot.
    let along = (t - p).dot(&x_h);
    let lateral = side * (t - p).dot(&y_h);
    let along_c = along.clamp(-s.max_step_length, s.max_step_length);
    let lateral_c = lateral.min(s.max_width);
    if along_c != along || lateral_c != lateral {
        t = p + x_h * along_c + y_h * (side * lateral_c);
        step_c = true;
    }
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
    (
        t,
        Clamps {
            reach: reach_c,
            crossing: cross_c,
            step: step_c,
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    const Z: f64 = 0.78;
    const T: f64 = 0.33;
    const L: f64 = 0.12;
    const D: f64 = 0.1;

    fn omega() -> f64 {
        (9.81 / Z).sqrt()
    }

    /// A straight plan: foothold j at (jℓ, ±d), left (+d) first.
    fn straight_plan(n: usize) -> Vec<Vector2<f64>> {
        (0..n)
            .map(|j| Vector2::new(j as f64 * L, if j % 2 == 0 { D } else { -D }))
            .collect()
    }

    /// The input at the start of step k: stance `p`, CoM at rest on the capture point `xi` (so ρ₀ = ξ).
    fn input_at(p: Vector2<f64>, xi: Vector2<f64>, swing: Side) -> FootPlacementInput {
        FootPlacementInput {
            p_stance: Vector3::new(p.x, p.y, 0.01),
            com: Vector3::new(xi.x, xi.y, 0.01 + Z),
            com_vel: Vector3::zeros(),
            p_torso: Vector3::new(xi.x, xi.y, 0.77),
            heading: 0.0,
            swing_side: swing,
            t_remaining: T,
            step_time: T,
            step_length: L,
            half_width: D,
            landing_z: 0.01,
        }
    }

    /// The nominal end-of-step capture point of step `k` of the periodic straight gait (closed form; the
    /// backward recursion of planner-high's `end_of_step_capture_points` is checked against it there):
    /// ℓ/(E − 1) ahead of and 2d/(E + 1) inside the landing foot.
    fn periodic_xi_end(plan: &[Vector2<f64>], k: usize) -> Vector2<f64> {
        let e = (omega() * T).exp();
        let land = plan[k + 1];
        land + Vector2::new(L / (e - 1.0), -land.y.signum() * 2.0 * D / (e + 1.0))
    }

    /// The shared part of the rule that the step-timing candidates reuse does not depend on the remaining
    /// time: one `PlanPlacement` evaluated at `t` gives exactly (bitwise) what `place_foot_on_plan` gives for
    /// an input with `t_remaining = t`, for moving, turned and clamped states and times inside and outside the
    /// [0, 10] s clamp.
    #[test]
    fn a_prepared_plan_placement_equals_the_rule_at_every_remaining_time() {
        let s = FootPlacementSettings::default();
        for (k, (vx, vy, heading)) in [
            (0.0, 0.0, 0.0),
            (0.4, -0.3, 0.7),
            (-1.5, 2.0, -2.5),
            (3.0, 0.1, 3.0),
        ]
        .into_iter()
        .enumerate()
        {
            let mut inp = input_at(
                Vector2::new(0.02, -0.1),
                Vector2::new(0.05, 0.0),
                Side::Left,
            );
            inp.com_vel = Vector3::new(vx, vy, 0.0);
            inp.heading = heading;
            inp.t_remaining = 0.1 * k as f64;
            let plan = PlanTarget {
                p_world_foothold: Vector2::new(0.15, 0.1),
                xi_end_nominal: Vector2::new(0.13, 0.04),
            };
            let rule = PlanPlacement::new(&s, &inp, &plan);
            for t in [-0.1, 0.0, 0.05, 0.2, 0.33, 0.6, 12.0] {
                let direct = place_foot_on_plan(
                    &s,
                    &FootPlacementInput {
                        t_remaining: t,
                        ..inp
                    },
                    &plan,
                );
                assert_eq!(rule.at(t), direct, "state {k}, t = {t}");
            }
        }
    }

    /// The step-to-step LIPM (exact exponentials) under the tracking rule: a robot displaced by δ from the plan
    /// (stance foot and capture point, the neutral mode) has capture-point error r^k δ after k steps and lands
    /// g r^k δ off the planned foothold; with r = 1 the error stays (the plain rule). Tolerance: rounding of the
    /// exponentials over 8 steps.
    #[test]
    fn plan_tracking_error_shrinks_by_position_decay_per_step() {
        let plan = straight_plan(40);
        let w = omega();
        let xi_nom: Vec<_> = (0..9).map(|k| periodic_xi_end(&plan, k)).collect();
        let e = (w * T).exp();
        let delta = Vector2::new(0.05, 0.03);
        for r in [0.0, 0.5, 1.0] {
            let s = FootPlacementSettings {
                position_decay: r,
                max_return_shift: f64::INFINITY,
                ..FootPlacementSettings::default()
            };
            let g = (e - r) / (e - 1.0);
            // ξ at the start of step 0 (= ξ*_{-1} + δ) and the displaced stance foot.
            let xi_start_nom = plan[0] + (xi_nom[0] - plan[0]) / e;
            let mut xi = xi_start_nom + delta;
            let mut p = plan[0] + delta;
            for k in 0..8 {
                let swing = if (k + 1) % 2 == 0 {
                    Side::Left
                } else {
                    Side::Right
                };
                let inp = input_at(p, xi, swing);
                let step = PlanTarget {
                    p_world_foothold: plan[k + 1],
                    xi_end_nominal: xi_nom[k],
                };
                let out = place_foot_on_plan(&s, &inp, &step);
                assert!(!out.clamped_reach && !out.clamped_crossing && !out.clamped_step);
                let xi_end = p + (xi - p) * e;
                assert!((out.predicted - xi_end).norm() < 1e-12);
                let err = xi_end - xi_nom[k];
                let want = delta * r.powi(k as i32);
                assert!(
                    (err - want).norm() < 1e-12,
                    "r = {r}, step {k}: capture-point error {err} expected {want}"
                );
                let foot_err = out.target.xy() - plan[k + 1];
                assert!(
                    (foot_err - want * g).norm() < 1e-12,
                    "r = {r}, step {k}: foothold error {foot_err} expected {}",
                    want * g
                );
                p = out.target.xy();
                xi = xi_end;
            }
        }
    }

    /// The return limit in the step-to-step LIPM (exact exponentials): a robot displaced 0.3 m forward (stance foot
    /// and capture point, the neutral mode) returns by exactly (E − 1) c per step while the return term is
    /// saturated, and each foothold lies exactly c beyond the plain capture-point rule's; once the error is
    /// small the rule is the unlimited one (error × r). Negative control: without the limit (c = ∞) the first
    /// step already leaves only r of the error, and its foothold lies (g − 1)|δ| > c beyond the plain rule's.
    /// Tolerance: rounding of the exponentials over 10 steps.
    #[test]
    fn the_return_limit_shrinks_a_large_error_by_a_fixed_length_per_step() {
        let plan = straight_plan(40);
        let w = omega();
        let e = (w * T).exp();
        let xi_nom: Vec<_> = (0..11).map(|k| periodic_xi_end(&plan, k)).collect();
        // Along the walk: the lateral no-crossing line stays out of the way of a forward error.
        let delta = Vector2::new(0.3, 0.0);
        let r = 0.3;
        let run = |c: f64| {
            let s = FootPlacementSettings {
                position_decay: r,
                max_return_shift: c,
                ..FootPlacementSettings::default()
            };
            let xi_start_nom = plan[0] + (xi_nom[0] - plan[0]) / e;
            let (mut xi, mut p) = (xi_start_nom + delta, plan[0] + delta);
            let mut out = Vec::new();
            for k in 0..10 {
                let swing = if (k + 1) % 2 == 0 {
                    Side::Left
                } else {
                    Side::Right
                };
                let step = PlanTarget {
                    p_world_foothold: plan[k + 1],
                    xi_end_nominal: xi_nom[k],
                };
                let f = place_foot_on_plan(&s, &input_at(p, xi, swing), &step);
                assert!(
                    !f.clamped_reach && !f.clamped_crossing && !f.clamped_step,
                    "{f:?}"
                );
                let xi_end = p + (xi - p) * e;
                let err = xi_end - xi_nom[k];
                // Beyond the plain rule's foothold p* + Δξ by the return term.
                let extra = f.target.xy() - (plan[k + 1] + err);
                out.push((err, extra));
                p = f.target.xy();
                xi = xi_end;
            }
            out
        };
        let c = 0.03;
        let limited = run(c);
        let (g1, fixed) = ((1.0 - r) / (e - 1.0), (e - 1.0) * c);
        let mut saturated = 0;
        for k in 0..9 {
            let (err, extra) = limited[k];
            let next = limited[k + 1].0;
            if g1 * err.norm() > c {
                saturated += 1;
                assert!((extra.norm() - c).abs() < 1e-12, "step {k}: return {extra}");
                assert!(
                    (err.norm() - next.norm() - fixed).abs() < 1e-12,
                    "step {k}: error {} → {}, expected a decrease by {fixed}",
                    err.norm(),
                    next.norm()
                );
            } else {
                assert!((next - err * r).norm() < 1e-12, "step {k}: {err} → {next}");
            }
        }
        // 0.3 m at (E − 1) c ≈ 6.7 cm per step: saturated for the first 3 steps, linear after.
        assert!((3..=4).contains(&saturated), "{saturated} saturated steps");
        let free = run(f64::INFINITY);
        assert!((free[1].0 - delta * r).norm() < 1e-12, "{}", free[1].0);
        assert!(
            free[0].1.norm() > 2.0 * c,
            "unlimited return {} vs limit {c}",
            free[0].1.norm()
        );
    }

    /// With r = 1 the tracking rule is the plain capture-point rule on a periodic plan: two routes to the same
    /// landing point, for any CoM state (the difference is the nominal offsets, equal to 1e-12 far from the end).
    #[test]
    fn plan_tracking_with_no_decay_is_the_plain_rule() {
        let plan = straight_plan(40);
        let xi_nom: Vec<_> = (0..9).map(|k| periodic_xi_end(&plan, k)).collect();
        let s = FootPlacementSettings {
            position_decay: 1.0,
            ..FootPlacementSettings::default()
        };
        for (k, v) in [(0usize, (0.1, 0.2)), (3, (-0.2, 0.05)), (6, (0.3, -0.3))] {
            let swing = if (k + 1) % 2 == 0 {
                Side::Left
            } else {
                Side::Right
            };
            let mut inp = input_at(plan[k], plan[k] + Vector2::new(0.02, -0.04), swing);
            inp.com_vel = Vector3::new(v.0, v.1, 0.0);
            inp.t_remaining = 0.2;
            let a = place_foot(&s, &inp);
            let b = place_foot_on_plan(
                &s,
                &inp,
                &PlanTarget {
                    p_world_foothold: plan[k + 1],
                    xi_end_nominal: xi_nom[k],
                },
            );
            assert!(
                (a.target - b.target).norm() < 1e-12,
                "step {k}: plain {} vs tracking {}",
                a.target,
                b.target
            );
        }
    }

    #[test]
    fn step_box_limits_length_and_width_and_reports_it() {
        let s = FootPlacementSettings {
            max_step_length: 0.3,
            max_width: 0.35,
            ..FootPlacementSettings::default()
        };
        let p = Vector2::new(0.0, 0.1);
        let mut inp = input_at(p, Vector2::new(0.0, 0.0), Side::Right);
        // Far ahead and far to the right: both limits act.
        let out = place_foot_on_plan(
            &s,
            &inp,
            &PlanTarget {
                p_world_foothold: Vector2::new(0.6, -0.5),
                xi_end_nominal: Vector2::new(0.0, -0.0),
            },
        );
        let rel = out.target.xy() - p;
        assert!(out.clamped_step, "{out:?}");
        assert!(
            rel.x <= 0.3 + 1e-12 && -rel.y <= 0.35 + 1e-12,
            "step {rel} exceeds (0.3, 0.35)"
        );
        // Inside the box nothing moves: on the plan (predicted = nominal) the foot lands on the foothold.
        inp.com_vel = Vector3::zeros();
        let on_plan = PlanTarget {
            p_world_foothold: Vector2::new(0.1, -0.1),
            xi_end_nominal: out.predicted,
        };
        let out = place_foot_on_plan(&s, &inp, &on_plan);
        assert!(!out.clamped_step && !out.clamped_reach, "{out:?}");
        assert!((out.target.xy() - on_plan.p_world_foothold).norm() < 1e-12);
    }

    #[test]
    fn validate_names_the_bad_field() {
        let bad = [
            (
                FootPlacementSettings {
                    max_width: 0.01,
                    ..FootPlacementSettings::default()
                },
                "max_width",
            ),
            (
                FootPlacementSettings {
                    max_step_length: 0.0,
                    ..FootPlacementSettings::default()
                },
                "max_step_length",
            ),
            (
                FootPlacementSettings {
                    position_decay: 1.5,
                    ..FootPlacementSettings::default()
                },
                "position_decay",
            ),
            (
                FootPlacementSettings {
                    max_return_shift: -0.01,
                    ..FootPlacementSettings::default()
                },
                "max_return_shift",
            ),
        ];
        for (s, name) in bad {
            match s.validate().expect_err("invalid") {
                SettingsError::OutOfRange(e) => assert_eq!(e.name, name, "{e}"),
                e => panic!("{name}: expected OutOfRange, got {e}"),
            }
        }
        assert!(FootPlacementSettings::default().validate().is_ok());
    }
}
