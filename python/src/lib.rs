//! `swarm_rmp._native`: the Python package's compiled core, a thin layer over the `swarm-rmp`
//! crate. Arrays come in as any numpy array-like (converted once to float64) and go out as
//! numpy arrays; the crate's errors become the `swarm_rmp.errors` exceptions with the CLI's
//! messages; long calls release the GIL and stop on Ctrl-C.

mod arrays;
mod errors;
mod policy;
mod run_result;
mod scenario;
mod study;

use pyo3::prelude::*;

/// The names of the built-in scenarios, fixed and sized.
#[pyfunction]
fn builtins() -> Vec<&'static str> {
    let fixed = swarm_rmp::scenario::BUILTINS.iter().map(|(name, _)| *name);
    fixed.chain(swarm_rmp::scenario::SIZED.iter().map(|(name, _, _)| *name)).collect()
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    swarm_rmp::gpu::quiet_mesa();
    m.add_class::<scenario::PyScenario>()?;
    m.add_class::<run_result::RunResult>()?;
    m.add_class::<study::MonteCarloResult>()?;
    m.add_class::<policy::PyPolicy>()?;
    m.add_function(wrap_pyfunction!(builtins, m)?)?;
    m.add_function(wrap_pyfunction!(study::merge, m)?)?;
    m.add_function(wrap_pyfunction!(study::results_from_files, m)?)?;
    Ok(())
}
