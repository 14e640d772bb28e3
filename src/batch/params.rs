//! Typed run parameters of a batched evaluation or run, built in one place for every backend,
//! and the clock of a run.

use super::layout::BatchLayout;
use crate::run::{Integrator, Limits, SimConfig};
use crate::team::Framework;

/// The most rounds of conjugate gradients a centralized solve may take (`2 d N` when smaller:
/// in exact arithmetic CG ends within the system's dimension).
pub const CG_MAX_ROUNDS: usize = 1000;
/// Corrections of the mixed-precision refinement per centralized solve, at most.
pub const REFINEMENTS: usize = 12;

/// What the passes of a batched backend compute: the framework, the clock's origin and step,
/// the integrator with its limits, the centralized solve's stopping rule, and whether the
/// Lyapunov monitor runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunParams {
    /// Which RMPflow.
    pub framework: Framework,
    /// The integrator.
    pub integrator: Integrator,
    /// Time at step 0 (the time of a lone evaluation).
    pub time: f64,
    /// Time step.
    pub dt: f64,
    /// Speed and acceleration limits.
    pub limits: Limits,
    /// Centralized: the most rounds of conjugate gradients per solve.
    pub cg_max_rounds: usize,
    /// Centralized: the relative residual at which conjugate gradients stop; `None` for the
    /// backend's scalar's own ([`crate::Real::cg_tolerance`]).
    pub cg_tolerance: Option<f64>,
    /// Centralized: the most corrections of the mixed-precision refinement per solve (SPEC
    /// §4.2); 1 solves once, as a GPU without float64 does.
    pub refinements: usize,
    /// Whether the Lyapunov monitor of SPEC §6 runs (static goals only).
    pub monitor: bool,
}

impl RunParams {
    /// A lone evaluation of `layout` at time `time` with `framework`.
    pub fn at(layout: &BatchLayout, framework: Framework, time: f64) -> Self {
        Self {
            framework,
            integrator: Integrator::Euler,
            time,
            dt: 0.0,
            limits: Limits::default(),
            cg_max_rounds: (2 * layout.dim * layout.robots).clamp(1, CG_MAX_ROUNDS),
            cg_tolerance: None,
            refinements: REFINEMENTS,
            monitor: false,
        }
    }

    /// A run of `layout` with `framework` and `config`'s integrator, step and limits, from
    /// time 0; the monitor runs where every goal is static.
    pub fn for_run(layout: &BatchLayout, framework: Framework, config: &SimConfig) -> Self {
        Self {
            integrator: config.integrator,
            dt: config.dt,
            limits: config.limits,
            monitor: layout.goals_static,
            ..Self::at(layout, framework, 0.0)
        }
    }
}

/// Where a run is (WGSL twin: `Clock` in `shaders/common.wgsl`): steps taken and the RK4
/// stage's fraction of a step.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Clock {
    /// Steps taken.
    pub step: u32,
    /// The RK4 stage's fraction of a step.
    pub fraction: f32,
}

impl Clock {
    /// The time of the current stage.
    pub fn time(&self, run: &RunParams) -> f64 {
        run.time + (self.step as f64 + self.fraction as f64) * run.dt
    }
}
