//! The result of planning: an immutable, time-indexed value.

use serde::{Deserialize, Serialize};

use biped_core::Side;

use crate::Point2;
use crate::path::PathElement;

/// One foothold (= the CoP of one support phase).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Foothold {
    /// Position x in the world frame `[m]`.
    pub x: f64,
    /// Position y in the world frame `[m]`.
    pub y: f64,
    /// Which foot.
    pub side: Side,
    /// Nominal touchdown time = start of its support `[s]` (plan time; may be < 0 for the current stance
    /// foot of a replan).
    pub t: f64,
    /// Path station the foothold belongs to `[m]`.
    pub s: f64,
}

impl Foothold {
    /// Position `[m]` in the world frame.
    pub fn p_world(&self) -> Point2 {
        [self.x, self.y]
    }
}

/// One sample of the CoM reference (both axes of the LIPM, Eq. 1) in the world frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ComSample {
    /// Time `[s]`.
    pub t: f64,
    /// CoM x `[m]`.
    pub x: f64,
    /// CoM ẋ `[m/s]`.
    pub vx: f64,
    /// CoM ẍ `[m/s²]`.
    pub ax: f64,
    /// CoM y `[m]`.
    pub y: f64,
    /// CoM ẏ `[m/s]`.
    pub vy: f64,
    /// CoM ÿ `[m/s²]`.
    pub ay: f64,
    /// CoP x of the LIPM, `x − z_c/g·ẍ` `[m]`.
    pub cop_x: f64,
    /// CoP y of the LIPM `[m]`.
    pub cop_y: f64,
    /// Reference CoP x (the planned foothold) `[m]`.
    pub cop_ref_x: f64,
    /// Reference CoP y `[m]`.
    pub cop_ref_y: f64,
}

/// A planned walk: path, arcs, footholds, midpoints (Eq. 5) and the CoM reference (Eq. 1–4).
///
/// Time 0 is the start of the plan. Footholds are in walking order; `footsteps[0]` is the first stance foot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WalkPlan {
    /// Polyline after line-of-sight shortcutting (start, turning points B_i, goal) `[m]`.
    pub path: Vec<Point2>,
    /// The path with its arcs (Fig. 4b), element by element.
    pub segments: Vec<PathElement>,
    /// Length of the path with arcs `[m]`.
    pub path_length: f64,
    /// The footholds (CoPs) in order.
    pub footsteps: Vec<Foothold>,
    /// Where the first swing foot starts (standstill start), if known.
    pub initial_swing_foot: Option<Foothold>,
    /// Midpoints `Mid[i] = (CoP[i] + CoP[i+1]) / 2` (Eq. 5) `[m]`.
    pub midpoints: Vec<Point2>,
    /// CoM reference, one sample per MPC period.
    pub com: Vec<ComSample>,
    /// The inflation radius used `[m]`.
    pub inflation_radius: f64,
    /// Step time `[s]`.
    pub step_time: f64,
    /// LIPM CoM height `[m]`.
    pub com_height: f64,
    /// Gravity of the LIPM `[m/s²]`.
    pub gravity: f64,
    /// MPC sampling period `[s]`.
    pub mpc_period: f64,
    /// How the turning footholds were obtained: one entry per Eq. 6 window.
    pub turn_windows: Vec<TurnWindow>,
    /// Heading of the robot at the start `[rad]`: before the first step, and of steps that do not move
    /// ([`WalkPlan::with_start_heading`]; default the direction of the path's first segment).
    pub start_heading: f64,
    /// Heading of each step `[rad]`, one per foothold ([`WalkPlan::step`]; derived from the footholds).
    #[serde(default)]
    pub headings: Vec<f64>,
    /// Nominal end-of-step capture points `[m]`, one per step and two steps of stepping in place after the
    /// plan ([`WalkPlan::step`]; derived from the footholds and the LIPM).
    #[serde(default)]
    pub xi_end: Vec<Point2>,
}

/// One window of turning footholds optimised by Eq. 6.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TurnWindow {
    /// First foothold index of the window.
    pub first: usize,
    /// Last foothold index of the window (inclusive).
    pub last: usize,
    /// Whether the QP solved (otherwise the nominal footholds were kept).
    pub solved: bool,
}

