//! The batched evaluator: `B` independent copies of a team of `N` robots, evaluated stage by
//! stage, each stage a WGSL kernel in `shaders/` beside a CPU twin that computes the same
//! thing in Rust (`f32`, with the reference's own leaf formulas).
//!
//! 1. [`evaluate`]: every pair and unary leaf, pulled back into its robots' slots;
//! 2. [`reduce`]: each robot gathers its slots over its CSR range, in a fixed order;
//! 3. [`resolve`]: one `d×d` solve per robot (the RMP-forest, SPEC §5), or [`cg`]: the
//!    centralized root system by preconditioned conjugate gradients (SPEC §4);
//! 4. [`integrate`]: semi-implicit Euler or RK4 with the limits, and the cycling goals;
//!    [`metrics`]: the run's metrics, accumulated step by step.

pub mod cg;
pub mod evaluate;
pub mod integrate;
mod layout;
pub mod metrics;
mod pipeline;
pub mod reduce;
pub mod resolve;
mod simulate;

pub use layout::*;
pub use pipeline::{shader_source, CgScalars, GpuBatch, Pass, RunMetrics, STAGES};
pub use simulate::{accelerations_gpu, copy_state, simulate_gpu};
