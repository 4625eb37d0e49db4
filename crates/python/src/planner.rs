//! `Planner` and `WalkPlan`: planner-high's A* → arcs → footholds (Eq. 5–6) → LIPM CoM reference (Eq. 1–4).

use biped_core::Side;
use numpy::{AllowTypeChange, PyArray1, PyArray2, PyArrayLike1};
use planner_high::{FootstepPlanner, OccupancyGrid, PlanStart, PlannerSettings, WalkPlan};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::{point2, rows, settings_from_kwargs};
use crate::errors::value_error;

/// A side by name (`"left"` or `"right"`).
pub fn side_of(name: &str) -> PyResult<Side> {
    Side::BOTH
        .into_iter()
        .find(|s| s.name() == name)
        .ok_or_else(|| value_error(format!("unknown side `{name}`: use \"left\" or \"right\"")))
}

/// The footstep planner on one map (ROS map_server YAML + PGM).
#[pyclass(name = "Planner", module = "biped_locomotion", frozen)]
#[derive(Debug)]
pub struct PyPlanner {
    planner: planner_high::Planner,
}

#[pymethods]
impl PyPlanner {
    /// Loads the map and sets the planner up. `inflation` is the obstacle inflation radius [m] (default:
    /// PlannerSettings' `inflation_radius`); `settings` are any other PlannerSettings fields (step_length [m],
    /// step_width [m], step_time [s], com_height [m], mpc_horizon, …) over their documented defaults.
    ///
    /// Raises ValueError with the planner's message for an unreadable map or bad settings.
    #[new]
    #[pyo3(signature = (map_yaml, inflation = None, **settings))]
    fn new(
        py: Python<'_>,
        map_yaml: &str,
        inflation: Option<f64>,
        settings: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let mut s: PlannerSettings =
            settings_from_kwargs("PlannerSettings", &PlannerSettings::default(), settings)?;
        if let Some(r) = inflation {
            s.inflation_radius = r;
        }
        let path = std::path::PathBuf::from(map_yaml);
        let planner = py
            .detach(|| {
                let grid = OccupancyGrid::load_yaml(&path).map_err(|e| e.to_string())?;
                planner_high::Planner::new(&grid, s).map_err(|e| e.to_string())
            })
            .map_err(value_error)?;
        Ok(Self { planner })
    }

    /// Plans a walk from standing at `start` (x, y) [m] to `goal` (x, y) [m], world frame; `first_stance` is
    /// the foot that stays down for the first step. Raises ValueError with the planner's message (start or
    /// goal off the map or in an obstacle, unreachable goal).
    #[pyo3(signature = (start, goal, first_stance = "left"))]
    fn plan(
        &self,
        py: Python<'_>,
        start: PyArrayLike1<'_, f64, AllowTypeChange>,
        goal: PyArrayLike1<'_, f64, AllowTypeChange>,
        first_stance: &str,
    ) -> PyResult<PyWalkPlan> {
        let start = PlanStart::Standstill {
            p_world: point2(&start, "start")?,
            first_stance: side_of(first_stance)?,
        };
        let goal = point2(&goal, "goal")?;
        let plan = py
            .detach(|| self.planner.plan(&start, goal))
            .map_err(value_error)?;
        Ok(PyWalkPlan { plan })
    }

    /// The effective inflation radius of the obstacles [m].
    #[getter]
    fn inflation(&self) -> f64 {
        self.planner.settings().inflation_radius
    }
}

/// A walk plan: the footholds (CoPs), the midpoints of Eq. 5 and the CoM reference of Eq. 1–4, world frame.
#[pyclass(name = "WalkPlan", module = "biped_locomotion", frozen)]
#[derive(Debug)]
pub struct PyWalkPlan {
    pub(crate) plan: WalkPlan,
}

#[pymethods]
impl PyWalkPlan {
    /// Footholds p_world_foothold (N × 2) [m], in stepping order (index 0: the first stance foot).
    #[getter]
    fn footholds<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let r: Vec<Vec<f64>> = self.plan.footsteps.iter().map(|f| vec![f.x, f.y]).collect();
        rows(py, &r, 2)
    }

    /// Side of each foothold ("left" / "right").
    #[getter]
    fn foothold_sides(&self) -> Vec<&'static str> {
        self.plan.footsteps.iter().map(|f| f.side.name()).collect()
    }

    /// Nominal time each foothold starts supporting (N,) [s].
    #[getter]
    fn foothold_times<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let t: Vec<f64> = self.plan.footsteps.iter().map(|f| f.t).collect();
        PyArray1::from_vec(py, t)
    }

    /// Midpoints of Eq. 5 on the path (M × 2) [m].
    #[getter]
    fn midpoints<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let r: Vec<Vec<f64>> = self.plan.midpoints.iter().map(|p| p.to_vec()).collect();
        rows(py, &r, 2)
    }

    /// The collision-free polyline (P × 2) [m].
    #[getter]
    fn path<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let r: Vec<Vec<f64>> = self.plan.path.iter().map(|p| p.to_vec()).collect();
        rows(py, &r, 2)
    }

    /// CoM reference (K × 7), one row per MPC period: t [s], x [m], vx [m/s], ax [m/s²], y [m], vy [m/s],
    /// ay [m/s²] (world frame).
    #[getter]
    fn com<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let r: Vec<Vec<f64>> = self
            .plan
            .com
            .iter()
            .map(|c| vec![c.t, c.x, c.vx, c.ax, c.y, c.vy, c.ay])
            .collect();
        rows(py, &r, 7)
    }

    /// Nominal step time [s].
    #[getter]
    fn step_time(&self) -> f64 {
        self.plan.step_time
    }

    /// CoM height of the LIPM [m].
    #[getter]
    fn com_height(&self) -> f64 {
        self.plan.com_height
    }

    /// Length of the path [m].
    #[getter]
    fn path_length(&self) -> f64 {
        self.plan.path_length
    }

    /// Duration of the plan [s].
    #[getter]
    fn duration(&self) -> f64 {
        self.plan.duration()
    }

    fn __len__(&self) -> usize {
        self.plan.footsteps.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "WalkPlan({} footholds, {:.2} m, {:.2} s)",
            self.plan.footsteps.len(),
            self.plan.path_length,
            self.plan.duration()
        )
    }
}
