//! The plan step by step: [`WalkPlan::step`] hands out each step ready to use — stance foothold, landing
//! foothold, heading, nominal start time and end-of-step capture point — and goes on stepping in place on
//! the last two footholds past the end of the plan.
//!
//! Step `k` stands on foothold `k` and lands the other foot on foothold `k + 1`. The heading of step `k` is
//! the direction from midpoint `k` to midpoint `k + 1` (Eq. 5); where a step does not move the midpoint
//! (stepping in place, the end of a walk), it keeps the last heading with motion, or the plan's start heading.
//!
//! The nominal end-of-step capture points are those of the LIPM of the plan (ω = √(g / z_c), steps of the
//! plan's step time T): `ξ*_k = p*_{k+1} + e^{−ωT} (ξ*_{k+1} − p*_{k+1})` backward from the robot at rest
//! between its feet, here at the end of the stepping in place that follows the plan (so the capture points of
//! the planned steps are those of a walk that goes on stepping in place, not of one that stops).

use biped_core::Side;

use crate::Point2;
use crate::walkplan::{Foothold, WalkPlan};

/// Steps of stepping in place after the planned footholds over which the capture-point recursion starts
/// (from the midpoint of the last two footholds). The recursion contracts by e^{−ωT} per step (0.31 for the
/// paper's robot), so after this many steps its start is far below rounding: the capture points of every
/// step are those of stepping in place forever.
const IN_PLACE_STEPS: usize = 400;

/// One step of a plan, ready to use: what the foot placement and the swing need.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlannedStep {
    /// Index of the step in the plan.
    pub k: usize,
    /// The stance foot of the step (it stands on `p_world_stance`); the other foot swings.
    pub stance: Side,
    /// Foothold `k`, where the stance foot stands, world frame `[m]`.
    pub p_world_stance: Point2,
    /// Foothold `k + 1`, where the swinging foot lands, world frame `[m]`.
    pub p_world_foothold: Point2,
    /// Heading of the step `[rad]` (midpoint direction, Eq. 5).
    pub heading: f64,
    /// Length of the step along its heading, foothold `k` to `k + 1` `[m]` (0 in place, up to the lateral
    /// rounding of the heading).
    pub step_length: f64,
    /// Nominal start time of the step (touchdown of foothold `k`), plan time `[s]`.
    pub t_start: f64,
    /// Nominal capture point at the end of the step, world frame `[m]`.
    pub xi_end: Point2,
    /// Whether foothold `k + 1` is one of the plan's footholds (false: stepping in place past the end).
    pub planned: bool,
}

fn mid(a: Point2, b: Point2) -> Point2 {
    [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])]
}

impl WalkPlan {
    /// Step `k` of the plan; past the last planned foothold the robot steps in place on the last two.
    /// A plan with fewer than two footholds has no steps: it stands on its only foothold (or the origin).
    pub fn step(&self, k: usize) -> PlannedStep {
        let n = self.footsteps.len();
        let heading = self.heading(k);
        let stance = self.foothold_at(k);
        let land = self.foothold_at(k + 1);
        let (dx, dy) = (land.x - stance.x, land.y - stance.y);
        PlannedStep {
            k,
            stance: stance.side,
            p_world_stance: stance.p_world(),
            p_world_foothold: land.p_world(),
            heading,
            step_length: dx * heading.cos() + dy * heading.sin(),
            t_start: stance.t,
            xi_end: self.xi_end_of(k),
            planned: k + 1 < n,
        }
    }

    /// Number of planned footholds (the first is the stance foot of step 0).
    pub fn planned_footholds(&self) -> usize {
        self.footsteps.len()
    }

    /// Heading `[rad]` of step `k` (the last heading with motion past the end).
    pub fn heading(&self, k: usize) -> f64 {
        self.headings
            .get(k)
            .or(self.headings.last())
            .copied()
            .unwrap_or(self.start_heading)
    }

    /// The planned CoM `[m]` at the planned touchdown of foothold `k` (`None` past the planned footholds).
    pub fn com_at_foothold(&self, k: usize) -> Option<Point2> {
        let f = self.footsteps.get(k)?;
        let c = self.com_at(f.t)?;
        Some([c.x, c.y])
    }

    /// This plan with another start heading `[rad]` (the heading before the first step and of steps that do
    /// not move); the step headings are worked out again.
    pub fn with_start_heading(mut self, yaw: f64) -> Self {
        self.start_heading = yaw;
        self.derive_steps();
        self
    }

