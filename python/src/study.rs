//! `MonteCarloResult`: a study's rows (numpy columns, or `rollouts.csv`'s text) and its
//! summary, written whole to a directory, pickled as its two files (so that Dask can carry it
//! between processes), and merged from shards exactly as `swarm-rmp merge` merges them.

use std::path::{Path, PathBuf};

use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};
use swarm_rmp::montecarlo::{keep, KeptRun, Results, Row};

use crate::errors::to_py;
use crate::run_result::{json, RunResult};

/// A row's metric, if it has it.
type Metric = dyn Fn(&Row) -> Option<f64>;

/// A callable and its arguments: how a pickled object is rebuilt.
type Reduced<'py> = (Bound<'py, PyAny>, (Bound<'py, PyBytes>, Bound<'py, PyBytes>));

/// A Monte Carlo study's results (or a shard's).
#[pyclass(module = "swarm_rmp._native", frozen)]
pub struct MonteCarloResult {
    inner: Results,
    /// The worst rollouts rerun (`montecarlo(keep=K)`); not carried by pickling or merges.
    kept: Vec<KeptRun>,
}

impl MonteCarloResult {
    pub fn new(inner: Results) -> Self {
        Self { inner, kept: Vec::new() }
    }

    pub fn with_kept(inner: Results, kept: Vec<KeptRun>) -> Self {
        Self { inner, kept }
    }
}

#[pymethods]
impl MonteCarloResult {
    /// `summary.json` as a dict.
    #[getter]
    fn summary(&self, py: Python<'_>) -> PyResult<PyObject> {
        json(py, &self.inner.summary_json())
    }

    /// `rollouts.csv` as text.
    #[getter]
    fn csv(&self) -> PyResult<String> {
        Ok(String::from_utf8(self.inner.csv().map_err(to_py)?).expect("CSV is UTF-8"))
    }

    /// The rows as columns named as in `rollouts.csv`: `index` (int64), each varied
    /// parameter and each metric (float64, NaN where the CSV cell is empty), `failure` (a
    /// list of str or None).
    #[getter]
    fn rollouts<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let rows = &self.inner.rows;
        let columns = PyDict::new(py);
        let index: Vec<i64> = rows.iter().map(|r| r.index as i64).collect();
        columns.set_item("index", PyArray1::from_vec(py, index))?;
        for (k, name) in self.inner.summary.identity.parameters.iter().enumerate() {
            let values: Vec<f64> = rows.iter().map(|r| r.parameters.get(k).copied().unwrap_or(f64::NAN)).collect();
            columns.set_item(name, PyArray1::from_vec(py, values))?;
        }
        let metric = |f: &Metric| -> Vec<f64> { rows.iter().map(|r| f(r).unwrap_or(f64::NAN)).collect() };
        let metrics: [(&str, &Metric); 9] = [
            ("min_pair_distance", &|r| r.min_pair_distance),
            ("first_collision_time", &|r| r.first_collision_time),
            ("collisions", &|r| r.collisions.map(|c| c as f64)),
            ("max_edge_error", &|r| r.max_edge_error),
            ("final_edge_error", &|r| r.final_edge_error),
            ("final_goal_error", &|r| r.final_goal_error),
            ("goals_reached", &|r| r.goals_reached),
            ("time_to_goals", &|r| r.time_to_goals),
            ("lyapunov_max_increase", &|r| r.lyapunov_max_increase),
        ];
        for (name, f) in metrics {
            columns.set_item(name, PyArray1::from_vec(py, metric(f)))?;
        }
        columns.set_item("failure", rows.iter().map(|r| r.failure.clone()).collect::<Vec<_>>())?;
        Ok(columns)
    }

    /// The rows as a pandas DataFrame (pandas must be installed).
    fn to_pandas<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let pandas = py
            .import("pandas")
            .map_err(|_| pyo3::exceptions::PyImportError::new_err("to_pandas() needs pandas: pip install pandas"))?;
        pandas.call_method1("DataFrame", (self.rollouts(py)?,))
    }

    /// Writes `rollouts.csv`, `summary.json`, `histograms.svg` and `study.html` into `dir`,
    /// whole or not at all, and each kept rollout's run files into `dir/rollout-R/` (what
    /// `swarm-rmp montecarlo --out DIR --keep K` writes).
    fn save(&self, dir: PathBuf) -> PyResult<()> {
        keep::write(&dir, &self.inner, &self.kept).map_err(to_py)
    }

    /// What one would otherwise miss: results that hold only part of the study (a shard, an
    /// interruption), kept rollouts that could not be rerun.
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.inner.warnings().into_iter().chain(self.kept.iter().filter_map(KeptRun::warning)).collect()
    }

    /// The kept rollouts, worst first (`montecarlo(keep=K)`): a dict from each rollout's index
    /// to its rerun as a `RunResult` (its states, summary and viewer; for a rollout that failed
    /// in the study, up to its failure, with `summary["failure"]`), or to the reason it has
    /// none (a str: its rerun could not begin).
    #[getter]
    fn kept<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let kept = PyDict::new(py);
        for k in &self.kept {
            match &k.rerun {
                Ok((scenario, run, outputs)) => {
                    let result = RunResult::new(py, scenario, (run.clone(), outputs.clone()))?;
                    kept.set_item(k.row.index, Py::new(py, result)?)?
                }
                Err(why) => kept.set_item(k.row.index, why)?,
            }
        }
        Ok(kept)
    }

    /// The number of rows.
    fn __len__(&self) -> usize {
        self.inner.rows.len()
    }

    fn __repr__(&self) -> String {
        let s = &self.inner.summary;
        format!(
            "MonteCarloResult({:?}, rollouts={}, collision_probability={}, success_probability={}, complete={})",
            s.identity.scenario,
            s.statistics.rollouts,
            s.statistics.collision_probability,
            s.statistics.success_probability,
            s.complete
        )
    }

    /// Pickles as its two files.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Reduced<'py>> {
        let rebuild = py.import("swarm_rmp._native")?.getattr("results_from_files")?;
        let (rows, summary) = (self.inner.csv().map_err(to_py)?, self.inner.summary_json());
        Ok((rebuild, (PyBytes::new(py, &rows), PyBytes::new(py, summary.as_bytes()))))
    }
}

/// The results whose `rollouts.csv` and `summary.json` are `rows` and `summary` (bytes).
#[pyfunction]
pub fn results_from_files(rows: &[u8], summary: &[u8]) -> PyResult<MonteCarloResult> {
    let summary =
        std::str::from_utf8(summary).map_err(|e| crate::errors::invalid("summary", format!("not UTF-8 text: {e}")))?;
    Ok(MonteCarloResult::new(Results::parse(rows, summary, Path::new("<results>")).map_err(to_py)?))
}

/// Shards of one study merged into the results of one unsharded run (as `swarm-rmp merge`):
/// the same rows, the statistics of all of them; an error if two hold the same rollout or
/// they are of different studies.
#[pyfunction]
pub fn merge(results: Vec<PyRef<'_, MonteCarloResult>>) -> PyResult<MonteCarloResult> {
    let parts = results.iter().enumerate().map(|(k, r)| (format!("results[{k}]"), r.inner.clone())).collect();
    Ok(MonteCarloResult::new(Results::merge(parts).map_err(to_py)?))
}
