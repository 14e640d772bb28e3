//! A run's vocabulary, below both the reference's simulation (`sim`) and the batched pipeline
//! (`batch`), which each drive runs in these words: how a run is stepped and where
//! ([`SimConfig`], [`Integrator`], [`Limits`], [`Backend`]), what it keeps ([`Run`],
//! [`Stopped`]), what it measures ([`Metrics`]), and how its start is checked (spacing).

mod config;
mod metrics;
mod outcome;
mod spacing;

pub use config::{check_divergence, time_to_step_digits, Backend, Integrator, Limits, SimConfig};
pub use metrics::{MetricSpec, Metrics, GOAL_REACHED};
pub use outcome::{OnStep, Run, Sample, Stoppable, Stopped};
pub use spacing::{near_words, TightPair, NEAR};
