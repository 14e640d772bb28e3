//! Simulation of a team under a policy (SPEC §6): integrators, optional limits, the Lyapunov
//! monitor and the per-run metrics.

mod integrator;
mod metrics;
mod policy;
mod spacing;

pub use integrator::{Integrator, Limits};
pub use metrics::{MetricSpec, Metrics, GOAL_REACHED};
pub use policy::{Policy, TeamPolicy};
pub use spacing::{near_words, TightPair, NEAR};

use nalgebra::DVector;

use crate::error::Result;

/// Where a team is resolved and stepped.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum Backend {
    /// The exact `f64` RMP-tree, general and readable: the oracle the others are tested against.
    Reference,
    /// The batched pipeline on the CPU in `f64`, multi-threaded (`crate::batch::cpu`).
    #[default]
    Cpu,
    /// The batched pipeline on a GPU in `f32` (`crate::batch::gpu`).
    Gpu,
}

impl std::fmt::Display for Backend {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Backend::Reference => "reference",
            Backend::Cpu => "cpu",
            Backend::Gpu => "gpu",
        })
    }
}

/// How to step a simulation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimConfig {
    /// Dimension `d` of each robot's position.
    pub dim: usize,
    /// Time step in seconds.
    pub dt: f64,
    /// Number of steps.
    pub steps: usize,
    /// The integrator.
    pub integrator: Integrator,
    /// Optional speed and acceleration limits.
    pub limits: Limits,
    /// Keep every `every`-th state in the trajectory (the final state is always kept).
    pub every: usize,
    /// Keep every `plot_every`-th state in the plot track (the final state is always kept),
    /// whatever `every` is: the plot is thinned by its geometry, not by the trajectory's rate.
    pub plot_every: usize,
    /// A robot farther than this from the origin (metres), or a non-finite state, means the
    /// integration diverged: the run stops with [`crate::Error::Diverged`]. `None`: only
    /// non-finite states.
    pub divergence_bound: Option<f64>,
}

impl SimConfig {
    /// Whether the state after step `k` goes into the trajectory.
    pub fn keeps_sample(&self, k: usize) -> bool {
        k.is_multiple_of(self.every.max(1)) || k == self.steps
    }

    /// Whether the state after step `k` goes into the plot track.
    pub fn keeps_track(&self, k: usize) -> bool {
        k.is_multiple_of(self.plot_every.max(1)) || k == self.steps
    }

    /// The next step after `k` whose state is kept in the trajectory or the plot track.
    pub fn next_kept(&self, k: usize) -> usize {
        let next = |every: usize| (k / every.max(1) + 1) * every.max(1);
        next(self.every).min(next(self.plot_every)).min(self.steps)
    }
}

/// Time `t` written to the digits of a step `dt` (`0.03 × 667` reads `20.01`, not
/// `20.009999999999998`), without trailing zeros.
pub fn time_to_step_digits(t: f64, dt: f64) -> String {
    let digits = (-dt.log10().floor()).clamp(0.0, 9.0) as usize + 1;
    let text = format!("{t:.digits$}");
    if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        text
    }
}

/// Checks a state against `config`'s divergence bound after `step` steps: a non-finite
/// position or velocity, or a robot beyond the bound, is [`crate::Error::Diverged`] naming the
/// step, the time and the robot.
pub fn check_divergence(config: &SimConfig, q: &DVector<f64>, qd: &DVector<f64>, step: usize) -> Result<()> {
    let d = config.dim;
    for r in 0..q.len() / d {
        let (x, v) = (q.rows(r * d, d), qd.rows(r * d, d));
        let what = if !x.iter().chain(v.iter()).all(|c| c.is_finite()) {
            "state is not finite".to_string()
        } else {
            match config.divergence_bound {
                Some(bound) if x.norm() > bound => {
                    format!("position is {:.3e} m from the origin (bound {bound:.3e} m)", x.norm())
                }
                _ => continue,
            }
        };
        return Err(crate::Error::Diverged {
            step,
            time: step as f64 * config.dt,
            robot: r,
            what,
            dt: config.dt,
            cause: None,
        });
    }
    Ok(())
}

/// One kept state of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    /// Time in seconds.
    pub t: f64,
    /// Positions, flat `(x_0, x_1, …)`.
    pub q: DVector<f64>,
    /// Velocities, flat.
    pub qd: DVector<f64>,
}

/// What a run produced: the kept states and the metrics over every step.
#[derive(Debug, Clone)]
pub struct Run {
    /// Kept states (every `every`-th), first and last included.
    pub samples: Vec<Sample>,
    /// The plot track (every `plot_every`-th state), first and last included.
    pub track: Vec<Sample>,
    /// The metrics of SPEC §6 and the summary.
    pub metrics: Metrics,
    /// What ran it, for batched backends: the adapter, or the CPU pipeline and its threads.
    pub device: Option<String>,
}

