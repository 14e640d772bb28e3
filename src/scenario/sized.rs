//! Built-in scenarios with a size: large swarms generated for any number of robots (and a
//! seed), built directly (a million robots would be a 100 MB file) and written out as the
//! TOML file they equal on request (`swarm-rmp show NAME --robots N`).
//!
//! - `circle-swap`: RVO2's `Circle` benchmark at the paper's scale: `N` robots on a circle with
//!   0.3 m between neighbours, each going to its antipode, so they all meet in the middle.
//! - `random-goals`: `N` robots at one per 0.25 m² (the density of the synthetic grid, about a
//!   dozen neighbours within 1 m) in a square of side `√N / 2` m, random starts and random
//!   goals, no two starts and no two goals closer than 2 `d_S`.
//!
//! Both avoid collisions with the goal-swap experiments' leaf (`d_S` 0.18, `α` 1e-5, `ε` 1e-5,
//! `η` 0.2) on every pair within a **cutoff of 1 m** (taper 0.25 m, SPEC §3.2.1): 5.6 safety
//! distances, beyond which the barrier `w = z⁻⁴` is below 0.003 (against its 12 at 1.5 `d_S`).
//! The cutoff still changes the policy (SPEC §3.2.1), and every summary reports it. Goal RMPa is
//! the goal-swap experiments' (`w_u` 10, `w_l` 0.01, `σ` 0.1, `β` 1, `α` 1, `η` 1, a top speed of
//! about `β/η` = 1 m/s), and every robot has a damper (`c` 0.01, `η` 0.01). Robots start at
//! rest; the forest resolves them (SPEC §5).

use std::fmt::Write;

use nalgebra::DVector;

use super::{Controller, Scenario};
use crate::error::{Error, Result};
use crate::goal::Goal;
use crate::leaves::{Collision, Damper, GoalA, Taper};
use crate::sim::{Integrator, Limits};
use crate::team::{Framework, NeighbourCollision, Subtask, Team};

/// `(name, description, default robots)` of every sized built-in.
pub const SIZED: &[(&str, &str, usize)] = &[
    (
        "circle-swap",
        "RVO2's Circle benchmark: N robots 0.3 m apart on a circle swap to their antipodes (--robots N, default 250)",
        250,
    ),
    (
        "random-goals",
        "N robots at one per 0.25 m² go from random starts to random goals (--robots N --seed S, default 1000, seed 1)",
        1000,
    ),
];

const SAFETY: f64 = 0.18;
const CUTOFF: f64 = 1.0;
const TAPER: f64 = 0.25;
/// Arc length between neighbours on the circle.
const SPACING: f64 = 0.3;
/// Area per robot of `random-goals`.
const AREA_PER_ROBOT: f64 = 0.25;

fn collision() -> Collision {
    Collision { taper: Some(Taper::new(CUTOFF, TAPER, SAFETY)), ..Collision::new(1e-5, 1e-5, 0.2) }
}

fn goal_leaf() -> GoalA {
    GoalA { dim: 2, w_u: 10.0, w_l: 0.01, sigma: 0.1, beta: 1.0, alpha: 1.0, eta: 1.0 }
}

fn damper() -> Damper {
    Damper { dim: 2, c: 0.01, eta: 0.01 }
}

/// SplitMix64: the layouts' generator (a seed gives the same swarm everywhere).
struct SplitMix(u64);

