//! The crate's errors as Python exceptions: each kind of `swarm_rmp::Error` raises its class of
//! `swarm_rmp.errors` (all `SwarmRmpError`s; bad input also a `ValueError`, a failed run or
//! device also a `RuntimeError`, a file also an `OSError`) with the CLI's message.

use std::sync::Mutex;

use pyo3::prelude::*;
use pyo3::types::PyType;
use swarm_rmp::Error;

/// The `swarm_rmp.errors` class that `e` raises.
fn class_of(e: &Error) -> &'static str {
    match e {
        Error::Scenario { .. }
        | Error::Invalid { .. }
        | Error::Dimension { .. }
        | Error::RobotIndex { .. }
        | Error::StartsInside { .. } => "InputError",
        Error::SingularMetric { .. }
        | Error::IllConditioned { .. }
        | Error::NonFinite { .. }
        | Error::Diverged { .. } => "SimulationError",
        Error::NoAdapter { .. } | Error::Gpu { .. } => "DeviceError",
        Error::Io { .. } => "FileError",
    }
}

/// `e` as the Python exception of its kind.
pub fn to_py(e: Error) -> PyErr {
    Python::with_gil(|py| {
        let class = py.import("swarm_rmp.errors").and_then(|m| m.getattr(class_of(&e)));
        match class.and_then(|c| c.downcast_into::<PyType>().map_err(PyErr::from)) {
            Ok(class) => PyErr::from_type(class, e.render(swarm_rmp::frontend::Frontend::Python)),
            Err(missing) => missing,
        }
    })
}

/// An invalid argument, named.
pub fn invalid(what: &str, message: String) -> PyErr {
    to_py(Error::Invalid { what: what.into(), message })
}

/// Runs `work` without the GIL; `work` is handed a check to call now and then (it takes the
/// GIL briefly), which says whether to stop because Python has a signal pending (Ctrl-C). A
/// stopped call raises that signal's exception (`KeyboardInterrupt`) rather than its own
/// result.
pub fn without_gil<T: Send>(
    py: Python<'_>,
    work: impl Send + FnOnce(&(dyn Fn() -> bool + Sync)) -> Result<T, Error>,
) -> PyResult<T> {
    let pending: Mutex<Option<PyErr>> = Mutex::new(None);
    let interrupted = || {
        let mut pending = pending.lock().expect("no panic holds it");
        if pending.is_none() {
            *pending = Python::with_gil(|py| py.check_signals().err());
        }
        pending.is_some()
    };
    let result = py.allow_threads(|| work(&interrupted));
    if let Some(signal) = pending.into_inner().expect("no panic holds it") {
        return Err(signal);
    }
    result.map_err(to_py)
}
