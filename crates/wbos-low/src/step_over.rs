//! The step-over reflex of the swing foot: when the swing foot runs into something that is not a place to
//! land (a contact whose force pushes the foot back against its swing: the face of an unknown step), it
//! backs off, re-lifts `lift` above the height where it was stopped, moves over to the landing
//! point and descends onto it ([`StepOverKind::Over`]), within the time left until
//! [`StepOverSettings::max_delay`] after the step's nominal end (landing late lets the CoM run on over the
//! stance foot), but not faster than [`StepOverSettings::min_duration`] (a violent swing unloads the stance
//! foot) nor slower than [`StepOverSettings::duration`]. When even the fastest one would end too late, it
//! lands short instead, just in front of the face ([`StepOverKind::Short`]), and the next swing, which starts
//! closer to the face and meets it early, steps over. Nothing about the obstacle is known beforehand; the
//! swing learns it from its own contact ([`crate::swing_contact`] decides what is an obstruction). Where it was stopped tells the
//! swing where the face is: the landing point is moved forward, along the swing's direction, to at least
//! [`StepOverSettings::foothold_margin`] beyond the stopped foot, so that the foot lands on the top and not on
//! its edge (the planner does not know the step, so its foothold may fall anywhere near the edge).
//!
//! With `σ = τ / T_o` (τ the time since the obstruction, `T_o` the step-over's duration) and the
//! minimum-jerk blend `s(u) = 10u³ − 15u⁴ + 6u⁵` on the sub-intervals below (0 before, 1 after):
//! - rise, `σ ∈ [0, 0.35]`: `z` from the obstructed height `z_o` to `z_o + lift`; the horizontal point backs
//!   off by `backoff` away from the landing point (so the foot leaves the face it hit);
//! - transfer, `σ ∈ [0.25, 0.75]`: horizontal from the backed-off point to the landing point;
//! - descent, from `σ = 0.65`: `z` down at [`StepOverSettings::descent_speed`] `v_d` (reached with a constant
//!   acceleration over [`DESCENT_RAMP`] s), until `end_depth` below the landing height, then held there, so
//!   that contact (on the obstacle's top, whose height the swing does not know, or on the ground) ends the
//!   swing at a moderate speed.
//!
//! Landing short is the same profile without lift, over [`StepOverSettings::short_duration`], to a landing
//! point `backoff` behind the stopped foot along the swing (the placement's lateral offset kept).
//!
//! A step-over lands later than the nominal step would have. With [`StepOverSettings::replace_lateral`] the
//! caller places the foot once more at the obstruction (Eq. 45) with the time left until the step-over's
//! expected landing ([`StepOverSettings::expected_landing_after`]) and holds that lateral target to the end
//! of the swing. The expected landing takes the unknown top halfway up the lift (module constant
//! `TOP_ESTIMATE`): the top lies between where the foot was stopped and that plus the lift, so the midpoint
//! halves the worst timing error, to `lift / (2 v_d)` (35 ms with the defaults).

use biped_core::Range;
use nalgebra::{Vector2, Vector3};

use crate::error::SettingsError;
use crate::swing::min_jerk;
use crate::tasks::PointTarget;

/// Phase interval of the rise `[σ₀, σ₁]`.
const RISE: (f64, f64) = (0.0, 0.35);
/// Phase interval of the horizontal transfer.
const TRANSFER: (f64, f64) = (0.25, 0.75);
/// Phase at which the descent starts.
const DESCENT_START: f64 = 0.65;
/// Time over which the descent reaches its speed `[s]`.
pub const DESCENT_RAMP: f64 = 0.03;
/// Where [`StepOverSettings::expected_landing_after`] takes the unknown top: this fraction of the lift above
/// the obstructed height. 0.3, 0.5 and 0.7 stepped onto 119, 120 and 120 of the 140 boxes of the obstacle
/// sweep (14 edge positions × 1–10 cm), 0 (the top at the obstructed height: the latest landing) onto 103
/// and 1 onto 118 (docs/robustness.md, "Unknown terrain").
const TOP_ESTIMATE: f64 = 0.5;

