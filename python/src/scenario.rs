//! `Scenario` (a scenario file, built-in or not, with its TOML text) and `RunResult` (a run's
//! trajectory as arrays, its summary and its files).

use std::path::PathBuf;
use std::time::Instant;

use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use swarm_rmp::montecarlo::Study;
use swarm_rmp::outputs::{overrides, RunOutputs};
use swarm_rmp::scenario::{Noise, RunOptions, Size};
use swarm_rmp::sim::Stoppable;
use swarm_rmp::{Error, LoopPolicy, Scenario};

use crate::arrays::{self, StateArg};
use crate::errors::{invalid, to_py, without_gil};
use crate::policy::PyPolicy;
use crate::run_result::RunResult;
use crate::study::MonteCarloResult;

/// A scenario: robots, subtasks and settings, from a file, a built-in or TOML text.
#[pyclass(module = "swarm_rmp._native", name = "Scenario", frozen)]
pub struct PyScenario {
    pub(crate) inner: Scenario,
    text: String,
    /// A sized built-in's `robots`, `seed` and leaves, as a run's summary records them.
    size: Size,
}

/// The settings `run` and `montecarlo` share, as run options (the scenario's own where `None`).
fn settings(
    duration: Option<f64>,
    dt: Option<f64>,
    integrator: Option<&str>,
    framework: Option<&str>,
    backend: &str,
    precision: Option<&str>,
) -> PyResult<RunOptions> {
    Ok(RunOptions {
        framework: arrays::framework(framework)?,
        integrator: arrays::integrator(integrator)?,
        dt,
        duration,
        backend: arrays::backend(backend)?,
        precision: arrays::precision(precision)?,
        ..Default::default()
    })
}

#[pymethods]
impl PyScenario {
    /// Reads and validates the scenario file at `path`.
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<Self> {
        let text = std::fs::read_to_string(&path).map_err(|source| to_py(Error::Io { path: path.clone(), source }))?;
        Ok(Self { inner: Scenario::load(&path).map_err(to_py)?, text, size: Size::default() })
    }

    /// The built-in scenario `name` (see `builtins()`); the sized ones take `robots`, `seed`
    /// and `paper_leaves` (the paper's goal-swap leaves, which jam a crowd, in place of the
    /// crowd leaves).
    #[staticmethod]
    #[pyo3(signature = (name, robots = None, seed = None, paper_leaves = false))]
    fn builtin(name: &str, robots: Option<usize>, seed: Option<u64>, paper_leaves: bool) -> PyResult<Self> {
        let size = Size { robots, seed, paper_leaves };
        let text = Scenario::builtin_text(name, &size).map_err(to_py)?;
        Ok(Self { inner: Scenario::find_sized(name, &size).map_err(to_py)?, text, size })
    }

    /// The scenario whose file is `text`, named `name` in reports.
    #[staticmethod]
    #[pyo3(signature = (text, name = "scenario"))]
    fn from_toml(text: String, name: &str) -> PyResult<Self> {
        let inner = Scenario::parse(&text, "TOML text", name).map_err(to_py)?;
        Ok(Self { inner, text, size: Size::default() })
    }

    /// Its name.
    #[getter]
    fn name(&self) -> &str {
        &self.inner.name
    }

    /// Its number of robots.
    #[getter]
    fn robots(&self) -> usize {
        self.inner.robots()
    }

    /// The dimension of the robots' space (2 or 3).
    #[getter]
    fn dim(&self) -> usize {
        self.inner.dim
    }

    /// Its framework: "centralized", "decentralized" or "potential" (the baseline).
    #[getter]
    fn framework(&self) -> PyResult<String> {
        let framework = self.inner.run_framework(&RunOptions::default()).map_err(to_py)?;
        Ok(self.inner.framework_name(framework))
    }

    /// Its time step, seconds.
    #[getter]
    fn dt(&self) -> PyResult<f64> {
        Ok(self.inner.sim_config(&RunOptions::default()).map_err(to_py)?.dt)
    }

