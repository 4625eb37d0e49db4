//! Scenarios from Python: `run_scenario` (the path of `cargo xtask run-scenario`), `load_log` (a run's
//! `log.csv` as numpy columns), `export_mjcf`, and what a plant of a scenario is built from.

use std::path::{Path, PathBuf};

use biped_sim::{InitialState, RobotSpec, SimSettings, World};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use runner::Scenario;
use runner::plant_choice::PlantKind;

use crate::errors::{run_error, runtime_error, value_error};

/// A scenario by name (`scenarios/<name>.toml` of the repository the module was built from) or path, with
/// its `plant` overridden by `plant` ("rapier" | "mujoco") when given.
pub fn load_scenario(name_or_path: &str, plant: Option<&str>) -> PyResult<(PathBuf, Scenario)> {
    let path = runner::scenario::locate(name_or_path).map_err(value_error)?;
    let mut s = Scenario::load(&path).map_err(value_error)?;
    if let Some(name) = plant {
        let kind = PlantKind::parse(name).map_err(|e| value_error(format!("plant: {e}")))?;
        if !kind.available() {
            return Err(value_error(format!(
                "plant {name}: {}",
                runner::plant_choice::MUJOCO_DISABLED
            )));
        }
        s.plant = kind;
    }
    Ok((path, s))
}

/// What a plant of the scenario is built from: the runner's own [`runner::closed_loop::plant_inputs`] (the
/// robot with the scenario's model error, the plant settings, the world, the standing start), its errors as
/// Python exceptions.
pub fn plant_inputs(
    s: &Scenario,
    scenario_path: &Path,
) -> PyResult<(RobotSpec, SimSettings, World, InitialState)> {
    runner::closed_loop::plant_inputs(s, scenario_path).map_err(run_error)
}

/// A JSON value as Python objects (through the `json` module).
pub fn json_to_py<'py>(py: Python<'py>, v: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (v.to_string(),))
}

/// Runs a scenario (name or path) to its end or a fall and writes its outputs (summary.json, log.csv,
/// steps.csv, plots, report.html) into `out` (default: `runs/<scenario>/` of the repository, as the CLI).
/// `plant` overrides the scenario's simulator ("rapier"; "mujoco" needs a build with the feature).
/// Returns the summary (what summary.json holds) as a dict. The GIL is released during the run.
///
/// Raises ValueError with the runner's message for a bad scenario, RuntimeError when the outputs cannot be
/// written.
#[pyfunction]
#[pyo3(signature = (name_or_path, out = None, plant = None))]
pub fn run_scenario<'py>(
    py: Python<'py>,
    name_or_path: &str,
    out: Option<PathBuf>,
    plant: Option<&str>,
) -> PyResult<Bound<'py, PyAny>> {
    let (path, s) = load_scenario(name_or_path, plant)?;
    let out = out.unwrap_or_else(|| runner::workspace_root().join("runs").join(&s.name));
    let report = py
        .detach(|| runner::run_scenario(&path, &s, &out, &mut |_| {}))
        .map_err(run_error)?;
    let v = serde_json::to_value(&report.summary).map_err(runtime_error)?;
    json_to_py(py, &v)
}

/// One parsed CSV column: numbers when every entry is one, text otherwise.
#[derive(Debug, Clone, PartialEq)]
pub enum Column {
    /// Every entry parsed as a number.
    Numbers(Vec<f64>),
    /// At least one entry is not a number.
    Text(Vec<String>),
}

/// Parses CSV text with a header line into named columns. Errors name the line that has the wrong number of
/// fields.
pub fn parse_csv(text: &str, what: &str) -> Result<Vec<(String, Column)>, String> {
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .ok_or_else(|| format!("{what} is empty"))?
        .split(',')
        .map(|h| h.trim().to_owned())
        .collect();
    let mut text_cols: Vec<Vec<String>> = vec![Vec::new(); header.len()];
    for (k, line) in lines.enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let fields: Vec<&str> = line.split(',').collect();
        if fields.len() != header.len() {
            return Err(format!(
                "{what}: line {} has {} fields, the header {}",
                k + 2,
                fields.len(),
                header.len()
            ));
        }
        for (c, f) in fields.iter().enumerate() {
            text_cols[c].push(f.trim().to_owned());
        }
    }
    Ok(header
        .into_iter()
        .zip(text_cols)
        .map(|(h, col)| {
            let numbers: Option<Vec<f64>> = col.iter().map(|x| x.parse::<f64>().ok()).collect();
            (h, numbers.map_or(Column::Text(col), Column::Numbers))
        })
        .collect())
}

