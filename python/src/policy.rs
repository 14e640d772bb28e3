//! `Policy`: a scenario's policy opened once on a backend, for a control loop written in
//! Python (a Robotarium script): `accel(x, v, t)` at every step, with its state buffers and
//! the backend's reused: a call allocates its output array (and, on a batched backend, the
//! backend's readback of the accelerations).

use std::sync::Mutex;

use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use swarm_rmp::LoopPolicy;

use crate::arrays::{read_state, StateArg};
use crate::errors::{invalid, to_py};

/// Positions and velocities `(N, d)`.
type States<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>);

/// A scenario's policy on one backend: `accel(x, v, t)` at any state.
#[pyclass(module = "swarm_rmp._native", name = "Policy", frozen)]
pub struct PyPolicy {
    robots: usize,
    dim: usize,
    /// The policy and its buffers (a Python object may be shared between threads).
    state: Mutex<State>,
}

/// A policy and the buffers of its calls (`a`: the accelerations of `euler`'s steps).
struct State {
    policy: LoopPolicy,
    x: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
}

impl PyPolicy {
    pub fn new(policy: LoopPolicy, robots: usize, dim: usize) -> Self {
        let len = robots * dim;
        Self {
            robots,
            dim,
            state: Mutex::new(State { policy, x: vec![0.0; len], v: vec![0.0; len], a: vec![0.0; len] }),
        }
    }

    /// Reads `x` and `v` into the buffers of `state`.
    fn read(&self, state: &mut State, x: &StateArg<'_>, v: &StateArg<'_>) -> PyResult<()> {
        read_state(x, "x", self.robots, self.dim, &mut state.x)?;
        read_state(v, "v", self.robots, self.dim, &mut state.v)
    }
}

#[pymethods]
impl PyPolicy {
    /// The accelerations `(N, d)` at positions `x` and velocities `v` `(N, d)` and time `t`.
    #[pyo3(signature = (x, v, t = 0.0))]
    pub fn accel<'py>(
        &self,
        py: Python<'py>,
        x: StateArg<'py>,
        v: StateArg<'py>,
        t: f64,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let mut guard = self.state.lock().expect("no panic holds it");
        let state = &mut *guard;
        self.read(state, &x, &v)?;
        let out = PyArray2::<f64>::zeros(py, [self.robots, self.dim], false);
        // A new C-ordered array: contiguous, and not shared yet.
        let a = unsafe { out.as_slice_mut() }.expect("a new array is contiguous");
        state.policy.accel(&state.x, &state.v, t, a).map_err(to_py)?;
        Ok(out)
    }

    /// `steps` steps of semi-implicit Euler (`v += a dt`, then `x += v dt`) from `(x, v)` at
    /// time `t`, inside Rust: the final `(x, v)`. The same loop as one written in Python around
    /// `accel`, without Python in it (docs/python.md's overhead benchmark compares the two).
    #[pyo3(signature = (x, v, dt, steps, t = 0.0))]
    fn euler<'py>(
        &self,
        py: Python<'py>,
        x: StateArg<'py>,
        v: StateArg<'py>,
        dt: f64,
        steps: usize,
        t: f64,
    ) -> PyResult<States<'py>> {
        if !(dt > 0.0 && dt.is_finite()) {
            return Err(invalid("dt", format!("must be positive and finite, got {dt}")));
        }
        let mut guard = self.state.lock().expect("no panic holds it");
        let state = &mut *guard;
        self.read(state, &x, &v)?;
        let State { policy, x: xs, v: vs, a } = state;
        for k in 0..steps {
            policy.accel(xs, vs, t + k as f64 * dt, a).map_err(to_py)?;
            for ((x, v), a) in xs.iter_mut().zip(vs.iter_mut()).zip(a.iter()) {
                *v += a * dt;
                *x += *v * dt;
            }
        }
        let array = |flat: &[f64]| PyArray1::from_slice(py, flat).reshape([self.robots, self.dim]);
        Ok((array(xs)?, array(vs)?))
    }

    /// Its number of robots.
    #[getter]
    fn robots(&self) -> usize {
        self.robots
    }

    /// The dimension of the robots' space.
    #[getter]
    fn dim(&self) -> usize {
        self.dim
    }
}
