//! Scenario files: one TOML file per closed-loop experiment (`scenarios/<name>.toml`).
//!
//! Every table rejects unknown keys; every error names the file and the offending field. Relative paths
//! (`robot`, `route.map`) are looked up next to the scenario file first, then under the repository root.
//!
//! The tables of a level are that level's own settings types, with its defaults and its ranges: `[gait]`
//! ([`wbos_low::GaitSettings`]), `[swing]` ([`wbos_low::SwingSettings`]), `[placement]`
//! ([`wbos_low::FootPlacementSettings`]), `[gains]` ([`wbos_low::TaskGains`], each gain pair given whole:
//! `swing_foot = { kp = 1500.0, kd = 80.0 }`), `[height_controller] settings` (com-mid's settings of the chosen
//! kind; `[height_controller.coupling]` is the runner's [`crate::stages::HeightCoupling`]). `[walking]` is the walk every level shares; planner-high's `PlannerSettings::validate` judges it. The
//! runner's own tables (`[route]`, `[replan]`, `[fall]`, `[[push]]`, `[[obstacle]]`, `[expect]`, `[output]`)
//! state their ranges here.
//!
//! ```toml
//! description = "Stepping in place on flat ground (Fig. 11a)."
//! robot = "robots/biped.toml"
//! duration_s = 20.0
//!
//! [walking]
//! step_length_m = 0.0
//! step_width_m = 0.2
//! com_height_m = 0.78
//! step_time_s = 0.33
//!
//! [gait]
//! stand_time = 0.3          # double support before the first step `[s]`
//!
//! [swing]
//! apex_height = 0.06        # `[m]`
//! end_depth = 0.03          # the swing aims this far below the ground, so contact ends it `[m]`
//!
//! [height_controller]
//! kind = "constant"
//!
//! [expect]
//! no_fall = true
//! ```
//!
//! A walk on a map adds a route, optionally the replanning thresholds, and the free-space check:
//!
//! ```toml
//! [route]
//! map = "maps/depot.yaml"
//! start = [3.0, 12.0, -0.3325]   # x, y `[m]`, yaw `[rad]`: face the path's first segment
//! goal = [25.0, 4.4]
//! inflation_m = 0.3              # planner-high's inflation radius
//!
//! [replan]                       # at touchdowns, PlanStart::Walking from the robot's state
//! stance_foot_m = 0.1
//! com_m = 0.2
//!
//! [expect]
//! goal_tolerance_m = 0.5
//! footholds_in_free_space = true
//! ```

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use biped_core::OutOfRange;
use com_mid::ControllerKind;
use wbos_low::{FootPlacementSettings, GaitSettings, SwingSettings, TaskGains};

use crate::error::ScenarioError;

/// A closed-loop experiment as read from its TOML file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Name of the scenario; defaults to the file stem (`walk_forward` for `walk_forward.toml`).
    #[serde(default)]
    pub name: String,
    /// One line saying what the scenario shows.
    #[serde(default)]
    pub description: String,
    /// The robot description, `robots/<name>.toml` ([`crate::robot::RobotDescription`]; relative to the scenario
    /// file or the repository root). A URDF path is taken as the description of the same stem beside it.
    pub robot: PathBuf,
    /// The simulator: `"rapier"` (default) or `"mujoco"` (a build with the `mujoco` feature).
    #[serde(default)]
    pub plant: crate::plant_choice::PlantKind,
    /// Simulated time `[s]`, in (0, 3600].
    pub duration_s: f64,
    /// The walk: step length, width and time, CoM height (handed to planner-high, com-mid and wbos-low).
    #[serde(default)]
    pub walking: Walking,
    /// The walking state machine (wbos-low's [`GaitSettings`]).
    #[serde(default)]
    pub gait: GaitSettings,
    /// The swing-foot reference (wbos-low's [`SwingSettings`]).
    #[serde(default)]
    pub swing: SwingSettings,
    /// Foot placement, Eq. (45), and its limits Ω (wbos-low's [`FootPlacementSettings`]).
    #[serde(default)]
    pub placement: FootPlacementSettings,
    /// Optional map, start and goal.
    #[serde(default)]
    pub route: Route,
    /// The CoM-height controller of com-mid and its settings.
    #[serde(default)]
    pub height_controller: HeightControllerSpec,
    /// How the simulated robot differs from the controller's URDF ([`crate::plant_error::ModelError`]).
    #[serde(default)]
    pub model_error: crate::plant_error::ModelError,
    /// The ground ([`crate::plant_error::Ground`]).
    #[serde(default)]
    pub ground: crate::plant_error::Ground,
    /// The actuators: latency, torque bandwidth ([`crate::stages::ActuationSettings`]).
    #[serde(default)]
    pub actuation: crate::stages::ActuationSettings,
    /// The controller's sensors ([`crate::stages::SensingSettings`]); the default is perfect sensing.
    #[serde(default)]
    pub sensing: crate::stages::SensingSettings,
    /// Where the controller's state comes from: `"ground_truth"` (the default) or `"kinematic_inertial"`
    /// ([`crate::stages::EstimatorKind`]).
    #[serde(default)]
    pub estimator: crate::stages::EstimatorKind,
    /// Gains of the whole-body tasks, Eq. (44) (wbos-low's [`TaskGains`]); default the robot description's
    /// `[gains]`, else wbos-low's defaults. A `[gains]` table replaces the robot's as a whole: keys it omits take
    /// wbos-low's defaults.
    #[serde(default)]
    pub gains: Option<TaskGains>,
    /// The WBOS's yaw tasks (torso yaw and swing-foot yaw in single support, the feet's yaw held by their
    /// contact; [`wbos_low::WbosSettings::yaw_tasks`]). Default: on for a robot whose description names a
    /// `hip_yaw` joint on both legs, off otherwise; `true` on a robot without hip yaw is refused at setup.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub yaw_tasks: Option<bool>,
    /// When the run counts as a fall.
    #[serde(default)]
    pub fall: FallLimits,
    /// Pushes on the robot (`[[push]]`).
    #[serde(default, rename = "push")]
    pub pushes: Vec<Push>,
    /// Box obstacles the controller is not told about (`[[obstacle]]`).
    #[serde(default, rename = "obstacle")]
    pub obstacles: Vec<BoxObstacle>,
    /// When the loop replans from the robot's current state (walks with a planner only).
    #[serde(default)]
    pub replan: Replan,
    /// What must hold at the end of the run.
    #[serde(default)]
    pub expect: Expect,
    /// Settings of the run's outputs (`[output]`): the plots' zoom window.
    #[serde(default, skip_serializing_if = "Output::is_default")]
    pub output: Output,
    /// Monte-Carlo ranges: a setting's dotted path → uniform `[lo, hi]` ([`crate::randomize`]). Checked at
    /// load; `run-scenario` runs the nominal scenario and draws nothing.
    #[serde(default, skip_serializing_if = "std::collections::BTreeMap::is_empty")]
    pub randomize: std::collections::BTreeMap<String, [f64; 2]>,
}

