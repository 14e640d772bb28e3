//! Rollouts stepped together: batches of `B` rollouts laid out as the copies of one batched
//! pipeline (each with its own parameters, `BatchLayout::of_copies`), stepped on the backend
//! with their metrics accumulated there, states and flags read back every [`PIECE`] steps
//! (never per step) to find the rollouts that failed, and the metrics read once per batch.

use std::ops::Range;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use nalgebra::DVector;
use rayon::prelude::*;

use super::draw;
use super::results::Results;
use super::row::Row;
use super::summary::{Identity, Sigmas, Summary};
use crate::batch::{self, BatchBackend, BatchLayout, BatchRun, CopyReport, Sensing};
use crate::error::{Error, Result};
use crate::frontend::{param, suggest, Frontend};
use crate::run::{Backend, SimConfig};
use crate::scenario::{MonteCarlo, RunOptions, Scenario};
use crate::team::{Framework, Team};

/// Steps between readbacks of the states and flags (a failed rollout is found within this
/// many steps; the same whatever the batch, so its message is too).
pub const PIECE: usize = 100;

/// The most robots (over its copies) a batch holds by default on each backend: the GPU's is
/// far within lavapipe's 128 MiB bindings at the paper's team sizes, the CPU's keeps each
/// pass's parallel chunks many.
const GPU_ROBOTS: usize = 1 << 18;
const CPU_ROBOTS: usize = 1 << 15;

/// A Monte Carlo study to run: which rollouts of which scenario, where.
#[derive(Debug, Clone)]
pub struct Study<'a> {
    /// The scenario, whose `[montecarlo]` table says how rollouts differ (none: they do not).
    pub scenario: &'a Scenario,
    /// The seed.
    pub seed: u64,
    /// Rollouts of the whole study.
    pub rollouts: u32,
    /// Which shard of how many to run: `(K, N)` runs rollouts `[K R / N, (K + 1) R / N)`;
    /// `(0, 1)` runs them all.
    pub shard: (u32, u32),
    /// Where, and with which overrides (framework, integrator, step, duration, precision).
    pub options: RunOptions,
    /// Rollouts per batch (`None`: [`Study::default_batch`]).
    pub batch: Option<usize>,
}

