//! Built-in scenarios with a size: large swarms generated for any number of robots (and a
//! seed), built directly (a million robots would be a 100 MB file) and written out as the
//! TOML file they equal on request (`swarm-rmp show NAME --robots N`).
//!
//! - `circle-swap`: RVO2's `Circle` benchmark at the paper's scale: `N` robots on a circle with
//!   0.3 m between neighbours, each going to its antipode, so they all meet in the middle.
//! - `random-goals`: `N` robots at one per 0.25 m² (the density of the synthetic grid, about a
//!   dozen neighbours within 1 m) in a square of side `√N / 2` m, random starts and random
//!   goals, no two starts and no two goals closer than 2 `d_S`.
//! - `sphere-swap`: RVO2-3D's `Sphere` benchmark at the same spacing: `N` robots on a sphere
//!   (a Fibonacci lattice, one robot per 0.078 m², the area of a hexagonal lattice of 0.3 m;
//!   the closest two start 0.24 m apart; radius at least 0.3 m), each going to its antipode
//!   through the centre; in 3-D.
//!
//! - `crossing-flows`: two blocks of `N/2` robots on a square grid of 0.5 m (the density of
//!   `random-goals`) cross at right angles, one heading east and one north, each robot keeping
//!   its place in its block; the blocks meet in the middle.
//! - `facing-lines`: two blocks of `N/2` robots in ranks and files 0.5 m apart, twice as wide
//!   as deep, face each other 2 m apart and trade places, each robot keeping its place in its
//!   block: every robot meets the robots of the other block's same file head-on.
//! - `mixed-densities`: a dense block and a sparse field trade robots: `N − N/2` robots packed on
//!   a 0.4 m grid spread out to every other point of a 1 m grid beside them (one point per m²),
//!   and `N/2` robots from the field's other points pack into the block's places, so that the
//!   two groups cross between a dense and a sparse crowd.
//!
//! All avoid collisions on every pair within a cutoff (SPEC §3.2.1) and run decentralized from
//! rest, RK4 at `dt` 0.005 (0.01 with the paper's leaves). They take the **crowd leaves** (`docs/math.md` §3.2.2–5) unless [`Size::paper_leaves`]:
//! the goal-swap experiments' collision leaf (`d_S` 0.18, `α` 1e-5, `η` 0.2) with a closing
//! weight `γ` of 0.001, a gyroscopic pair force of weight `κ` 30 with a 2 s anticipation
//! within 1.5 m (§3.2.4: pairs on a collision course pass, each to the side that widens its
//! miss) and a metric floor `ε` of 0.001 that rises near contact to bound the barrier's
//! frequency to `Ω` 200 rad/s (§3.2.5), within a **0.5 m cutoff** (taper 0.15 m), and goal
//! RMPa with one weight near and far (`w_u` = `w_l` = 10, `σ` 0.1, `α` 1) and gains `β` = `η` = 4,
//! a top speed of about `β/η` = 1 m/s and critically damped near the goal. The paper's leaves
//! are the goal-swap experiments' own (`γ` 1, `ε` 1e-5, `w_l` 0.01, `β` = `η` = 1) within a 1 m
//! cutoff (taper 0.25 m), which
//! jam a crowd. Every robot has a damper (`c` 0.01, `η` 0.01).

use std::fmt::Write;

use nalgebra::DVector;

use super::{Controller, Scenario};
use crate::error::{Error, Result};
use crate::goal::Goal;
use crate::leaves::{Anticipation, Collision, Damper, GoalA, Taper};
use crate::sim::{Integrator, Limits};
use crate::team::{Framework, NeighbourCollision, Subtask, Team};

/// `(name, description, default robots)` of every sized built-in; the description names its
/// parameters as library messages do ([`crate::frontend::param`]), for each front end to render.
pub const SIZED: &[(&str, &str, usize)] = &[
    (
        "circle-swap",
        "RVO2's Circle benchmark: N robots 0.3 m apart on a circle swap to their antipodes (⟨robots⟩ N, default 250)",
        250,
    ),
    (
        "random-goals",
        "N robots at one per 0.25 m² go from random starts to random goals (⟨robots⟩ N ⟨seed⟩ S, default 1000, seed 1)",
        1000,
    ),
    (
        "sphere-swap",
        "RVO2-3D's Sphere benchmark: N robots about 0.3 m apart on a sphere swap to their antipodes, in 3-D (⟨robots⟩ N, default 500)",
        500,
    ),
    (
        "crossing-flows",
        "two blocks of N/2 robots on a 0.5 m grid cross at right angles (⟨robots⟩ N, default 250)",
        250,
    ),
    (
        "facing-lines",
        "two blocks of N/2 robots in ranks 0.5 m apart face each other and trade places head-on (⟨robots⟩ N, default 250)",
        250,
    ),
    (
        "mixed-densities",
        "N/2 robots packed on a 0.4 m grid spread out over a field at one per m² while N/2 from the field pack into their places (⟨robots⟩ N, default 250)",
        250,
    ),
];