/// Settings of the step-over reflex (the scenario table `[swing.step_over]`).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct StepOverSettings {
    /// Re-lift of the foot above the height where it was obstructed `[m]`. Range [0, 0.5]; 0 turns the reflex
    /// off (every contact of the swing foot is a landing, the behaviour before the reflex). Default 0.07 (the
    /// toe hits an unknown face 1–5 cm up; 0.08 and 0.1 stepped onto fewer boxes of the obstacle sweep: the
    /// longer descent lands later).
    pub lift: f64,
    /// Longest duration `T_o` of the step-over reference (rise, transfer, descent) `[s]`. Range [0.05, 2].
    /// Default 0.25.
    pub duration: f64,
    /// Shortest duration of the step-over reference `[s]`. Range [0.05, 2] (at most `duration` in effect).
    /// Default 0.12.
    pub min_duration: f64,
    /// Speed of the descent onto the unknown top `[m/s]`. Range [0.05, 5]. Default 1.0 (the nominal swing
    /// lands at about 0.6 m/s; 0.5 and 0.8 landed later and stepped onto fewer boxes of the obstacle sweep).
    pub descent_speed: f64,
    /// Latest end of a step-over after the step's nominal end `[s]`; an obstruction later in the step lands
    /// short. Range [0, 2]; a large value always steps over. Default 0.06 (a fifth of the step time: the
    /// lateral capture-point offset grows by e^(ωΔt) ≈ 1.24 for Δt = 0.06 s, ω = 3.5 1/s).
    pub max_delay: f64,
    /// Duration of the reference that lands short `[s]`. Range [0.02, 1]. Default 0.1.
    pub short_duration: f64,
    /// Horizontal back-off away from the landing point during the rise `[m]`. Range [0, 0.1]. Default 0.02.
    pub backoff: f64,
    /// A swing-foot contact is an obstruction when its force's component against the swing is tilted more
    /// than this from the vertical `[rad]`. Range (0, π/2). Default 1.1 (63°, tan ≈ 2): a landing's force lies
    /// inside the friction cone (45° for the ground's μ = 1) even when the foot lands still moving (on a low
    /// step early in the swing); a toe against a vertical face pushed back at 3–10× the vertical force in the
    /// closed loop (72–84°).
    pub obstruction_angle: f64,
    /// Within this height of the landing height a contact is an obstruction only when pushed back more than
    /// [`crate::swing_contact::BAND_STEEPNESS`] times its vertical force `[m]`. Range [0, 0.2]. Default 0.015
    /// (contact penetration and the passive foot's tilt are below 1 cm).
    pub landing_band: f64,
    /// Most step-overs in one swing; a contact after them is a landing. Range [0, 10]. Default 3.
    pub max_per_swing: u32,
    /// Least distance of the landing point beyond the stopped foot's task point, along the swing's direction
    /// `[m]`. Range [0, 0.3]. Default 0.08: the toe that hit the face is half a foot (3 cm) ahead of the ankle,
    /// the landing foot's heel half a foot behind it, plus 2 cm so that the heel is clear of the edge.
    pub foothold_margin: f64,
    /// Swings after the obstructed one whose landing keeps clear of the edge the obstruction found (a landing
    /// less than `backoff` in front of the stopped foot or less than `foothold_margin` beyond it, along the
    /// obstructed swing's direction, moves to `foothold_margin` beyond it). Range [0, 10]. Default 2 (the
    /// other foot still has to step up past the same edge).
    pub edge_memory_swings: u32,
    /// Whether the landing point's lateral coordinate (heading frame) is placed once more at the obstruction,
    /// by Eq. 45 with the time left until [`StepOverSettings::expected_landing_after`] instead of the
    /// nominal step's end, and then held for the rest of the swing. Default true: landing late where the
    /// nominal placement aimed leaves the foot laterally short of the capture point, which grew meanwhile,
    /// and the next steps cross (3 cm boxes: stepped onto at 6 of the sweep's 14 edge positions without it,
    /// 13 with it). Only once and only lateral: re-placing at every tick moves the swing leg, which moves the
    /// measured CoM velocity the placement reads (98 of the sweep's 140 boxes laterally, 83 in both axes,
    /// against 120); the forward coordinate is the step-over's own ([`step_over_landing`]).
    pub replace_lateral: bool,
}

