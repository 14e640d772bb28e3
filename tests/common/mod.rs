//! Helpers shared by the integration tests: a seeded generator and finite differences.
#![allow(dead_code)]

use nalgebra::{DMatrix, DVector};
use swarm_rmp::leaves::{Anticipation, Collision, Damper, DistanceA, DistanceB, Energy, GoalA, GoalB, Taper};
use swarm_rmp::taskmap::PairGeometry;
use swarm_rmp::{Goal, RobotKind, Subtask, Team};

/// A small seeded generator (xorshift64*), so every test input is reproducible.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Self(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }
    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }
    /// A vector with entries uniform in [lo, hi).
    pub fn vector(&mut self, n: usize, lo: f64, hi: f64) -> DVector<f64> {
        DVector::from_fn(n, |_, _| self.range(lo, hi))
    }
}

/// Central-difference Jacobian of `f` at `x`.
pub fn jacobian(f: impl Fn(&DVector<f64>) -> DVector<f64>, x: &DVector<f64>, h: f64) -> DMatrix<f64> {
    let m = f(x).len();
    let mut j = DMatrix::zeros(m, x.len());
    for k in 0..x.len() {
        let mut xp = x.clone();
        let mut xm = x.clone();
        xp[k] += h;
        xm[k] -= h;
        j.set_column(k, &((f(&xp) - f(&xm)) / (2.0 * h)));
    }
    j
}

/// Central-difference gradient of a scalar `f` at `x`.
pub fn gradient(f: impl Fn(&DVector<f64>) -> f64, x: &DVector<f64>, h: f64) -> DVector<f64> {
    jacobian(|y| DVector::from_element(1, f(y)), x, h).row(0).transpose()
}

/// `max |a − b| / (1 + max |b|)`: an error relative to the reference's scale.
pub fn rel_err(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len(), "compared values differ in length");
    let scale = 1.0 + b.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    a.iter().zip(b).fold(0.0_f64, |m, (x, y)| m.max((x - y).abs())) / scale
}

/// `qd` with every ground robot's held coordinate zero: a velocity of the team's configuration
/// space (a ground robot moves in its plane).
pub fn in_plane(team: &Team, mut qd: DVector<f64>) -> DVector<f64> {
    let d = team.dim();
    for (r, kind) in team.kinds().iter().enumerate() {
        if let Some(c) = kind.held() {
            qd[r * d + c] = 0.0;
        }
    }
    qd
}

/// The team's tree in its configuration space (`Team::tree_with_robot_maps`): each robot's own
/// map (a ground robot's `Plane` at its height in `q`), and the team coordinates the
/// configuration keeps, in order (a ground robot's `z` is not one of them).
pub fn configuration_tree(team: &Team, q: &DVector<f64>) -> (swarm_rmp::RmpTree, Vec<usize>) {
    use std::sync::Arc;
    use swarm_rmp::taskmap::{Identity, Plane, TaskMap};
    let d = team.dim();
    let (mut maps, mut kept): (Vec<Arc<dyn TaskMap>>, Vec<usize>) = (Vec::new(), Vec::new());
    for (r, kind) in team.kinds().iter().enumerate() {
        match kind.held() {
            Some(c) => maps.push(Arc::new(Plane { height: q[r * d + c] })),
            None => maps.push(Arc::new(Identity(d))),
        }
        kept.extend((0..d).filter(|&c| kind.held() != Some(c)).map(|c| r * d + c));
    }
    (team.tree_with_robot_maps(&maps).unwrap(), kept)
}

