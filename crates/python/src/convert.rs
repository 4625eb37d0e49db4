//! numpy arrays in and out, and keyword settings onto a settings struct's documented defaults.

use nalgebra::{DMatrix, DVector};
use numpy::ndarray::Array2;
use numpy::{AllowTypeChange, IntoPyArray, PyArray1, PyArray2, PyArrayLike1};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use serde::Serialize;
use serde::de::DeserializeOwned;

use crate::errors::value_error;

/// A 1-D float vector of length `expected` (`None`: any length), named `what` in the error.
pub fn vector(
    a: &PyArrayLike1<'_, f64, AllowTypeChange>,
    what: &str,
    expected: Option<usize>,
) -> PyResult<Vec<f64>> {
    let v: Vec<f64> = a.as_array().iter().copied().collect();
    if let Some(n) = expected
        && v.len() != n
    {
        return Err(value_error(format!(
            "{what} has {} entries, expected {n}",
            v.len()
        )));
    }
    if v.iter().any(|x| !x.is_finite()) {
        return Err(value_error(format!("{what} has a non-finite entry")));
    }
    Ok(v)
}

/// A 2-vector `[m]` (a point on the ground plane).
pub fn point2(a: &PyArrayLike1<'_, f64, AllowTypeChange>, what: &str) -> PyResult<[f64; 2]> {
    let v = vector(a, what, Some(2))?;
    Ok([v[0], v[1]])
}

/// A 3-vector.
pub fn point3(a: &PyArrayLike1<'_, f64, AllowTypeChange>, what: &str) -> PyResult<[f64; 3]> {
    let v = vector(a, what, Some(3))?;
    Ok([v[0], v[1], v[2]])
}

/// A numpy vector.
pub fn array1<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v)
}

/// A numpy vector of a nalgebra vector.
pub fn dvector<'py>(py: Python<'py>, v: &DVector<f64>) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v.as_slice())
}

/// A numpy matrix (row-major, C order) of a nalgebra matrix.
pub fn dmatrix<'py>(py: Python<'py>, m: &DMatrix<f64>) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn((m.nrows(), m.ncols()), |(r, c)| m[(r, c)]).into_pyarray(py)
}

/// A numpy matrix of rows of equal length `ncols` (an empty list gives a 0 × `ncols` matrix).
pub fn rows<'py>(py: Python<'py>, rows: &[Vec<f64>], ncols: usize) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn((rows.len(), ncols), |(r, c)| rows[r][c]).into_pyarray(py)
}

/// `defaults` with the entries of `kwargs` (field names of `T`, nested tables as dicts) put over them.
/// Unknown names are refused, naming the name and the known ones; the settings' own `validate` runs later.
pub fn settings_from_kwargs<T: Serialize + DeserializeOwned>(
    what: &str,
    defaults: &T,
    kwargs: Option<&Bound<'_, PyDict>>,
) -> PyResult<T> {
    let Some(kwargs) = kwargs else {
        return serde_json::from_value(serde_json::to_value(defaults).map_err(value_error)?)
            .map_err(value_error);
    };
    let py = kwargs.py();
    let text: String = py
        .import("json")?
        .call_method1("dumps", (kwargs,))?
        .extract()?;
    let given: serde_json::Value = serde_json::from_str(&text).map_err(value_error)?;
    let mut base = serde_json::to_value(defaults).map_err(value_error)?;
    merge(what, &mut base, given)?;
    serde_json::from_value(base).map_err(|e| value_error(format!("{what}: {e}")))
}

/// Puts `given` over `base`, recursing into tables; a key `base` lacks is an error.
fn merge(what: &str, base: &mut serde_json::Value, given: serde_json::Value) -> PyResult<()> {
    match (base, given) {
        (serde_json::Value::Object(b), serde_json::Value::Object(g)) => {
            for (k, v) in g {
                let known: Vec<&str> = b.keys().map(String::as_str).collect();
                let known = known.join(", ");
                let Some(slot) = b.get_mut(&k) else {
                    return Err(value_error(format!(
                        "{what}: unknown setting `{k}` (known: {known})"
                    )));
                };
                if slot.is_object() && v.is_object() {
                    merge(&format!("{what}.{k}"), slot, v)?;
                } else {
                    *slot = v;
                }
            }
            Ok(())
        }
        (b, g) => {
            *b = g;
            Ok(())
        }
    }
}
