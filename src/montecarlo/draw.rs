//! What makes rollout `r` of a study with seed `S` differ from the plain run: its varied
//! parameters and the perturbations of its initial state and fixed goals, each a named draw
//! of the counter-based generator (`crate::random`), so that a rollout is the same whatever
//! batch, shard, thread or backend runs it. A ground robot's start and goal move in its plane.
//!
//! Draws are keyed by the seed (its two words) and counted by `[item, 0, r, stream]`: the
//! robot (initial positions, stream 0; velocities, stream 1), the fixed goal in subtask order
//! (stream 2) or the `vary` entry (stream 3, its first word's uniform in (0, 1)); the sensing
//! noise of step `k` is `[robot, k, r, 4]` (`crate::batch::Sensing`). A Gaussian draw of `d`
//! coordinates takes the first `d` of the counter's four normals.

use nalgebra::DVector;

use crate::batch::STREAM_SENSING;
use crate::error::Result;
use crate::random::{key, normals, philox4x32_10, unit_open};
use crate::scenario::{Controller, MonteCarlo, Scenario};

const STREAM_POSITION: u32 = 0;
const STREAM_VELOCITY: u32 = 1;
const STREAM_GOAL: u32 = 2;
const STREAM_VARY: u32 = 3;
const _: () = assert!(STREAM_SENSING > STREAM_VARY);

/// `σ` times the standard normal draws of `item` in `stream` of rollout `r`, `dim` of them.
fn gaussian(seed: u64, r: u32, stream: u32, item: usize, dim: usize, sigma: f64) -> DVector<f64> {
    let z = normals([item as u32, 0, r, stream], key(seed));
    DVector::from_fn(dim, |c, _| sigma * z[c])
}

/// Rollout `r`'s varied parameters, one per `vary` entry, in order.
pub fn parameters(montecarlo: &MonteCarlo, seed: u64, r: u32) -> Vec<f64> {
    let uniform = |k: usize| unit_open(philox4x32_10([k as u32, 0, r, STREAM_VARY], key(seed))[0]) as f64;
    montecarlo.vary.iter().enumerate().map(|(k, v)| v.at(uniform(k))).collect()
}

/// Rollout `r`'s scenario: `base` with its varied parameters, its initial positions and
/// velocities perturbed and its fixed goals jittered; and the parameters.
pub fn rollout(base: &Scenario, montecarlo: &MonteCarlo, seed: u64, r: u32) -> Result<(Scenario, Vec<f64>)> {
    let values = parameters(montecarlo, seed, r);
    let mut s = montecarlo.rollout_scenario(base, &values)?;
    let d = s.dim;
    let kinds = match &s.controller {
        Controller::Rmp(team) => team.kinds().to_vec(),
        Controller::Potential(_) => Vec::new(),
    };
    for robot in 0..s.robots() {
        let mut dx = gaussian(seed, r, STREAM_POSITION, robot, d, montecarlo.position_sigma);
        let mut dv = gaussian(seed, r, STREAM_VELOCITY, robot, d, montecarlo.velocity_sigma);
        if let Some(c) = kinds.get(robot).and_then(|k| k.held()) {
            (dx[c], dv[c]) = (0.0, 0.0); // a ground robot starts in its plane, at its height
        }
        let mut x = s.positions.rows_mut(robot * d, d);
        x += dx;
        let mut v = s.velocities.rows_mut(robot * d, d);
        v += dv;
    }
    if let Controller::Rmp(team) = &mut s.controller {
        team.shift_fixed_goals(|k| gaussian(seed, r, STREAM_GOAL, k, d, montecarlo.goal_sigma));
    }
    Ok((s, values))
}