/// A random team in `R^d` with every kind of leaf, robots spread so that pairs are apart.
/// Robot `r` sits near `(0.7 r, 0.21 r, …)`, so a pair `m` robots apart is about `0.73 m` apart.
/// Pairs and obstacles of even robots have a cutoff (SPEC §3.2.1) that leaves pairs one apart
/// untapered, puts pairs two apart inside the taper and pairs three apart beyond the cutoff.
/// In 3-D every fourth robot from the second is a ground robot (`RobotKind::Ground`).
pub fn random_team(rng: &mut Rng, d: usize, n: usize, moving_goals: bool) -> (Team, DVector<f64>, DVector<f64>) {
    let mut team = Team::new(d, n).unwrap();
    let q = DVector::from_fn(d * n, |k, _| {
        (k / d) as f64 * 0.7 * if k % d == 0 { 1.0 } else { 0.3 } + rng.range(-0.1, 0.1)
    });
    let mut qd = rng.vector(d * n, -1.0, 1.0);
    // Every eighth robot and the next close nearly head-on (the anticipation's pairs, below).
    for i in (0..n - 1).step_by(8) {
        let toward = (q.rows((i + 1) * d, d) - q.rows(i * d, d)).normalize();
        let noise = rng.vector(d, -0.05, 0.05);
        qd.rows_mut(i * d, d).copy_from(&(&toward * 0.6 + &noise));
        qd.rows_mut((i + 1) * d, d).copy_from(&(&toward * -0.6 - &noise * 0.5));
    }
    if d == 3 {
        // Every fourth robot from the second is a ground robot, in its plane at its height.
        let kinds: Vec<RobotKind> =
            (0..n).map(|i| if i % 4 == 1 { RobotKind::Ground } else { RobotKind::Point }).collect();
        for (i, kind) in kinds.iter().enumerate() {
            if let Some(c) = kind.held() {
                qd[i * d + c] = 0.0;
            }
        }
        team.set_kinds(kinds).unwrap();
    }
    for i in 0..n {
        for j in i + 1..n.min(i + 4) {
            let taper = (i % 2 == 0).then(|| Taper::new(1.8, 0.6, 0.18));
            // Every third robot's pairs weigh their closing rate less (§3.2.2).
            let closing = if i % 3 == 2 { 0.01 } else { 1.0 };
            // Every fourth robot's pairs, all with a cutoff, have the gyroscopic force (§3.2.3),
            // and every eighth robot's weigh it by its anticipation (§3.2.4), reaching 2.5 m.
            let gyroscopic = if i % 4 == 0 { 0.7 } else { 0.0 };
            let anticipation = (i % 8 == 0).then_some(Anticipation { horizon: 3.0, reach: 2.5 });
            // Every fifth robot's pairs, from the second, bound the barrier's frequency
            // (§3.2.5): 50 rad/s, whose knee (`z_Ω` 1.75 with `ε` 1e-8) the pairs are inside.
            let frequency_bound = (i % 5 == 1).then_some(50.0);
            let leaf = Collision {
                taper,
                closing,
                gyroscopic,
                anticipation,
                frequency_bound,
                ..Collision::new(1e-5, 1e-8, 0.5)
            };
            team.push(Subtask::Collision { pair: [i, j], safety_distance: 0.18, leaf }).unwrap();
            team.push(Subtask::DistanceA {
                pair: [i, j],
                length: 0.5,
                leaf: DistanceA { c: 10.0, alpha: 10.0, eta: 5.0 },
            })
            .unwrap();
        }
        if i + 1 < n {
            let leaf = DistanceB { dim: d, c: 1.0, alpha: 1.0, eta: 2.0, length: 0.6, energy: Energy::Squared };
            team.push(Subtask::DistanceB { pair: [i, i + 1], leaf }).unwrap();
        }
        let goal = if moving_goals {
            Goal::Circle { center: DVector::zeros(d), radius: 1.0, omega: 0.5, phase: i as f64 }
        } else {
            Goal::Fixed(rng.vector(d, -2.0, 2.0))
        };
        team.push(Subtask::GoalA {
            robot: i,
            goal,
            leaf: GoalA { dim: d, w_u: 10.0, w_l: 0.01, sigma: 0.1, beta: 1.0, alpha: 1.0, eta: 1.0 },
        })
        .unwrap();
        team.push(Subtask::Obstacle {
            robot: i,
            center: DVector::from_element(d, -1.0),
            radius: 0.3,
            leaf: Collision {
                taper: (i % 2 == 0).then(|| Taper::new(2.5, 1.5, 0.3)),
                closing: if i % 3 == 1 { 0.1 } else { 1.0 },
                ..Collision::new(1e-5, 1e-8, 0.0)
            },
        })
        .unwrap();
        team.push(Subtask::Damper { robot: i, leaf: Damper { dim: d, c: 0.01, eta: 0.01 } }).unwrap();
        if i % 3 == 0 {
            let points = vec![rng.vector(d, -1.0, 1.0), rng.vector(d, -1.0, 1.0)];
            let goal = Goal::Cycle { points, tolerance: 0.05, group: None, current: 1 };
            team.push(Subtask::GoalB { robot: i, goal, leaf: GoalB { dim: d, c: 0.5, alpha: 1.0, eta: 2.0 } }).unwrap();
        }
    }
    (team, q, qd)
}