impl Study<'_> {
    /// The rollouts of this study's shard.
    pub fn range(&self) -> Range<u32> {
        let (k, n) = (self.shard.0 as u64, self.shard.1.max(1) as u64);
        let at = |k: u64| (k * self.rollouts as u64 / n) as u32;
        at(k)..at(k + 1)
    }

    /// What the study runs, as its summary records it.
    pub fn identity(&self) -> Result<Identity> {
        let config = self.scenario.sim_config(&self.options)?;
        let framework = self.scenario.run_framework(&self.options)?;
        Ok(Identity {
            scenario: self.scenario.name.clone(),
            backend: self.options.backend.to_string(),
            framework: self.scenario.framework_name(framework),
            seed: self.seed,
            study_rollouts: self.rollouts,
            robots: self.scenario.robots(),
            steps: config.steps,
            dt: config.dt,
            parameters: self.scenario.montecarlo.iter().flat_map(|m| m.vary.iter().map(|v| v.name())).collect(),
            safety_distance: self.scenario.safety_distance(),
            sigmas: self.scenario.montecarlo.as_ref().map_or_else(Default::default, |m| Sigmas {
                position: m.position_sigma,
                velocity: m.velocity_sigma,
                goal: m.goal_sigma,
                sensing: m.sensing_sigma,
            }),
        })
    }

    /// The default batch: every rollout of the study, within a number of robots over all the
    /// copies that suits the backend.
    pub fn default_batch(&self) -> usize {
        let robots = match self.options.backend {
            Backend::Gpu => GPU_ROBOTS,
            _ => CPU_ROBOTS,
        };
        (robots / self.scenario.robots().max(1)).clamp(1, self.range().len().max(1))
    }

    /// Runs the study's shard; `progress` is told the rollouts done (fractions while a batch
    /// steps), and `stop` ends it after the last whole batch (the results then say they are
    /// not complete).
    pub fn run(&self, mut progress: impl FnMut(f64), stop: &AtomicBool) -> Result<Results> {
        let started = Instant::now();
        if self.options.backend == Backend::Reference {
            return Err(Error::Invalid {
                what: param("backend"),
                message: format!(
                    "Monte Carlo rollouts run batched: use {} or {}",
                    suggest("backend", "cpu"),
                    suggest("backend", "gpu")
                ),
            });
        }
        let batch = self.batch.unwrap_or_else(|| self.default_batch());
        if batch == 0 {
            return Err(Error::Invalid { what: param("batch"), message: "must be at least 1".into() });
        }
        if self.shard.1 == 0 || self.shard.0 >= self.shard.1 {
            return Err(Error::Invalid {
                what: param("shard"),
                message: format!("K/N needs 0 <= K < N, got {}/{}", self.shard.0, self.shard.1),
            });
        }
        if self.scenario.montecarlo.is_none() {
            return Err(Error::Invalid {
                what: "Monte Carlo study".into(),
                message: format!(
                    "`{}` has no randomization, so every rollout would be the same run: give the study {}, {}, {} or {}, or add a table such as\n\n{}",
                    self.scenario.name,
                    param("position_sigma"),
                    param("velocity_sigma"),
                    param("goal_sigma"),
                    param("sensing_sigma"),
                    crate::scenario::MONTECARLO_TEMPLATE
                ),
            });
        }
        let identity = self.identity()?;
        let config = self.scenario.sim_config(&self.options)?;
        let framework = self.scenario.run_framework(&self.options)?;
        let montecarlo = self.scenario.montecarlo.clone().unwrap_or_default();
        let (range, mut rows, mut complete, mut device) = (self.range(), Vec::new(), true, String::new());
        let mut start = range.start;
        while start < range.end {
            let end = (start + batch as u32).min(range.end);
            let done = (start - range.start) as f64;
            let on_piece = |fraction: f64| progress(done + fraction * (end - start) as f64);
            match self.run_batch(&montecarlo, start..end, &config, framework, on_piece, stop)? {
                Some((batch_rows, name)) => {
                    rows.extend(batch_rows);
                    device = name;
                }
                None => {
                    complete = false;
                    break;
                }
            }
            start = end;
        }
        let summary = Summary::new(identity, &rows, complete, batch, device, started.elapsed().as_secs_f64())?;
        Ok(Results { summary, rows })
    }

    /// One batch of rollouts: their rows and the backend's description, or `None` if stopped.
    /// On the CPU the batch is stepped in parts of [`batch::cpu::copies_per_task`] copies, one
    /// thread to a part, each part with no hand-off between its passes; a rollout's results do
    /// not depend on its part or batch.
    fn run_batch(
        &self,
        montecarlo: &MonteCarlo,
        rollouts: Range<u32>,
        config: &SimConfig,
        framework: Framework,
        mut progress: impl FnMut(f64),
        stop: &AtomicBool,
    ) -> Result<Option<(Vec<Row>, String)>> {
        let drawn: Vec<(Scenario, Vec<f64>)> = rollouts
            .clone()
            .into_par_iter()
            .map(|r| draw::rollout(self.scenario, montecarlo, self.seed, r))
            .collect::<Result<_>>()?;
        let teams = drawn.par_iter().map(|(s, _)| s.batched_team()).collect::<Result<Vec<_>>>()?;
        let states: Vec<_> = drawn.iter().map(|(s, _)| (s.positions.clone(), s.velocities.clone())).collect();
        let size = match self.options.backend {
            Backend::Cpu => batch::cpu::copies_per_task(&BatchLayout::of_copies(&teams[..1], &states[..1])?),
            _ => drawn.len(),
        };
        let mut parts = Vec::new();
        for first in (0..drawn.len()).step_by(size) {
            let copies = first..(first + size).min(drawn.len());
            let mut layout = BatchLayout::of_copies(&teams[copies.clone()], &states[copies.clone()])?;
            if montecarlo.sensing_sigma > 0.0 {
                let first_rollout = rollouts.start + first as u32;
                layout.sensing = Some(Sensing { sigma: montecarlo.sensing_sigma, seed: self.seed, first_rollout });
            }
            parts.push((
                copies.start,
                batch::open(self.options.backend, layout, framework, config.integrator, self.options.precision)?,
            ));
        }
        let mut failures: Vec<Option<String>> = vec![None; drawn.len()];
        let mut run = BatchRun::begin(
            parts.iter_mut().map(|(_, b)| &mut **b as &mut dyn BatchBackend).collect(),
            framework,
            config,
        )?;
        while run.done() < config.steps {
            if stop.load(Ordering::Relaxed) {
                return Ok(None);
            }
            let next = (run.done() + PIECE).min(config.steps);
            let mut readback = run.advance(next, &format!("every {PIECE} steps"))?;
            for (failure, copy) in failures.iter_mut().zip(readback.copies.iter_mut()) {
                if failure.is_none() {
                    *failure = copy.failure(&readback.when, config, next).map(|e| e.render(Frontend::Plain));
                }
            }
            progress(next as f64 / config.steps as f64);
        }
        let finished = run.finish()?;
        let mut rows = Vec::with_capacity(drawn.len());
        for ((first, backend), copies) in parts.iter().zip(finished) {
            for (b, copy) in copies.iter().enumerate() {
                let k = *first + b;
                let (index, layout) = (rollouts.start + k as u32, backend.layout());
                rows.push(self.row(index, &drawn[k], &teams[k], layout, &copy.report, &copy.q, config, &failures[k]));
            }
        }
        Ok(Some((rows, parts[0].1.describe())))
    }

    /// Rollout `index`'s row, from its copy's report and final state `q` in `layout`.
    #[allow(clippy::too_many_arguments)]
    fn row(
        &self,
        index: u32,
        (scenario, parameters): &(Scenario, Vec<f64>),
        team: &Team,
        layout: &BatchLayout,
        report: &CopyReport,
        q: &DVector<f64>,
        config: &SimConfig,
        failure: &Option<String>,
    ) -> Row {
        let at = |step: Option<u32>| step.map(|k| k as f64 * config.dt);
        let first_collision_time = at(report.first_collision);
        let m = batch::copy_metrics(layout, team, &scenario.metric_spec(), config, report, q);
        if failure.is_some() {
            // The flags are sticky, and were raised before the failure.
            return Row {
                parameters: parameters.clone(),
                first_collision_time,
                collisions: m.collisions,
                failure: failure.clone(),
                ..Row::empty(index)
            };
        }
        Row {
            index,
            parameters: parameters.clone(),
            min_pair_distance: m.min_pair_distance,
            first_collision_time,
            collisions: m.collisions,
            max_edge_error: m.max_edge_error,
            final_edge_error: m.final_edge_error,
            final_goal_error: m.final_goal_error,
            goals_reached: m.goals_reached,
            time_to_goals: if layout.has_cycles() { None } else { at(report.goals_reached) },
            lyapunov_max_increase: m.lyapunov_max_increase,
            failure: None,
        }
    }
}

impl Row {
    /// A row with nothing but its index.
    pub(crate) fn empty(index: u32) -> Row {
        Row {
            index,
            parameters: Vec::new(),
            min_pair_distance: None,
            first_collision_time: None,
            collisions: None,
            max_edge_error: None,
            final_edge_error: None,
            final_goal_error: None,
            goals_reached: None,
            time_to_goals: None,
            lyapunov_max_increase: None,
            failure: None,
        }
    }
}
