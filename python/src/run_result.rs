//! `RunResult`: a finished run's states as numpy arrays, its summary, warnings and outcome,
//! and its files (`save`), its viewer inline in Jupyter and its matplotlib animation.

use std::path::PathBuf;

use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyAny;
use swarm_rmp::outputs::{files, RunOutputs};
use swarm_rmp::Scenario;

use crate::errors::to_py;

/// `json.loads(text)`.
pub fn json(py: Python<'_>, text: &str) -> PyResult<PyObject> {
    Ok(py.import("json")?.call_method1("loads", (text,))?.unbind())
}

/// A finished run: times `t` `(T,)`, positions `x` and velocities `v` `(T, N, d)` of the kept
/// states, in a team with headings `headings` `(T, N, 3)` (heading, v, ω; else `None`),
/// `summary` (the dict of `summary.json`), `warnings`, and `save(dir)`.
#[pyclass(module = "swarm_rmp._native", frozen)]
pub struct RunResult {
    /// Times of the kept states, seconds.
    #[pyo3(get)]
    t: Py<PyAny>,
    /// Positions of the kept states, `(T, N, d)`.
    #[pyo3(get)]
    x: Py<PyAny>,
    /// Velocities of the kept states, `(T, N, d)`.
    #[pyo3(get)]
    v: Py<PyAny>,
    /// Each robot's heading and commands `(θ, v, ω)` at the kept states, `(T, N, 3)`, where
    /// the team has robots with headings (unicycles, look-ahead robots; zeros for a robot of
    /// another kind); else `None`.
    #[pyo3(get)]
    headings: Option<Py<PyAny>>,
    /// `summary.json` as a dict.
    #[pyo3(get)]
    summary: Py<PyAny>,
    /// What a user would otherwise miss about the run.
    #[pyo3(get)]
    warnings: Vec<String>,
    /// The outcome in one line, as `swarm-rmp run` says it.
    #[pyo3(get)]
    outcome: String,
    files: Vec<(&'static str, Vec<u8>)>,
    /// What `repr` shows: its size and its outcome.
    repr: String,
}

impl RunResult {
    pub(crate) fn new(
        py: Python<'_>,
        scenario: &Scenario,
        (run, outputs): (swarm_rmp::sim::Run, RunOutputs),
    ) -> PyResult<Self> {
        let (n, d, kept) = (scenario.robots(), scenario.dim, run.samples.len());
        let t: Vec<f64> = run.samples.iter().map(|s| s.t).collect();
        let span = |t: Option<&f64>| t.copied().unwrap_or(0.0);
        let repr = format!(
            "<RunResult: {n} robots in {d}-D, {kept} states from t = {} to {} s; {}>",
            span(t.first()),
            span(t.last()),
            outputs.outcome
        );
        let stack = |state: &dyn Fn(&swarm_rmp::sim::Sample) -> &[f64]| -> PyResult<Py<PyAny>> {
            let flat: Vec<f64> = run.samples.iter().flat_map(|s| state(s).iter().copied()).collect();
            Ok(PyArray1::from_vec(py, flat).reshape([kept, n, d])?.into_any().unbind())
        };
        let headings = match run.samples.first().is_some_and(|s| !s.headings.is_empty()) {
            true => {
                let flat: Vec<f64> =
                    run.samples.iter().flat_map(|s| s.headings.as_flattened().iter().copied()).collect();
                Some(PyArray1::from_vec(py, flat).reshape([kept, n, 3])?.into_any().unbind())
            }
            false => None,
        };
        Ok(Self {
            headings,
            t: PyArray1::from_vec(py, t).into_any().unbind(),
            x: stack(&|s| s.q.as_slice())?,
            v: stack(&|s| s.qd.as_slice())?,
            summary: json(py, &outputs.summary)?,
            warnings: outputs.warnings,
            outcome: outputs.outcome,
            files: outputs.files,
            repr,
        })
    }
}

#[pymethods]
impl RunResult {
    fn __repr__(&self) -> String {
        self.repr.clone()
    }

    /// Writes the files `swarm-rmp run` writes (`trajectory.csv`, `summary.json`, `plot.svg`,
    /// `plot.png`, `viewer.html`) into `dir`, whole or not at all.
    fn save(&self, dir: PathBuf) -> PyResult<()> {
        files::write_all(&dir, &self.files).map_err(to_py)
    }

    /// The run's viewer (`viewer.html`), inline in a Jupyter notebook: an `<iframe>` whose
    /// `srcdoc` is the page.
    fn _repr_html_(&self) -> String {
        let page = self.files.iter().find(|(name, _)| *name == "viewer.html").map(|(_, bytes)| bytes.as_slice());
        let page = String::from_utf8_lossy(page.unwrap_or_default());
        let escaped = page.replace('&', "&amp;").replace('"', "&quot;");
        format!(r#"<iframe srcdoc="{escaped}" style="width: 100%; height: 640px; border: 0"></iframe>"#)
    }

    /// The run as a matplotlib `FuncAnimation` of at most `frames` frames, `interval` ms apart,
    /// with trails of `trail` frames, on `ax` (`swarm_rmp/animation.py`; needs matplotlib).
    #[pyo3(signature = (frames = 200, interval = 40.0, trail = 20, ax = None))]
    fn animate<'py>(
        slf: &Bound<'py, Self>,
        frames: i64,
        interval: f64,
        trail: usize,
        ax: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let module = slf.py().import("swarm_rmp.animation")?;
        module.getattr("animate")?.call1((slf, frames, interval, trail, ax))
    }

    /// The files, by name, as bytes.
    fn files(&self) -> Vec<(&'static str, std::borrow::Cow<'_, [u8]>)> {
        self.files.iter().map(|(name, bytes)| (*name, std::borrow::Cow::Borrowed(bytes.as_slice()))).collect()
    }
}