/// One step of `config.dt` from `(q, q̇)` at time `t`, with `config`'s integrator and limits:
/// the next `(q, q̇)`. No metrics, no goal updates: the bare step, as benchmarks time it.
pub fn advance(
    policy: &dyn Policy,
    config: &SimConfig,
    q: &DVector<f64>,
    qd: &DVector<f64>,
    t: f64,
) -> Result<(DVector<f64>, DVector<f64>)> {
    let step = config.integrator.step(policy, config, q, qd, t)?;
    Ok((step.q, step.qd))
}

/// What a simulation tells after each completed step (for progress), and how it may be
/// stopped: any `FnMut(usize)` closure, or a [`Stoppable`] one whose error ends the run.
pub trait OnStep {
    /// Step `step` is done; an error stops the run and is returned.
    fn completed(&mut self, step: usize) -> Result<()>;
}

impl<F: FnMut(usize)> OnStep for F {
    fn completed(&mut self, step: usize) -> Result<()> {
        self(step);
        Ok(())
    }
}

/// A step callback that may stop the run (an interrupt, a deadline) by returning an error.
pub struct Stoppable<F>(pub F);

impl<F: FnMut(usize) -> Result<()>> OnStep for Stoppable<F> {
    fn completed(&mut self, step: usize) -> Result<()> {
        (self.0)(step)
    }
}

/// A run stopped by an error, with the states it had kept before it (its trajectory's and its
/// plot track's): what led to the failure, to be watched ([`Stopped::partial`]).
#[derive(Debug)]
pub struct Stopped {
    /// Why the run stopped (boxed: an error is large beside the run it stands for).
    pub error: Box<crate::Error>,
    /// The trajectory's states kept before the error (none where it stopped before it began).
    pub samples: Vec<Sample>,
    /// The plot track's states kept before the error.
    pub track: Vec<Sample>,
}

impl From<crate::Error> for Stopped {
    /// An error before the run began: nothing kept.
    fn from(error: crate::Error) -> Self {
        Stopped { error: Box::new(error), samples: Vec::new(), track: Vec::new() }
    }
}

impl Stopped {
    /// The run up to the error: the states it kept, with metrics over those states only (a run
    /// that completes observes every step; this one's steps after its last kept state are
    /// lost), `steps` up to its last kept state, and `goal_errors` at that state. `None` where
    /// nothing was kept.
    pub fn partial(&self, spec: &MetricSpec, dt: f64, goal_errors: impl Fn(&Sample) -> Vec<f64>) -> Option<Run> {
        let mut states: Vec<&Sample> = self.samples.iter().chain(&self.track).collect();
        states.sort_by(|a, b| a.t.total_cmp(&b.t));
        states.dedup_by(|a, b| a.t == b.t);
        let last = *states.last()?;
        let mut metrics = Metrics::new(spec.clone(), dt);
        for s in &states {
            metrics.observe_state(&s.q, None);
        }
        metrics.steps = (last.t / dt).round() as usize;
        metrics.finish(&goal_errors(last));
        Some(Run { samples: self.samples.clone(), track: self.track.clone(), metrics, device: None })
    }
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
    let mut samples = vec![Sample { t: 0.0, q: q0.clone(), qd: qd0.clone() }];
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
    let mut metrics = Metrics::new(spec.clone(), config.dt);
    let mut lyapunov = policy.lyapunov(&q, &qd, t);
    metrics.observe_state(&q, lyapunov);
    for k in 1..=config.steps {
        let when = || format!("in step {k} (t = {} s)", (k - 1) as f64 * config.dt);
        let cause = || spec.divergence_cause(&start);
        let step = config
            .integrator
            .step(policy, config, &q, &qd, t)
            .map_err(|e| e.during(&when()).with_divergence_cause(cause))?;
        metrics.observe_step(&step.acceleration, step.limited);
        (q, qd, t) = (step.q, step.qd, k as f64 * config.dt);
        check_divergence(config, &q, &qd, k).map_err(|e| e.with_divergence_cause(cause))?;
        metrics.goal_advances += policy.after_step(&q);
        lyapunov = policy.lyapunov(&q, &qd, t);
        metrics.observe_state(&q, lyapunov);
        let sample = || Sample { t, q: q.clone(), qd: qd.clone() };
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

#[cfg(test)]
mod tests {
    #[test]
    fn times_are_written_to_the_digits_of_the_step() {
        assert_eq!(super::time_to_step_digits(667.0 * 0.03, 0.03), "20.01");
        assert_eq!(super::time_to_step_digits(60.0, 0.01), "60");
        assert_eq!(super::time_to_step_digits(0.5, 0.25), "0.5");
        assert_eq!(super::time_to_step_digits(12.0, 5.0), "12");
    }
}