impl SplitMix {
    fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A generated swarm: starts and goals, and how long to run it.
struct Swarm {
    name: &'static str,
    description: String,
    duration: f64,
    starts: Vec<[f64; 2]>,
    goals: Vec<[f64; 2]>,
}

/// `n` points in a square of side `side`, no two closer than `gap`: random sequential addition
/// on a grid of cells of side `gap/√2`, so that a cell holds at most one point and a point's
/// rivals lie within two cells of it.
fn spread(random: &mut SplitMix, n: usize, side: f64, gap: f64) -> Vec<[f64; 2]> {
    let cell = gap / std::f64::consts::SQRT_2;
    let cells = (side / cell).ceil().max(1.0) as usize;
    let mut grid: Vec<u32> = vec![u32::MAX; cells * cells];
    let mut points: Vec<[f64; 2]> = Vec::with_capacity(n);
    let around = |c: usize| c.saturating_sub(2)..=(c + 2).min(cells - 1);
    while points.len() < n {
        let p = [random.uniform() * side, random.uniform() * side];
        let (cx, cy) = (((p[0] / cell) as usize).min(cells - 1), ((p[1] / cell) as usize).min(cells - 1));
        let near = around(cx).any(|x| {
            around(cy).any(|y| {
                let k = grid[y * cells + x];
                k != u32::MAX && (points[k as usize][0] - p[0]).hypot(points[k as usize][1] - p[1]) < gap
            })
        });
        if !near {
            grid[cy * cells + cx] = points.len() as u32;
            points.push(p);
        }
    }
    points
}

fn circle_swap(robots: usize) -> Swarm {
    let radius = SPACING * robots as f64 / std::f64::consts::TAU;
    let at = |k: usize, half_turn: f64| {
        let angle = std::f64::consts::TAU * k as f64 / robots as f64 + half_turn;
        [radius * angle.cos(), radius * angle.sin()]
    };
    Swarm {
        name: "circle-swap",
        description: format!(
            "RVO2's Circle benchmark: {robots} robots 0.3 m apart on a circle of radius {radius:.3} m swap to their antipodes; collision within a 1 m cutoff"
        ),
        // Across the circle at about 1 m/s, and time to untangle in the middle.
        duration: (4.0 * radius).max(20.0).ceil(),
        starts: (0..robots).map(|k| at(k, 0.0)).collect(),
        goals: (0..robots).map(|k| at(k, std::f64::consts::PI)).collect(),
    }
}

fn random_goals(robots: usize, seed: u64) -> Swarm {
    let side = (AREA_PER_ROBOT * robots as f64).sqrt();
    let mut random = SplitMix(seed);
    let mut starts = spread(&mut random, robots, side, 2.0 * SAFETY);
    // Robots numbered row by row of 1 m strips, so that neighbours have nearby indices (and
    // nearby memory); each keeps its random goal.
    starts.sort_by(|a, b| (a[1].floor(), a[0]).partial_cmp(&(b[1].floor(), b[0])).expect("finite"));
    let goals = spread(&mut random, robots, side, 2.0 * SAFETY);
    Swarm {
        name: "random-goals",
        description: format!(
            "{robots} robots at one per 0.25 m² in a {side:.3} m square go from random starts to random goals (seed {seed}); collision within a 1 m cutoff"
        ),
        duration: (side + 20.0).ceil(),
        starts,
        goals,
    }
}

impl Swarm {
    fn scenario(&self) -> Result<Scenario> {
        let n = self.starts.len();
        let mut team = Team::new(2, n)?;
        team.set_neighbour_collision(NeighbourCollision::new(SAFETY, collision())?)?;
        for (robot, goal) in self.goals.iter().enumerate() {
            let goal = Goal::Fixed(DVector::from_row_slice(goal));
            team.push(Subtask::GoalA { robot, goal, leaf: goal_leaf() })?;
        }
        for robot in 0..n {
            team.push(Subtask::Damper { robot, leaf: damper() })?;
        }
        Ok(Scenario {
            name: self.name.to_string(),
            description: Some(self.description.clone()),
            framework: Framework::Decentralized,
            dim: 2,
            dt: 0.01,
            duration: self.duration,
            integrator: Integrator::Rk4,
            limits: Limits::default(),
            positions: DVector::from_iterator(2 * n, self.starts.iter().flatten().copied()),
            velocities: DVector::zeros(2 * n),
            controller: Controller::Rmp(team),
            montecarlo: None,
        })
    }

    /// The scenario file this swarm equals (numbers written to round-trip).
    fn toml(&self) -> String {
        let (c, g, d) = (collision(), goal_leaf(), damper());
        let mut t = String::new();
        let _ = write!(
            t,
            "description = {:?}\nframework = \"decentralized\"\ndim = 2\ndt = 0.01\nduration = {:?}\nintegrator = \"rk4\"\n",
            self.description, self.duration
        );
        for p in &self.starts {
            let _ = write!(t, "\n[[robot]]\nposition = [{:?}, {:?}]\n", p[0], p[1]);
        }
        let _ = write!(
            t,
            "\n[[collision]]\npairs = \"all\"\nsafety_distance = {SAFETY:?}\nalpha = {:?}\nepsilon = {:?}\neta = {:?}\ncutoff = {CUTOFF:?}\ntaper = {TAPER:?}\n",
            c.alpha, c.epsilon, c.eta
        );
        for (robot, p) in self.goals.iter().enumerate() {
            let _ = write!(
                t,
                "\n[[goal]]\nkind = \"a\"\nrobot = {robot}\ntarget = [{:?}, {:?}]\nw_u = {:?}\nw_l = {:?}\nsigma = {:?}\nbeta = {:?}\nalpha = {:?}\neta = {:?}\n",
                p[0], p[1], g.w_u, g.w_l, g.sigma, g.beta, g.alpha, g.eta
            );
        }
        let _ = write!(t, "\n[[damper]]\nrobots = \"all\"\nmetric = {:?}\neta = {:?}\n", d.c, d.eta);
        t
    }
}

/// The swarm of sized built-in `name` with `robots` robots (its default when `None`) and
/// `seed` (where it has one; default 1).
fn swarm(name: &str, robots: Option<usize>, seed: Option<u64>) -> Result<Option<Swarm>> {
    let Some(&(_, _, default)) = SIZED.iter().find(|(n, _, _)| *n == name) else { return Ok(None) };
    let robots = robots.unwrap_or(default);
    if robots < 2 {
        return Err(Error::Invalid {
            what: "--robots".into(),
            message: format!("{name} needs at least 2 robots, got {robots}"),
        });
    }
    Ok(Some(match name {
        "circle-swap" => {
            if seed.is_some() {
                return Err(Error::Invalid {
                    what: "--seed".into(),
                    message: "circle-swap has no randomness: it takes --robots only".into(),
                });
            }
            circle_swap(robots)
        }
        _ => random_goals(robots, seed.unwrap_or(1)),
    }))
}

/// Sized built-in `name` as a scenario; `None` when there is none of that name.
pub(super) fn scenario(name: &str, robots: Option<usize>, seed: Option<u64>) -> Result<Option<Scenario>> {
    swarm(name, robots, seed)?.map(|s| s.scenario()).transpose()
}

/// Sized built-in `name` as the TOML file it equals; `None` when there is none of that name.
pub fn toml(name: &str, robots: Option<usize>, seed: Option<u64>) -> Result<Option<String>> {
    Ok(swarm(name, robots, seed)?.map(|s| s.toml()))
}