impl Default for StepOverSettings {
    fn default() -> Self {
        Self {
            lift: 0.07,
            duration: 0.25,
            min_duration: 0.12,
            descent_speed: 1.0,
            max_delay: 0.06,
            short_duration: 0.1,
            backoff: 0.02,
            obstruction_angle: 1.1,
            landing_band: 0.015,
            max_per_swing: 3,
            foothold_margin: 0.08,
            edge_memory_swings: 2,
            replace_lateral: true,
        }
    }
}

impl StepOverSettings {
    /// Checks the documented ranges.
    ///
    /// # Errors
    /// [`SettingsError::OutOfRange`] naming the first field outside its range.
    pub fn validate(&self) -> Result<(), SettingsError> {
        Range::closed(0.0, 0.5).check("step_over.lift", self.lift)?;
        Range::closed(0.05, 2.0).check("step_over.duration", self.duration)?;
        Range::closed(0.05, 2.0).check("step_over.min_duration", self.min_duration)?;
        Range::closed(0.05, 5.0).check("step_over.descent_speed", self.descent_speed)?;
        Range::closed(0.0, 2.0).check("step_over.max_delay", self.max_delay)?;
        Range::closed(0.02, 1.0).check("step_over.short_duration", self.short_duration)?;
        Range::closed(0.0, 0.1).check("step_over.backoff", self.backoff)?;
        Range::open(0.0, std::f64::consts::FRAC_PI_2)
            .check("step_over.obstruction_angle", self.obstruction_angle)?;
        Range::closed(0.0, 0.2).check("step_over.landing_band", self.landing_band)?;
        Range::closed(0.0, 10.0).check("step_over.max_per_swing", f64::from(self.max_per_swing))?;
        Range::closed(0.0, 0.3).check("step_over.foothold_margin", self.foothold_margin)?;
        Range::closed(0.0, 10.0).check(
            "step_over.edge_memory_swings",
            f64::from(self.edge_memory_swings),
        )?;
        Ok(())
    }

    /// Whether the reflex is on (a positive lift and at least one step-over per swing).
    pub fn enabled(&self) -> bool {
        self.lift > 0.0 && self.max_per_swing > 0
    }

    /// What to do about an obstruction `t_in` `[s]` into a step of nominal duration `nominal` `[s]`: step
    /// over, ending `max_delay` after the nominal end (within `[min_duration, duration]`), or land short when
    /// even `min_duration` ends later.
    pub fn choose(&self, t_in: f64, nominal: f64) -> StepOverKind {
        let left = nominal + self.max_delay - t_in;
        let fastest = self.min_duration.min(self.duration);
        if left >= fastest {
            StepOverKind::Over {
                duration: left.min(self.duration),
            }
        } else {
            StepOverKind::Short
        }
    }

    /// Whether a new obstruction `tau` `[s]` into a step-over of `kind` starts another one: only once an
    /// over-step has finished its rise (contacts while backing off the face, or while landing short, are the
    /// same obstruction).
    pub fn may_restart(&self, kind: StepOverKind, tau: f64) -> bool {
        matches!(kind, StepOverKind::Over { duration } if tau >= RISE.1 * duration)
    }

    /// Expected time from the obstruction to the landing of a step-over of `kind` `[s]`, for a foot stopped
    /// at height `z_obstructed` and a landing height `z_landing` (world frame `[m]`): the descent's start
    /// plus the time [`step_over_target`]'s descent takes to come down to the top, taken `TOP_ESTIMATE` of
    /// the lift above `z_obstructed` when stepping over (its true height is unknown), or to `z_landing`
    /// when landing short.
    pub fn expected_landing_after(
        &self,
        kind: StepOverKind,
        z_obstructed: f64,
        z_landing: f64,
    ) -> f64 {
        let drop = match kind {
            StepOverKind::Over { .. } => (1.0 - TOP_ESTIMATE) * self.lift,
            StepOverKind::Short => (z_obstructed - z_landing).max(0.0),
        };
        DESCENT_START * self.duration_of(kind).max(1e-3) + descent_time(self.descent_speed, drop)
    }