/// A realistic random team of `n` robots in the plane, drawn as issue 8 draws them: robots at
/// least 1.3 d_S apart in a square holding about one robot per 0.3 m², speeds up to 0.6 m/s in
/// random directions, formations of five consecutive robots joined in a ring by distance RMPa
/// edges (the two-teams parameters), collision avoidance between every pair, goal RMPa on each
/// formation's first robot, a damper on every robot and one static obstacle (paper values).
pub fn realistic_team(rng: &mut Rng, n: usize) -> (Team, DVector<f64>, DVector<f64>) {
    let (d, safety) = (2, 0.18);
    let side = (0.3 * n as f64).sqrt();
    let mut points: Vec<[f64; 2]> = Vec::new();
    while points.len() < n {
        let p = [rng.range(0.0, side), rng.range(0.0, side)];
        if points.iter().all(|q| (p[0] - q[0]).hypot(p[1] - q[1]) >= 1.3 * safety) {
            points.push(p);
        }
    }
    let q = DVector::from_iterator(d * n, points.iter().flatten().copied());
    let qd = DVector::from_iterator(
        d * n,
        (0..n).flat_map(|_| {
            let (speed, angle) = (0.6 * rng.uniform(), std::f64::consts::TAU * rng.uniform());
            [speed * angle.cos(), speed * angle.sin()]
        }),
    );
    let mut team = Team::new(d, n).unwrap();
    for i in 0..n {
        for j in i + 1..n {
            let leaf = Collision::new(1e-5, 1e-8, 1.0);
            team.push(Subtask::Collision { pair: [i, j], safety_distance: safety, leaf }).unwrap();
        }
        let first = i - i % 5;
        let size = 5.min(n - first);
        if size > 1 && (i - first + 1 < size || size > 2) {
            let j = first + (i - first + 1) % size;
            let length = (q.rows(i * d, d) - q.rows(j * d, d)).norm();
            let leaf = DistanceA { c: 10.0, alpha: 10.0, eta: 50.0 };
            team.push(Subtask::DistanceA { pair: [i.min(j), i.max(j)], length, leaf }).unwrap();
        }
        if i == first {
            let goal = Goal::Fixed(rng.vector(d, 0.0, side));
            let leaf = GoalA { dim: d, w_u: 10.0, w_l: 1.0, sigma: 0.1, beta: 1.0, alpha: 10.0, eta: 2.0 };
            team.push(Subtask::GoalA { robot: i, goal, leaf }).unwrap();
        }
        team.push(Subtask::Damper { robot: i, leaf: Damper { dim: d, c: 0.01, eta: 1.0 } }).unwrap();
        let center = DVector::from_vec(vec![-0.5, -0.5]);
        let leaf = Collision::new(1e-5, 1e-8, 1.0);
        team.push(Subtask::Obstacle { robot: i, center, radius: 0.2, leaf }).unwrap();
    }
    (team, q, qd)
}

/// `n` random points of `R^d` at about `density` per unit area (volume), no two closer than
/// `gap`, as a flat team vector.
fn spread(rng: &mut Rng, d: usize, n: usize, density: f64, gap: f64) -> DVector<f64> {
    let side = (n as f64 / density).powf(1.0 / d as f64);
    let mut points: Vec<DVector<f64>> = Vec::new();
    while points.len() < n {
        let p = rng.vector(d, 0.0, side);
        if points.iter().all(|o| (o - &p).norm() >= gap) {
            points.push(p);
        }
    }
    DVector::from_iterator(d * n, points.iter().flat_map(|p| p.iter().copied().collect::<Vec<_>>()))
}

/// A swarm of `n` robots in `R^d` at about `density` robots per unit area (volume), at least
/// 1.5 d_S apart, moving at up to 0.4 m/s, each with a goal RMPa and a damper,
/// and collision avoidance on every pair within a 1 m cutoff (SPEC §3.2.1, d_S 0.18, the
/// default taper 0.25 m). With `listed`, the same collision leaf is listed on every pair
/// instead (no search: the exact all-pairs policy to compare with).
pub fn swarm_team(rng: &mut Rng, d: usize, n: usize, density: f64, listed: bool) -> (Team, DVector<f64>, DVector<f64>) {
    let q = spread(rng, d, n, density, 1.5 * 0.18);
    let qd = rng.vector(d * n, -0.3, 0.3);
    (swarm_team_at(rng, d, &q, listed), q, qd)
}

/// [`swarm_team`] at rest, robots at least 2 d_S apart: a start that RK4 at dt = 0.01 follows
/// smoothly (random velocities of closing pairs store `½ w ż⁴`-sized energy in the collision
/// metric, which can fling robots against each other's barrier).
pub fn swarm_at_rest(rng: &mut Rng, d: usize, n: usize, density: f64, listed: bool) -> (Team, DVector<f64>) {
    let q = spread(rng, d, n, density, 2.0 * 0.18);
    (swarm_team_at(rng, d, &q, listed), q)
}

