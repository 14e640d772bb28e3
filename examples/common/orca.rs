//! ORCA's step as the examples run it (RVO2's `Circle` example, scaled), through the `dodgy_2d`
//! crate, shared by `orca.rs` (the yardstick) and `crowd_probe.rs` (ORCA as a tracking target).

use std::borrow::Cow;

use dodgy_2d::{Agent, AvoidanceOptions, Vec2};
use rayon::prelude::*;
use swarm_rmp::neighbours::NeighbourLists;

/// ORCA's settings.
pub struct Orca {
    pub radius: f64,
    pub max_speed: f64,
    pub neighbours: usize,
    pub range: f64,
    pub horizon: f64,
}

/// A uniform draw in [0, 1) from the robot, the step and the coordinate (SplitMix64).
fn draw(robot: usize, step: usize, k: u64) -> f64 {
    let mut z = (robot as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ (step as u64).rotate_left(32) ^ k;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
}

impl Orca {
    /// Every agent's new velocity at step `step` of `dt`: the preferred velocity towards its
    /// goal (its full length within 1 m of it) with RVO2's perturbation of up to 1e-4 m/s
    /// (drawn from the robot and the step, so runs repeat), avoiding the `neighbours` nearest
    /// within `range` of those `lists` holds (nearest first, ties by index).
    pub fn velocities(
        &self,
        x: &[[f64; 2]],
        v: &[[f64; 2]],
        goals: &[[f64; 2]],
        lists: &NeighbourLists,
        dt: f64,
        step: usize,
    ) -> Vec<[f64; 2]> {
        let options =
            AvoidanceOptions { obstacle_margin: 0.0, time_horizon: self.horizon as f32, obstacle_time_horizon: 1.0 };
        let v2 = |p: [f64; 2]| Vec2::new(p[0] as f32, p[1] as f32);
        let distance = |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).hypot(a[1] - b[1]);
        let agents: Vec<Agent> = (0..x.len())
            .map(|k| Agent {
                position: v2(x[k]),
                velocity: v2(v[k]),
                radius: self.radius as f32,
                avoidance_responsibility: 1.0,
            })
            .collect();
        (0..x.len())
            .into_par_iter()
            .map(|k| {
                let mut near: Vec<(f64, usize)> = lists
                    .of(k)
                    .iter()
                    .map(|&j| (distance(x[k], x[j as usize]), j as usize))
                    .filter(|&(d, _)| d <= self.range)
                    .collect();
                near.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
                near.truncate(self.neighbours);
                let others: Vec<Cow<Agent>> = near.iter().map(|&(_, j)| Cow::Borrowed(&agents[j])).collect();
                let to_goal = [goals[k][0] - x[k][0], goals[k][1] - x[k][1]];
                let length = to_goal[0].hypot(to_goal[1]);
                let scale = if length > 1.0 { 1.0 / length } else { 1.0 };
                let (angle, size) = (std::f64::consts::TAU * draw(k, step, 1), 1e-4 * draw(k, step, 2));
                let preferred = [to_goal[0] * scale + size * angle.cos(), to_goal[1] * scale + size * angle.sin()];
                let max_speed = self.max_speed as f32;
                let chosen =
                    agents[k].compute_avoiding_velocity(&others, &[], v2(preferred), max_speed, dt as f32, &options);
                [chosen.x as f64, chosen.y as f64]
            })
            .collect()
    }
}