    /// Foothold `k`, extended past the plan by stepping in place on the last two (alternating).
    fn foothold_at(&self, k: usize) -> Foothold {
        let n = self.footsteps.len();
        match n {
            0 => Foothold {
                x: 0.0,
                y: 0.0,
                side: Side::Left,
                t: 0.0,
                s: 0.0,
            },
            1 => self.footsteps[0],
            _ if k < n => self.footsteps[k],
            _ => {
                let j = n - 2 + (k - n) % 2;
                let last_t = self.footsteps[n - 1].t;
                Foothold {
                    t: last_t + (k + 1 - n) as f64 * self.step_time,
                    ..self.footsteps[j]
                }
            }
        }
    }

    fn xi_end_of(&self, k: usize) -> Point2 {
        let m = self.xi_end.len();
        if m == 0 {
            return self.foothold_at(k + 1).p_world();
        }
        if k < m {
            return self.xi_end[k];
        }
        // Past the stored steps: the stepping-in-place cycle of the same parity.
        let j = m - 2 + (k - m) % 2;
        self.xi_end[j]
    }

    /// Works out the headings and nominal end-of-step capture points of the steps (called when the plan is
    /// made and when its start heading changes).
    pub(crate) fn derive_steps(&mut self) {
        let n = self.footsteps.len();
        let f: Vec<Point2> = self.footsteps.iter().map(Foothold::p_world).collect();
        let mut headings = Vec::with_capacity(n);
        let mut last = self.start_heading;
        for k in 0..n {
            if k + 2 < n {
                let m0 = mid(f[k], f[k + 1]);
                let m1 = mid(f[k + 1], f[k + 2]);
                let (dx, dy) = (m1[0] - m0[0], m1[1] - m0[1]);
                if dx.hypot(dy) >= 1e-6 {
                    last = dy.atan2(dx);
                }
            }
            headings.push(last);
        }
        self.headings = headings;
        self.xi_end = if n < 2 {
            Vec::new()
        } else {
            // The planned footholds, then IN_PLACE_STEPS steps in place; keep the planned steps and the first
            // two in place (one of each parity), which the recursion has made the stepping-in-place cycle.
            let omega = (self.gravity / self.com_height).sqrt();
            let total = n + IN_PLACE_STEPS;
            let p = |j: usize| -> Point2 { if j < n { f[j] } else { f[n - 2 + (j - n) % 2] } };
            let xi = end_of_step_capture_points_by(total, p, omega, self.step_time);
            xi[..(n + 1).min(xi.len())].to_vec()
        };
    }
}

/// The nominal end-of-step capture points `ξ*_0 … ξ*_{n−2}` of the footholds `p(0) … p(n−1)` (step `k` stands
/// on `p(k)` and lands on `p(k + 1)`), for steps of duration `step_time` `[s]` of a pendulum with `omega`
/// `[1/s]`: `ξ*_{n−2}` = the midpoint of the last two footholds, `ξ*_k = p_{k+1} + e^{−ωT} (ξ*_{k+1} − p_{k+1})`.
/// Returns `n − 1` points (none for fewer than two footholds).
pub fn end_of_step_capture_points(footholds: &[Point2], omega: f64, step_time: f64) -> Vec<Point2> {
    end_of_step_capture_points_by(footholds.len(), |j| footholds[j], omega, step_time)
}

fn end_of_step_capture_points_by(
    n: usize,
    p: impl Fn(usize) -> Point2,
    omega: f64,
    step_time: f64,
) -> Vec<Point2> {
    if n < 2 {
        return Vec::new();
    }
    let decay = (-omega * step_time).exp();
    let mut xi = vec![[0.0; 2]; n - 1];
    let (a, b) = (p(n - 2), p(n - 1));
    xi[n - 2] = [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])];
    for k in (0..n - 2).rev() {
        let q = p(k + 1);
        xi[k] = [
            q[0] + (xi[k + 1][0] - q[0]) * decay,
            q[1] + (xi[k + 1][1] - q[1]) * decay,
        ];
    }
    xi
}

#[cfg(test)]
mod tests {
    use super::*;
    use biped_core::GRAVITY;

    const T: f64 = 0.35;
    const Z: f64 = 0.79;
    const L: f64 = 0.2;
    const D: f64 = 0.1;

    fn omega() -> f64 {
        (GRAVITY / Z).sqrt()
    }