impl WalkPlan {
    /// A plan of stepping in place: the first stance foot on `footholds[0]`, the other on `footholds[1]`
    /// (world frame `[m]`), the CoM at rest at `p_world_com` `[m]`, facing `heading` `[rad]`; steps of
    /// `step_time` `[s]` of a LIPM of height `com_height` `[m]` under `gravity` `[m/s²]`. No path, no map.
    pub fn stepping_in_place(
        footholds: [(Point2, Side); 2],
        p_world_com: Point2,
        heading: f64,
        step_time: f64,
        com_height: f64,
        gravity: f64,
    ) -> Self {
        let footsteps = footholds
            .iter()
            .enumerate()
            .map(|(k, (p, side))| Foothold {
                x: p[0],
                y: p[1],
                side: *side,
                t: k as f64 * step_time,
                s: 0.0,
            })
            .collect();
        let [x, y] = p_world_com;
        let mut plan = Self {
            path: Vec::new(),
            segments: Vec::new(),
            path_length: 0.0,
            footsteps,
            initial_swing_foot: None,
            midpoints: Vec::new(),
            com: vec![ComSample {
                t: 0.0,
                x,
                vx: 0.0,
                ax: 0.0,
                y,
                vy: 0.0,
                ay: 0.0,
                cop_x: x,
                cop_y: y,
                cop_ref_x: x,
                cop_ref_y: y,
            }],
            inflation_radius: 0.0,
            step_time,
            com_height,
            gravity,
            mpc_period: step_time,
            turn_windows: Vec::new(),
            start_heading: heading,
            headings: Vec::new(),
            xi_end: Vec::new(),
        };
        plan.derive_steps();
        plan
    }

    /// The i-th foothold.
    pub fn foothold(&self, i: usize) -> Option<&Foothold> {
        self.footsteps.get(i)
    }
    /// Number of footholds.
    pub fn num_footholds(&self) -> usize {
        self.footsteps.len()
    }
    /// The arcs of the path.
    pub fn arcs(&self) -> impl Iterator<Item = &PathElement> {
        self.segments
            .iter()
            .filter(|e| matches!(e, PathElement::Arc { .. }))
    }
    /// Duration of the plan `[s]` (time of the last CoM sample).
    pub fn duration(&self) -> f64 {
        self.com.last().map_or(0.0, |c| c.t)
    }
    /// Index of the foothold supporting the robot at time `t` `[s]` (the last one with touchdown ≤ t), or `None`
    /// before the first one (initial double support).
    pub fn support_index_at(&self, t: f64) -> Option<usize> {
        let k = self.footsteps.partition_point(|f| f.t <= t);
        k.checked_sub(1)
    }
    /// The CoM reference at time `t` `[s]`, clamped to the plan. Between samples the jerk is constant
    /// (Eq. 1), so the state is interpolated exactly by the cubic of that jerk.
    pub fn com_at(&self, t: f64) -> Option<ComSample> {
        let first = self.com.first()?;
        if t <= first.t || self.com.len() == 1 {
            return Some(*first);
        }
        let dt = self.mpc_period;
        let k = (((t - first.t) / dt).floor() as usize).min(self.com.len() - 2);
        let (a, b) = (&self.com[k], &self.com[k + 1]);
        let tau = (t - a.t).clamp(0.0, dt);
        let h = self.com_height / self.gravity;
        let axis = |p: f64, v: f64, acc: f64, acc_next: f64| {
            let jerk = (acc_next - acc) / dt;
            (
                p + v * tau + 0.5 * acc * tau * tau + jerk * tau * tau * tau / 6.0,
                v + acc * tau + 0.5 * jerk * tau * tau,
                acc + jerk * tau,
            )
        };
        let (x, vx, ax) = axis(a.x, a.vx, a.ax, b.ax);
        let (y, vy, ay) = axis(a.y, a.vy, a.ay, b.ay);
        Some(ComSample {
            t,
            x,
            vx,
            ax,
            y,
            vy,
            ay,
            cop_x: x - h * ax,
            cop_y: y - h * ay,
            cop_ref_x: a.cop_ref_x,
            cop_ref_y: a.cop_ref_y,
        })
    }
}
