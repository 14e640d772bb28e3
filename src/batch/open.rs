//! The backend factory: a batched backend opened by name ([`open`]), and one evaluation on a
//! backend opened so ([`accelerations_on`], [`solve_on`]), apart from the [`BatchBackend`]
//! trait, so that the backends depend on the trait and not on each other.

use nalgebra::DVector;

use super::backend::{solve, BatchBackend, SolveQuality};
use super::layout::BatchLayout;
use crate::error::{Error, Result};
use crate::real::Precision;
use crate::run::{Backend, Integrator};
use crate::team::{Framework, Team};

/// The precision a GPU run uses when none is asked for: float64 for centralized runs where
/// the adapter has it (their root system is ill-conditioned whenever robots close in),
/// float32 otherwise (the forest's per-robot blocks are well within its reach).
pub fn gpu_default(framework: Framework, adapter_f64: bool) -> Precision {
    if framework == Framework::Centralized && adapter_f64 {
        Precision::F64
    } else {
        Precision::F32
    }
}

/// Opens `backend` (`cpu` or `gpu`) on `layout` in `precision`, for runs of `framework` with
/// `integrator` (the GPU's pipeline leaves out what they do not use: the forest's the
/// centralized solve, Euler's RK4's stages).
/// Without a precision the CPU computes in float64 and the GPU as
/// [`gpu_default`] says; float64 on a GPU without it is an error.
///
/// ```
/// use swarm_rmp::batch::{self, BatchLayout};
/// use swarm_rmp::{sim::{Backend, Integrator}, Framework, Scenario};
///
/// let s = Scenario::builtin("goal-swap-rmpa")?;
/// let layout = BatchLayout::new(s.team().unwrap(), &[(s.positions.clone(), s.velocities.clone())])?;
/// let mut cpu = batch::open(Backend::Cpu, layout, Framework::Centralized, Integrator::Rk4, None)?;
/// let a = batch::accelerations(cpu.as_mut(), Framework::Centralized, 0.0)?;
/// let exact = s.initial_acceleration(Framework::Centralized)?;
/// assert!(a.iter().zip(exact.iter()).all(|(x, y)| (x - y).abs() < 1e-12));
/// # Ok::<(), swarm_rmp::Error>(())
/// ```
pub fn open(
    backend: Backend,
    layout: BatchLayout,
    framework: Framework,
    integrator: Integrator,
    precision: Option<Precision>,
) -> Result<Box<dyn BatchBackend>> {
    match (backend, precision) {
        (Backend::Cpu, None | Some(Precision::F64)) => super::cpu::open::<f64>(layout),
        (Backend::Cpu, Some(Precision::F32)) => super::cpu::open::<f32>(layout),
        (Backend::Gpu, _) => {
            let gpu = crate::gpu::Gpu::new()?;
            let precision = precision.unwrap_or_else(|| gpu_default(framework, gpu.f64));
            super::gpu::open_for(&gpu, layout, precision, framework, integrator)
        }
        (Backend::Reference, _) => Err(Error::Invalid {
            what: "backend".into(),
            message: "the reference is the exact RMP-tree, not a batched backend".into(),
        }),
    }
}

/// Opens `backend` on one copy of `team` at `(q, q̇)` and resolves it at time `t`.
pub fn accelerations_on(
    backend: Backend,
    team: &Team,
    framework: Framework,
    q: &DVector<f64>,
    qd: &DVector<f64>,
    t: f64,
) -> Result<DVector<f64>> {
    solve_on(backend, None, team, framework, q, qd, t).map(|(a, _)| a)
}

/// [`accelerations_on`] in `precision` (see [`open`]), with the quality of the centralized
/// solve.
pub fn solve_on(
    backend: Backend,
    precision: Option<Precision>,
    team: &Team,
    framework: Framework,
    q: &DVector<f64>,
    qd: &DVector<f64>,
    t: f64,
) -> Result<(DVector<f64>, SolveQuality)> {
    // One evaluation: no step, so the leanest pipeline (Euler's).
    let layout = BatchLayout::new(team, &[(q.clone(), qd.clone())])?;
    let mut batch = open(backend, layout, framework, Integrator::Euler, precision)?;
    let (a, quality) = solve(batch.as_mut(), framework, t)?;
    Ok((DVector::from_vec(a), quality))
}
