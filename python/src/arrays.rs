//! Arguments from Python: team states as `(N, d)` float64 arrays (any array-like, C- or
//! F-ordered, converted once), and names of backends, frameworks, integrators and precisions,
//! each checked with an error that names the argument.

use numpy::{AllowTypeChange, PyArrayLike2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use swarm_rmp::batch::Precision;
use swarm_rmp::sim::{Backend, Integrator};
use swarm_rmp::Framework;

use crate::errors::invalid;

/// A team state: an array-like of shape `(N, d)`, converted to float64 ([`read_state`]).
pub type StateArg<'py> = Bound<'py, PyAny>;

/// Copies `state` (argument `what`) robot by robot into `into`, after checking that it is an
/// array-like of numbers of shape `(robots, dim)`: any other shape (a flat array too) is an
/// error naming the shape expected and the one given.
pub fn read_state(state: &StateArg<'_>, what: &str, robots: usize, dim: usize, into: &mut [f64]) -> PyResult<()> {
    let expected =
        format!("expected an array of shape ({robots}, {dim}): one row per robot, one column per coordinate");
    let Ok(array) = state.extract::<PyArrayLike2<'_, f64, AllowTypeChange>>() else {
        // Not two-dimensional numbers: say what numpy makes of it.
        let shape = state.py().import("numpy").and_then(|np| np.call_method1("shape", (state,)));
        let got = shape.map_or_else(|_| "not an array of numbers".to_string(), |s| format!("got shape {s}"));
        return Err(invalid(what, format!("{expected}; {got}")));
    };
    let shape = array.shape();
    if shape != [robots, dim] {
        return Err(invalid(what, format!("{expected}; got shape ({}, {})", shape[0], shape[1])));
    }
    into.iter_mut().zip(array.as_array().iter()).for_each(|(o, &v)| *o = v);
    Ok(())
}

/// The value among `options` whose name is `value`, for argument `what`.
fn choice<T: std::fmt::Display + Copy>(what: &str, value: &str, options: &[T]) -> PyResult<T> {
    options.iter().copied().find(|o| o.to_string() == value).ok_or_else(|| {
        let names: Vec<String> = options.iter().map(|o| format!("{o:?}", o = o.to_string())).collect();
        invalid(what, format!("expected one of {}, got {value:?}", names.join(", ")))
    })
}

/// `backend`: "reference", "cpu" or "gpu".
pub fn backend(value: &str) -> PyResult<Backend> {
    choice("backend", value, &[Backend::Reference, Backend::Cpu, Backend::Gpu])
}

/// `framework`: "centralized" or "decentralized", or the scenario's own.
pub fn framework(value: Option<&str>) -> PyResult<Option<Framework>> {
    value.map(|v| choice("framework", v, &[Framework::Centralized, Framework::Decentralized])).transpose()
}

/// `integrator`: "euler" or "rk4", or the scenario's own.
pub fn integrator(value: Option<&str>) -> PyResult<Option<Integrator>> {
    value.map(|v| choice("integrator", v, &[Integrator::Euler, Integrator::Rk4])).transpose()
}

/// `precision`: "f32" or "f64", or the backend's default.
pub fn precision(value: Option<&str>) -> PyResult<Option<Precision>> {
    value.map(|v| choice("precision", v, &[Precision::F32, Precision::F64])).transpose()
}