/// The log of a run as a dict of numpy arrays, one per column (float64; text columns such as `stance` as numpy
/// string arrays), ready for `pandas.DataFrame(log)`: `dir/log.csv` (as `run_scenario` or `cargo xtask
/// run-scenario` write it) or, where the run wrote only `dir/log.parquet` (`--log-format parquet`), that file,
/// read with pyarrow (`pip install pyarrow`; its columns come out as numpy arrays the same way). Columns and
/// units: docs/python.md and docs/logs.md (t [s], com_* [m, m/s], `tau_<joint>` [N·m], …). Raises ValueError
/// for a missing or malformed file, ImportError for a Parquet log without pyarrow.
#[pyfunction]
pub fn load_log<'py>(py: Python<'py>, dir: PathBuf) -> PyResult<Bound<'py, PyDict>> {
    let file = dir.join("log.csv");
    let parquet = dir.join("log.parquet");
    if !file.exists() && parquet.exists() {
        return load_parquet(py, &parquet);
    }
    let text = std::fs::read_to_string(&file)
        .map_err(|e| value_error(format!("cannot read {}: {e}", file.display())))?;
    let cols = py
        .detach(|| parse_csv(&text, &file.display().to_string()))
        .map_err(value_error)?;
    let np = py.import("numpy")?;
    let d = PyDict::new(py);
    for (name, col) in cols {
        match col {
            Column::Numbers(v) => d.set_item(name, PyArray1::from_vec(py, v))?,
            Column::Text(v) => d.set_item(name, np.call_method1("array", (v,))?)?,
        }
    }
    Ok(d)
}

/// `log.parquet` through pyarrow: each column as a numpy array (booleans as float64 0/1, as in the CSV).
fn load_parquet<'py>(py: Python<'py>, file: &std::path::Path) -> PyResult<Bound<'py, PyDict>> {
    let pq = py.import("pyarrow.parquet").map_err(|_| {
        pyo3::exceptions::PyImportError::new_err(format!(
            "{} is a Parquet log: reading it needs pyarrow (pip install pyarrow)",
            file.display()
        ))
    })?;
    let table = pq.call_method1("read_table", (file.display().to_string(),))?;
    let np = py.import("numpy")?;
    let d = PyDict::new(py);
    let names: Vec<String> = table.getattr("column_names")?.extract()?;
    for name in names {
        let col = table.call_method1("column", (name.as_str(),))?;
        let arr = np.call_method1("asarray", (col.call_method0("to_numpy")?,))?;
        let kind: String = arr.getattr("dtype")?.getattr("kind")?.extract()?;
        let arr = match kind.as_str() {
            "b" | "i" | "u" | "f" => arr.call_method1("astype", ("float64",))?,
            _ => np.call_method1("array", (arr.call_method0("tolist")?,))?,
        };
        d.set_item(name, arr)?;
    }
    Ok(d)
}

/// The MJCF (MuJoCo XML) of a scenario's robot and world: the model biped-sim's MuJoCo plant loads (pure
/// string generation, no MuJoCo needed). Raises ValueError for a bad scenario or robot.
#[pyfunction]
#[pyo3(signature = (scenario = "walk_forward"))]
pub fn export_mjcf(scenario: &str) -> PyResult<String> {
    let (path, s) = load_scenario(scenario, None)?;
    let (spec, settings, world, _) = plant_inputs(&s, &path)?;
    biped_sim::mujoco::write_mjcf(&spec, &settings, &world, false)
        .map(|m| m.xml)
        .map_err(value_error)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_columns_are_numbers_or_text_and_a_short_line_is_named() {
        let cols = parse_csv("t,stance\n0.0,left\n0.001,double\n", "log").expect("parses");
        assert_eq!(cols[0], ("t".into(), Column::Numbers(vec![0.0, 0.001])));
        assert_eq!(
            cols[1],
            (
                "stance".into(),
                Column::Text(vec!["left".into(), "double".into()])
            )
        );
        let err = parse_csv("a,b\n1,2\n3\n", "log").expect_err("short line");
        assert!(err.contains("line 3"), "{err}");
    }
}
