//! Step-timing adaptation: the swing ends earlier (or later) than the nominal step time when the foothold the
//! capture point demands is outside the reachable set `Ω` at the nominal touchdown but less so at another
//! (Khadiv et al. 2020, "Walking control based on step timing adaptation"; IHMC's ICP optimisation adapts the
//! swing time the same way).
//!
//! The capture point diverges from the stance point as `ξ_end(τ) = p + (ρ₀ − p) e^{ω (τ − t)}` (τ the
//! touchdown time measured from lift-off, t the time in the step; [`crate::foot_placement`]). The placement
//! rule maps `ξ_end(τ)` to a raw foothold `p_raw(τ)`, which `Ω` clamps to `p(τ)`. After a large push `p_raw`
//! leaves `Ω` (reach, step box, no crossing) and the shortfall `‖p_raw(τ) − p(τ)‖` is the capture-point error
//! the next step inherits, times a factor > 1. Each tick, among `n` touchdown times evenly spaced on
//! `[max(a T, min(t + t_min, τ_c)), max(b T, ·)]` (a = [`StepTimingSettings::earliest_fraction`], b =
//! [`StepTimingSettings::latest_fraction`], T the nominal duration of this step, t_min =
//! [`StepTimingSettings::min_remaining_s`], τ_c the touchdown time chosen so far) we choose the one that
//! minimises
//!
//! `J(τ) = ‖p_raw(τ) − p(τ)‖ + w |τ − T|`,  subject to  `‖p(τ) − p_swing‖ ≤ v_max (τ − t)`,
//!
//! `w` = [`StepTimingSettings::timing_cost`] [m/s] (a time shift must buy at least `w` metres of shortfall per
//! second), `v_max` = [`StepTimingSettings::max_swing_speed`] (the swing foot, now at `p_swing`, must be able to
//! get there: its mean horizontal speed). Without a shortfall the nominal time wins (`J = w|τ − T|`), so the
//! undisturbed gait is unchanged. If no time is feasible, the latest is taken.
//!
//! **Two steps toward the stance side.** A push toward the stance foot moves the capture point across it; the
//! swing foot may not cross (`min_width`), so the first step cannot catch the robot whatever its timing, and its
//! shortfall grows with τ as the capture point diverges. The rule then lands it as early as possible beside the
//! stance foot, and the second, wide step starts while the capture point is still near: a short first step then
//! a wide one, without crossing.

use biped_core::Range;
use nalgebra::Vector2;

use crate::error::SettingsError;
#[cfg(doc)]
use crate::foot_placement::place_foot_on_plan;
use crate::foot_placement::{
    FootPlacement, FootPlacementInput, FootPlacementSettings, PlanPlacement, PlanTarget,
};

/// Settings of the step-timing adaptation (the scenario table `[gait.timing]`).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct StepTimingSettings {
    /// Whether the touchdown time adapts at all (false: every swing lasts its nominal duration). Default true.
    pub enabled: bool,
    /// Earliest touchdown as a fraction `a` of the step's nominal duration. Range [0.1, 1]; default 0.45 (the
    /// gait's `min_swing_fraction` 0.4 must lie below it, or the early contact is taken for a scuff).
    pub earliest_fraction: f64,
    /// Latest touchdown as a fraction `b` of the step's nominal duration. Range
    /// [[`earliest_fraction`](Self::earliest_fraction), 3]; default 1.0 (never later than nominal: a late
    /// touchdown lets the capture point diverge further, which only pays where the reach is not the limit).
    pub latest_fraction: f64,
    /// Touchdown times tried per tick. Range [2, 100]; default 12.
    pub candidates: usize,
    /// Least time from now to the touchdown `t_min` `[s]`: the foot must come down from its apex. Range
    /// [0, 1]; default 0.06 s.
    pub min_remaining_s: f64,
    /// Largest mean horizontal speed of the swing foot over the rest of the swing `v_max` [m/s]. Range (0, 20];
    /// default 2.5 m/s (0.65 m, the widest step, in 0.26 s; the widest recovery steps measured without the
    /// lever moved 0.6 m in 0.31 s, ≈ 2 m/s, and tracked within 2 cm).
    pub max_swing_speed: f64,
    /// Cost `w` of moving the touchdown away from its nominal time, in metres of shortfall per second [m/s].
    /// Range [0, 100]; default 0.1 (a touchdown 0.1 s early must save at least 1 cm of shortfall).
    pub timing_cost: f64,
}