    /// Duration of the reference of `kind` `[s]`.
    pub fn duration_of(&self, kind: StepOverKind) -> f64 {
        match kind {
            StepOverKind::Over { duration } => duration,
            StepOverKind::Short => self.short_duration,
        }
    }
}

/// The two answers to an obstruction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StepOverKind {
    /// Re-lift and step over onto the obstacle's top.
    Over {
        /// Duration of the step-over reference `[s]`.
        duration: f64,
    },
    /// Land just in front of it.
    Short,
}

/// The blend `s` on the phase interval `iv` at phase `sigma`, with its first two derivatives in σ.
fn blend(iv: (f64, f64), sigma: f64) -> (f64, f64, f64) {
    let w = iv.1 - iv.0;
    let (s, ds, dds) = min_jerk((sigma - iv.0) / w);
    (s, ds / w, dds / (w * w))
}

/// A landing `target` `[m]` of a later swing near an edge found by an obstruction at `p_obstructed` (swing
/// direction `dir`): moved to `foothold_margin` beyond it when it lies less than `backoff` in front of it or
/// less than `foothold_margin` beyond it; otherwise unchanged.
pub fn clear_of_edge(
    s: &StepOverSettings,
    p_obstructed: &Vector3<f64>,
    target: &Vector3<f64>,
    dir: &Vector2<f64>,
) -> Vector3<f64> {
    let along = (target.x - p_obstructed.x) * dir.x + (target.y - p_obstructed.y) * dir.y;
    if along > -s.backoff && along < s.foothold_margin {
        let along_only = StepOverKind::Over { duration: 0.0 };
        step_over_landing(s, along_only, p_obstructed, target, dir)
    } else {
        *target
    }
}

/// The landing task point of a step-over of `kind`: `target` `[m]` moved along the swing's horizontal
/// direction `dir` (unit, world frame) until it lies at least [`StepOverSettings::foothold_margin`] beyond
/// `p_obstructed` (over), or at least `backoff` behind it (short).
pub fn step_over_landing(
    s: &StepOverSettings,
    kind: StepOverKind,
    p_obstructed: &Vector3<f64>,
    target: &Vector3<f64>,
    dir: &Vector2<f64>,
) -> Vector3<f64> {
    let along = (target.x - p_obstructed.x) * dir.x + (target.y - p_obstructed.y) * dir.y;
    let shift = match kind {
        StepOverKind::Over { .. } => (s.foothold_margin - along).max(0.0),
        StepOverKind::Short => (-s.backoff - along).min(0.0),
    };
    Vector3::new(target.x + dir.x * shift, target.y + dir.y * shift, target.z)
}

/// How far the descent has gone `u` `[s]` after its start at speed `v` `[m/s]`: distance `[m]`, speed
/// `[m/s]` and acceleration `[m/s²]` (constant acceleration over [`DESCENT_RAMP`], then constant speed).
fn descent(v: f64, u: f64) -> (f64, f64, f64) {
    let a = v / DESCENT_RAMP;
    if u <= 0.0 {
        (0.0, 0.0, 0.0)
    } else if u < DESCENT_RAMP {
        (0.5 * a * u * u, a * u, a)
    } else {
        (v * (u - 0.5 * DESCENT_RAMP), v, 0.0)
    }
}

/// Time the descent at speed `v` `[m/s]` takes to come down by `drop` `[m]` (the inverse of [`descent`]) `[s]`.
fn descent_time(v: f64, drop: f64) -> f64 {
    let ramp_drop = 0.5 * v * DESCENT_RAMP;
    if drop <= ramp_drop {
        (2.0 * drop * DESCENT_RAMP / v).sqrt()
    } else {
        drop / v + 0.5 * DESCENT_RAMP
    }
}