/// The walk: what the plan, the height controller's orbit and the foot placement share. The levels judge
/// these values (planner-high's [`planner_high::PlannerSettings::validate`], com-mid's orbit, wbos-low's
/// state machine); the scenario states no ranges of its own but for what only the runner uses.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Walking {
    /// Nominal step length `[m]` once the speed ramp is done, ≥ 0; 0 steps in place (no planner needed).
    pub step_length_m: f64,
    /// Lateral distance between the feet `[m]`.
    pub step_width_m: f64,
    /// Nominal CoM height above the ground `[m]`.
    pub com_height_m: f64,
    /// Nominal step (swing) time `[s]`.
    pub step_time_s: f64,
    /// Steps over which the step length ramps up from zero.
    pub ramp_steps: u32,
    /// Integral gain κ on each touchdown's error (heading frame), in [0, 0.5]: the placement aims at the
    /// planned foothold plus the learned offset, which removes the steady offset an unmodelled per-step drift
    /// leaves; 0 switches it off.
    pub foothold_integral_gain: f64,
}

impl Default for Walking {
    fn default() -> Self {
        Self {
            step_length_m: 0.0,
            step_width_m: 0.2,
            com_height_m: 0.78,
            step_time_s: 0.33,
            ramp_steps: 6,
            foothold_integral_gain: 0.05,
        }
    }
}

/// Where the robot starts and where it should go.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Route {
    /// A ROS map_server YAML file (relative to the scenario file or the repository root).
    #[serde(default)]
    pub map: Option<PathBuf>,
    /// Start pose `[x, y, yaw]` in the world frame [m, m, rad]; default the origin facing +x.
    #[serde(default)]
    pub start: Option<[f64; 3]>,
    /// Goal position `[x, y]` in the world frame `[m]`.
    #[serde(default)]
    pub goal: Option<[f64; 2]>,
    /// Inflation radius of the planner's map `[m]`, in [0, 2]; default planner-high's (0.3 m).
    #[serde(default)]
    pub inflation_m: Option<f64>,
}

/// Replanning (planner-high's `PlanStart::Walking`) when the robot has drifted from its plan. Checked at each
/// touchdown: the new stance foot against its planned foothold, the CoM against the plan's CoM at that
/// foothold's planned touchdown.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Replan {
    /// Whether to replan at all.
    pub enabled: bool,
    /// Largest distance of the stance foot from its planned foothold before replanning `[m]`, in (0, 10].
    pub stance_foot_m: f64,
    /// Largest distance of the CoM from the plan's CoM before replanning `[m]`, in (0, 10].
    pub com_m: f64,
    /// Least time between two replans `[s]`, in [0, 100].
    pub min_interval_s: f64,
    /// No replanning when fewer planned steps than this remain, in [0, 1000].
    pub min_steps_left: u32,
}

impl Default for Replan {
    fn default() -> Self {
        Self {
            enabled: true,
            stance_foot_m: 0.1,
            com_m: 0.2,
            min_interval_s: 1.0,
            min_steps_left: 6,
        }
    }
}

impl Route {
    /// Start pose `[x, y, yaw]` [m, m, rad].
    pub fn start_pose(&self) -> [f64; 3] {
        self.start.unwrap_or([0.0, 0.0, 0.0])
    }
}

/// Which height controller runs, and its settings (handed to com-mid's settings type of that controller).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HeightControllerSpec {
    /// Which controller.
    #[serde(default)]
    pub kind: ControllerKind,
    /// Settings of that controller; keys are the fields of com-mid's settings struct; missing keys take
    /// com-mid's defaults.
    #[serde(default)]
    pub settings: toml::Table,
    /// How the controller is coupled to the closed loop (orbit, continuity blend, band limit).
    #[serde(default)]
    pub coupling: crate::stages::HeightCoupling,
}