impl Default for StepTimingSettings {
    fn default() -> Self {
        Self {
            enabled: true,
            earliest_fraction: 0.45,
            latest_fraction: 1.0,
            candidates: 12,
            min_remaining_s: 0.06,
            max_swing_speed: 2.5,
            timing_cost: 0.1,
        }
    }
}

impl StepTimingSettings {
    /// Checks the documented ranges.
    ///
    /// # Errors
    /// [`SettingsError::OutOfRange`] naming the first field outside its range.
    pub fn validate(&self) -> Result<(), SettingsError> {
        Range::closed(0.1, 1.0).check("earliest_fraction", self.earliest_fraction)?;
        Range::closed(self.earliest_fraction, 3.0)
            .check("latest_fraction", self.latest_fraction)?;
        Range::closed(2.0, 100.0).check("candidates", self.candidates as f64)?;
        Range::closed(0.0, 1.0).check("min_remaining_s", self.min_remaining_s)?;
        Range::open_closed(0.0, 20.0).check("max_swing_speed", self.max_swing_speed)?;
        Range::closed(0.0, 100.0).check("timing_cost", self.timing_cost)?;
        Ok(())
    }
}

/// The current step, as the timing adaptation sees it (world frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepClock {
    /// Time since lift-off `t` `[s]`.
    pub t_in: f64,
    /// Nominal duration of this step `T` `[s]`.
    pub nominal: f64,
    /// The touchdown time chosen so far for this swing (`T` at its start) `[s]`: `t_min` only keeps the rule
    /// from moving the touchdown earlier than `t + t_min`, never from keeping one already chosen.
    pub current: f64,
    /// Horizontal position of the swing foot now `p_swing` `[m]`.
    pub p_world_swing: Vector2<f64>,
}

/// The chosen touchdown and the placement for it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepTiming {
    /// Touchdown time from lift-off `τ` `[s]`.
    pub duration: f64,
    /// The placement for a touchdown at `τ` ([`place_foot_on_plan`] with `t_remaining = τ − t`).
    pub placement: FootPlacement,
    /// The shortfall `‖p_raw(τ) − p(τ)‖` at the chosen time `[m]`.
    pub shortfall: f64,
    /// The shortfall at the nominal time `[m]` (what the adaptation saved is the difference).
    pub shortfall_nominal: f64,
}

/// The placement for a touchdown at `tau` ([`place_foot_on_plan`] with `t_remaining = τ − t`) and its
/// shortfall.
fn placement_at(rule: &PlanPlacement<'_>, t_in: f64, tau: f64) -> (FootPlacement, f64) {
    let p = rule.at((tau - t_in).max(0.0));
    let shortfall = (p.unclamped - p.target.xy()).norm();
    (p, shortfall)
}

