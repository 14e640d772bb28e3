//! Simulation of a team under a policy on the exact tree (SPEC §6): the reference's steps, the
//! Lyapunov monitor and the per-run metrics. A run's vocabulary (its configuration, backend,
//! kept states and metrics) is `crate::run`'s, shared with the batched pipeline, and is
//! re-exported here.

mod drive;
mod integrator;
mod policy;

pub use crate::run::{
    check_divergence, near_words, time_to_step_digits, Backend, Integrator, Limits, MetricSpec, Metrics, OnStep, Run,
    Sample, SimConfig, Stoppable, Stopped, TightPair, GOAL_REACHED, NEAR,
};
pub use policy::{Policy, TeamPolicy};

use nalgebra::DVector;

use crate::error::Result;

/// One step of `config.dt` from `(q, q̇)` at time `t`, with `config`'s integrator and limits:
/// the next `(q, q̇)`. No metrics, no goal updates, no unicycle's drive: the bare step of the
/// team's points, as benchmarks time it.
pub fn advance(
    policy: &dyn Policy,
    config: &SimConfig,
    q: &DVector<f64>,
    qd: &DVector<f64>,
    t: f64,
) -> Result<(DVector<f64>, DVector<f64>)> {
    let headings = crate::team::unicycle::start_headings(policy.kinds());
    let step = config.integrator.step(policy, config, (q, qd, &headings), t)?;
    Ok((step.q, step.qd))
}

/// Simulates `policy` from `(q0, q̇0)`; `on_step` is told each completed step ([`OnStep`]).
/// Any error (singular metric, a diverging state) aborts the run and is returned whole.
pub fn simulate(
    policy: &mut dyn Policy,
    config: &SimConfig,
    spec: &MetricSpec,
    q0: DVector<f64>,
    qd0: DVector<f64>,
    on_step: impl OnStep,
) -> Result<Run> {
    simulate_keeping(policy, config, spec, q0, qd0, on_step).map_err(|stopped| *stopped.error)
}

/// [`simulate`], which on an error keeps the states kept before it ([`Stopped`]).
pub fn simulate_keeping(
    policy: &mut dyn Policy,
    config: &SimConfig,
    spec: &MetricSpec,
    q0: DVector<f64>,
    qd0: DVector<f64>,
    on_step: impl OnStep,
) -> std::result::Result<Run, Stopped> {
    let headings = crate::team::unicycle::start_headings(policy.kinds());
    let mut samples = vec![Sample { t: 0.0, q: q0.clone(), qd: qd0.clone(), headings }];
    let mut track = samples.clone();
    match steps(policy, config, spec, (q0, qd0), on_step, &mut samples, &mut track) {
        Ok(metrics) => Ok(Run { samples, track, metrics, device: None }),
        Err(error) => Err(Stopped { error: Box::new(error), samples, track }),
    }
}

/// The steps of [`simulate_keeping`], the states kept pushed onto `samples` and `track`.
fn steps(
    policy: &mut dyn Policy,
    config: &SimConfig,
    spec: &MetricSpec,
    (q0, qd0): (DVector<f64>, DVector<f64>),
    mut on_step: impl OnStep,
    samples: &mut Vec<Sample>,
    track: &mut Vec<Sample>,
) -> Result<Metrics> {
    let start = q0.clone();
    let (mut q, mut qd, mut t) = (q0, qd0, 0.0);
    let mut headings = samples[0].headings.clone();
    let mut metrics = Metrics::new(spec.clone(), config.dt);
    let mut lyapunov = policy.lyapunov_with(&q, &qd, &headings, t);
    metrics.observe_state(&q, lyapunov);
    for k in 1..=config.steps {
        let when = || format!("in step {k} (t = {} s)", (k - 1) as f64 * config.dt);
        let cause = || spec.divergence_cause(&start);
        let mut step = config
            .integrator
            .step(policy, config, (&q, &qd, &headings), t)
            .map_err(|e| e.during(&when()).with_divergence_cause(cause))?;
        if !step.headings.is_empty() {
            step.limited |= drive::step(policy.kinds(), config.dt, &q, &mut step.headings, &mut step.q, &mut step.qd);
        }
        metrics.observe_step(&step.acceleration, step.limited);
        (q, qd, headings, t) = (step.q, step.qd, step.headings, k as f64 * config.dt);
        check_divergence(config, &q, &qd, k).map_err(|e| e.with_divergence_cause(cause))?;
        metrics.goal_advances += policy.after_step(&q);
        lyapunov = policy.lyapunov_with(&q, &qd, &headings, t);
        metrics.observe_state(&q, lyapunov);
        let sample = || Sample { t, q: q.clone(), qd: qd.clone(), headings: headings.clone() };
        if config.keeps_sample(k) {
            samples.push(sample());
        }
        if config.keeps_track(k) {
            track.push(sample());
        }
        on_step.completed(k)?;
    }
    metrics.finish(&policy.goal_errors(&q, t));
    Ok(metrics)
}