/// When a run counts as a fall (it then stops with `fell = true`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FallLimits {
    /// Lowest allowed height of the torso frame above the ground `[m]`, in (0, 1).
    pub min_torso_height_m: f64,
    /// Largest allowed tilt of the torso from upright `[rad]`, in (0, π/2].
    pub max_tilt_rad: f64,
}

impl Default for FallLimits {
    fn default() -> Self {
        Self {
            min_torso_height_m: 0.45,
            max_tilt_rad: 0.7,
        }
    }
}

/// A push: a constant force on a point of a link during a short time.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Push {
    /// Start time `[s]`.
    pub t_s: f64,
    /// Link pushed (a link of the URDF); default the robot's torso link.
    #[serde(default)]
    pub link: Option<String>,
    /// Point of application in the link frame `[m]`.
    #[serde(default)]
    pub point_m: [f64; 3],
    /// Force in the world frame `[N]`.
    pub force_n: [f64; 3],
    /// Duration `[s]`, > 0.
    pub duration_s: f64,
}

impl Push {
    /// Magnitude of the impulse ‖F‖ Δt [N·s].
    pub fn impulse_ns(&self) -> f64 {
        let [x, y, z] = self.force_n;
        (x * x + y * y + z * z).sqrt() * self.duration_s
    }
}

/// A box standing on the ground that the planner and the controller do not know of.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoxObstacle {
    /// Centre of the box's footprint on the ground, world frame `[m]`.
    pub position_m: [f64; 2],
    /// Size along its own x, y and z `[m]`, each > 0.
    pub size_m: [f64; 3],
    /// Rotation about the vertical `[rad]`.
    #[serde(default)]
    pub yaw_rad: f64,
}

/// Settings of the run's outputs (`[output]`).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Output {
    /// The zoom window `[t0, t1]` `[s]` of every time-series plot, 0 ≤ t0 < t1, t0 < `duration_s`; default
    /// none: the plots choose it around the run's most interesting event ([`crate::plot_window`]).
    #[serde(default)]
    pub zoom_window_s: Option<[f64; 2]>,
}

impl Output {
    /// Whether every setting has its default (the table is then left out when a scenario is written).
    pub fn is_default(&self) -> bool {
        *self == Self::default()
    }
}

/// What must hold at the end of a run; each present key is one expectation.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Expect {
    /// The robot must not fall.
    #[serde(default)]
    pub no_fall: Option<bool>,
    /// Least forward distance walked by the CoM `[m]`.
    #[serde(default)]
    pub min_distance_m: Option<f64>,
    /// Least average forward speed after the standing phase [m/s].
    #[serde(default)]
    pub min_speed_mps: Option<f64>,
    /// Largest lateral drift of the CoM from the start line `[m]`.
    #[serde(default)]
    pub max_lateral_drift_m: Option<f64>,
    /// Largest drift of the torso's heading from the planned step heading over the run `[rad]` (the paper's
    /// robot has no hip yaw, so it crabs through turns; this bounds how far).
    #[serde(default)]
    pub max_heading_drift_rad: Option<f64>,
    /// Largest |torso yaw − the landing step's planned heading| at any touchdown `[rad]` (a robot with hip
    /// yaw turns its torso to each step's heading by its touchdown; docs/robot.md, "The hip-yaw variant").
    #[serde(default)]
    pub max_heading_error_rad: Option<f64>,
    /// Least number of steps (touchdowns).
    #[serde(default)]
    pub min_steps: Option<u32>,
    /// Largest standard deviation of the swing times `[s]` ("steady swing times").
    #[serde(default)]
    pub max_swing_time_std_s: Option<f64>,
    /// Largest distance of the final CoM from the goal `[m]`.
    #[serde(default)]
    pub goal_tolerance_m: Option<f64>,
    /// After each push, the lateral CoM state must return to its bounded ball within this time `[s]`.
    #[serde(default)]
    pub recover_within_s: Option<f64>,
    /// Every touchdown must lie in a free cell of the planner's inflated map (needs `route.map`).
    #[serde(default)]
    pub footholds_in_free_space: Option<bool>,
}

