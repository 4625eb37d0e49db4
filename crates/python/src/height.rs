//! `HeightController`: com-mid's four CoM-height controllers (constant, Algorithm 1, Algorithm 2, Eq. 38–39).

use com_mid::{
    AnyController, ControllerKind, ControllerSet, HeightController, LateralState, NominalOrbit,
};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::settings_from_kwargs;
use crate::errors::value_error;
use crate::planner::side_of;

/// The nominal lateral orbit of a periodic step (y0_rel [m], ydot0 [m/s], lambda_n [1/s²]): the LIPM orbit of
/// the point mass at `z_nominal` [m] under `gravity` [m/s²] for a step of `step_time` [s] with feet
/// `half_width` [m] either side of the path, `stance` the supporting foot.
#[pyfunction]
#[pyo3(signature = (gravity, z_nominal, step_time, half_width, stance))]
pub fn nominal_orbit(
    gravity: f64,
    z_nominal: f64,
    step_time: f64,
    half_width: f64,
    stance: &str,
) -> PyResult<(f64, f64, f64)> {
    let o = NominalOrbit::periodic(gravity, z_nominal, step_time, half_width, side_of(stance)?)
        .map_err(value_error)?;
    Ok((o.y0_rel, o.ydot0, o.lambda_n))
}

/// One of com-mid's height controllers, chosen by `kind` ("constant", "oscillation", "smoothing", "hybrid");
/// `settings` are the chosen controller's settings fields over their documented defaults.
#[pyclass(name = "HeightController", module = "biped_locomotion")]
#[derive(Debug)]
pub struct PyHeightController {
    controller: AnyController,
    orbit: Option<NominalOrbit>,
}

#[pymethods]
impl PyHeightController {
    /// Raises ValueError for an unknown kind, an unknown setting or settings the controller refuses.
    #[new]
    #[pyo3(signature = (kind = "constant", **settings))]
    fn new(kind: &str, settings: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let k = ControllerKind::from_name(kind).ok_or_else(|| {
            value_error(format!(
                "unknown height controller `{kind}`: use constant, oscillation, smoothing or hybrid"
            ))
        })?;
        let mut set = ControllerSet::default();
        match k {
            ControllerKind::Constant => {
                set.constant = settings_from_kwargs("HeightSettings", &set.constant, settings)?
            }
            ControllerKind::Oscillation => {
                set.oscillation =
                    settings_from_kwargs("OscillationSettings", &set.oscillation, settings)?
            }
            ControllerKind::Smoothing => {
                set.smoothing = settings_from_kwargs("SmoothingSettings", &set.smoothing, settings)?
            }
            ControllerKind::Hybrid => {
                set.hybrid = settings_from_kwargs("HybridSettings", &set.hybrid, settings)?
            }
        }
        let controller = k.build(&set).map_err(value_error)?;
        Ok(Self {
            controller,
            orbit: None,
        })
    }

    /// Starts a step on the nominal orbit (y0_rel [m], ydot0 [m/s], lambda_n [1/s²]) — see `nominal_orbit`.
    fn start_step(&mut self, y0_rel: f64, ydot0: f64, lambda_n: f64) -> PyResult<()> {
        let orbit = NominalOrbit {
            y0_rel,
            ydot0,
            lambda_n,
        };
        orbit.validate().map_err(value_error)?;
        self.controller.start_step(&orbit);
        self.orbit = Some(orbit);
        Ok(())
    }

    /// One tick: the lateral state relative to the stance foot (y_rel [m], ydot [m/s]) at time `t` [s] since
    /// the step started. Returns {"z" [m], "zdot" [m/s], "zddot" [m/s²], "lambda" [1/s²]} (Eq. 7–17).
    /// Raises RuntimeError before `start_step`.
    fn update<'py>(
        &mut self,
        py: Python<'py>,
        y_rel: f64,
        ydot: f64,
        t: f64,
    ) -> PyResult<Bound<'py, PyDict>> {
        let orbit = self.orbit.ok_or_else(|| {
            crate::errors::runtime_error("HeightController.update before start_step")
        })?;
        let c = self
            .controller
            .update(LateralState::new(y_rel, ydot), &orbit, t);
        let d = PyDict::new(py);
        d.set_item("z", c.z)?;
        d.set_item("zdot", c.zdot)?;
        d.set_item("zddot", c.zddot)?;
        d.set_item("lambda", c.lambda)?;
        Ok(d)
    }

    /// The last tick's diagnostics: s (manifold value, Eq. 18), v (Lyapunov function), distance, eta, sigma,
    /// switch_sign and the tick status flags.
    fn diagnostics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let g = self.controller.diagnostics();
        let d = PyDict::new(py);
        d.set_item("s", g.s)?;
        d.set_item("v", g.v)?;
        d.set_item("distance", g.distance)?;
        d.set_item("eta", g.eta)?;
        d.set_item("sigma", g.sigma)?;
        d.set_item("switch_sign", g.switch_sign)?;
        d.set_item("input_rejected", g.status.input_rejected)?;
        d.set_item("height_clamped", g.status.height_clamped)?;
        d.set_item("lambda_clamped", g.status.lambda_clamped)?;
        Ok(d)
    }

    /// The controller's name.
    #[getter]
    fn name(&self) -> &'static str {
        self.controller.name()
    }
}
