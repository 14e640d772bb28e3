//! A run of one laid-out team on a batched backend, and a copy's metrics from what the backend
//! accumulated for it: both written once against [`BatchBackend`], driven by [`BatchRun`].

use nalgebra::DVector;

use super::backend::BatchBackend;
use super::layout::BatchLayout;
use super::report::CopyReport;
use super::run_loop::BatchRun;
use crate::error::Result;
use crate::run::{MetricSpec, Metrics, Run, Sample, SimConfig};
use crate::team::{Framework, Team};

/// Simulates copy 0 of the backend's layout with `framework` and `config`. The metrics are
/// accumulated on the backend at every step; states come back at every step the trajectory
/// or the plot track keeps ([`SimConfig::next_kept`]), when the flags are checked too.
pub fn simulate(
    backend: &mut dyn BatchBackend,
    team: &Team,
    framework: Framework,
    config: &SimConfig,
    spec: &MetricSpec,
    on_step: impl crate::run::OnStep,
) -> Result<Run> {
    simulate_keeping(backend, team, framework, config, spec, on_step).map_err(|stopped| *stopped.error)
}

/// [`simulate`], which on an error keeps the states that came back before it
/// ([`crate::sim::Stopped`]).
pub fn simulate_keeping(
    backend: &mut dyn BatchBackend,
    team: &Team,
    framework: Framework,
    config: &SimConfig,
    spec: &MetricSpec,
    on_step: impl crate::run::OnStep,
) -> std::result::Result<Run, crate::run::Stopped> {
    let layout = backend.layout();
    let mut samples = vec![Sample {
        t: 0.0,
        q: layout.copy_of(&layout.positions, 0),
        qd: layout.copy_of(&layout.velocities, 0),
        headings: layout.start_headings(),
    }];
    let mut track = samples.clone();
    match steps(backend, team, framework, config, spec, on_step, &mut samples, &mut track) {
        Ok(metrics) => Ok(Run { samples, track, metrics, device: Some(backend.describe()) }),
        Err(error) => Err(crate::run::Stopped { error: Box::new(error), samples, track }),
    }
}

/// The steps of [`simulate_keeping`] ([`BatchRun`], one part), the states kept pushed onto
/// `samples` and `track`: the metrics. Any copy's failure stops the run.
#[allow(clippy::too_many_arguments)]
fn steps(
    backend: &mut dyn BatchBackend,
    team: &Team,
    framework: Framework,
    config: &SimConfig,
    spec: &MetricSpec,
    mut on_step: impl crate::run::OnStep,
    samples: &mut Vec<Sample>,
    track: &mut Vec<Sample>,
) -> Result<crate::run::Metrics> {
    let mut run = BatchRun::begin(vec![&mut *backend], framework, config)?;
    while run.done() < config.steps {
        let next = config.next_kept(run.done());
        let mut readback = run.advance(next, "when states come back")?;
        let batch = readback.copies.len();
        for (b, copy) in readback.copies.iter_mut().enumerate() {
            let context = if batch > 1 { format!("batch copy {b}, {}", readback.when) } else { readback.when.clone() };
            if let Some(e) = copy.failure(&context, config, next) {
                return Err(e.with_divergence_cause(|| spec.divergence_cause(&samples[0].q)));
            }
        }
        let copy = readback.copies.swap_remove(0);
        let sample = Sample { t: next as f64 * config.dt, q: copy.q, qd: copy.qd, headings: copy.headings };
        if config.keeps_track(next) {
            track.push(sample.clone());
        }
        if config.keeps_sample(next) {
            samples.push(sample);
        }
        on_step.completed(next)?;
    }
    let quality = run.quality();
    let last = run.finish()?.swap_remove(0).swap_remove(0);
    let mut metrics = copy_metrics(backend.layout(), team, spec, config, &last.report, &last.q);
    metrics.cg_iterations_max = quality.rounds;
    metrics.cg_condition_max = quality.condition;
    metrics.cg_error_bound_max = quality.error_bound;
    metrics.cg_residual_max = quality.residual;
    Ok(metrics)
}

/// A copy's metrics over a run of `config.steps` steps: what the backend accumulated for it
/// (`report`), and the goal errors at its final positions `q` (a copy of `team`, its cycles
/// where the backend left them).
pub fn copy_metrics(
    layout: &BatchLayout,
    team: &Team,
    spec: &MetricSpec,
    config: &SimConfig,
    report: &CopyReport,
    q: &DVector<f64>,
) -> Metrics {
    let mut metrics = Metrics::new(spec.clone(), config.dt);
    metrics.steps = config.steps;
    let mut finished = team.clone();
    finished.set_unary_cycle_points(&report.cycles);
    metrics.finish(&finished.goal_errors(q, config.steps as f64 * config.dt));
    record(&mut metrics, layout, spec, report);
    metrics
}

/// Fills `metrics` from what the backend accumulated.
fn record(metrics: &mut Metrics, layout: &BatchLayout, spec: &MetricSpec, m: &CopyReport) {
    metrics.min_pair_distance = m.min_distance;
    if let Some((most, mean)) = m.neighbours {
        (metrics.neighbours_max, metrics.neighbours_mean) = (Some(most as usize), Some(mean));
    }
    if spec.has_collisions() {
        // Distinct robot pairs (or robot–obstacle leaves) that came inside their safety distance.
        let p = layout.pairs.len();
        let keys: std::collections::BTreeSet<(usize, usize)> = m
            .collided
            .iter()
            .enumerate()
            .filter(|(_, &f)| f)
            .map(|(k, _)| match layout.pairs.get(k) {
                Some(leaf) => (leaf.i.min(leaf.j) as usize, leaf.i.max(leaf.j) as usize),
                None => (layout.unaries[k - p].robot as usize, layout.robots + k - p),
            })
            .chain(m.neighbour_collisions.iter().map(|&(i, j)| (i as usize, j as usize)))
            .collect();
        metrics.collisions = Some(keys.len());
    }
    if !spec.edges.is_empty() {
        metrics.max_edge_error = Some(m.edge_max);
        metrics.mean_edge_error = Some(m.edge_sum / m.observations.max(1) as f64);
        metrics.final_edge_error = Some(m.edge_final);
    }
    metrics.jerk_integral = m.jerk;
    metrics.limits_active = m.limited;
    metrics.goal_advances = m.advances.iter().map(|&a| a as usize).sum();
    metrics.lyapunov_initial = m.lyapunov_initial;
    metrics.lyapunov_max_increase = m.lyapunov_max_increase;
}
