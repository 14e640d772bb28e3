//! One rollout of a study rerun alone with its states kept (`montecarlo --replay R`), and the
//! rollouts a study keeps to be watched (`--keep K`). A rollout is a function of the scenario,
//! the seed and its index (its draws are named, [`super::draw`]), so rerun alone on the same
//! backend it is the batch's rollout bit for bit: the study need not hold every trajectory to
//! show the worst ones.

use std::cmp::Ordering;

use super::{draw, Row, Study};
use crate::batch::{self, BatchLayout, Sensing};
use crate::error::{Error, Result};
use crate::run::{Backend, Run, Stopped};
use crate::scenario::Scenario;

impl Study<'_> {
    /// Rollout `r` of the study rerun alone on its backend, every state kept as a run keeps
    /// them: its drawn scenario and its run.
    pub fn replay(&self, r: u32) -> Result<(Scenario, Run)> {
        let (scenario, run) = self.replay_keeping(r)?;
        Ok((scenario, run.map_err(|stopped| *stopped.error)?))
    }

    /// [`Study::replay`], which keeps the states of a rollout that fails (it failed in the
    /// study too): its drawn scenario, and its run or where it stopped.
    pub fn replay_keeping(&self, r: u32) -> Result<(Scenario, std::result::Result<Run, Stopped>)> {
        if r >= self.rollouts {
            return Err(Error::Invalid {
                what: "rollout".into(),
                message: format!("{r} is not one of the study's {} rollouts (they are numbered from 0)", self.rollouts),
            });
        }
        if self.options.backend == Backend::Reference {
            return Err(Error::Invalid {
                what: crate::frontend::param("backend"),
                message: "a rollout is replayed on the batched backend that ran it: use cpu or gpu".into(),
            });
        }
        let montecarlo = self.scenario.montecarlo.clone().unwrap_or_default();
        let (scenario, _) = draw::rollout(self.scenario, &montecarlo, self.seed, r)?;
        let config = self.scenario.sim_config(&self.options)?;
        let framework = self.scenario.run_framework(&self.options)?;
        let team = scenario.batched_team()?;
        let state = (scenario.positions.clone(), scenario.velocities.clone());
        let mut layout = BatchLayout::of_copies(std::slice::from_ref(&team), &[state])?;
        if montecarlo.sensing_sigma > 0.0 {
            layout.sensing = Some(Sensing { sigma: montecarlo.sensing_sigma, seed: self.seed, first_rollout: r });
        }
        let mut backend =
            batch::open(self.options.backend, layout, framework, config.integrator, self.options.precision)?;
        let run = batch::simulate_keeping(backend.as_mut(), &team, framework, &config, &scenario.metric_spec(), |_| {});
        let run = run.map(|mut run| {
            run.metrics.time_to_goals = scenario.time_to_goals(&run);
            run
        });
        Ok((scenario, run))
    }
}

/// The `k` rollouts most worth watching, worst first: those that failed, then the closest
/// approaches, then the largest final goal errors (ties by index).
pub fn worst(rows: &[Row], k: usize) -> Vec<&Row> {
    // A missing value sorts after every number, either way.
    let by = |a: Option<f64>, b: Option<f64>, order: fn(&f64, &f64) -> Ordering| match (a, b) {
        (Some(a), Some(b)) => order(&a, &b),
        (Some(_), None) => Ordering::Less,
        (None, Some(_)) => Ordering::Greater,
        (None, None) => Ordering::Equal,
    };
    let mut sorted: Vec<&Row> = rows.iter().collect();
    sorted.sort_by(|a, b| {
        (a.failure.is_none().cmp(&b.failure.is_none()))
            .then_with(|| by(a.min_pair_distance, b.min_pair_distance, |a, b| a.total_cmp(b)))
            .then_with(|| by(a.final_goal_error, b.final_goal_error, |a, b| b.total_cmp(a)))
            .then_with(|| a.index.cmp(&b.index))
    });
    sorted.truncate(k);
    sorted
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(index: u32, closest: Option<f64>, goal_error: Option<f64>, failure: Option<&str>) -> Row {
        Row {
            min_pair_distance: closest,
            final_goal_error: goal_error,
            failure: failure.map(String::from),
            ..Row::empty(index)
        }
    }

    #[test]
    fn the_worst_are_the_failures_then_the_closest_then_the_farthest_from_home() {
        let rows = [
            row(0, Some(0.30), Some(0.01), None),
            row(1, Some(0.20), Some(0.01), None),
            row(2, None, None, Some("diverged")),
            row(3, Some(0.20), Some(0.50), None),
            row(4, None, Some(0.9), None),
            row(5, Some(0.25), None, None),
        ];
        let order: Vec<u32> = worst(&rows, 6).iter().map(|r| r.index).collect();
        assert_eq!(order, [2, 3, 1, 5, 0, 4]);
        assert_eq!(worst(&rows, 2).iter().map(|r| r.index).collect::<Vec<_>>(), [2, 3]);
        assert!(worst(&rows, 0).is_empty());
    }
}