    /// Two routes to the nominal capture point of a periodic straight gait: the backward recursion, far from
    /// the plan's end (the terminal condition has decayed by E^{-30} ≈ 1e-15), against the closed-form
    /// periodic offsets ℓ/(E − 1) ahead of and 2d/(E + 1) inside the landing foot. Tolerance: rounding.
    #[test]
    fn end_of_step_capture_points_match_the_periodic_offsets() {
        let plan: Vec<Point2> = (0..40)
            .map(|j| [j as f64 * L, if j % 2 == 0 { D } else { -D }])
            .collect();
        let xi = end_of_step_capture_points(&plan, omega(), T);
        assert_eq!(xi.len(), 39);
        let e = (omega() * T).exp();
        for k in 0..8 {
            let land = plan[k + 1];
            let inside = -land[1].signum() * 2.0 * D / (e + 1.0);
            let expected = [land[0] + L / (e - 1.0), land[1] + inside];
            let err = (xi[k][0] - expected[0]).hypot(xi[k][1] - expected[1]);
            assert!(
                err < 1e-12,
                "step {k}: recursion {:?} vs periodic {expected:?}",
                xi[k]
            );
        }
        let last = mid(plan[38], plan[39]);
        assert_eq!(xi[38], last, "ends between the last feet");
        assert!(end_of_step_capture_points(&plan[..1], omega(), T).is_empty());
    }

    fn in_place() -> WalkPlan {
        WalkPlan::stepping_in_place(
            [([0.0, D], Side::Left), ([0.0, -D], Side::Right)],
            [0.0, 0.0],
            0.3,
            T,
            Z,
            GRAVITY,
        )
    }

    /// Stepping in place: the steps alternate the two feet forever, keep the start heading, and the nominal
    /// capture point of each step lies 2d/(E + 1) inside the landing foot (the periodic lateral gait).
    /// Tolerance: rounding.
    #[test]
    fn stepping_in_place_alternates_and_has_the_periodic_capture_points() {
        let plan = in_place();
        let e = (omega() * T).exp();
        for k in 0..60 {
            let s = plan.step(k);
            let want_stance = if k % 2 == 0 { Side::Left } else { Side::Right };
            assert_eq!(s.stance, want_stance, "step {k}");
            assert_eq!(s.heading, 0.3, "step {k}");
            assert_eq!(s.planned, k == 0);
            let land = s.p_world_foothold;
            assert_eq!(land[1], if k % 2 == 0 { -D } else { D });
            let want = land[1] - land[1].signum() * 2.0 * D / (e + 1.0);
            assert!(
                (s.xi_end[1] - want).abs() < 1e-12 && s.xi_end[0].abs() < 1e-12,
                "step {k}: {:?}, expected y {want}",
                s.xi_end
            );
            assert!(
                (s.t_start - k as f64 * T).abs() < 1e-9,
                "step {k} starts at {}",
                s.t_start
            );
        }
    }

    /// The plan's headings follow the midpoints (Eq. 5) and hold at the end; past the end the steps go on in
    /// place on the last two footholds, and the capture points there are the stepping-in-place cycle (a fixed
    /// point of the recursion, to rounding).
    #[test]
    fn headings_follow_the_midpoints_and_hold_at_the_end() {
        let f = [[0.0, 0.1], [0.1, -0.1], [0.2, 0.1], [0.3, -0.1], [0.3, 0.1]];
        let mut plan = in_place();
        plan.footsteps = f
            .iter()
            .enumerate()
            .map(|(k, p)| Foothold {
                x: p[0],
                y: p[1],
                side: if k % 2 == 0 { Side::Left } else { Side::Right },
                t: k as f64 * T,
                s: 0.0,
            })
            .collect();
        let plan = plan.with_start_heading(1.0);
        assert!(
            plan.step(0).heading.abs() < 1e-12,
            "east: {}",
            plan.step(0).heading
        );
        let last = plan.step(4).heading;
        assert_eq!(
            last,
            plan.step(2).heading,
            "the last steps hold the heading"
        );
        assert_eq!(plan.step(5).p_world_foothold, f[4]);
        assert_eq!(plan.step(5).p_world_stance, f[3]);
        assert_eq!(plan.step(6).p_world_foothold, f[3]);
        assert!(!plan.step(4).planned && plan.step(3).planned);
        let decay = (-omega() * T).exp();
        for k in 6..12 {
            let (a, b) = (plan.step(k), plan.step(k + 1));
            let q = a.p_world_foothold;
            let rec = [
                q[0] + (b.xi_end[0] - q[0]) * decay,
                q[1] + (b.xi_end[1] - q[1]) * decay,
            ];
            let err = (rec[0] - a.xi_end[0]).hypot(rec[1] - a.xi_end[1]);
            assert!(err < 1e-15, "step {k}: {:?} vs recursion {rec:?}", a.xi_end);
        }
    }
}
