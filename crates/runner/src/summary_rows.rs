//! The facts of a [`Summary`] as labelled one-line rows: what the terminal table (`summary_table`) and
//! `report.html` both show, so the two never tell a run differently.

use crate::summary::Summary;

impl Summary {
    /// The replans in one line: count, times `[s]`, and how many the planner refused.
    pub fn replans_line(&self) -> String {
        let times: Vec<String> = self
            .replan_times_s
            .iter()
            .map(|t| format!("{t:.2}"))
            .collect();
        let refused = if self.replan_failures > 0 {
            format!("; {} refused by the planner", self.replan_failures)
        } else {
            String::new()
        };
        format!("{} at [{}] s{refused}", self.replans, times.join(", "))
    }

    /// The run's facts as (label, value) rows, in display order; the expectations are not among them.
    pub fn fact_rows(&self) -> Vec<(String, String)> {
        let s = self;
        let mut rows = vec![
            (
                "scenario".to_string(),
                format!("{} ({})", s.scenario, s.controller),
            ),
            ("plant".to_string(), s.plant.clone()),
            (
                "fell".to_string(),
                format!(
                    "{}{}",
                    s.fell,
                    s.fall_reason
                        .as_deref()
                        .map(|r| format!(": {r}"))
                        .unwrap_or_default()
                ),
            ),
            (
                "simulated".to_string(),
                format!(
                    "{:.2} s in {:.2} s wall (real-time factor {:.1})",
                    s.sim_time_s, s.wall_time_s, s.realtime_factor
                ),
            ),
            (
                "distance".to_string(),
                format!(
                    "{:.3} m along the start heading at {:.3} m/s; lateral drift {:.3} m; CoM path {:.2} m",
                    s.distance_m, s.mean_speed_mps, s.lateral_drift_m, s.com_path_length_m
                ),
            ),
        ];
        if let Some(g) = s.goal_error_m {
            rows.push(("goal error".to_string(), format!("{g:.3} m")));
        }
        rows.push((
            "heading".to_string(),
            format!(
                "torso turned {:.3} rad; drift from the planned heading: end {:.3}, max {:.3}, mean {:.3} rad; \
                 at touchdowns max {:.3}, mean {:.3} rad",
                s.heading_change_rad,
                s.heading_drift_final_rad,
                s.heading_drift_max_abs_rad,
                s.heading_drift_mean_abs_rad,
                s.heading_error_touchdown_max_abs_rad,
                s.heading_error_touchdown_mean_abs_rad
            ),
        ));
        let free_space = if s.footholds_checked > 0 {
            format!(
                "; {} of {} outside free space, min clearance {:.3} m (inflation {:.2} m)",
                s.footholds_outside_free_space,
                s.footholds_checked,
                s.min_foothold_clearance_m.unwrap_or(f64::NAN),
                s.inflation_radius_m.unwrap_or(f64::NAN)
            )
        } else {
            String::new()
        };
        rows.push((
            "footholds".to_string(),
            format!(
                "touchdown vs plan: mean {:.3} m, max {:.3} m{free_space}",
                s.foothold_error_mean_m, s.foothold_error_max_m
            ),
        ));
        rows.push(("replans".to_string(), s.replans_line()));
        rows.push((
            "steps".to_string(),
            format!(
                "{} (swing {:.3} ± {:.3} s)",
                s.steps, s.swing_time_mean_s, s.swing_time_std_s
            ),
        ));
        rows.push((
            "tick".to_string(),
            format!(
                "mean {:.1} µs (controller {:.1}, plant {:.1}), max {:.0} µs",
                s.mean_tick_us, s.mean_controller_us, s.mean_plant_us, s.max_tick_us
            ),
        ));
        rows.push((
            "controller faults".to_string(),
            s.controller_faults.to_string(),
        ));
        for p in &s.pushes {
            rows.push((
                "push".to_string(),
                format!(
                    "t {:.2} s, {:.2} N·s, recovered {}{}",
                    p.t,
                    p.impulse_ns,
                    p.recovered,
                    p.recovery_time_s
                        .map(|t| format!(" after {t:.2} s"))
                        .unwrap_or_default()
                ),
            ));
        }
        rows
    }
}
