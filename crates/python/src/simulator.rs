//! `Simulator`: a scenario's plant (biped-sim's rapier biped by default) stepped from Python.

use biped_sim::Plant;
use nalgebra::Vector3;
use numpy::{AllowTypeChange, PyArray1, PyArrayLike1};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use runner::plant_choice::ScenarioPlant;

use crate::convert::{array1, dvector, point3, rows, vector};
use crate::errors::{runtime_error, value_error};
use crate::scenario::load_scenario;

/// The robot of a scenario standing at its start pose in its world (flat ground, its boxes), simulated by
/// `plant` ("rapier"; "mujoco" in a build with biped-sim's MuJoCo plant). One `step` is one period `dt` [s].
#[pyclass(name = "Simulator", module = "biped_locomotion", unsendable)]
#[derive(Debug)]
pub struct PySimulator {
    plant: ScenarioPlant,
}

#[pymethods]
impl PySimulator {
    /// Raises ValueError with the runner's message for a bad scenario or an unavailable plant.
    #[new]
    #[pyo3(signature = (scenario = "walk_forward", plant = "rapier"))]
    fn new(scenario: &str, plant: &str) -> PyResult<Self> {
        let (path, s) = load_scenario(scenario, Some(plant))?;
        let plant = runner::closed_loop::scenario_plant(&s, &path).map_err(value_error)?;
        Ok(Self { plant })
    }

    /// Holds the actuated joint torques `tau` [N·m] (`actuated_joint_names` order; clamped to the URDF
    /// effort limits) for one period and advances it. Returns the period's events: touchdown / liftoff (foot
    /// indices), clamped (actuated joint indices). Raises ValueError for a torque vector of the wrong length
    /// and RuntimeError for a simulator fault (its message).
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        tau: PyArrayLike1<'py, f64, AllowTypeChange>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let n = self
            .plant
            .joint_info()
            .iter()
            .filter(|j| j.actuated)
            .count();
        let tau = vector(&tau, "tau", Some(n))?;
        self.plant.set_torques(&tau).map_err(value_error)?;
        let e = self.plant.step().map_err(runtime_error)?;
        let d = PyDict::new(py);
        d.set_item("touchdown", e.touchdown.iter().collect::<Vec<_>>())?;
        d.set_item("liftoff", e.liftoff.iter().collect::<Vec<_>>())?;
        d.set_item("clamped", e.clamped.iter().collect::<Vec<_>>())?;
        Ok(d)
    }

    /// The state after the last step: t [s]; q, v in RobotModel's coordinates (see WalkingController);
    /// contacts (one flag per foot); foot_forces (n_feet × 3, world axes [N]); body_contact.
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = self.plant.sensed();
        let (q, v) = runner::convert::sensed_to_qv(s).map_err(runtime_error)?;
        let d = PyDict::new(py);
        d.set_item("t", s.time)?;
        d.set_item("q", dvector(py, &q))?;
        d.set_item("v", dvector(py, &v))?;
        d.set_item(
            "contacts",
            s.feet.iter().map(|f| f.in_contact).collect::<Vec<_>>(),
        )?;
        let f: Vec<Vec<f64>> = s
            .feet
            .iter()
            .map(|f| f.f_world.as_slice().to_vec())
            .collect();
        d.set_item("foot_forces", rows(py, &f, 3))?;
        d.set_item("body_contact", s.body_contact)?;
        Ok(d)
    }

    /// Starts a push on `link`: force `force` (3,) [N], world axes, at `point` (3,) [m] in the link's frame,
    /// for `duration` [s]. Raises ValueError naming an unknown link or a bad duration.
    #[pyo3(signature = (link, force, duration, point = None))]
    fn push(
        &mut self,
        link: &str,
        force: PyArrayLike1<'_, f64, AllowTypeChange>,
        duration: f64,
        point: Option<PyArrayLike1<'_, f64, AllowTypeChange>>,
    ) -> PyResult<()> {
        let f = point3(&force, "force")?;
        let p = match &point {
            Some(p) => point3(p, "point")?,
            None => [0.0; 3],
        };
        self.plant
            .push(&biped_sim::Push {
                link: link.to_owned(),
                p_link_point: Vector3::from(p),
                f_world: Vector3::from(f),
                duration,
            })
            .map_err(value_error)
    }

    /// Simulated time [s].
    #[getter]
    fn time(&self) -> f64 {
        self.plant.time()
    }

    /// Duration of one step [s].
    #[getter]
    fn dt(&self) -> f64 {
        self.plant.dt()
    }

    /// Actuated joints, in the order of `tau`.
    #[getter]
    fn actuated_joint_names(&self) -> Vec<String> {
        self.plant
            .joint_info()
            .iter()
            .filter(|j| j.actuated)
            .map(|j| j.name.clone())
            .collect()
    }

    /// Total mass of the simulated robot [kg].
    #[getter]
    fn total_mass(&self) -> f64 {
        self.plant.total_mass()
    }

    /// The joint effort limits [N·m], `actuated_joint_names` order.
    fn effort_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let e: Vec<f64> = self
            .plant
            .joint_info()
            .iter()
            .filter(|j| j.actuated)
            .map(|j| j.effort)
            .collect();
        array1(py, &e)
    }
}
