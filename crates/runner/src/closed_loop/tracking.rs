//! Tracking the plan across steps: the integral of the touchdown errors that the foot placement adds to the
//! planned foothold, replanning from the robot's state at touchdowns, and the trace of every plan followed
//! (docs/architecture.md, "Tracking the plan" and "Replanning").

use nalgebra::{Vector2, Vector3};

use super::{ClosedLoop, Phase};
use crate::gait::Foot;
use crate::plan::StepPlan;
use crate::record::ReplanRecord;

/// A plan the loop followed, for the report: when it was made, its path and its planned footholds.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanTrace {
    /// Time the plan was made [s] (0 for the first plan).
    pub t: f64,
    /// The planned path with its arcs, sampled every 5 cm [m]; empty for stepping in place.
    pub path: Vec<[f64; 2]>,
    /// The planned footholds (without the stepping in place after the end) [m].
    pub footholds: Vec<[f64; 2]>,
    /// The planned CoM path [m].
    pub com: Vec<[f64; 2]>,
}

impl PlanTrace {
    pub(super) fn of(t: f64, p: &StepPlan) -> Self {
        Self {
            t,
            path: p
                .walk_plan
                .as_ref()
                .map(|w| planner_high::Path::new(w.segments.clone()).sample(0.05))
                .unwrap_or_default(),
            footholds: p.footholds[..p.planned].to_vec(),
            com: p.com.clone(),
        }
    }
}

impl ClosedLoop {
    /// Integral action on the touchdown error at the end of step `k` (landing on `planned`):
    /// `β ← β + κ (touchdown − planned)` in the heading frame of the step, `|β| ≤ 0.1 m`. The placement aims at
    /// `planned + β`; this removes the steady offset an unmodelled per-step bias leaves (docs/architecture.md).
    pub(super) fn learn_foot_bias(&mut self, k: usize, td: [f64; 2], planned: [f64; 2]) {
        let kappa = self.scenario.walking.foothold_integral_gain;
        if kappa <= 0.0 {
            return;
        }
        let h = self.plan.heading(k);
        let (ch, sh) = (h.cos(), h.sin());
        let (ex, ey) = (td[0] - planned[0], td[1] - planned[1]);
        let e = Vector2::new(ch * ex + sh * ey, -sh * ex + ch * ey);
        let b = &mut self.foot_bias;
        *b += e * kappa;
        let n = b.norm();
        if n > 0.1 {
            *b *= 0.1 / n;
        }
    }

    /// At the touchdown that starts step `k` on `stance`: replans from the robot's stance foot and CoM when
    /// either has drifted beyond the scenario's `[replan]` thresholds from the plan. Returns whether a new
    /// plan is followed (step 0 of it is the current step).
    pub(super) fn maybe_replan(
        &mut self,
        t: f64,
        stance: Foot,
        k: usize,
        p_feet: &[Vector3<f64>; 2],
        c: &Vector3<f64>,
        c_dot: &Vector3<f64>,
    ) -> bool {
        let rp = &self.scenario.replan;
        let Some(route) = &self.route else {
            return false;
        };
        if !rp.enabled
            || k + rp.min_steps_left as usize >= self.plan.planned
            || t - self.last_replan_t < rp.min_interval_s
        {
            return false;
        }
        let ps = p_feet[stance.index()];
        let Some(&f) = self.plan.footholds.get(k) else {
            return false;
        };
        let stance_error_m = (ps.x - f[0]).hypot(ps.y - f[1]);
        let com_error_m = self
            .plan
            .com_at_foothold(k)
            .map_or(0.0, |p| (c.x - p[0]).hypot(c.y - p[1]));
        if stance_error_m <= rp.stance_foot_m && com_error_m <= rp.com_m {
            return false;
        }
        self.last_replan_t = t;
        let heading = self.plan.heading(k);
        match route.replan(
            stance == Foot::Left,
            [ps.x, ps.y],
            [c.x, c_dot.x, 0.0],
            [c.y, c_dot.y, 0.0],
            0.0,
            heading,
        ) {
            Ok(plan) => {
                self.replans.push(ReplanRecord {
                    t,
                    stance_error_m,
                    com_error_m,
                    ok: true,
                    error: None,
                });
                self.plan = plan;
                self.plans.push(PlanTrace::of(t, &self.plan));
                if let Phase::Single { k, .. } = &mut self.phase {
                    *k = 0;
                }
                true
            }
            Err(e) => {
                self.replans.push(ReplanRecord {
                    t,
                    stance_error_m,
                    com_error_m,
                    ok: false,
                    error: Some(e.to_string()),
                });
                false
            }
        }
    }
}
