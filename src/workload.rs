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

fn invalid(message: String) -> crate::Error {
    crate::Error::Invalid { what: "synthetic swarm".into(), message }
}

/// A seeded xorshift64* generator, so that every swarm is reproducible from its seed.
pub(crate) struct Rng(u64);

impl Rng {
    /// The generator of `seed` (any `u64`: the state is made odd, never zero).
    pub(crate) fn seeded(seed: u64) -> Self {
        Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }

    /// Uniform on `[0, 1)`.
    pub(crate) fn uniform(&mut self) -> f64 {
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
    if pairs_per_robot == 0 || pairs_per_robot % 2 == 1 {
        return Err(invalid(format!(
            "{pairs_per_robot} pair leaves per robot: the swarm gives each neighbour a collision and a distance leaf, so it must be even and positive"
        )));
    }
    let Swarm { mut team, positions, velocities } = jittered_grid(robots, seed)?;
    let side = (robots as f64).sqrt().ceil().max(1.0) as usize;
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
                leaf: Collision::new(1e-5, 1e-8, 0.5),
            })?;
            team.push(Subtask::DistanceA { pair: [r, s], length, leaf: DistanceA { c: 1.0, alpha: 1.0, eta: 2.0 } })?;
        }
    }
    let mut swarm = Swarm { team, positions, velocities };
    add_goals_and_dampers(&mut swarm)?;
    Ok(swarm)
}

/// `robots` robots in the plane, 0.5 m apart on a square grid jittered by up to 5 cm, moving at
/// up to 0.1 m/s per axis, with no subtasks yet.
fn jittered_grid(robots: usize, seed: u64) -> Result<Swarm> {
    let mut rng = Rng::seeded(seed);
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
    Ok(Swarm { team: Team::new(2, robots)?, positions, velocities })
}

/// Every robot gets a goal RMPa 1 m ahead along x and a damper.
fn add_goals_and_dampers(swarm: &mut Swarm) -> Result<()> {
    for r in 0..swarm.team.robots() {
        let goal = Goal::Fixed(swarm.positions.rows(2 * r, 2) + DVector::from_vec(vec![1.0, 0.0]));
        swarm.team.push(Subtask::GoalA {
            robot: r,
            goal,
            leaf: GoalA { dim: 2, w_u: 10.0, w_l: 1.0, sigma: 0.1, beta: 1.0, alpha: 1.0, eta: 1.0 },
        })?;
        swarm.team.push(Subtask::Damper { robot: r, leaf: Damper { dim: 2, c: 0.01, eta: 0.01 } })?;
    }
    Ok(())
}

/// The peer-to-peer swarm of the fast-backend benchmark: `robots` robots 0.5 m apart on a
/// jittered square grid, moving at up to 0.1 m/s, each under collision avoidance with its
/// `neighbours` nearest grid neighbours (20: every grid point within √5 spacings; each pair
/// listed once), with a goal RMPa 1 m away and a damper. Leaf parameters are the paper's.
pub fn peer_swarm(robots: usize, neighbours: usize, seed: u64) -> Result<Swarm> {
    let mut swarm = jittered_grid(robots, seed)?;
    let side = (robots as f64).sqrt().ceil().max(1.0) as isize;
    // Grid offsets by distance (ties broken by angle), the nearest `neighbours` of them; of
    // each ± pair of offsets only the one ahead in reading order, so every pair appears once.
    let reach = (neighbours as f64).sqrt().ceil() as isize + 1;
    let mut offsets: Vec<(isize, isize)> =
        (-reach..=reach).flat_map(|dy| (-reach..=reach).map(move |dx| (dx, dy))).filter(|&o| o != (0, 0)).collect();
    let key = |&(dx, dy): &(isize, isize)| ((dx * dx + dy * dy), (dy as f64).atan2(dx as f64).to_bits() as i64);
    offsets.sort_by_key(key);
    // A count that splits a ring of equally distant grid points would not be symmetric.
    let ring = |k: usize| offsets[k].0 * offsets[k].0 + offsets[k].1 * offsets[k].1;
    if neighbours == 0 || neighbours >= offsets.len() || ring(neighbours - 1) == ring(neighbours) {
        let whole: Vec<usize> = (1..offsets.len()).filter(|&k| ring(k - 1) != ring(k)).take(8).collect();
        return Err(invalid(format!(
            "{neighbours} neighbours splits a ring of equally distant grid points: use one of {whole:?}, …"
        )));
    }
    offsets.truncate(neighbours);
    offsets.retain(|&(dx, dy)| dy > 0 || (dy == 0 && dx > 0));
    let leaf = Collision::new(1e-5, 1e-8, 0.5);
    for r in 0..robots as isize {
        let (cx, cy) = (r % side, r / side);
        for &(dx, dy) in &offsets {
            let (x, y) = (cx + dx, cy + dy);
            let s = y * side + x;
            if (0..side).contains(&x) && y >= 0 && s < robots as isize {
                swarm.team.push(Subtask::Collision { pair: [r as usize, s as usize], safety_distance: 0.18, leaf })?;
            }
        }
    }
    add_goals_and_dampers(&mut swarm)?;
    Ok(swarm)
}
