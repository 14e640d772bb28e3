//! What a run keeps and tells: its kept states and metrics ([`Run`]), the states kept before an
//! error stopped it ([`Stopped`]), and the callback told each completed step ([`OnStep`]).

use nalgebra::DVector;

use super::{MetricSpec, Metrics};
use crate::error::Result;

/// One kept state of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    /// Time in seconds.
    pub t: f64,
    /// Positions, flat `(x_0, x_1, …)`.
    pub q: DVector<f64>,
    /// Velocities, flat.
    pub qd: DVector<f64>,
    /// Each robot's heading `θ` and the commands `(v, ω)` held over the step that ended here
    /// (zero at the start), where the team has unicycles (`crate::team::Unicycle`); a robot
    /// of another kind has zeros. Empty in a team without unicycles.
    pub headings: Vec<[f64; 3]>,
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
