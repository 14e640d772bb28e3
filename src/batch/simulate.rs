//! Runs a team on the GPU: the layout and buffers built once, `every` steps streamed to the
//! device between readbacks, the kept states and their metrics brought back.

use nalgebra::DVector;

use super::layout::{BatchLayout, Params};
use super::pipeline::{GpuBatch, Pass};
use crate::error::{Error, Result};
use crate::gpu::Gpu;
use crate::sim::{MetricSpec, Metrics, Run, Sample, SimConfig, TeamPolicy};
use crate::team::{Framework, Team};

/// A centralized solve that did not reach the tolerance is an error that says how far it got.
fn check_cg(batch: &GpuBatch, gpu: &Gpu, framework: Framework, worst: &mut u32) -> Result<()> {
    if framework == Framework::Decentralized {
        return Ok(());
    }
    for (b, s) in batch.read_cg(gpu)?.iter().enumerate() {
        *worst = (*worst).max(s.iterations);
        if s.converged == 0 {
            let residual = (s.rr / s.ff.max(f32::MIN_POSITIVE)).sqrt();
            return Err(Error::Gpu {
                message: format!(
                    "conjugate gradients on copy {b} stopped at relative residual {residual:.2e} after {} rounds (tolerance {:.0e}): the team's coupled metric is too ill-conditioned for f32; use --backend cpu or --framework decentralized",
                    s.iterations, super::layout::CG_TOLERANCE
                ),
            });
        }
    }
    Ok(())
}

fn params(layout: &BatchLayout, framework: Framework, config: &SimConfig) -> Params {
    Params {
        integrator: (config.integrator == crate::sim::Integrator::Rk4) as u32,
        dt: config.dt as f32,
        max_speed: config.limits.max_speed.unwrap_or(0.0) as f32,
        max_accel: config.limits.max_accel.unwrap_or(0.0) as f32,
        ..Params::new(layout, framework, 0.0)
    }
}

/// Copy `b`'s state of a `[d][B][N]` buffer as a flat `(x_0, x_1, …)` vector.
pub fn copy_state(layout: &BatchLayout, buffer: &[f32], b: usize) -> DVector<f64> {
    let (d, n) = (layout.dim, layout.robots);
    DVector::from_fn(d * n, |k, _| buffer[((k % d) * layout.batch + b) * n + k / d] as f64)
}

fn check_singular(flags: &[u32], robots: usize) -> Result<()> {
    match flags.iter().position(|&f| f != 0) {
        Some(k) => Err(Error::SingularMetric { node: format!("robot {} (on the GPU)", k % robots) }),
        None => Ok(()),
    }
}

/// The accelerations of `team` at `(q, q̇)` and time `t`, resolved on the GPU in `f32`.
pub fn accelerations_gpu(
    gpu: &Gpu,
    team: &Team,
    framework: Framework,
    q: &DVector<f64>,
    qd: &DVector<f64>,
    t: f64,
) -> Result<DVector<f64>> {
    let layout = BatchLayout::new(team, &[(q.clone(), qd.clone())])?;
    let batch = GpuBatch::new(gpu, &layout)?;
    batch.set_params(gpu, &Params::new(&layout, framework, t));
    batch.evaluate(gpu);
    let (a, flags) = batch.read_accelerations(gpu)?;
    check_singular(&flags, team.robots())?;
    check_cg(&batch, gpu, framework, &mut 0)?;
    Ok(copy_state(&layout, &a, 0))
}

/// Simulates `team` from `(q0, q̇0)` on the GPU. The metrics are accumulated on the device at
/// every step; states come back every `config.every` steps. The Lyapunov monitor is not
/// available on this backend.
pub fn simulate_gpu(
    gpu: &Gpu,
    policy: &TeamPolicy,
    config: &SimConfig,
    spec: &MetricSpec,
    q0: DVector<f64>,
    qd0: DVector<f64>,
    mut on_step: impl FnMut(usize),
) -> Result<Run> {
    let (team, framework) = (&policy.team, policy.framework);
    let every = config.every.max(1);
    let layout = BatchLayout::new(team, &[(q0.clone(), qd0.clone())])?;
    let batch = GpuBatch::new(gpu, &layout)?;
    batch.set_params(gpu, &params(&layout, framework, config));
    batch.run(gpu, &[Pass::Observe]);
    let mut metrics = Metrics::new(spec.clone(), config.dt);
    let mut samples = vec![Sample { t: 0.0, q: q0, qd: qd0 }];
    let mut done = 0;
    while done < config.steps {
        let chunk = every.min(config.steps - done);
        batch.step(gpu, config.integrator, chunk);
        done += chunk;
        let (x, v) = batch.read_states(gpu)?;
        let (q, qd) = (copy_state(&layout, &x, 0), copy_state(&layout, &v, 0));
        crate::error::ensure_finite(q.as_slice(), || format!("positions after step {done} (on the GPU)"))?;
        check_singular(&batch.read_accelerations(gpu)?.1, team.robots())?;
        check_cg(&batch, gpu, framework, &mut metrics.cg_iterations_max)?;
        samples.push(Sample { t: done as f64 * config.dt, q, qd });
        on_step(done);
    }
    let (_, cycles, _) = batch.read_run_state(gpu)?;
    metrics.steps = config.steps;
    let (q, t) = (&samples.last().expect("the first sample is kept").q, config.steps as f64 * config.dt);
    // The goals as the device left them: cycles where they had advanced to.
    let mut finished = team.clone();
    finished.set_unary_cycle_points(&cycles);
    let goal_errors = finished.goal_errors(q, t);
    metrics.finish(&goal_errors);
    record(&mut metrics, &layout, spec, &batch, gpu)?;
    Ok(Run { samples, metrics })
}

/// Fills `metrics` from what the device accumulated.
fn record(metrics: &mut Metrics, layout: &BatchLayout, spec: &MetricSpec, batch: &GpuBatch, gpu: &Gpu) -> Result<()> {
    let (run, collided, jerk) = batch.read_metrics(gpu)?;
    let (limited, _, _) = batch.read_run_state(gpu)?;
    let m = run[0];
    metrics.min_pair_distance = (!layout.pairs.is_empty()).then_some(m.min_distance as f64);
    if !spec.collision_pairs.is_empty() || !spec.obstacles.is_empty() {
        // Distinct robot pairs (or robot–obstacle leaves) that came inside their safety distance.
        let p = layout.pairs.len();
        let keys: std::collections::BTreeSet<(usize, usize)> = collided
            .iter()
            .enumerate()
            .filter(|(_, &f)| f != 0)
            .map(|(k, _)| match layout.pairs.get(k) {
                Some(leaf) => (leaf.i.min(leaf.j) as usize, leaf.i.max(leaf.j) as usize),
                None => (layout.unaries[k - p].robot as usize, layout.robots + k - p),
            })
            .collect();
        metrics.collisions = Some(keys.len());
    }
    if !spec.edges.is_empty() {
        metrics.max_edge_error = Some(m.edge_max as f64);
        metrics.mean_edge_error = Some(m.edge_sum as f64 / m.observations.max(1) as f64);
        metrics.final_edge_error = Some(m.edge_final as f64);
    }
    metrics.jerk_integral = jerk.iter().map(|&j| j as f64).sum();
    metrics.limits_active = limited.iter().any(|&l| l != 0);
    metrics.goal_advances = batch.read_advances(gpu)?.iter().map(|&a| a as usize).sum();
    Ok(())
}
