//! `RobotModel`: wbos-low's floating-base model of a URDF (Eq. 40's A(q), b + g, and the CoM terms).

use std::path::PathBuf;

use nalgebra::DVector;
use numpy::{AllowTypeChange, PyArray1, PyArray2, PyArrayLike1};
use pyo3::prelude::*;
use wbos_low::{DynamicsData, LoadOptions};

use crate::convert::{dmatrix, dvector, vector};
use crate::errors::value_error;

/// The URDF of `path`: the file itself, or the one a robot description (`robots/<name>.toml`) names.
pub fn urdf_of(path: &str) -> PyResult<PathBuf> {
    let p = PathBuf::from(path);
    if p.extension().is_some_and(|e| e == "toml") {
        let robot = runner::robot::Robot::load(&p).map_err(value_error)?;
        Ok(robot.urdf_path)
    } else {
        Ok(p)
    }
}

/// The floating-base dynamics of a URDF (wbos-low's `RobotModel`).
///
/// Coordinates (wbos-low's convention, the one `cargo xtask inspect-model` prints):
/// q = [p_world_base (x, y, z) [m], quaternion world←base (qx, qy, qz, qw), joint positions [rad]] (nq = 7 + n);
/// v = [linear velocity of the base origin, BASE axes [m/s], angular velocity, BASE axes [rad/s],
/// joint velocities [rad/s]] (nv = 6 + n). Joints depth-first from the root link (`joint_names`).
#[pyclass(name = "RobotModel", module = "biped_locomotion", frozen)]
#[derive(Debug)]
pub struct PyRobotModel {
    pub(crate) model: wbos_low::RobotModel,
    warnings: Vec<String>,
}

impl PyRobotModel {
    fn terms(&self, q: &[f64], v: Option<&[f64]>) -> PyResult<DynamicsData> {
        let mut data = DynamicsData::new(&self.model);
        let q = DVector::from_column_slice(q);
        let v = v.map_or_else(
            || DVector::zeros(self.model.nv()),
            DVector::from_column_slice,
        );
        wbos_low::compute_all_terms(&self.model, &mut data, &q, &v).map_err(value_error)?;
        Ok(data)
    }

    fn q(&self, q: &PyArrayLike1<'_, f64, AllowTypeChange>) -> PyResult<Vec<f64>> {
        vector(q, "q", Some(self.model.nq()))
    }
}

#[pymethods]
impl PyRobotModel {
    /// Loads a URDF, or the URDF a robot description (`robots/<name>.toml`) names. `strict` refuses what
    /// the permissive loader accepts with a warning (see `warnings`).
    ///
    /// Raises ValueError with the loader's message for a file that cannot be read or a bad model.
    #[new]
    #[pyo3(signature = (urdf_or_description, strict = false))]
    fn new(urdf_or_description: &str, strict: bool) -> PyResult<Self> {
        let urdf = urdf_of(urdf_or_description)?;
        let loaded = wbos_low::RobotModel::load_urdf_path(&urdf, LoadOptions { strict })
            .map_err(value_error)?;
        Ok(Self {
            model: loaded.model,
            warnings: loaded.warnings.iter().map(ToString::to_string).collect(),
        })
    }

    /// Number of generalized positions (7 + joints).
    #[getter]
    fn nq(&self) -> usize {
        self.model.nq()
    }

    /// Number of generalized velocities (6 + joints).
    #[getter]
    fn nv(&self) -> usize {
        self.model.nv()
    }

    /// Total mass [kg].
    #[getter]
    fn total_mass(&self) -> f64 {
        self.model.total_mass()
    }

    /// Names of the moving joints, in the order of q[7:] and v[6:].
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.model.joint_names().to_vec()
    }

    /// What the permissive loader accepted with a warning.
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.warnings.clone()
    }

    /// The neutral configuration: base at the origin, identity orientation, joints at zero (nq,).
    fn neutral_q<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        dvector(py, &self.model.neutral_q())
    }

    /// Joint-space mass matrix A(q) of Eq. (40), nv × nv [kg, kg·m, kg·m²].
    fn mass_matrix<'py>(
        &self,
        py: Python<'py>,
        q: PyArrayLike1<'py, f64, AllowTypeChange>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = self.q(&q)?;
        let data = self.terms(&q, None)?;
        Ok(dmatrix(py, data.mass_matrix()))
    }

    /// Bias b(q, v) + g(q) of Eq. (40): Coriolis, centrifugal and gravity generalized forces (nv,) [N, N·m].
    fn bias<'py>(
        &self,
        py: Python<'py>,
        q: PyArrayLike1<'py, f64, AllowTypeChange>,
        v: PyArrayLike1<'py, f64, AllowTypeChange>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = self.q(&q)?;
        let v = vector(&v, "v", Some(self.model.nv()))?;
        let data = self.terms(&q, Some(&v))?;
        Ok(dvector(py, data.bias()))
    }

    /// Gravity generalized forces g(q) (nv,) [N, N·m].
    fn gravity<'py>(
        &self,
        py: Python<'py>,
        q: PyArrayLike1<'py, f64, AllowTypeChange>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = self.q(&q)?;
        let data = self.terms(&q, None)?;
        Ok(dvector(py, data.gravity()))
    }

    /// Centre of mass p_world_com (3,) [m], world frame.
    fn com<'py>(
        &self,
        py: Python<'py>,
        q: PyArrayLike1<'py, f64, AllowTypeChange>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = self.q(&q)?;
        let c = self.terms(&q, None)?.com();
        Ok(PyArray1::from_slice(py, c.as_slice()))
    }

    /// CoM Jacobian (3 × nv), world axes: v_world_com = J v [m/s].
    fn com_jacobian<'py>(
        &self,
        py: Python<'py>,
        q: PyArrayLike1<'py, f64, AllowTypeChange>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = self.q(&q)?;
        let data = self.terms(&q, None)?;
        Ok(dmatrix(py, data.com_jacobian()))
    }

    fn __repr__(&self) -> String {
        format!(
            "RobotModel('{}', nq={}, nv={}, mass={:.3} kg)",
            self.model.name(),
            self.model.nq(),
            self.model.nv(),
            self.model.total_mass()
        )
    }
}