/// [`swarm_team`]'s leaves on robots at `q`, each goal 0.5 m along the first axis from its
/// robot's start, give or take 0.1 m per axis: the swarm travels and its pairs close and open,
/// but it is not driven into a jam, where the barrier's `z⁻⁹` force near the safety distance
/// would be too stiff for RK4 at dt = 0.01.
pub fn swarm_team_at(rng: &mut Rng, d: usize, q: &DVector<f64>, listed: bool) -> Team {
    let n = q.len() / d;
    let mut team = Team::new(d, n).unwrap();
    let leaf = Collision { taper: Some(Taper::new(1.0, 0.25, 0.18)), ..Collision::new(1e-5, 1e-8, 0.5) };
    if listed {
        for i in 0..n {
            for j in i + 1..n {
                team.push(Subtask::Collision { pair: [i, j], safety_distance: 0.18, leaf }).unwrap();
            }
        }
    } else {
        team.set_neighbour_collision(swarm_rmp::NeighbourCollision::new(0.18, leaf).unwrap()).unwrap();
    }
    for i in 0..n {
        let leaf = GoalA { dim: d, w_u: 10.0, w_l: 1.0, sigma: 0.1, beta: 1.0, alpha: 1.0, eta: 1.0 };
        let mut goal = q.rows(i * d, d) + rng.vector(d, -0.1, 0.1);
        goal[0] += 0.5;
        team.push(Subtask::GoalA { robot: i, goal: Goal::Fixed(goal), leaf }).unwrap();
        team.push(Subtask::Damper { robot: i, leaf: Damper { dim: d, c: 0.5, eta: 0.5 } }).unwrap();
    }
    team
}

/// RK4 at dt = 0.01 s for `steps` steps in `R^dim`, keeping every `every`-th state, no limits,
/// no divergence bound: the runs the equivalence tests compare.
pub fn rk4_config(dim: usize, steps: usize, every: usize) -> swarm_rmp::sim::SimConfig {
    swarm_rmp::sim::SimConfig {
        dim,
        dt: 0.01,
        steps,
        integrator: swarm_rmp::sim::Integrator::Rk4,
        limits: Default::default(),
        every,
        plot_every: every,
        divergence_bound: None,
    }
}

/// `q̇ᵀ B q̇` of `framework` (SPEC §6): centralized `Σ_k ż_kᵀ B_k ż_k`; the forest's over each
/// robot's copies with their own rates (SPEC §5).
pub fn damping_power(team: &Team, framework: swarm_rmp::Framework, q: &DVector<f64>, qd: &DVector<f64>) -> f64 {
    match framework {
        swarm_rmp::Framework::Centralized => team
            .subtasks()
            .iter()
            .map(|s| {
                let p = team.task_point(s, q, qd, 0.0);
                p.zd.dot(&(s.leaf().damping(&p.z, &p.zd) * &p.zd))
            })
            .sum(),
        swarm_rmp::Framework::Decentralized => forest_damping_power(team, q, qd),
    }
}

/// `Σ_i Σ_copies ż^iᵀ B(z, ż^i) ż^i`, with `ż^i` the copy's own rate (SPEC §5).
fn forest_damping_power(team: &Team, q: &DVector<f64>, qd: &DVector<f64>) -> f64 {
    let d = team.dim();
    let mut power = 0.0;
    for s in team.subtasks() {
        let robots = s.robots();
        for (k, &r) in robots.iter().enumerate() {
            let v = team.block(qd, r);
            // The pair-distance leaves' own rate ż^i = nᵀv_i/s, from robot i's side of the pair.
            let distance_map = match s {
                Subtask::Collision { pair, safety_distance, .. } => Some((pair, *safety_distance, 1.0)),
                Subtask::DistanceA { pair, length, .. } => Some((pair, 1.0, *length)),
                _ => None,
            };
            let own = match (distance_map, s) {
                (Some((pair, scale, offset)), _) => {
                    let r = team.block(q, pair[0]) - team.block(q, pair[1]);
                    let g = PairGeometry::new(r, DVector::zeros(d), scale, offset);
                    let g = if k == 0 { g } else { g.mirrored() };
                    (DVector::from_element(1, g.z), DVector::from_element(1, g.own_rate(&v)))
                }
                (None, Subtask::Obstacle { center, radius, .. }) => {
                    let g = PairGeometry::new(team.block(q, r) - center, v.clone(), *radius, 1.0);
                    (DVector::from_element(1, g.z), DVector::from_element(1, g.own_rate(&v)))
                }
                (None, _) => {
                    let mut only = DVector::zeros(d * team.robots());
                    only.rows_mut(r * d, d).copy_from(&v);
                    let p = team.task_point(s, q, &only, 0.0);
                    (p.z, p.zd)
                }
            };
            power += own.1.dot(&(s.leaf().damping(&own.0, &own.1) * &own.1));
        }
    }
    power
}