/// Desired swing-foot point `τ` `[s]` after the obstruction at the task point `p_obstructed` (world frame
/// `[m]`) for a step-over of `kind`, toward the landing task point `target` (z = landing height; see
/// [`step_over_landing`]) `[m]`,
/// descending to `end_depth` `[m]` below it; the module docs give the profile. Position, velocity and
/// acceleration are those of the reference for a fixed target (the target may move between ticks, as for
/// the nominal swing).
pub fn step_over_target(
    s: &StepOverSettings,
    kind: StepOverKind,
    end_depth: f64,
    p_obstructed: &Vector3<f64>,
    target: &Vector3<f64>,
    tau: f64,
) -> PointTarget {
    let tt = s.duration_of(kind).max(1e-3);
    let lift = match kind {
        StepOverKind::Over { .. } => s.lift,
        StepOverKind::Short => 0.0,
    };
    let sigma = tau / tt;
    let (k1, k2) = (1.0 / tt, 1.0 / (tt * tt));
    let (r, rd, rdd) = blend(RISE, sigma);
    let (m, md, mdd) = blend(TRANSFER, sigma);

    // Horizontal: back off from the obstruction, then over to the landing point.
    let to_target = Vector3::new(target.x - p_obstructed.x, target.y - p_obstructed.y, 0.0);
    let n = to_target.norm();
    let back = if n > 1e-9 {
        to_target * (-s.backoff / n)
    } else {
        Vector3::zeros()
    };
    let transfer = to_target - back;
    let mut pos = p_obstructed + back * r + transfer * m;
    let mut vel = (back * rd + transfer * md) * k1;
    let mut acc = (back * rdd + transfer * mdd) * k2;

    // Vertical: up by the lift, then down at the descent speed to end_depth below the landing height.
    let (z_over, z_end) = (p_obstructed.z + lift, target.z - end_depth);
    let (drop, v_drop, a_drop) = descent(s.descent_speed, tau - DESCENT_START * tt);
    pos.z = p_obstructed.z + lift * r - drop;
    vel.z = lift * rd * k1 - v_drop;
    acc.z = lift * rdd * k2 - a_drop;
    if pos.z < z_end && z_end < z_over {
        pos.z = z_end;
        vel.z = 0.0;
        acc.z = 0.0;
    }
    PointTarget { pos, vel, acc }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn settings() -> StepOverSettings {
        StepOverSettings::default()
    }

    /// The default settings' step-over (its full duration, end depth 3 cm) from `p_o` to `target` at `tau`
    /// `[s]` after the obstruction.
    fn over(p_o: &Vector3<f64>, target: &Vector3<f64>, tau: f64) -> PointTarget {
        let s = settings();
        let kind = StepOverKind::Over {
            duration: s.duration,
        };
        step_over_target(&s, kind, 0.03, p_o, target, tau)
    }

    /// The expected landing is where the reference itself comes down to the estimated top: stepping over,
    /// the reference's height at `expected_landing_after` is the obstructed height plus `TOP_ESTIMATE` of
    /// the lift; landing short, it is the landing height (a drop longer than the ramp's and one within it,
    /// 1 cm and 1 mm). Two routes to the same time (the inverse of the descent here, the reference's
    /// forward profile there), so 1e-12 m covers the rounding.
    #[test]
    fn expected_landing_is_where_the_reference_reaches_the_estimated_top() {
        let s = settings();
        let (p_o, target) = (Vector3::new(0.1, 0.0, 0.03), Vector3::new(0.2, 0.0, 0.0));
        for duration in [s.min_duration, s.duration] {
            let kind = StepOverKind::Over { duration };
            let t = s.expected_landing_after(kind, p_o.z, target.z);
            let z = step_over_target(&s, kind, 0.03, &p_o, &target, t).pos.z;
            assert!(
                (z - (p_o.z + TOP_ESTIMATE * s.lift)).abs() < 1e-12,
                "{duration}: {z}"
            );
        }
        for drop in [0.01, 0.001] {
            let p_o = Vector3::new(0.1, 0.0, drop);
            let t = s.expected_landing_after(StepOverKind::Short, p_o.z, 0.0);
            let z = step_over_target(&s, StepOverKind::Short, 0.03, &p_o, &target, t)
                .pos
                .z;
            assert!(z.abs() < 1e-12, "drop {drop}: {z}");
        }
    }

    /// The estimate lies strictly between the earliest landing (the top a full lift above the obstructed
    /// height: at the descent's start) and the latest (the top at the obstructed height: a full lift of
    /// descent).
    #[test]
    fn expected_landing_lies_between_the_extreme_tops() {
        let s = settings();
        let kind = StepOverKind::Over {
            duration: s.duration,
        };
        let t = s.expected_landing_after(kind, 0.03, 0.0);
        let start = DESCENT_START * s.duration;
        let (earliest, latest) = (start, start + descent_time(s.descent_speed, s.lift));
        assert!(earliest < t && t < latest, "{earliest} < {t} < {latest}");
    }

    /// The reference starts at the obstruction at rest, is `lift` higher and backed off at the end of the
    /// rise, is over the landing point at `lift` above the obstruction at the end of the transfer, and ends
    /// `end_depth` below the landing height at rest. 1e-12 covers the rounding of the polynomials.
    #[test]
    fn the_step_over_rises_transfers_and_descends_onto_the_landing_point() {
        let s = settings();
        let p_o = Vector3::new(1.0, -0.1, 0.05);
        let target = Vector3::new(1.1, -0.1, 0.01);
        let at = |sigma: f64| over(&p_o, &target, sigma * s.duration);
        let start = at(0.0);
        assert!(
            (start.pos - p_o).norm() < 1e-12 && start.vel.norm() < 1e-12,
            "{start:?}"
        );
        // End of the transfer's start (σ = 0.25): only the back-off has happened horizontally.
        let risen = at(0.25);
        assert!(
            risen.pos.x < p_o.x && risen.pos.x > p_o.x - s.backoff,
            "{risen:?}"
        );
        let over = at(DESCENT_START);
        assert!(
            (over.pos.z - (p_o.z + s.lift)).abs() < 1e-12,
            "at the apex when the descent starts: {over:?}"
        );
        // The transfer is 84 % done then (min-jerk at u = 0.8), and done at σ = 0.75.
        assert!((over.pos.x - target.x).abs() < 0.2 * 0.12, "{over:?}");
        assert!((at(0.75).pos.x - target.x).abs() < 1e-12);
        // Descending at the set speed once the ramp is over.
        let later = at(DESCENT_START + 2.0 * DESCENT_RAMP / s.duration);
        assert!((later.vel.z + s.descent_speed).abs() < 1e-12, "{later:?}");
        for sigma in [20.0, 30.0] {
            let end = at(sigma);
            assert!(
                (end.pos - Vector3::new(target.x, target.y, target.z - 0.03)).norm() < 1e-12
                    && end.vel.norm() < 1e-12,
                "σ = {sigma}: {end:?}"
            );
        }
    }

    /// While the foot is still short of the obstruction's face horizontally (σ ≤ 0.35, the rise), it is
    /// never ahead of where it was stopped: it cannot run into the face again before it is `lift` higher.
    #[test]
    fn the_foot_does_not_move_toward_the_face_before_it_has_risen() {
        let s = settings();
        let p_o = Vector3::new(1.0, 0.1, 0.02);
        let target = Vector3::new(1.3, 0.1, 0.01);
        for i in 0..=35 {
            let tau = f64::from(i) / 100.0 * s.duration;
            let p = over(&p_o, &target, tau).pos;
            assert!(
                p.x <= p_o.x + 1e-12,
                "σ = {}: x = {}",
                f64::from(i) / 100.0,
                p.x
            );
        }
        let p = over(&p_o, &target, 0.35 * s.duration).pos;
        assert!(
            p.z > p_o.z + 0.95 * s.lift,
            "risen by 95 % of the lift: {p:?}"
        );
    }

    /// Velocity and acceleration are the derivatives of the position (central differences, h = 1e-6 s; the
    /// tolerances cover their O(h²) error and rounding at accelerations of ~100 m/s²).
    #[test]
    fn derivatives_match_finite_differences() {
        let s = settings();
        let p_o = Vector3::new(0.3, 0.05, 0.04);
        let target = Vector3::new(0.5, 0.1, 0.0);
        for sigma in [0.1, 0.3, 0.5, 0.72, 0.9, 1.1] {
            let (t, h) = (sigma * s.duration, 1e-6);
            let m = over(&p_o, &target, t - h);
            let c = over(&p_o, &target, t);
            let p = over(&p_o, &target, t + h);
            let v_fd = (p.pos - m.pos) / (2.0 * h);
            let a_fd = (p.vel - m.vel) / (2.0 * h);
            assert!(
                (v_fd - c.vel).norm() < 1e-5,
                "σ={sigma}: v {} vs {v_fd}",
                c.vel
            );
            assert!(
                (a_fd - c.acc).norm() < 1e-3,
                "σ={sigma}: a {} vs {a_fd}",
                c.acc
            );
        }
    }

    /// A landing point closer than the margin beyond the stopped foot is moved forward along the swing to the
    /// margin, its lateral offset and height kept; one already beyond it is kept as it is.
    #[test]
    fn the_landing_moves_beyond_the_edge_by_the_margin() {
        let s = settings();
        let p_o = Vector3::new(1.0, 0.1, 0.04);
        let dir = Vector2::new(1.0, 0.0);
        let over = StepOverKind::Over {
            duration: s.duration,
        };
        let near = step_over_landing(&s, over, &p_o, &Vector3::new(1.03, 0.12, 0.01), &dir);
        assert!(
            (near - Vector3::new(1.0 + s.foothold_margin, 0.12, 0.01)).norm() < 1e-12,
            "{near}"
        );
        let far = Vector3::new(1.2, 0.12, 0.01);
        assert_eq!(step_over_landing(&s, over, &p_o, &far, &dir), far);
        let diag = Vector2::new(1.0, 1.0).normalize();
        let moved = step_over_landing(&s, over, &p_o, &Vector3::new(1.0, 0.1, 0.0), &diag);
        assert!(
            (moved.x - 1.0 - s.foothold_margin * diag.x).abs() < 1e-12,
            "{moved}"
        );
        // Landing short: `backoff` behind the stopped foot, the lateral offset kept.
        let short = step_over_landing(&s, StepOverKind::Short, &p_o, &far, &dir);
        assert!(
            (short - Vector3::new(1.0 - s.backoff, 0.12, 0.01)).norm() < 1e-12,
            "{short}"
        );
    }

    /// Later swings keep clear of the edge: a landing just in front of it or on it moves beyond it by the
    /// margin, one well in front of it or well beyond it stays.
    #[test]
    fn later_landings_keep_clear_of_the_edge() {
        let s = settings();
        let p_o = Vector3::new(1.0, 0.1, 0.04);
        let dir = Vector2::new(1.0, 0.0);
        for x in [0.99, 1.0, 1.05] {
            let moved = clear_of_edge(&s, &p_o, &Vector3::new(x, -0.1, 0.08), &dir);
            assert!(
                (moved.x - 1.0 - s.foothold_margin).abs() < 1e-12 && moved.y == -0.1,
                "{x}: {moved}"
            );
        }
        for x in [1.0 - s.backoff - 0.01, 1.0 + s.foothold_margin + 0.01] {
            let t = Vector3::new(x, -0.1, 0.0);
            assert_eq!(clear_of_edge(&s, &p_o, &t, &dir), t);
        }
        // Restarts: not while backing off or landing short, yes once risen.
        assert!(!s.may_restart(
            StepOverKind::Over {
                duration: s.duration
            },
            0.3 * s.duration
        ));
        assert!(s.may_restart(
            StepOverKind::Over {
                duration: s.duration
            },
            0.4 * s.duration
        ));
        assert!(!s.may_restart(StepOverKind::Short, 10.0));
    }

    /// An early obstruction steps over in the longest duration, a later one faster so as to end `max_delay`
    /// after the nominal end, and one too late even for the shortest duration lands short, without lift.
    #[test]
    fn late_obstructions_step_over_faster_or_land_short() {
        let s = settings();
        let t = 0.33;
        let over = |d: f64| StepOverKind::Over { duration: d };
        assert_eq!(s.choose(0.0, t), over(s.duration));
        let late = t + s.max_delay - s.min_duration - 0.01;
        match s.choose(late, t) {
            StepOverKind::Over { duration } => {
                // 1e-12: the rounding of the sum.
                assert!(
                    (duration - s.min_duration - 0.01).abs() < 1e-12,
                    "{duration}"
                )
            }
            k => panic!("{k:?}"),
        }
        assert_eq!(s.choose(late + 0.02, t), StepOverKind::Short);
        let p_o = Vector3::new(1.0, 0.1, 0.04);
        let land = Vector3::new(0.98, 0.1, 0.01);
        let k = StepOverKind::Short;
        let mid = step_over_target(&s, k, 0.03, &p_o, &land, 0.3 * s.short_duration);
        assert!(mid.pos.z <= p_o.z + 1e-12, "no lift: {mid:?}");
        let end = step_over_target(&s, k, 0.03, &p_o, &land, 10.0 * s.short_duration);
        assert!(
            (end.pos - Vector3::new(0.98, 0.1, 0.01 - 0.03)).norm() < 1e-12,
            "{end:?}"
        );
    }

    #[test]
    fn settings_outside_their_ranges_are_named() {
        assert!(settings().validate().is_ok());
        let cases = [
            (
                "step_over.lift",
                StepOverSettings {
                    lift: -0.01,
                    ..settings()
                },
            ),
            (
                "step_over.duration",
                StepOverSettings {
                    duration: 0.0,
                    ..settings()
                },
            ),
            (
                "step_over.min_duration",
                StepOverSettings {
                    min_duration: 3.0,
                    ..settings()
                },
            ),
            (
                "step_over.descent_speed",
                StepOverSettings {
                    descent_speed: 0.0,
                    ..settings()
                },
            ),
            (
                "step_over.max_delay",
                StepOverSettings {
                    max_delay: -1.0,
                    ..settings()
                },
            ),
            (
                "step_over.short_duration",
                StepOverSettings {
                    short_duration: 0.0,
                    ..settings()
                },
            ),
            (
                "step_over.backoff",
                StepOverSettings {
                    backoff: f64::NAN,
                    ..settings()
                },
            ),
            (
                "step_over.obstruction_angle",
                StepOverSettings {
                    obstruction_angle: std::f64::consts::FRAC_PI_2,
                    ..settings()
                },
            ),
            (
                "step_over.landing_band",
                StepOverSettings {
                    landing_band: 0.3,
                    ..settings()
                },
            ),
            (
                "step_over.max_per_swing",
                StepOverSettings {
                    max_per_swing: 11,
                    ..settings()
                },
            ),
            (
                "step_over.foothold_margin",
                StepOverSettings {
                    foothold_margin: -0.1,
                    ..settings()
                },
            ),
            (
                "step_over.edge_memory_swings",
                StepOverSettings {
                    edge_memory_swings: 11,
                    ..settings()
                },
            ),
        ];
        for (name, bad) in cases {
            let e = bad.validate().expect_err(name);
            assert!(e.to_string().contains(name), "{name}: {e}");
        }
        assert!(
            !StepOverSettings {
                lift: 0.0,
                ..settings()
            }
            .enabled()
        );
        assert!(
            !StepOverSettings {
                max_per_swing: 0,
                ..settings()
            }
            .enabled()
        );
    }
}