impl Scenario {
    /// Parses scenario text; `path` names the file in errors and anchors relative paths.
    pub fn from_toml_str(text: &str, path: &Path) -> Result<Self, ScenarioError> {
        let mut s: Scenario = toml::from_str(text).map_err(|e| ScenarioError::Parse {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        if s.name.is_empty() {
            s.name = path
                .file_stem()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
        }
        s.validate(path)?;
        Ok(s)
    }

    /// Reads and validates a scenario file.
    pub fn load(path: &Path) -> Result<Self, ScenarioError> {
        let text = std::fs::read_to_string(path).map_err(|e| ScenarioError::Read {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        Self::from_toml_str(&text, path)
    }

    /// Checks ranges and finiteness of every number; errors name the field.
    pub fn validate(&self, path: &Path) -> Result<(), ScenarioError> {
        if !self.plant.available() {
            return Err(ScenarioError::Invalid {
                path: path.to_path_buf(),
                field: "plant".into(),
                reason: format!(
                    "`{}`: {}",
                    self.plant.name(),
                    crate::plant_choice::MUJOCO_DISABLED
                ),
            });
        }
        let bad = |field: &str, value: f64, range: &str| ScenarioError::Invalid {
            path: path.to_path_buf(),
            field: field.to_owned(),
            reason: format!("{value} is not in {range}"),
        };
        let check = |field: &str, value: f64, lo: f64, hi: f64, lo_open: bool| {
            let ok = value.is_finite()
                && (if lo_open { value > lo } else { value >= lo })
                && value <= hi;
            if ok {
                Ok(())
            } else {
                let open = if lo_open { "(" } else { "[" };
                Err(bad(field, value, &format!("{open}{lo}, {hi}]")))
            }
        };
        check("duration_s", self.duration_s, 0.0, 3600.0, true)?;
        let w = &self.walking;
        check(
            "walking.step_length_m",
            w.step_length_m,
            0.0,
            f64::INFINITY,
            false,
        )?;
        check(
            "walking.foothold_integral_gain",
            w.foothold_integral_gain,
            0.0,
            0.5,
            false,
        )?;
        self.validate_levels(path)?;
        let rp = &self.replan;
        check("replan.stance_foot_m", rp.stance_foot_m, 0.0, 10.0, true)?;
        check("replan.com_m", rp.com_m, 0.0, 10.0, true)?;
        check(
            "replan.min_interval_s",
            rp.min_interval_s,
            0.0,
            100.0,
            false,
        )?;
        check(
            "replan.min_steps_left",
            f64::from(rp.min_steps_left),
            0.0,
            1000.0,
            false,
        )?;
        check(
            "fall.min_torso_height_m",
            self.fall.min_torso_height_m,
            0.0,
            1.0,
            true,
        )?;
        check(
            "fall.max_tilt_rad",
            self.fall.max_tilt_rad,
            0.0,
            std::f64::consts::FRAC_PI_2,
            true,
        )?;
        for (i, v) in self.route.start.iter().flatten().enumerate() {
            check(&format!("route.start[{i}]"), *v, -1.0e4, 1.0e4, false)?;
        }
        for (i, v) in self.route.goal.iter().flatten().enumerate() {
            check(&format!("route.goal[{i}]"), *v, -1.0e4, 1.0e4, false)?;
        }
        for (k, p) in self.pushes.iter().enumerate() {
            check(
                &format!("push[{k}].t_s"),
                p.t_s,
                0.0,
                self.duration_s,
                false,
            )?;
            check(
                &format!("push[{k}].duration_s"),
                p.duration_s,
                0.0,
                10.0,
                true,
            )?;
            for (i, v) in p.force_n.iter().enumerate() {
                check(&format!("push[{k}].force_n[{i}]"), *v, -1.0e5, 1.0e5, false)?;
            }
            for (i, v) in p.point_m.iter().enumerate() {
                check(&format!("push[{k}].point_m[{i}]"), *v, -2.0, 2.0, false)?;
            }
            if p.link.as_deref().is_some_and(str::is_empty) {
                return Err(ScenarioError::Invalid {
                    path: path.to_path_buf(),
                    field: format!("push[{k}].link"),
                    reason: "empty link name".into(),
                });
            }
        }
        for (k, o) in self.obstacles.iter().enumerate() {
            for (i, v) in o.position_m.iter().enumerate() {
                check(
                    &format!("obstacle[{k}].position_m[{i}]"),
                    *v,
                    -1.0e4,
                    1.0e4,
                    false,
                )?;
            }
            for (i, v) in o.size_m.iter().enumerate() {
                check(&format!("obstacle[{k}].size_m[{i}]"), *v, 0.0, 100.0, true)?;
            }
            check(
                &format!("obstacle[{k}].yaw_rad"),
                o.yaw_rad,
                -10.0,
                10.0,
                false,
            )?;
        }
        if let Some([t0, t1]) = self.output.zoom_window_s {
            let field = "output.zoom_window_s";
            check(&format!("{field}[0]"), t0, 0.0, 3600.0, false)?;
            check(&format!("{field}[1]"), t1, 0.0, 3600.0, false)?;
            let reason = if t0 >= t1 {
                Some(format!("[{t0}, {t1}]: the start must be before the end"))
            } else if t0 >= self.duration_s {
                Some(format!(
                    "[{t0}, {t1}]: starts at or after the run's end (duration_s = {})",
                    self.duration_s
                ))
            } else {
                None
            };
            if let Some(reason) = reason {
                return Err(ScenarioError::Invalid {
                    path: path.to_path_buf(),
                    field: field.into(),
                    reason,
                });
            }
        }
        let e = &self.expect;
        for (f, v) in [
            ("expect.min_distance_m", e.min_distance_m),
            ("expect.min_speed_mps", e.min_speed_mps),
            ("expect.max_lateral_drift_m", e.max_lateral_drift_m),
            ("expect.max_heading_drift_rad", e.max_heading_drift_rad),
            ("expect.max_heading_error_rad", e.max_heading_error_rad),
            ("expect.max_swing_time_std_s", e.max_swing_time_std_s),
            ("expect.goal_tolerance_m", e.goal_tolerance_m),
            ("expect.recover_within_s", e.recover_within_s),
        ] {
            if let Some(v) = v {
                check(f, v, 0.0, 1.0e4, false)?;
            }
        }
        if e.goal_tolerance_m.is_some() && self.route.goal.is_none() {
            return Err(ScenarioError::Invalid {
                path: path.to_path_buf(),
                field: "expect.goal_tolerance_m".into(),
                reason: "needs a goal: set route.goal".into(),
            });
        }
        if e.footholds_in_free_space == Some(true) && self.route.map.is_none() {
            return Err(ScenarioError::Invalid {
                path: path.to_path_buf(),
                field: "expect.footholds_in_free_space".into(),
                reason: "needs a map: set route.map".into(),
            });
        }
        if e.recover_within_s.is_some() && self.pushes.is_empty() {
            return Err(ScenarioError::Invalid {
                path: path.to_path_buf(),
                field: "expect.recover_within_s".into(),
                reason: "needs at least one [[push]]".into(),
            });
        }
        crate::randomize::check(self, path)
    }

    /// Planner settings from the scenario's walking parameters (and the route's inflation radius).
    pub fn planner_settings(&self) -> planner_high::PlannerSettings {
        let (s, w) = (self, &self.walking);
        let d = planner_high::PlannerSettings::default();
        planner_high::PlannerSettings {
            step_length: w.step_length_m.max(0.02),
            step_width: w.step_width_m,
            step_time: w.step_time_s,
            com_height: w.com_height_m,
            ramp_steps: w.ramp_steps as usize,
            initial_shift_time: s.gait.stand_time,
            max_step_length: d.max_step_length.max(w.step_length_m),
            min_step_width: d.min_step_width.min(w.step_width_m),
            max_step_width: d.max_step_width.max(w.step_width_m),
            mpc_period: w.step_time_s / 10.0,
            inflation_radius: s.route.inflation_m.unwrap_or(d.inflation_radius),
            ..d
        }
    }

    /// The levels judge their own settings: planner-high the walk, wbos-low the state machine, swing,
    /// placement and gains. Their errors name the scenario's field.
    fn validate_levels(&self, path: &Path) -> Result<(), ScenarioError> {
        let invalid = |field: String, reason: String| ScenarioError::Invalid {
            path: path.to_path_buf(),
            field,
            reason,
        };
        let level = |table: &str, e: wbos_low::SettingsError| match e {
            wbos_low::SettingsError::OutOfRange(r) if r.name == "step_time" => {
                invalid("walking.step_time_s".into(), r.to_string())
            }
            wbos_low::SettingsError::OutOfRange(r) => {
                invalid(format!("{table}.{}", r.name), r.to_string())
            }
            other => invalid(table.to_owned(), other.to_string()),
        };
        let first_stance = biped_core::Side::Left;
        wbos_low::GaitStateMachine::new(
            self.gait,
            self.walking.step_time_s,
            first_stance,
            [true; 2],
        )
        .map_err(|e| level("gait", e))?;
        self.swing.validate().map_err(|e| level("swing", e))?;
        self.placement
            .validate()
            .map_err(|e| level("placement", e))?;
        if let Some(g) = &self.gains {
            g.validate().map_err(|e| level("gains", e))?;
        }
        self.actuation
            .validate()
            .map_err(|r| invalid(format!("actuation.{}", r.name), r.to_string()))?;
        self.sensing
            .validate()
            .map_err(|r| invalid(format!("sensing.{}", r.name), r.to_string()))?;
        self.model_error
            .validate()
            .map_err(|(field, reason)| invalid(format!("model_error.{field}"), reason))?;
        self.height_controller
            .coupling
            .validate()
            .map_err(|r| invalid(r.name.to_owned(), r.to_string()))?;
        biped_core::Range::closed(0.0, 5.0)
            .check("friction", self.ground.friction)
            .map_err(|r| invalid("ground.friction".into(), r.to_string()))?;
        biped_core::Range::closed(0.0, 0.1)
            .check("torsional_friction_m", self.ground.torsional_friction_m)
            .map_err(|r| invalid("ground.torsional_friction_m".into(), r.to_string()))?;
        self.planner_settings().validate().map_err(|e| match e {
            planner_high::SettingsError::OutOfRange(r) => {
                invalid(planner_field(&r).to_owned(), r.to_string())
            }
            other => invalid("walking".into(), other.to_string()),
        })
    }
}

/// The scenario field a planner setting comes from.
fn planner_field(r: &OutOfRange) -> &'static str {
    match r.name {
        "step_length" | "max_step_length" => "walking.step_length_m",
        "step_width" | "min_step_width" | "max_step_width" => "walking.step_width_m",
        "step_time" | "mpc_period" => "walking.step_time_s",
        "com_height" => "walking.com_height_m",
        "ramp_steps" => "walking.ramp_steps",
        "initial_shift_time" => "gait.stand_time",
        "inflation_radius" => "route.inflation_m",
        _ => "walking",
    }
}

impl Scenario {
    /// Resolves a path of the scenario (the robot, the map): absolute as is; relative next to the scenario
    /// file if it exists there, else under the repository root. Errors name the field.
    pub fn resolve(
        &self,
        scenario_path: &Path,
        field: &str,
        rel: &Path,
    ) -> Result<PathBuf, ScenarioError> {
        let candidates: Vec<PathBuf> = if rel.is_absolute() {
            vec![rel.to_path_buf()]
        } else {
            let beside = scenario_path.parent().unwrap_or(Path::new(".")).join(rel);
            vec![beside, crate::workspace_root().join(rel)]
        };
        candidates
            .iter()
            .find(|p| p.is_file())
            .cloned()
            .ok_or_else(|| ScenarioError::Invalid {
                path: scenario_path.to_path_buf(),
                field: field.to_owned(),
                reason: format!(
                    "file not found (looked at {})",
                    candidates
                        .iter()
                        .map(|p| p.display().to_string())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            })
    }
}

impl Scenario {
    /// The scenario's robot: its description ([`crate::robot::Robot::load`]) and URDF. A `robot` that names a
    /// URDF takes the description of the same stem beside it.
    ///
    /// # Errors
    /// [`ScenarioError::Invalid`] on field `robot` naming the missing file or the description's problem.
    pub fn load_robot(&self, scenario_path: &Path) -> Result<crate::robot::Robot, ScenarioError> {
        let mut path = self.resolve(scenario_path, "robot", &self.robot)?;
        if path.extension().is_some_and(|e| e == "urdf") {
            let description = path.with_extension("toml");
            if !description.is_file() {
                return Err(ScenarioError::Invalid {
                    path: scenario_path.to_path_buf(),
                    field: "robot".into(),
                    reason: format!(
                        "{} is a URDF without a robot description beside it ({}); write one (docs/robot.md)",
                        path.display(),
                        description.display()
                    ),
                });
            }
            path = description;
        }
        crate::robot::Robot::load(&path).map_err(|e| ScenarioError::Invalid {
            path: scenario_path.to_path_buf(),
            field: "robot".into(),
            reason: e.to_string(),
        })
    }
}

/// Finds a scenario by name (`scenarios/<name>.toml` under the repository root) or takes it as a path.
pub fn locate(name_or_path: &str) -> Result<PathBuf, ScenarioError> {
    let as_path = PathBuf::from(name_or_path);
    if as_path.is_file() {
        return Ok(as_path);
    }
    let dir = crate::workspace_root().join("scenarios");
    let by_name = dir.join(format!("{name_or_path}.toml"));
    if by_name.is_file() {
        return Ok(by_name);
    }
    let mut known: Vec<String> = std::fs::read_dir(&dir)
        .map(|rd| {
            rd.filter_map(|e| e.ok())
                .filter_map(|e| {
                    let p = e.path();
                    if p.extension()? == "toml" {
                        Some(p.file_stem()?.to_string_lossy().into_owned())
                    } else {
                        None
                    }
                })
                .collect()
        })
        .unwrap_or_default();
    known.sort();
    Err(ScenarioError::NotFound {
        name: name_or_path.to_owned(),
        known,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const MINIMAL: &str = "robot = \"robots/biped.urdf\"\nduration_s = 2.0\n";

    fn parse(text: &str) -> Result<Scenario, ScenarioError> {
        Scenario::from_toml_str(text, Path::new("scenarios/example.toml"))
    }

    fn err_text(text: &str) -> String {
        match parse(text) {
            Ok(s) => panic!("expected an error, parsed {s:?}"),
            Err(e) => e.to_string(),
        }
    }

    #[test]
    fn minimal_file_takes_defaults_and_file_stem_as_name() {
        let s = parse(MINIMAL).expect("minimal scenario parses");
        assert_eq!(s.name, "example");
        assert_eq!(s.walking, Walking::default());
        assert_eq!(s.height_controller.kind, ControllerKind::Constant);
        assert!(s.pushes.is_empty() && s.obstacles.is_empty());
    }

    #[test]
    fn full_file_parses_every_table() {
        let text = r#"
            name = "full"
            robot = "robots/biped.urdf"
            duration_s = 10.0
            [walking]
            step_length_m = 0.12
            ramp_steps = 4
            [route]
            map = "maps/depot.yaml"
            start = [1.0, 2.0, 0.5]
            goal = [5.0, 2.0]
            [height_controller]
            kind = "hybrid"
            settings = { beta = 2.0 }
            [gait]
            stand_time = 0.4
            [swing]
            apex_height = 0.08
            [placement]
            max_width = 0.5
            [gains]
            swing_foot = { kp = 1200.0, kd = 80.0 }
            [fall]
            max_tilt_rad = 0.5
            [[push]]
            t_s = 3.0
            force_n = [0.0, 2100.0, 0.0]
            duration_s = 0.002
            [[obstacle]]
            position_m = [1.0, 0.0]
            size_m = [0.3, 0.6, 0.05]
            [expect]
            no_fall = true
            goal_tolerance_m = 0.5
            recover_within_s = 5.0
        "#;
        let s = parse(text).expect("full scenario parses");
        assert_eq!(s.name, "full");
        assert_eq!(s.height_controller.kind, ControllerKind::Hybrid);
        assert_eq!(
            s.height_controller
                .settings
                .get("beta")
                .and_then(toml::Value::as_float),
            Some(2.0)
        );
        assert_eq!(
            s.pushes[0].link, None,
            "no link: the robot's torso, named at setup"
        );
        // 2100 N for 2 ms is the paper's 4.2 N·s push (Fig. 12); 1e-9 covers rounding.
        assert!(
            (s.pushes[0].impulse_ns() - 4.2).abs() < 1e-9,
            "impulse {}",
            s.pushes[0].impulse_ns()
        );
        assert_eq!(s.route.start_pose(), [1.0, 2.0, 0.5]);
        let gains = s.gains.expect("the file has [gains]");
        assert_eq!(gains.swing_foot, wbos_low::tasks::Pd::new(1200.0, 80.0));
        assert_eq!(gains.com_height, TaskGains::default().com_height);
        assert_eq!(
            (
                s.gait.stand_time,
                s.swing.apex_height,
                s.placement.max_width
            ),
            (0.4, 0.08, 0.5)
        );
        assert_eq!(
            s.swing.end_depth,
            SwingSettings::default().end_depth,
            "the level's defaults"
        );
    }

    #[test]
    fn unknown_top_level_key_is_named_with_the_file() {
        let msg = err_text(&format!("{MINIMAL}durration = 3\n"));
        assert!(
            msg.contains("durration") && msg.contains("example.toml"),
            "message: {msg}"
        );
    }

    #[test]
    fn unknown_key_in_a_table_is_named() {
        let msg = err_text(&format!("{MINIMAL}[walking]\nstep_lenght_m = 0.1\n"));
        assert!(
            msg.contains("step_lenght_m") && msg.contains("example.toml"),
            "message: {msg}"
        );
        let msg = err_text(&format!(
            "{MINIMAL}[[push]]\nt_s = 1.0\nforce_n = [1.0, 0.0, 0.0]\nduration_s = 0.1\nforse = 2\n"
        ));
        assert!(msg.contains("forse"), "message: {msg}");
    }

    #[test]
    fn missing_required_key_is_named() {
        let msg = err_text("robot = \"robots/biped.urdf\"\n");
        assert!(
            msg.contains("duration_s") && msg.contains("example.toml"),
            "message: {msg}"
        );
    }

    #[test]
    fn unknown_controller_is_rejected_with_its_name() {
        let msg = err_text(&format!(
            "{MINIMAL}[height_controller]\nkind = \"wobbly\"\n"
        ));
        assert!(
            msg.contains("wobbly") && msg.contains("kind"),
            "message: {msg}"
        );
    }

    #[test]
    fn negative_duration_is_rejected_naming_the_field() {
        let msg = err_text("robot = \"r.urdf\"\nduration_s = -1.0\n");
        assert!(
            msg.contains("duration_s") && msg.contains("-1") && msg.contains("example.toml"),
            "message: {msg}"
        );
    }

    #[test]
    fn nan_and_infinity_are_rejected() {
        let msg = err_text(&format!("{MINIMAL}[walking]\nstep_time_s = nan\n"));
        assert!(
            msg.contains("walking.step_time_s") && msg.contains("NaN"),
            "message: {msg}"
        );
        let msg = err_text(&format!(
            "{MINIMAL}[[push]]\nt_s = 1.0\nforce_n = [inf, 0.0, 0.0]\nduration_s = 0.1\n"
        ));
        assert!(msg.contains("push[0].force_n[0]"), "message: {msg}");
    }

    /// The ground's torsional friction is a length in [0, 0.1] m; outside it the error names the field.
    #[test]
    fn torsional_friction_out_of_range_is_rejected_naming_the_field() {
        for bad in ["-0.01", "0.5", "nan"] {
            let msg = err_text(&format!(
                "{MINIMAL}[ground]\ntorsional_friction_m = {bad}\n"
            ));
            assert!(
                msg.contains("ground.torsional_friction_m"),
                "{bad}: message: {msg}"
            );
        }
    }

    /// The levels judge the walk (planner-high's ranges here) and the error names the scenario's field.
    #[test]
    fn out_of_range_walking_values_are_rejected_by_the_levels() {
        for (key, value, level_name) in [
            ("step_width_m", "0.01", "step_width"),
            ("com_height_m", "10.0", "com_height"),
            ("step_time_s", "0.01", "step_time"),
            ("ramp_steps", "50", "ramp_steps"),
        ] {
            let msg = err_text(&format!("{MINIMAL}[walking]\n{key} = {value}\n"));
            assert!(
                msg.contains(&format!("walking.{key}")) && msg.contains(level_name),
                "{key}: message: {msg}"
            );
        }
        let msg = err_text(&format!("{MINIMAL}[walking]\nstep_length_m = -0.1\n"));
        assert!(msg.contains("walking.step_length_m"), "message: {msg}");
        let msg = err_text(&format!("{MINIMAL}[swing]\napex_height = 0.6\n"));
        assert!(msg.contains("swing.apex_height"), "message: {msg}");
        let msg = err_text(&format!(
            "{MINIMAL}[gains]\ncom_height = {{ kp = -1.0, kd = 20.0 }}\n"
        ));
        assert!(msg.contains("gains.com_height.kp"), "message: {msg}");
        let msg = err_text(&format!("{MINIMAL}[gains]\ncom_height = {{ kp = 1.0 }}\n"));
        assert!(msg.contains("kd"), "a gain pair needs both gains: {msg}");
    }

    #[test]
    fn push_after_the_end_and_flat_obstacles_are_rejected() {
        let msg = err_text(&format!(
            "{MINIMAL}[[push]]\nt_s = 5.0\nforce_n = [0.0, 1.0, 0.0]\nduration_s = 0.1\n"
        ));
        assert!(msg.contains("push[0].t_s"), "message: {msg}");
        let msg = err_text(&format!(
            "{MINIMAL}[[obstacle]]\nposition_m = [1.0, 0.0]\nsize_m = [0.3, 0.3, 0.0]\n"
        ));
        assert!(msg.contains("obstacle[0].size_m[2]"), "message: {msg}");
    }

    /// `[output] zoom_window_s`: absent by default, kept when valid, refused with its field named when empty,
    /// reversed, non-finite or after the run's end (`MINIMAL` lasts 2 s).
    #[test]
    fn the_zoom_window_setting_is_validated() {
        assert_eq!(parse(MINIMAL).expect("minimal").output.zoom_window_s, None);
        let s = parse(&format!("{MINIMAL}[output]\nzoom_window_s = [0.5, 1.5]\n")).expect("valid");
        assert_eq!(s.output.zoom_window_s, Some([0.5, 1.5]));
        for (window, says) in [
            ("[1.5, 0.5]", "before the end"),
            ("[1.0, 1.0]", "before the end"),
            ("[2.0, 3.0]", "run's end"),
            ("[nan, 1.0]", "NaN"),
            ("[0.0, inf]", "inf"),
            ("[-1.0, 1.0]", "-1"),
        ] {
            let msg = err_text(&format!("{MINIMAL}[output]\nzoom_window_s = {window}\n"));
            assert!(
                msg.contains("output.zoom_window_s") && msg.contains(says),
                "{window}: message: {msg}"
            );
        }
        let msg = err_text(&format!("{MINIMAL}[output]\nzoom_window_s = [1.0]\n"));
        assert!(msg.contains("zoom_window_s"), "a single number: {msg}");
    }

    #[test]
    fn expectations_that_need_context_say_so() {
        let msg = err_text(&format!("{MINIMAL}[expect]\ngoal_tolerance_m = 0.5\n"));
        assert!(msg.contains("route.goal"), "message: {msg}");
        let msg = err_text(&format!("{MINIMAL}[expect]\nrecover_within_s = 5.0\n"));
        assert!(msg.contains("push"), "message: {msg}");
    }

    #[test]
    fn replan_and_free_space_fields_are_checked() {
        let msg = err_text(&format!("{MINIMAL}[replan]\nstance_foot_m = 0.0\n"));
        assert!(msg.contains("replan.stance_foot_m"), "message: {msg}");
        let msg = err_text(&format!("{MINIMAL}[replan]\ncom_mm = 0.1\n"));
        assert!(msg.contains("com_mm"), "message: {msg}");
        let msg = err_text(&format!("{MINIMAL}[route]\ninflation_m = -0.1\n"));
        assert!(msg.contains("route.inflation_m"), "message: {msg}");
        for (table, key, value) in [
            ("placement", "max_width", "0.05"),
            ("placement", "max_step_length", "0.0"),
            ("placement", "reach", "6.0"),
            ("placement", "position_decay", "1.2"),
            ("gait", "min_swing_fraction", "1.5"),
            ("gait", "stand_time", "-1.0"),
        ] {
            let msg = err_text(&format!("{MINIMAL}[{table}]\n{key} = {value}\n"));
            assert!(msg.contains(&format!("{table}.{key}")), "{key}: {msg}");
        }
        let msg = err_text(&format!("{MINIMAL}[placement]\nreach_m = 0.9\n"));
        assert!(
            msg.contains("reach_m"),
            "unknown keys of a level's table are named: {msg}"
        );
        let msg = err_text(&format!(
            "{MINIMAL}[expect]\nfootholds_in_free_space = true\n"
        ));
        assert!(msg.contains("route.map"), "message: {msg}");
        let s = parse(&format!(
            "{MINIMAL}[route]\nmap = \"maps/depot.yaml\"\ninflation_m = 0.2\n[replan]\ncom_m = 0.3\n[expect]\nfootholds_in_free_space = true\n"
        ))
        .expect("parses");
        assert_eq!(s.route.inflation_m, Some(0.2));
        assert_eq!(s.replan.com_m, 0.3);
        assert_eq!(s.replan.stance_foot_m, Replan::default().stance_foot_m);
    }

    #[test]
    fn wrong_type_is_named() {
        let msg = err_text("robot = \"r.urdf\"\nduration_s = \"long\"\n");
        assert!(msg.contains("duration_s"), "message: {msg}");
    }

    #[test]
    fn missing_robot_file_is_named_when_resolved() {
        let s = parse(MINIMAL).expect("parses");
        let err = s
            .resolve(
                Path::new("scenarios/example.toml"),
                "robot",
                Path::new("robots/nope.urdf"),
            )
            .expect_err("missing file");
        let msg = err.to_string();
        assert!(
            msg.contains("robot") && msg.contains("nope.urdf"),
            "message: {msg}"
        );
        let ok = s.resolve(
            Path::new("scenarios/example.toml"),
            "robot",
            Path::new("robots/biped.urdf"),
        );
        assert!(ok.is_ok(), "the repository's robot resolves: {ok:?}");
    }

    #[test]
    fn a_urdf_takes_the_description_beside_it_and_a_bare_urdf_is_named() {
        let scn = Path::new("scenarios/example.toml");
        // The repository's URDF has robots/biped.toml beside it: the same robot as naming the description.
        let by_urdf = parse(MINIMAL)
            .expect("parses")
            .load_robot(scn)
            .expect("loads");
        let by_toml = parse("robot = \"robots/biped.toml\"\nduration_s = 2.0\n")
            .expect("parses")
            .load_robot(scn)
            .expect("loads");
        assert_eq!(by_urdf.description, by_toml.description);
        assert_eq!(by_urdf.urdf_path, by_toml.urdf_path);
        // A URDF with no description beside it.
        let dir = std::env::temp_dir().join(format!("bare-urdf-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("temp dir");
        let urdf = dir.join("bare.urdf");
        std::fs::copy(crate::workspace_root().join("robots/biped.urdf"), &urdf).expect("copy");
        let s = parse(&format!(
            "robot = \"{}\"\nduration_s = 2.0\n",
            urdf.display()
        ))
        .expect("parses");
        let err = s.load_robot(scn).expect_err("no description");
        let _ = std::fs::remove_dir_all(&dir);
        let msg = err.to_string();
        assert!(
            msg.contains("field `robot`")
                && msg.contains("bare.toml")
                && msg.contains("docs/robot.md"),
            "message: {msg}"
        );
    }

    #[test]
    fn unknown_scenario_name_lists_the_known_ones() {
        let err = locate("no_such_scenario_xyz").expect_err("unknown");
        assert!(
            err.to_string().contains("no_such_scenario_xyz"),
            "message: {err}"
        );
    }
}
