//! Synthetic swarms for benchmarks and scaling tests: `N` robots on a jittered grid, each with
//! collision and distance-preservation leaves to its nearest neighbours, a goal and a damper.

use nalgebra::DVector;

use crate::error::Result;
use crate::goal::Goal;
use crate::leaves::{Collision, Damper, DistanceA, GoalA};
use crate::team::{Subtask, Team};

/// A synthetic swarm: the team and its initial state.
#[derive(Debug, Clone)]
pub struct Swarm {
    /// The team with its subtasks.
    pub team: Team,
    /// Initial positions, flat.
    pub positions: DVector<f64>,
    /// Initial velocities, flat.
    pub velocities: DVector<f64>,
}

/// A seeded xorshift64* generator, so that every swarm is reproducible from its seed.
struct Rng(u64);

impl Rng {
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// `robots` robots in the plane, 0.5 m apart on a jittered square grid, moving at up to
/// 0.1 m/s. Each robot owns about `pairs_per_robot` pair leaves: a collision leaf and a
/// distance RMPa with each of its `⌈pairs_per_robot / 2⌉` nearest neighbours ahead of it in
/// the grid's reading order (so every pair is listed once and the graph is fixed). Every
/// robot also has a goal RMPa 1 m away and a damper. Leaf parameters are the paper's.
pub fn grid_swarm(robots: usize, pairs_per_robot: usize, seed: u64) -> Result<Swarm> {
    let mut rng = Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1);
    let side = (robots as f64).sqrt().ceil().max(1.0) as usize;
    let spacing = 0.5;
    let mut positions = DVector::zeros(2 * robots);
    let mut velocities = DVector::zeros(2 * robots);
    for r in 0..robots {
        positions[2 * r] = (r % side) as f64 * spacing + 0.1 * (rng.uniform() - 0.5);
        positions[2 * r + 1] = (r / side) as f64 * spacing + 0.1 * (rng.uniform() - 0.5);
        velocities[2 * r] = 0.1 * (rng.uniform() - 0.5);
        velocities[2 * r + 1] = 0.1 * (rng.uniform() - 0.5);
    }
    let mut team = Team::new(2, robots)?;
    // Neighbours ahead of r in the grid's reading order, nearest first: each pair once.
    let reach = (pairs_per_robot as f64).sqrt().ceil() as isize + 1;
    for r in 0..robots {
        let (cx, cy) = ((r % side) as isize, (r / side) as isize);
        let mut ahead: Vec<(f64, usize)> = Vec::new();
        for dy in 0..=reach {
            for dx in -reach..=reach {
                let (x, y) = (cx + dx, cy + dy);
                let s = y * side as isize + x;
                if (dy > 0 || dx > 0) && (0..side as isize).contains(&x) && s >= 0 && (s as usize) < robots {
                    let s = s as usize;
                    let d = (positions.rows(2 * r, 2) - positions.rows(2 * s, 2)).norm();
                    ahead.push((d, s));
                }
            }
        }
        ahead.sort_by(|a, b| a.0.total_cmp(&b.0));
        for &(length, s) in ahead.iter().take(pairs_per_robot.div_ceil(2)) {
            team.push(Subtask::Collision {
                pair: [r, s],
                safety_distance: 0.18,
                leaf: Collision { alpha: 1e-5, epsilon: 1e-8, eta: 0.5 },
            })?;
            team.push(Subtask::DistanceA { pair: [r, s], length, leaf: DistanceA { c: 1.0, alpha: 1.0, eta: 2.0 } })?;
        }
        let goal = Goal::Fixed(positions.rows(2 * r, 2) + DVector::from_vec(vec![1.0, 0.0]));
        team.push(Subtask::GoalA {
            robot: r,
            goal,
            leaf: GoalA { dim: 2, w_u: 10.0, w_l: 1.0, sigma: 0.1, beta: 1.0, alpha: 1.0, eta: 1.0 },
        })?;
        team.push(Subtask::Damper { robot: r, leaf: Damper { dim: 2, c: 0.01, eta: 0.01 } })?;
    }
    Ok(Swarm { team, positions, velocities })
}