const SAFETY: f64 = 0.18;
/// The crowd leaves' cutoff and taper, and the paper's leaves'.
const CUTOFF: [f64; 2] = [0.5, 1.0];
const TAPER: [f64; 2] = [0.15, 0.25];
/// The crowd leaves' closing weight (§3.2.2), gyroscopic weight (§3.2.3) and its
/// anticipation (§3.2.4), metric floor and goal far weight.
const CLOSING_WEIGHT: f64 = 1e-3;
const GYROSCOPIC: f64 = 30.0;
const ANTICIPATION: Anticipation = Anticipation { horizon: 2.0, reach: 1.5 };
const CROWD_EPSILON: f64 = 1e-3;
const CROWD_W_L: f64 = 10.0;
/// The crowd leaves' goal gains `β = η`: the top speed `β/η` stays 1 m/s, and near the goal
/// `η² = 4αβ` (with the paper's `α` 1), critically damped where the paper's `β = η = 1` is
/// half so (§3.2.2).
const CROWD_GOAL_GAIN: f64 = 4.0;
/// The crowd leaves' time step, s (the paper's leaves keep the goal-swap experiments' 0.01).
const CROWD_DT: f64 = 0.005;
/// The crowd leaves' frequency bound `Ω` (§3.2.5), rad/s: `Ω dt` = 1 at [`CROWD_DT`] (200), a
/// margin of 2.8 on RK4's stability limit (2.83) at any depth of the barrier.
const CROWD_FREQUENCY_BOUND: f64 = 1.0 / CROWD_DT;
/// Arc length between neighbours on the circle.
const SPACING: f64 = 0.3;
/// Area per robot of `random-goals`.
const AREA_PER_ROBOT: f64 = 0.25;
/// Spacing of the blocks' grids (`crossing-flows`, `facing-lines`): the density of
/// `random-goals`.
const GRID: f64 = 0.5;
/// The spacings of `mixed-densities`' dense block and sparse field.
const DENSE: f64 = 0.4;
const SPARSE: f64 = 1.0;
/// Area per robot of `sphere-swap`: a hexagonal lattice of side [`SPACING`], `√3/2 · 0.3²`.
const SPHERE_AREA_PER_ROBOT: f64 = 0.077_942_286_340_599_48;

/// What a sized built-in is generated from: its robots and seed (its defaults where `None`),
/// and whether it takes the paper's goal-swap leaves instead of the crowd leaves.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Size {
    /// The number of robots.
    pub robots: Option<usize>,
    /// The seed of a random layout (`random-goals`).
    pub seed: Option<u64>,
    /// The paper's goal-swap leaves (`γ` 1, no gyroscopic force, `ε` 1e-5, `w_l` 0.01, `β` = `η` = 1, a 1 m
    /// cutoff), which jam a crowd.
    pub paper_leaves: bool,
}

impl Size {
    /// `robots` robots and `seed`, with the crowd leaves.
    pub fn of(robots: Option<usize>, seed: Option<u64>) -> Self {
        Self { robots, seed, paper_leaves: false }
    }
}

/// The collision leaf on every pair within the cutoff: the crowd leaves' or the paper's.
fn collision(paper: bool) -> Collision {
    let (cutoff, taper) = (CUTOFF[paper as usize], TAPER[paper as usize]);
    let (closing, gyroscopic, anticipation, epsilon) =
        if paper { (1.0, 0.0, None, 1e-5) } else { (CLOSING_WEIGHT, GYROSCOPIC, Some(ANTICIPATION), CROWD_EPSILON) };
    let leaf = Collision::new(1e-5, epsilon, 0.2);
    let frequency_bound = (!paper).then_some(CROWD_FREQUENCY_BOUND);
    Collision {
        taper: Some(Taper::new(cutoff, taper, SAFETY)),
        closing,
        gyroscopic,
        anticipation,
        frequency_bound,
        ..leaf
    }
}

