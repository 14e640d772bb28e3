//! The batched pipeline: `B` independent copies of a team of `N` robots, evaluated stage by
//! stage, behind one interface ([`BatchBackend`]) with two backends: the CPU pipeline
//! ([`cpu`], `f64` and multi-threaded: `--backend cpu`; in `f32` the GPU's twin) and the GPU
//! ([`gpu`], a WGSL kernel per stage in `shaders/`).
//!
//! 1. evaluate: every pair leaf, pulled back into its slot;
//! 2. reduce: each robot gathers its RMP over its CSR range, in a fixed order (the slots of
//!    its pair leaves, and its unary leaves, evaluated there), then its pairs of a neighbour
//!    collision over its neighbour list (SPEC §3.2.1);
//! 3. resolve: one `d×d` solve per robot (the RMP-forest, SPEC §5), or conjugate gradients on
//!    the centralized root system (SPEC §4);
//! 4. integrate: semi-implicit Euler or RK4 (its own stage on the GPU) with the limits, and the cycling goals; the run's
//!    metrics and the Lyapunov monitor (SPEC §6), accumulated step by step.
//!
//! The passes and their order are [`Pass`]; their parameters [`RunParams`].

mod backend;
pub mod cpu;
pub mod gpu;
mod groups;
mod lanczos;
mod layout;
mod open;
mod params;
mod report;
mod run_loop;
mod schedule;
pub mod shaders;
mod simulate;

pub use crate::real::Precision;
pub use backend::{
    accelerations, check, failures, solve, BatchBackend, CgReport, InspectableBackend, SolveQuality, StageBuffers,
    ERROR_BOUND_MAX, ROBOT_RMP, SLOT,
};
pub use gpu::STAGES;
pub use lanczos::{condition, LANCZOS_ROUNDS};
pub use layout::*;
pub use open::{accelerations_on, gpu_default, open, solve_on};
pub use params::{Clock, RunParams, CG_MAX_ROUNDS, REFINEMENTS};
pub use report::{CopyReport, CopyTally, Tallies};
pub use run_loop::{BatchRun, CopyAt, Finished, Readback};
pub use schedule::Pass;
pub use simulate::{copy_metrics, simulate, simulate_keeping};

/// The complete WGSL of stage `index` in the scalar `T` ([`shaders::complete`]).
pub fn shader_source<T: gpu::GpuReal>(index: usize) -> String {
    shaders::complete(T::PRELUDE, STAGES[index].1, &[])
}
