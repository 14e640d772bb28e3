//! A study's statistics, computed from its rows alone (so that shards merged give exactly the
//! statistics of one run): how often the swarm collided and how often it succeeded (every goal
//! reached, no collision, no failure), each with its Wilson interval; quantiles of the closest
//! approach and of the final goal error; the mean time to the goals with its interval.

use serde::{Deserialize, Serialize};

use super::row::Row;
use crate::error::Result;
use crate::stats::{quantile, wilson, Z95};

/// The quantiles a summary gives of a metric.
pub const QUANTILES: [f64; 3] = [0.05, 0.5, 0.95];

/// What a study ran: enough to check that shards belong to one study, and to rerun it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Identity {
    /// The scenario's name.
    pub scenario: String,
    /// `cpu` or `gpu`.
    pub backend: String,
    /// The framework.
    pub framework: String,
    /// The seed.
    pub seed: u64,
    /// Rollouts of the whole study (all shards).
    pub study_rollouts: u32,
    /// Robots per rollout.
    pub robots: usize,
    /// Steps per rollout.
    pub steps: usize,
    /// Time step, s.
    pub dt: f64,
    /// The varied parameters' names (`table[index].key`).
    pub parameters: Vec<String>,
    /// The smallest safety distance of the collision leaves, m.
    pub safety_distance: Option<f64>,
    /// The sigmas of the initial positions (m), initial velocities (m/s), goals (m) and sensed
    /// positions (m): the file's, or the ones the study was given.
    #[serde(default)]
    pub sigmas: Sigmas,
}

/// A study's Gaussian sigmas ([`crate::scenario::MonteCarlo`]).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Sigmas {
    /// Initial position coordinates, m.
    pub position: f64,
    /// Initial velocity coordinates, m/s.
    pub velocity: f64,
    /// Fixed goals' coordinates, m.
    pub goal: f64,
    /// Sensed positions, drawn each step, m.
    pub sensing: f64,
}

/// The statistics of a set of rows.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Statistics {
    /// Rows counted.
    pub rollouts: usize,
    /// Rollouts that failed (divergence, a singular metric, an untrusted solve).
    pub failures: usize,
    /// The share of rollouts with a collision (before the end or the failure).
    pub collision_probability: f64,
    /// Its Wilson 95% interval `[lo, hi]`.
    pub collision_ci95: [f64; 2],
    /// The share of rollouts that succeeded: no failure, no collision, every goal robot
    /// within 0.05 m of its goal at the end.
    pub success_probability: f64,
    /// Its Wilson 95% interval.
    pub success_ci95: [f64; 2],
    /// Quantiles 0.05, 0.5, 0.95 of the closest approach over the rollouts that did not fail.
    pub min_pair_distance_quantiles: Option<[f64; 3]>,
    /// Quantiles 0.05, 0.5, 0.95 of the final goal error over the rollouts that did not fail.
    pub final_goal_error_quantiles: Option<[f64; 3]>,
    /// Rollouts that reached every goal.
    pub time_to_goals_count: usize,
    /// Their mean time to the goals, s.
    pub time_to_goals_mean: Option<f64>,
    /// The 95% interval of that mean, `mean ± z s/√n` (the normal approximation; needs two).
    pub time_to_goals_ci95: Option<[f64; 2]>,
}

fn quantiles(values: Vec<f64>) -> Result<Option<[f64; 3]>> {
    let [a, b, c] = QUANTILES.map(|p| quantile(&values, p));
    Ok(match (a?, b?, c?) {
        (Some(a), Some(b), Some(c)) => Some([a, b, c]),
        _ => None,
    })
}

impl Statistics {
    /// The statistics of `rows` (in any order; the same rows give the same bits).
    pub fn of(rows: &[Row]) -> Result<Self> {
        let mut rows: Vec<&Row> = rows.iter().collect();
        rows.sort_by_key(|r| r.index);
        let n = rows.len() as u64;
        let collided = rows.iter().filter(|r| r.collided()).count() as u64;
        let succeeded = rows.iter().filter(|r| r.succeeded()).count() as u64;
        let share = |k: u64| if n == 0 { 0.0 } else { k as f64 / n as f64 };
        let kept = || rows.iter().filter(|r| r.failure.is_none());
        let times: Vec<f64> = kept().filter_map(|r| r.time_to_goals).collect();
        let mean = (!times.is_empty()).then(|| times.iter().sum::<f64>() / times.len() as f64);
        let interval = mean.filter(|_| times.len() >= 2).map(|m| {
            let variance = times.iter().map(|t| (t - m).powi(2)).sum::<f64>() / (times.len() - 1) as f64;
            let half = Z95 * (variance / times.len() as f64).sqrt();
            [m - half, m + half]
        });
        Ok(Self {
            rollouts: rows.len(),
            failures: rows.iter().filter(|r| r.failure.is_some()).count(),
            collision_probability: share(collided),
            collision_ci95: wilson(collided, n, Z95),
            success_probability: share(succeeded),
            success_ci95: wilson(succeeded, n, Z95),
            min_pair_distance_quantiles: quantiles(kept().filter_map(|r| r.min_pair_distance).collect())?,
            final_goal_error_quantiles: quantiles(kept().filter_map(|r| r.final_goal_error).collect())?,
            time_to_goals_count: times.len(),
            time_to_goals_mean: mean,
            time_to_goals_ci95: interval,
        })
    }
}

/// A study's `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// What ran.
    #[serde(flatten)]
    pub identity: Identity,
    /// The rollouts of this summary's rows: `[start, end)` ranges in index order (one for a
    /// run or a shard; a merge's shards join where they meet).
    pub rollout_ranges: Vec<[u32; 2]>,
    /// Whether every rollout asked for finished (false: interrupted, the rows are the batches
    /// that finished).
    pub complete: bool,
    /// The statistics of the rows.
    #[serde(flatten)]
    pub statistics: Statistics,
    /// Rollouts per batch (the largest, for a merge).
    pub batch: usize,
    /// The device (of the first shard, for a merge).
    pub device: String,
    /// Seconds of wall time (summed over shards, for a merge).
    pub wall_seconds: f64,
    /// Rollouts per second of wall time.
    pub rollouts_per_second: f64,
    /// Robot-steps (robots × steps × rollouts) per second of wall time.
    pub robot_steps_per_second: f64,
}

impl Summary {
    /// The summary of `rows` of study `identity`, run in `wall_seconds`.
    pub fn new(
        identity: Identity,
        rows: &[Row],
        complete: bool,
        batch: usize,
        device: String,
        wall_seconds: f64,
    ) -> Result<Self> {
        let statistics = Statistics::of(rows)?;
        let per_second = |count: f64| if wall_seconds > 0.0 { count / wall_seconds } else { 0.0 };
        let robot_steps = rows.len() as f64 * identity.robots as f64 * identity.steps as f64;
        Ok(Self {
            rollout_ranges: ranges(rows),
            complete,
            batch,
            device,
            wall_seconds,
            rollouts_per_second: per_second(rows.len() as f64),
            robot_steps_per_second: per_second(robot_steps),
            identity,
            statistics,
        })
    }
}

/// The `[start, end)` ranges the rows' indices cover, in order.
pub fn ranges(rows: &[Row]) -> Vec<[u32; 2]> {
    let mut indices: Vec<u32> = rows.iter().map(|r| r.index).collect();
    indices.sort_unstable();
    let mut out: Vec<[u32; 2]> = Vec::new();
    for k in indices {
        match out.last_mut() {
            Some(last) if last[1] == k => last[1] = k + 1,
            _ => out.push([k, k + 1]),
        }
    }
    out
}
