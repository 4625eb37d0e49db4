//! Tracking the plan across steps: what happens at the gait's events — the step record, the integral of the
//! touchdown errors, the next step's orbit and swing, replanning from the robot's state — and the trace of
//! every plan followed (docs/architecture.md, "Tracking the plan" and "Replanning").

use biped_core::Side;
use biped_sim::Plant;
use planner_high::WalkPlan;
use wbos_low::GaitEvent;

use super::ClosedLoop;
use crate::record::{ReplanRecord, StepRecord};
use crate::stages::Kinematics;

/// A plan the loop followed, for the report: when it was made, its path and its planned footholds.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanTrace {
    /// Time the plan was made `[s]` (0 for the first plan).
    pub t: f64,
    /// The planned path with its arcs, sampled every 5 cm `[m]`; empty for stepping in place.
    pub path: Vec<[f64; 2]>,
    /// The planned footholds (without the stepping in place after the end) `[m]`.
    pub footholds: Vec<[f64; 2]>,
    /// The planned CoM path `[m]`.
    pub com: Vec<[f64; 2]>,
}

impl PlanTrace {
    pub(super) fn of(t: f64, p: &WalkPlan) -> Self {
        Self {
            t,
            path: if p.segments.is_empty() {
                Vec::new()
            } else {
                planner_high::Path::new(p.segments.clone()).sample(0.05)
            },
            footholds: p.footsteps.iter().map(|f| f.p_world()).collect(),
            com: p.com.iter().map(|c| [c.x, c.y]).collect(),
        }
    }
}

impl<P: Plant> ClosedLoop<P> {
    /// Acts on the gait's event of this tick; returns whether a new plan is followed.
    pub(super) fn on_gait_event(&mut self, event: GaitEvent, kin: &Kinematics) -> bool {
        match event {
            GaitEvent::None => false,
            GaitEvent::FirstStep { stance } => {
                self.start_step(stance, kin);
                false
            }
            GaitEvent::Touchdown {
                side,
                k,
                t_start,
                t_end,
            } => {
                self.record_touchdown(side, k, t_start, t_end, kin);
                self.start_step(side, kin);
                self.maybe_replan(t_end, side, k + 1, kin)
            }
        }
    }

    fn start_step(&mut self, stance: Side, kin: &Kinematics) {
        let heading = self.plan.heading(self.gait.step_index());
        self.height.start_step(stance, kin, heading);
        self.targets.start_step(stance, kin);
    }

    /// The record of step `k`, which `side` ended by touching down, and the touchdown error's integral.
    fn record_touchdown(
        &mut self,
        side: Side,
        k: usize,
        t_start: f64,
        t_end: f64,
        kin: &Kinematics,
    ) {
        let step = self.plan.step(k);
        let planned = step.p_world_foothold;
        let p = kin.foot(side);
        let td = [p.x, p.y];
        let (in_free_space, clearance_m) = match &self.route {
            Some(r) if r.has_map => (
                Some(r.inflated().is_free_world(td)),
                Some(r.inflated().clearance_world(td)),
            ),
            _ => (None, None),
        };
        self.targets.learn_foot_bias(step.heading, td, planned);
        self.steps.push(StepRecord {
            swing: side,
            t_start,
            t_end,
            p_world_touchdown: td,
            p_world_target: self.targets.landing_target(),
            p_world_planned: planned,
            heading_rad: step.heading,
            in_free_space,
            clearance_m,
        });
    }

    /// At the touchdown that starts step `k` on `stance`: replans from the robot's stance foot and CoM when
    /// either has drifted beyond the scenario's `[replan]` thresholds from the plan. Returns whether a new
    /// plan is followed (step 0 of it is the current step).
    fn maybe_replan(&mut self, t: f64, stance: Side, k: usize, kin: &Kinematics) -> bool {
        let rp = &self.scenario.replan;
        let Some(route) = &self.route else {
            return false;
        };
        if !rp.enabled
            || k + rp.min_steps_left as usize >= self.plan.planned_footholds()
            || t - self.last_replan_t < rp.min_interval_s
        {
            return false;
        }
        let (ps, c, c_dot) = (kin.foot(stance), kin.com, kin.com_vel);
        let step = self.plan.step(k);
        let f = step.p_world_stance;
        let stance_error_m = (ps.x - f[0]).hypot(ps.y - f[1]);
        let com_error_m = self
            .plan
            .com_at_foothold(k)
            .map_or(0.0, |p| (c.x - p[0]).hypot(c.y - p[1]));
        if stance_error_m <= rp.stance_foot_m && com_error_m <= rp.com_m {
            return false;
        }
        self.last_replan_t = t;
        let result = route.replan(
            stance,
            [ps.x, ps.y],
            [c.x, c_dot.x, 0.0],
            [c.y, c_dot.y, 0.0],
            0.0,
            step.heading,
        );
        let ok = result.is_ok();
        self.replans.push(ReplanRecord {
            t,
            stance_error_m,
            com_error_m,
            ok,
            error: result.as_ref().err().map(ToString::to_string),
        });
        if let Ok(plan) = result {
            self.plan = plan;
            self.plans.push(PlanTrace::of(t, &self.plan));
            self.gait.rebase_step_index(0);
        }
        ok
    }
}