/// Chooses the touchdown time of the current swing (module docs) and returns the placement for it.
/// `inp.t_remaining` is ignored (the clock gives it). With `s.enabled == false`, the nominal time.
pub fn adapt_step_timing(
    s: &StepTimingSettings,
    placement: &FootPlacementSettings,
    inp: &FootPlacementInput,
    plan: &PlanTarget,
    clock: &StepClock,
) -> StepTiming {
    let t_in = clock.t_in.max(0.0);
    let nominal = clock.nominal.max(1e-3);
    // The candidates differ only in the remaining time: the rest of the rule is evaluated once.
    let rule = PlanPlacement::new(placement, inp, plan);
    let (p_nom, short_nom) = placement_at(&rule, t_in, nominal.max(t_in));
    let nominal_choice = StepTiming {
        duration: nominal.max(t_in),
        placement: p_nom,
        shortfall: short_nom,
        shortfall_nominal: short_nom,
    };
    if !s.enabled {
        return nominal_choice;
    }
    let lo = (s.earliest_fraction * nominal).max((t_in + s.min_remaining_s).min(clock.current));
    let hi = (s.latest_fraction * nominal).max(lo);
    let n = s.candidates.max(2);
    let feasible = |p: &FootPlacement, tau: f64| {
        (p.target.xy() - clock.p_world_swing).norm() <= s.max_swing_speed * (tau - t_in)
    };
    let mut best: Option<(f64, StepTiming)> = None;
    let mut latest: Option<StepTiming> = None;
    // The nominal time itself is a candidate whenever it lies in the window.
    let taus = (0..n)
        .map(|j| lo + (hi - lo) * j as f64 / (n - 1) as f64)
        .chain((lo..=hi).contains(&nominal).then_some(nominal));
    for tau in taus {
        let (p, short) = placement_at(&rule, t_in, tau);
        let choice = StepTiming {
            duration: tau,
            placement: p,
            shortfall: short,
            shortfall_nominal: short_nom,
        };
        if latest.is_none_or(|l| tau > l.duration) {
            latest = Some(choice);
        }
        if !feasible(&p, tau) {
            continue;
        }
        let cost = short + s.timing_cost * (tau - nominal).abs();
        if best.is_none_or(|(c, _)| cost < c - 1e-12) {
            best = Some((cost, choice));
        }
    }
    best.map(|(_, c)| c).or(latest).unwrap_or(nominal_choice)
}

#[cfg(test)]
mod tests {
    use super::*;
    use biped_core::Side;
    use nalgebra::Vector3;

    const Z: f64 = 0.78;
    const T: f64 = 0.33;
    const D: f64 = 0.1;

    /// Stepping in place, right foot in stance at y = −d, left foot swinging from y = +d, `t_in` into the step,
    /// the CoM at the origin with lateral velocity `vy`.
    fn setup(vy: f64, t_in: f64) -> (FootPlacementInput, PlanTarget, StepClock) {
        let inp = FootPlacementInput {
            p_stance: Vector3::new(0.0, -D, 0.0),
            com: Vector3::new(0.0, 0.0, Z),
            com_vel: Vector3::new(0.0, vy, 0.0),
            p_torso: Vector3::new(0.0, 0.0, 0.76),
            heading: 0.0,
            swing_side: Side::Left,
            t_remaining: T - t_in,
            step_time: T,
            step_length: 0.0,
            half_width: D,
            landing_z: 0.0,
        };
        let e = ((9.81 / Z).sqrt() * T).exp();
        let plan = PlanTarget {
            p_world_foothold: Vector2::new(0.0, D),
            xi_end_nominal: Vector2::new(0.0, D - 2.0 * D / (e + 1.0)),
        };
        let clock = StepClock {
            t_in,
            nominal: T,
            current: T,
            p_world_swing: Vector2::new(0.0, D),
        };
        (inp, plan, clock)
    }

    /// Undisturbed (the CoM on the periodic orbit's velocity at mid-stance is 0 here, a few cm/s off it makes
    /// no shortfall either): no clamp binds, so the nominal time wins exactly.
    #[test]
    fn without_a_shortfall_the_nominal_time_is_kept() {
        for vy in [-0.05, 0.0, 0.05] {
            let (inp, plan, clock) = setup(vy, 0.05);
            let t = adapt_step_timing(
                &StepTimingSettings::default(),
                &FootPlacementSettings::default(),
                &inp,
                &plan,
                &clock,
            );
            assert_eq!(t.duration, T, "vy = {vy}: {t:?}");
            assert_eq!(t.shortfall, 0.0, "vy = {vy}: {t:?}");
        }
    }