fn goal_leaf(dim: usize, paper: bool) -> GoalA {
    let (w_l, gain) = if paper { (0.01, 1.0) } else { (CROWD_W_L, CROWD_GOAL_GAIN) };
    GoalA { dim, w_u: 10.0, w_l, sigma: 0.1, beta: gain, alpha: 1.0, eta: gain }
}

/// How a description names the leaves.
fn leaves(paper: bool) -> &'static str {
    if paper {
        "the paper's leaves, collision within a 1 m cutoff"
    } else {
        "crowd leaves (closing weight 0.001, gyroscopic weight 30 with a 2 s anticipation within 1.5 m, metric floor 0.001 bounding the barrier's frequency to 200 rad/s, a uniform, critically damped goal), collision within a 0.5 m cutoff"
    }
}

/// The time step: the crowd leaves' [`CROWD_DT`], where their frequency bound is `1/dt` and
/// a crowd's last robots get home sooner than at 0.01 s (§3.2.5); the paper's leaves keep
/// the goal-swap experiments' 0.01 s.
fn step(paper: bool) -> f64 {
    if paper {
        0.01
    } else {
        CROWD_DT
    }
}

fn damper(dim: usize) -> Damper {
    Damper { dim, c: 0.01, eta: 0.01 }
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

/// A generated swarm in `R^dim`: starts and goals (their first `dim` coordinates), and how long
/// to run it.
struct Swarm {
    name: &'static str,
    /// The paper's leaves, not the crowd leaves.
    paper: bool,
    description: String,
    dim: usize,
    duration: f64,
    starts: Vec<[f64; 3]>,
    goals: Vec<[f64; 3]>,
}

fn flat(points: Vec<[f64; 2]>) -> Vec<[f64; 3]> {
    points.into_iter().map(|p| [p[0], p[1], 0.0]).collect()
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

fn circle_swap(robots: usize, paper: bool) -> Swarm {
    let radius = SPACING * robots as f64 / std::f64::consts::TAU;
    let at = |k: usize, half_turn: f64| {
        let angle = std::f64::consts::TAU * k as f64 / robots as f64 + half_turn;
        [radius * angle.cos(), radius * angle.sin(), 0.0]
    };
    Swarm {
        name: "circle-swap",
        paper,
        description: format!(
            "RVO2's Circle benchmark: {robots} robots 0.3 m apart on a circle of radius {radius:.3} m swap to their antipodes; {}",
            leaves(paper)
        ),
        dim: 2,
        // Across the circle at about 1 m/s, and time to untangle in the middle (the crowd
        // leaves bring 250 robots home in about 53 s, 1,000 in about 126 s).
        duration: (5.0 * radius + 10.0).ceil(),
        starts: (0..robots).map(|k| at(k, 0.0)).collect(),
        goals: (0..robots).map(|k| at(k, std::f64::consts::PI)).collect(),
    }
}

fn random_goals(robots: usize, seed: u64, paper: bool) -> Swarm {
    let side = (AREA_PER_ROBOT * robots as f64).sqrt();
    let mut random = SplitMix(seed);
    let mut starts = spread(&mut random, robots, side, 2.0 * SAFETY);
    // Robots numbered row by row of 1 m strips, so that neighbours have nearby indices (and
    // nearby memory); each keeps its random goal.
    starts.sort_by(|a, b| (a[1].floor(), a[0]).partial_cmp(&(b[1].floor(), b[0])).expect("finite"));
    let goals = spread(&mut random, robots, side, 2.0 * SAFETY);
    let (starts, goals) = (flat(starts), flat(goals));
    Swarm {
        dim: 2,
        name: "random-goals",
        paper,
        description: format!(
            "{robots} robots at one per 0.25 m² in a {side:.3} m square go from random starts to random goals (seed {seed}); {}",
            leaves(paper)
        ),
        // The crowd leaves bring 250 robots home in about 35 s (1,000 in about 79 s).
        duration: (4.0 * side + 20.0).ceil(),
        starts,
        goals,
    }
}

/// `n` points of a block `files` wide on a grid of [`GRID`], in ranks along x from `x = 0`
/// backwards (x ≤ 0), centred across in y: rank by rank, file by file.
fn block(n: usize, files: usize) -> Vec<[f64; 2]> {
    block_of(n, files, GRID)
}

/// [`block`] on a grid of `spacing`.
fn block_of(n: usize, files: usize, spacing: f64) -> Vec<[f64; 2]> {
    let width = (files.min(n) - 1) as f64 * spacing;
    (0..n).map(|k| [-((k / files) as f64) * spacing, (k % files) as f64 * spacing - width / 2.0]).collect()
}

/// The depth of a block of `n` robots `files` wide, from its front rank to its back, in metres.
fn depth(n: usize, files: usize) -> f64 {
    ((n - 1) / files) as f64 * GRID
}

/// A block's robots' starts and its heading, `(axis, ±1)`.
type Marching = (Vec<[f64; 2]>, (usize, f64));

/// The starts and goals of robots in blocks, block after block: each block's robots at its
/// starts go `travel` along its heading, the other coordinate kept.
fn marching(blocks: [Marching; 2], travel: f64) -> (Vec<[f64; 3]>, Vec<[f64; 3]>) {
    let starts = blocks.iter().flat_map(|(b, _)| b.iter().map(|p| [p[0], p[1], 0.0])).collect();
    let goals = blocks.iter().flat_map(|&(ref b, (axis, sign))| {
        b.iter().map(move |p| {
            let mut g = [p[0], p[1], 0.0];
            g[axis] += sign * travel;
            g
        })
    });
    (starts, goals.collect())
}

fn crossing_flows(robots: usize, paper: bool) -> Swarm {
    let (east, north) = (robots - robots / 2, robots / 2);
    let files = (east as f64).sqrt().ceil() as usize;
    // Each block's front rank starts 1 m short of the column the other block crosses in, and
    // its back rank ends 1 m beyond it.
    let half = (files - 1) as f64 * GRID / 2.0;
    let (start, travel) = (-(half + 1.0), 2.0 * (half + 1.0) + depth(east, files));
    let a = block(east, files).into_iter().map(|p| [p[0] + start, p[1]]).collect();
    let b = block(north, files).into_iter().map(|p| [-p[1], p[0] + start]).collect();
    let (starts, goals) = marching([(a, (0, 1.0)), (b, (1, 1.0))], travel);
    Swarm {
        name: "crossing-flows",
        paper,
        description: format!(
            "two blocks of {east} and {north} robots on a 0.5 m grid cross at right angles, each robot going {travel:.2} m; {}",
            leaves(paper)
        ),
        dim: 2,
        // Four times the straight run and 20 s: the crowd leaves bring 250 robots home in about
        // 50 s.
        duration: (4.0 * travel + 20.0).ceil(),
        starts,
        goals,
    }
}

fn facing_lines(robots: usize, paper: bool) -> Swarm {
    let (west, east) = (robots - robots / 2, robots / 2);
    // Twice as wide as deep: `files · files/2 ≥ N/2`.
    let files = ((2 * west) as f64).sqrt().ceil() as usize;
    let gap = 2.0;
    let travel = depth(west, files) + gap;
    // Block A's front rank at x = −gap/2 facing east, block B's at +gap/2 facing west; each
    // goes `travel` forwards, to where the other block stood.
    let a = block(west, files).into_iter().map(|p| [p[0] - gap / 2.0, p[1]]).collect();
    let b = block(east, files).into_iter().map(|p| [gap / 2.0 - p[0], p[1]]).collect();
    let (starts, goals) = marching([(a, (0, 1.0)), (b, (0, -1.0))], travel);
    Swarm {
        name: "facing-lines",
        paper,
        description: format!(
            "two blocks of {west} and {east} robots, {files} files 0.5 m apart, face each other {gap} m apart and trade places, each robot going {travel:.2} m; {}",
            leaves(paper)
        ),
        dim: 2,
        // Four times the straight run and 20 s: the crowd leaves bring 250 robots home in about
        // 36 s.
        duration: (4.0 * travel + 20.0).ceil(),
        starts,
        goals,
    }
}

fn mixed_densities(robots: usize, paper: bool) -> Swarm {
    let (spreading, packing) = (robots - robots / 2, robots / 2);
    let gap = 2.0;
    // The dense block: its front rank at x = −gap/2, facing the field.
    let dense = block_of(spreading, (spreading as f64).sqrt().ceil() as usize, DENSE);
    let dense: Vec<[f64; 2]> = dense.iter().map(|p| [p[0] - gap / 2.0, p[1]]).collect();
    // The field: a square grid of every robot's place, its front rank at x = gap/2, an odd
    // number of files wide so that its even points (the spreading robots' goals) and its odd
    // points (the packing robots' starts) make a checkerboard.
    let field = block_of(robots, (robots as f64).sqrt().ceil() as usize | 1, SPARSE);
    let field: Vec<[f64; 2]> = field.iter().map(|p| [gap / 2.0 - p[0], p[1]]).collect();
    let (even, odd): (Vec<_>, Vec<_>) = field.iter().enumerate().partition(|(k, _)| k % 2 == 0);
    let starts: Vec<[f64; 2]> = dense.iter().copied().chain(odd.iter().map(|(_, p)| **p)).collect();
    let goals: Vec<[f64; 2]> = even.iter().map(|(_, p)| **p).chain(dense[..packing].iter().copied()).collect();
    let farthest = starts.iter().zip(&goals).map(|(a, b)| (a[0] - b[0]).hypot(a[1] - b[1])).fold(0.0, f64::max);
    Swarm {
        name: "mixed-densities",
        paper,
        description: format!(
            "{spreading} robots packed on a 0.4 m grid spread out over a 1 m grid while {packing} from it pack into their places, the farthest going {farthest:.2} m; {}",
            leaves(paper)
        ),
        dim: 2,
        // Twice the longest straight run and 20 s.
        duration: (2.0 * farthest + 20.0).ceil(),
        starts: flat(starts),
        goals: flat(goals),
    }
}

/// `robots` points of the Fibonacci lattice on the sphere of radius `radius`: point `k` at
/// height `1 − (2k + 1)/N` of the unit sphere and longitude `k` golden angles.
fn fibonacci_sphere(robots: usize, radius: f64) -> Vec<[f64; 3]> {
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    (0..robots)
        .map(|k| {
            let z = 1.0 - (2 * k + 1) as f64 / robots as f64;
            let ring = (1.0 - z * z).sqrt();
            let angle = golden * k as f64;
            [radius * ring * angle.cos(), radius * ring * angle.sin(), radius * z]
        })
        .collect()
}

fn sphere_swap(robots: usize, paper: bool) -> Swarm {
    // At least 0.3 m, so that a handful of robots still start apart.
    let radius = (robots as f64 * SPHERE_AREA_PER_ROBOT / (4.0 * std::f64::consts::PI)).sqrt().max(SPACING);
    let starts = fibonacci_sphere(robots, radius);
    let goals = starts.iter().map(|p| [-p[0], -p[1], -p[2]]).collect();
    Swarm {
        name: "sphere-swap",
        paper,
        description: format!(
            "RVO2-3D's Sphere benchmark: {robots} robots about 0.3 m apart on a sphere of radius {radius:.3} m swap to their antipodes; {}",
            leaves(paper)
        ),
        dim: 3,
        // The crowd leaves bring 500 robots home in about 27 s.
        duration: (5.0 * radius + 10.0).max(40.0).ceil(),
        starts,
        goals,
    }
}

impl Swarm {
    fn scenario(&self) -> Result<Scenario> {
        let (n, dim) = (self.starts.len(), self.dim);
        let mut team = Team::new(dim, n)?;
        team.set_neighbour_collision(NeighbourCollision::new(SAFETY, collision(self.paper))?)?;
        for (robot, goal) in self.goals.iter().enumerate() {
            let goal = Goal::Fixed(DVector::from_row_slice(&goal[..dim]));
            team.push(Subtask::GoalA { robot, goal, leaf: goal_leaf(dim, self.paper) })?;
        }
        for robot in 0..n {
            team.push(Subtask::Damper { robot, leaf: damper(dim) })?;
        }
        Ok(Scenario {
            name: self.name.to_string(),
            description: Some(self.description.clone()),
            framework: Framework::Decentralized,
            dim,
            dt: step(self.paper),
            duration: self.duration,
            integrator: Integrator::Rk4,
            limits: Limits::default(),
            positions: DVector::from_iterator(dim * n, self.starts.iter().flat_map(|p| p[..dim].iter().copied())),
            velocities: DVector::zeros(dim * n),
            radii: None,
            controller: Controller::Rmp(team),
            montecarlo: None,
        })
    }

    /// The scenario file this swarm equals (numbers written to round-trip).
    fn toml(&self) -> String {
        let (c, g, d) = (collision(self.paper), goal_leaf(self.dim, self.paper), damper(self.dim));
        let (cutoff, taper) = (CUTOFF[self.paper as usize], TAPER[self.paper as usize]);
        let mut t = String::new();
        let _ = write!(
            t,
            "description = {:?}\nframework = \"decentralized\"\ndim = {}\ndt = {:?}\nduration = {:?}\nintegrator = \"rk4\"\n",
            self.description, self.dim, step(self.paper), self.duration
        );
        let point = |p: &[f64; 3]| p[..self.dim].iter().map(|v| format!("{v:?}")).collect::<Vec<_>>().join(", ");
        for p in &self.starts {
            let _ = write!(t, "\n[[robot]]\nposition = [{}]\n", point(p));
        }
        let _ = write!(
            t,
            "\n[[collision]]\npairs = \"all\"\nsafety_distance = {SAFETY:?}\nalpha = {:?}\nepsilon = {:?}\neta = {:?}\nclosing_weight = {:?}\n",
            c.alpha, c.epsilon, c.eta, c.closing
        );
        if c.gyroscopic != 0.0 {
            let _ = writeln!(t, "gyroscopic = {:?}", c.gyroscopic);
        }
        if let Some(a) = c.anticipation {
            let _ = writeln!(t, "anticipation = {:?}\nanticipation_reach = {:?}", a.horizon, a.reach);
        }
        if let Some(f) = c.frequency_bound {
            let _ = writeln!(t, "frequency_bound = {f:?}");
        }
        let _ = write!(t, "cutoff = {cutoff:?}\ntaper = {taper:?}\n");
        for (robot, p) in self.goals.iter().enumerate() {
            let _ = write!(
                t,
                "\n[[goal]]\nkind = \"a\"\nrobot = {robot}\ntarget = [{}]\nw_u = {:?}\nw_l = {:?}\nsigma = {:?}\nbeta = {:?}\nalpha = {:?}\neta = {:?}\n",
                point(p), g.w_u, g.w_l, g.sigma, g.beta, g.alpha, g.eta
            );
        }
        let _ = write!(t, "\n[[damper]]\nrobots = \"all\"\nmetric = {:?}\neta = {:?}\n", d.c, d.eta);
        t
    }
}

/// The swarm of sized built-in `name` of `size`: its robots (its default when `None`), its
/// seed (where it has one; default 1) and its leaves.
fn swarm(name: &str, size: &Size) -> Result<Option<Swarm>> {
    let Some(&(_, _, default)) = SIZED.iter().find(|(n, _, _)| *n == name) else { return Ok(None) };
    let (robots, seed, paper) = (size.robots.unwrap_or(default), size.seed, size.paper_leaves);
    if robots < 2 {
        return Err(Error::Invalid {
            what: crate::frontend::param("robots"),
            message: format!("{name} needs at least 2 robots, got {robots}"),
        });
    }
    if seed.is_some() && name != "random-goals" {
        return Err(Error::Invalid {
            what: crate::frontend::param("seed"),
            message: format!("{name} has no randomness: it takes {} only", crate::frontend::param("robots")),
        });
    }
    Ok(Some(match name {
        "circle-swap" => circle_swap(robots, paper),
        "sphere-swap" => sphere_swap(robots, paper),
        "crossing-flows" => crossing_flows(robots, paper),
        "facing-lines" => facing_lines(robots, paper),
        "mixed-densities" => mixed_densities(robots, paper),
        _ => random_goals(robots, seed.unwrap_or(1), paper),
    }))
}

/// Sized built-in `name` of `size` as a scenario; `None` when there is none of that name.
pub(super) fn scenario(name: &str, size: &Size) -> Result<Option<Scenario>> {
    swarm(name, size)?.map(|s| s.scenario()).transpose()
}

/// Sized built-in `name` of `size` as the TOML file it equals; `None` when there is none of
/// that name.
pub fn toml(name: &str, size: &Size) -> Result<Option<String>> {
    Ok(swarm(name, size)?.map(|s| s.toml()))
}