    /// Its duration, seconds.
    #[getter]
    fn duration(&self) -> PyResult<f64> {
        let config = self.inner.sim_config(&RunOptions::default()).map_err(to_py)?;
        Ok(config.dt * config.steps as f64)
    }

    /// Its initial positions, `(N, d)`.
    #[getter]
    fn positions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let (n, d) = (self.inner.robots(), self.inner.dim);
        PyArray1::from_slice(py, self.inner.positions.as_slice()).reshape([n, d])
    }

    /// Each robot's radius, `(N,)`, where every robot gives one (`None` otherwise).
    #[getter]
    fn radii<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.inner.radii.as_ref().map(|radii| PyArray1::from_slice(py, radii))
    }

    /// Each robot's kind, `"point"` or `"ground"` (`docs/math.md` §4.3), as a list.
    #[getter]
    fn kinds(&self) -> Vec<&'static str> {
        self.inner.kinds().iter().map(|k| k.name()).collect()
    }

    /// Its initial velocities, `(N, d)`.
    #[getter]
    fn velocities<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let (n, d) = (self.inner.robots(), self.inner.dim);
        PyArray1::from_slice(py, self.inner.velocities.as_slice()).reshape([n, d])
    }

    /// Its file's text (TOML): what `Scenario.from_toml` reads back.
    fn to_toml(&self) -> &str {
        &self.text
    }

    fn __repr__(&self) -> String {
        format!("Scenario({:?}, robots={}, dim={})", self.inner.name, self.inner.robots(), self.inner.dim)
    }

    /// The resolved accelerations `(N, d)` at positions `x` and velocities `v` `(N, d)` and
    /// time `t`, on `backend` ("reference", "cpu" or "gpu"), in the scenario's framework or
    /// `framework`: the digits of `swarm-rmp accel` at the initial state.
    #[pyo3(signature = (x, v, t = 0.0, backend = "cpu", framework = None, precision = None))]
    #[allow(clippy::too_many_arguments)]
    fn accel<'py>(
        &self,
        py: Python<'py>,
        x: StateArg<'py>,
        v: StateArg<'py>,
        t: f64,
        backend: &str,
        framework: Option<&str>,
        precision: Option<&str>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.policy(backend, framework, precision)?.accel(py, x, v, t)
    }

    /// A policy opened once on `backend`, for a control loop of one's own: `policy.accel(x,
    /// v, t)` at every step reuses its buffers.
    #[pyo3(signature = (backend = "cpu", framework = None, precision = None))]
    fn policy(&self, backend: &str, framework: Option<&str>, precision: Option<&str>) -> PyResult<PyPolicy> {
        let options = RunOptions { framework: arrays::framework(framework)?, ..Default::default() };
        let framework = self.inner.run_framework(&options).map_err(to_py)?;
        let inner = LoopPolicy::new(&self.inner, framework, arrays::backend(backend)?, arrays::precision(precision)?)
            .map_err(to_py)?;
        Ok(PyPolicy::new(inner, self.inner.robots(), self.inner.dim))
    }

    /// Simulates the scenario (its own settings, or those given) on `backend`, keeping every
    /// `every`-th state (default as `swarm-rmp run`'s: every state, or about 200,000
    /// robot-states of a swarm): a `RunResult` with the trajectory and the summary `swarm-rmp run`
    /// writes.
    #[pyo3(signature = (duration = None, dt = None, integrator = None, framework = None, backend = "cpu", every = None, precision = None, plot_every = None, divergence_bound = None))]
    #[allow(clippy::too_many_arguments)]
    fn run(
        &self,
        py: Python<'_>,
        duration: Option<f64>,
        dt: Option<f64>,
        integrator: Option<&str>,
        framework: Option<&str>,
        backend: &str,
        every: Option<usize>,
        precision: Option<&str>,
        plot_every: Option<usize>,
        divergence_bound: Option<f64>,
    ) -> PyResult<RunResult> {
        if every == Some(0) {
            return Err(invalid("every", "must be at least 1".into()));
        }
        let options = RunOptions {
            every,
            plot_every,
            divergence_bound,
            ..settings(duration, dt, integrator, framework, backend, precision)?
        };
        let scenario = &self.inner;
        let overrides = overrides(&options, &self.size);
        let (outputs, failure) = without_gil(py, |interrupted| {
            let started = Instant::now();
            let stop = |k: usize| match k % 100 == 0 && interrupted() {
                true => Err(Error::Invalid { what: "run".into(), message: "interrupted".into() }),
                false => Ok(()),
            };
            let ended = scenario.run_keeping(&options, Stoppable(stop));
            let wall = started.elapsed().as_secs_f64();
            let (run, outputs, failure) = RunOutputs::ended(scenario, &options, overrides, ended, wall, 2)?;
            Ok(((run, outputs), failure))
        })?;
        let result = RunResult::new(py, scenario, outputs)?;
        // A run that failed after keeping states beyond its start raises with them, as the
        // command writes them: the exception's `partial` is the run up to its failure.
        match failure {
            None => Ok(result),
            Some(error) => {
                let raised = to_py(error);
                raised.value(py).setattr("partial", Py::new(py, result)?)?;
                Err(raised)
            }
        }
    }

    /// Runs rollouts of the scenario's `[montecarlo]` table: `rollouts` in all with `seed`,
    /// `batch` at a time (default: as many as suit the backend), only shard `(K, N)` of them
    /// if given; `position_sigma`, `velocity_sigma`, `goal_sigma` and `sensing_sigma` set
    /// the table's sigmas (a scenario without a table needs one of them); the `keep` worst
    /// rollouts are rerun with their states (`MonteCarloResult.kept`, written by `save` as
    /// `swarm-rmp montecarlo --keep` writes them). A `MonteCarloResult`: the rows of
    /// `rollouts.csv` and `summary.json`.
    #[pyo3(signature = (rollouts, seed, backend = "cpu", batch = None, shard = None, duration = None, dt = None, integrator = None, framework = None, precision = None, position_sigma = None, velocity_sigma = None, goal_sigma = None, sensing_sigma = None, keep = 0))]
    #[allow(clippy::too_many_arguments)]
    fn montecarlo(
        &self,
        py: Python<'_>,
        rollouts: u32,
        seed: u64,
        backend: &str,
        batch: Option<usize>,
        shard: Option<(u32, u32)>,
        duration: Option<f64>,
        dt: Option<f64>,
        integrator: Option<&str>,
        framework: Option<&str>,
        precision: Option<&str>,
        position_sigma: Option<f64>,
        velocity_sigma: Option<f64>,
        goal_sigma: Option<f64>,
        sensing_sigma: Option<f64>,
        keep: usize,
    ) -> PyResult<MonteCarloResult> {
        if rollouts == 0 {
            return Err(invalid("rollouts", "must be at least 1".into()));
        }
        let options = settings(duration, dt, integrator, framework, backend, precision)?;
        let mut scenario = self.inner.clone();
        let noise = Noise { position_sigma, velocity_sigma, goal_sigma, sensing_sigma };
        scenario.set_noise(&noise).map_err(to_py)?;
        let study = Study { scenario: &scenario, seed, rollouts, shard: shard.unwrap_or((0, 1)), options, batch };
        let overrides = overrides(&study.options, &self.size);
        let (results, kept) = without_gil(py, |interrupted| {
            let stop = std::sync::atomic::AtomicBool::new(false);
            let results = study.run(|_| stop.store(interrupted(), std::sync::atomic::Ordering::Relaxed), &stop)?;
            let kept = study.keep(&results, keep, &overrides);
            Ok((results, kept))
        })?;
        Ok(MonteCarloResult::with_kept(results, kept))
    }
}