    /// A push toward the stance side (−y, 0.8 m/s) early in the swing: the capture point crosses the stance
    /// foot by 13 cm, the first step is held at `min_width` whatever its timing, and its shortfall grows with τ
    /// faster than the timing cost (a weaker push, whose capture point creeps across, keeps a later time). The
    /// rule lands it at the earliest time, `a T` (a = 0.45, exact: the first candidate), saving shortfall;
    /// with the lever off (the negative control) the nominal time is kept and the shortfall is larger.
    #[test]
    fn a_push_toward_the_stance_side_lands_the_first_step_early() {
        let (inp, plan, clock) = setup(-0.8, 0.05);
        let placement = FootPlacementSettings::default();
        let on = StepTimingSettings::default();
        let t = adapt_step_timing(&on, &placement, &inp, &plan, &clock);
        assert!(
            (t.duration - on.earliest_fraction * T).abs() < 1e-12,
            "earliest touchdown expected at {}: {t:?}",
            on.earliest_fraction * T
        );
        assert!(t.placement.clamped_crossing, "{t:?}");
        // Both shortfalls are centimetres: the saving must be more than rounding.
        assert!(
            t.shortfall < t.shortfall_nominal - 0.01,
            "shortfall {} vs nominal {}",
            t.shortfall,
            t.shortfall_nominal
        );
        let off = StepTimingSettings {
            enabled: false,
            ..on
        };
        let n = adapt_step_timing(&off, &placement, &inp, &plan, &clock);
        assert_eq!(n.duration, T, "{n:?}");
        assert_eq!(n.shortfall, t.shortfall_nominal);
    }

    /// The swing-speed limit: a wide step cannot be taken earlier than the foot can travel. With a 1.5 m/s limit
    /// the chosen time leaves at least distance / v_max for the travel (to 1e-9: the constraint is checked on
    /// the candidates exactly); with 2.5 m/s it is earlier.
    #[test]
    fn the_swing_speed_bounds_how_early_a_wide_step_lands() {
        let (inp, plan, mut clock) = setup(0.8, 0.05);
        clock.p_world_swing = Vector2::new(0.0, -0.02);
        let placement = FootPlacementSettings::default();
        let fast = StepTimingSettings::default();
        let slow = StepTimingSettings {
            max_swing_speed: 1.5,
            ..fast
        };
        let tf = adapt_step_timing(&fast, &placement, &inp, &plan, &clock);
        let ts = adapt_step_timing(&slow, &placement, &inp, &plan, &clock);
        for (t, v) in [(tf, fast.max_swing_speed), (ts, slow.max_swing_speed)] {
            let dist = (t.placement.target.xy() - clock.p_world_swing).norm();
            assert!(
                dist <= v * (t.duration - clock.t_in) + 1e-9,
                "{dist} m in {} s at {v} m/s",
                t.duration - clock.t_in
            );
        }
        assert!(
            ts.duration > tf.duration,
            "slow {} vs fast {}",
            ts.duration,
            tf.duration
        );
        assert!(tf.duration < T, "a wide clamped step lands early: {tf:?}");
    }

    #[test]
    fn validate_names_the_bad_field() {
        let d = StepTimingSettings::default();
        let bad = [
            (
                StepTimingSettings {
                    earliest_fraction: 0.05,
                    ..d
                },
                "earliest_fraction",
            ),
            (
                StepTimingSettings {
                    latest_fraction: 0.3,
                    ..d
                },
                "latest_fraction",
            ),
            (StepTimingSettings { candidates: 1, ..d }, "candidates"),
            (
                StepTimingSettings {
                    max_swing_speed: 0.0,
                    ..d
                },
                "max_swing_speed",
            ),
            (
                StepTimingSettings {
                    timing_cost: f64::NAN,
                    ..d
                },
                "timing_cost",
            ),
        ];
        for (s, name) in bad {
            match s.validate().expect_err("invalid") {
                SettingsError::OutOfRange(e) => assert_eq!(e.name, name, "{e}"),
                e => panic!("{name}: expected OutOfRange, got {e}"),
            }
        }
        assert!(d.validate().is_ok());
    }
}
