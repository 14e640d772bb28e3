//! The batched swarm layout, shared by every batched backend: `B` independent copies of a team
//! of `N` robots, the pair and unary leaf tables shared by all copies (with the reference's own
//! `f64` leaves), the cycling goals' points, and each robot's CSR range of its leaves: the
//! pair slots it reads and the unary leaves it evaluates (the fixed order of the per-robot
//! reduction). Backends keep their own state buffers;
//! the layout holds the initial states.

use nalgebra::DVector;

use crate::error::{Error, Result};
use crate::goal::Goal;
use crate::leaves::{Collision, Damper, DistanceA, DistanceB, GoalA, GoalB};
use crate::team::{NeighbourCollision, RobotKind, Subtask, Team};

/// A flag in a CSR entry: the entry is a unary leaf, not a pair slot's end.
pub const ENTRY_UNARY: u32 = 1 << 31;

/// [`BatchLayout::held`] of a robot that holds no coordinate (a point robot).
pub const NO_HELD: u32 = u32::MAX;

/// `Unary::group` of a cycle that advances alone.
pub const NO_GROUP: u32 = u32::MAX;

/// The leaf of a pair slot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PairKind {
    /// Collision avoidance on the distance map (SPEC §3.2).
    Collision(Collision),
    /// Distance preservation RMPa on the distance map (SPEC §3.3).
    DistanceA(DistanceA),
    /// Distance preservation RMPb on the product space (SPEC §3.4).
    DistanceB(DistanceB),
}

/// One pair leaf: robots `i`, `j` and the distance map `z = ρ/s − o` (SPEC §3.1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pair {
    /// First robot.
    pub i: u32,
    /// Second robot.
    pub j: u32,
    /// Map scale `s`.
    pub scale: f64,
    /// Map offset `o`.
    pub offset: f64,
    /// The leaf.
    pub kind: PairKind,
}

/// The leaf of a unary subtask.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum UnaryKind {
    /// Goal attractor RMPa (SPEC §3.5), with its bump-integral knots (SPEC §6) at
    /// `bump_knots[knots..knots + knot_count]` of [`BatchLayout`] (`I, I', I''` per knot).
    GoalA {
        /// The leaf.
        leaf: GoalA,
        /// First float of its knots.
        knots: u32,
        /// Floats of its knots (three per knot).
        knot_count: u32,
    },
    /// Goal attractor RMPb (SPEC §3.6).
    GoalB(GoalB),
    /// Damper (SPEC §3.7).
    Damper(Damper),
    /// Static obstacle of radius `radius` at `center` (SPEC §3.2).
    Obstacle(Collision),
}

/// Where a unary leaf's goal is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GoalPath {
    /// No goal (damper, obstacle).
    None,
    /// A fixed point, `center`.
    Fixed,
    /// A circle around `center` of radius `radius`.
    Circle {
        /// `ω`.
        omega: f64,
        /// `φ`.
        phase: f64,
    },
    /// A cycle of `len` points from `start` in [`BatchLayout::cycle_points`].
    Cycle {
        /// First point.
        start: u32,
        /// Number of points.
        len: u32,
        /// Arrival tolerance.
        tolerance: f64,
        /// Goals of one group advance together; [`NO_GROUP`] advances alone.
        group: u32,
    },
}

/// One unary leaf.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Unary {
    /// The robot.
    pub robot: u32,
    /// The leaf.
    pub kind: UnaryKind,
    /// The goal's path.
    pub goal: GoalPath,
    /// Fixed target, circle centre or obstacle centre (unused coordinates 0).
    pub center: [f64; 3],
    /// Circle or obstacle radius.
    pub radius: f64,
}

/// A team laid out for the batched backends, with `B` initial states.
#[derive(Debug, Clone, PartialEq)]
pub struct BatchLayout {
    /// `d`.
    pub dim: usize,
    /// `N`.
    pub robots: usize,
    /// `B`.
    pub batch: usize,
    /// Pair leaves.
    pub pairs: Vec<Pair>,
    /// Unary leaves, the one-robot subtasks in order.
    pub unaries: Vec<Unary>,
    /// Points of all cycles.
    pub cycle_points: Vec<[f64; 3]>,
    /// Initial point of each cycling goal, `[B][U]`.
    pub cycle_current: Vec<u32>,
    /// Goal RMPa bump-integral knots, one table per distinct `(σ, α)` (SPEC §6).
    pub bump_knots: Vec<f64>,
    /// Robot `i`'s entries are `entries[offsets[i]..offsets[i + 1]]`.
    pub offsets: Vec<u32>,
    /// `2p + end` for a pair slot's end, `ENTRY_UNARY | u` for unary leaf `u`.
    pub entries: Vec<u32>,
    /// Initial positions, `[B][N d]` (each copy a flat team vector).
    pub positions: Vec<f64>,
    /// Initial velocities, `[B][N d]`.
    pub velocities: Vec<f64>,
    /// Whether every goal is static, so that the Lyapunov monitor applies (SPEC §6).
    pub goals_static: bool,
    /// The centralized preconditioner's groups of robots (`batch::groups`), `[G + 1]` starts.
    pub groups: Vec<u32>,
    /// Where each group's factor starts in a copy's table, `[G + 1]`.
    pub factor_offsets: Vec<u32>,
    /// Collision avoidance on every pair within a cutoff, its pairs found by each backend's
    /// neighbour search (SPEC §3.2.1); its leaf is stored once, not per pair.
    pub neighbours: Option<NeighbourCollision>,
    /// Each copy's own leaves, where copies of one team differ in their parameters (a Monte
    /// Carlo's jittered goals and varied leaves, [`BatchLayout::of_copies`]); empty where every
    /// copy has `pairs`, `unaries` and `neighbours`.
    pub copy_leaves: Vec<CopyLeaves>,
    /// Noise on the positions the leaves see, where the copies are a Monte Carlo's rollouts
    /// (the integrator moves the true state).
    pub sensing: Option<Sensing>,
    /// The coordinate each robot holds fixed (a ground robot's `z`, `team::RobotKind`), or
    /// [`NO_HELD`]: its RMP is resolved in its own coordinates (`docs/math.md` §4.3).
    pub held: Vec<u32>,
    /// Each robot's kind, where some robot has a heading (a unicycle, `docs/math.md` §4.4, or
    /// a look-ahead robot, §4.5); empty where none has.
    pub kinds: Vec<RobotKind>,
}

/// Sensing noise of a Monte Carlo's rollouts: in every evaluation of step `k`, the leaves of
/// copy `b` see robot `i` at its position plus `σ z`, `z` the standard normal draws of
/// [`Sensing::noise`] for rollout `first_rollout + b` (the same on every backend).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sensing {
    /// `σ`, metres.
    pub sigma: f64,
    /// The Monte Carlo's seed.
    pub seed: u64,
    /// The rollout of copy 0.
    pub first_rollout: u32,
}

/// The counter-based generator's stream of sensing noise (`crate::random`; twin in
/// `shaders/sensed.wgsl`).
pub const STREAM_SENSING: u32 = 4;

impl Sensing {
    /// The noise of robot `robot` at step `step` in copy `b`, in units of `σ`: the first `dim`
    /// of its counter's four standard normal draws (`random::normals`; the last two are drawn
    /// only for `dim > 2`, and are 0 otherwise).
    pub fn noise(&self, b: usize, robot: usize, step: u32, dim: usize) -> [f64; 4] {
        use crate::random::{key, normal_pair, philox4x32_10};
        let counter = [robot as u32, step, self.first_rollout + b as u32, STREAM_SENSING];
        let w = philox4x32_10(counter, key(self.seed));
        let ([x, y], [z, t]) = (normal_pair(w[0], w[1]), if dim > 2 { normal_pair(w[2], w[3]) } else { [0.0; 2] });
        [x, y, z, t]
    }
}

/// One copy's leaves where copies differ: the same subtasks on the same robots as the layout's
/// own, with their own parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct CopyLeaves {
    /// The pair leaves, as [`BatchLayout::pairs`].
    pub pairs: Vec<Pair>,
    /// The unary leaves, as [`BatchLayout::unaries`].
    pub unaries: Vec<Unary>,
    /// The neighbour collision, as [`BatchLayout::neighbours`].
    pub neighbours: Option<NeighbourCollision>,
}

fn point3(v: &DVector<f64>) -> [f64; 3] {
    [0, 1, 2].map(|k| v.get(k).copied().unwrap_or(0.0))
}

impl BatchLayout {
    /// Each robot's `(θ, v, ω)` at the start, where some robot has a heading (else empty).
    pub fn start_headings(&self) -> Vec<[f64; 3]> {
        crate::team::unicycle::start_headings(&self.kinds)
    }

    /// Lays out `team` with one copy per `(q, q̇)` in `states`.
    pub fn new(team: &Team, states: &[(DVector<f64>, DVector<f64>)]) -> Result<Self> {
        let mut layout = Self {
            dim: team.dim(),
            robots: team.robots(),
            batch: states.len(),
            pairs: Vec::new(),
            unaries: Vec::new(),
            cycle_points: Vec::new(),
            cycle_current: team.unary_cycle_points().repeat(states.len()),
            bump_knots: Vec::new(),
            offsets: Vec::new(),
            entries: Vec::new(),
            positions: Vec::new(),
            velocities: Vec::new(),
            goals_static: team.goals_static(),
            groups: Vec::new(),
            factor_offsets: Vec::new(),
            neighbours: team.neighbour_collision().cloned(),
            copy_leaves: Vec::new(),
            sensing: None,
            held: team.kinds().iter().map(|k| k.held().map_or(NO_HELD, |c| c as u32)).collect(),
            kinds: if team.has_headings() { team.kinds().to_vec() } else { Vec::new() },
        };
        let mut groups = Vec::new();
        let mut knot_tables: Vec<((u64, u64), u32, u32)> = Vec::new();
        for subtask in team.subtasks() {
            layout.push(subtask, &mut groups, &mut knot_tables);
        }
        (layout.offsets, layout.entries) = csr(layout.robots, &layout.pairs, &layout.unaries);
        layout.groups = super::groups::formation_groups(layout.robots, formation_edges(&layout.pairs));
        layout.factor_offsets = super::groups::factor_offsets(&layout.groups, layout.dim);
        layout.set_states(team, states)?;
        Ok(layout)
    }

    /// Lays out one copy per team, `teams[b]` at `states[b]`: copies of one team whose leaves
    /// differ only in their parameters (targets, gains, distances), each evaluated with its
    /// own. Teams that differ in their subtasks or robots are an error naming the copy.
    pub fn of_copies(teams: &[Team], states: &[(DVector<f64>, DVector<f64>)]) -> Result<Self> {
        if teams.len() != states.len() || teams.is_empty() {
            return Err(Error::Dimension { what: "teams of a batch".into(), expected: states.len(), got: teams.len() });
        }
        let mut layout = Self::new(&teams[0], states)?;
        let mut copies = Vec::with_capacity(teams.len());
        for (b, team) in teams.iter().enumerate() {
            let mut own = Self::new(team, &states[b..b + 1])?;
            if !layout.same_structure(&own) {
                return Err(Error::Invalid {
                    what: format!("batch copy {b}"),
                    message: "its team differs from copy 0's in its robots or subtasks (copies may differ in parameters only)".into(),
                });
            }
            layout.share_knots(&mut own);
            copies.push(CopyLeaves { pairs: own.pairs, unaries: own.unaries, neighbours: own.neighbours });
        }
        let shared = CopyLeaves {
            pairs: layout.pairs.clone(),
            unaries: layout.unaries.clone(),
            neighbours: layout.neighbours.clone(),
        };
        if copies.iter().any(|c| *c != shared) {
            layout.copy_leaves = copies;
        }
        Ok(layout)
    }

    /// Whether `other` has the same robots and subtasks (pair ends, unary robots, kinds and
    /// goal paths, cycles) as `self`, whatever their parameters.
    fn same_structure(&self, other: &Self) -> bool {
        use std::mem::discriminant;
        let pairs = self.pairs.len() == other.pairs.len()
            && self
                .pairs
                .iter()
                .zip(&other.pairs)
                .all(|(a, b)| (a.i, a.j) == (b.i, b.j) && discriminant(&a.kind) == discriminant(&b.kind));
        let unaries = self.unaries.len() == other.unaries.len()
            && self.unaries.iter().zip(&other.unaries).all(|(a, b)| {
                let cycles = match (a.goal, b.goal) {
                    (GoalPath::Cycle { .. }, _) | (_, GoalPath::Cycle { .. }) => a.goal == b.goal,
                    _ => discriminant(&a.goal) == discriminant(&b.goal),
                };
                a.robot == b.robot && discriminant(&a.kind) == discriminant(&b.kind) && cycles
            });
        (self.dim, self.robots) == (other.dim, other.robots)
            && self.held == other.held
            && self.kinds == other.kinds
            && pairs
            && unaries
            && self.cycle_points == other.cycle_points
            && self.neighbours.is_some() == other.neighbours.is_some()
    }

    /// Points `other`'s goal RMPa leaves at knot tables of `self`: copy 0's where their `(σ, α)`
    /// are the same, else their own, appended.
    fn share_knots(&mut self, other: &mut Self) {
        for u in &mut other.unaries {
            if let UnaryKind::GoalA { leaf, knots, knot_count } = &mut u.kind {
                let table = &other.bump_knots[*knots as usize..(*knots + *knot_count) as usize];
                let known = self.unaries.iter().find_map(|mine| match mine.kind {
                    UnaryKind::GoalA { leaf: l, knots: k, knot_count: c }
                        if (l.sigma, l.alpha) == (leaf.sigma, leaf.alpha) && c == *knot_count =>
                    {
                        Some(k)
                    }
                    _ => None,
                });
                *knots = known.unwrap_or_else(|| {
                    self.bump_knots.extend_from_slice(table);
                    (self.bump_knots.len() - table.len()) as u32
                });
            }
        }
    }

    /// Whether copies have leaves of their own ([`BatchLayout::copy_leaves`]).
    pub fn leaf_copies(&self) -> usize {
        if self.copy_leaves.is_empty() {
            1
        } else {
            self.batch
        }
    }

    /// Copy `b`'s pair leaves.
    pub fn pairs_of(&self, b: usize) -> &[Pair] {
        self.copy_leaves.get(b).map_or(&self.pairs, |c| &c.pairs)
    }

    /// Copy `b`'s unary leaves.
    pub fn unaries_of(&self, b: usize) -> &[Unary] {
        self.copy_leaves.get(b).map_or(&self.unaries, |c| &c.unaries)
    }

    /// Copy `b`'s neighbour collision.
    pub fn neighbours_of(&self, b: usize) -> Option<&NeighbourCollision> {
        self.copy_leaves.get(b).map_or(self.neighbours.as_ref(), |c| c.neighbours.as_ref())
    }

    fn push(&mut self, subtask: &Subtask, groups: &mut Vec<String>, knots: &mut Vec<((u64, u64), u32, u32)>) {
        let pair = |p: &[usize; 2], scale, offset, kind| Pair { i: p[0] as u32, j: p[1] as u32, scale, offset, kind };
        let unary = |robot: &usize, kind| Unary {
            robot: *robot as u32,
            kind,
            goal: GoalPath::None,
            center: [0.0; 3],
            radius: 0.0,
        };
        match subtask {
            Subtask::Collision { pair: p, safety_distance, leaf } => {
                self.pairs.push(pair(p, *safety_distance, 1.0, PairKind::Collision(*leaf)))
            }
            Subtask::DistanceA { pair: p, length, leaf } => {
                self.pairs.push(pair(p, 1.0, *length, PairKind::DistanceA(*leaf)))
            }
            Subtask::DistanceB { pair: p, leaf } => self.pairs.push(pair(p, 1.0, 0.0, PairKind::DistanceB(*leaf))),
            Subtask::Obstacle { robot, center, radius, leaf } => self.unaries.push(Unary {
                center: point3(center),
                radius: *radius,
                ..unary(robot, UnaryKind::Obstacle(*leaf))
            }),
            Subtask::Damper { robot, leaf } => self.unaries.push(unary(robot, UnaryKind::Damper(*leaf))),
            Subtask::GoalA { robot, goal, leaf } => {
                let key = (leaf.sigma.to_bits(), leaf.alpha.to_bits());
                let (start, count) = match knots.iter().find(|(k, _, _)| *k == key) {
                    Some(&(_, start, count)) => (start, count),
                    None => {
                        let table = crate::leaves::bump_knots_cached(leaf);
                        let entry = (self.bump_knots.len() as u32, table.len() as u32);
                        self.bump_knots.extend(table.iter());
                        knots.push((key, entry.0, entry.1));
                        entry
                    }
                };
                let kind = UnaryKind::GoalA { leaf: *leaf, knots: start, knot_count: count };
                let u = self.with_goal(unary(robot, kind), goal, groups);
                self.unaries.push(u);
            }
            Subtask::GoalB { robot, goal, leaf } => {
                let u = self.with_goal(unary(robot, UnaryKind::GoalB(*leaf)), goal, groups);
                self.unaries.push(u);
            }
        }
    }

    fn with_goal(&mut self, mut u: Unary, goal: &Goal, groups: &mut Vec<String>) -> Unary {
        match goal {
            Goal::Fixed(p) => (u.goal, u.center) = (GoalPath::Fixed, point3(p)),
            Goal::Circle { center, radius, omega, phase } => {
                (u.goal, u.center, u.radius) =
                    (GoalPath::Circle { omega: *omega, phase: *phase }, point3(center), *radius)
            }
            Goal::Cycle { points, tolerance, group, .. } => {
                let group = match group {
                    Some(name) => groups.iter().position(|g| g == name).unwrap_or_else(|| {
                        groups.push(name.clone());
                        groups.len() - 1
                    }) as u32,
                    None => NO_GROUP,
                };
                let start = self.cycle_points.len() as u32;
                self.cycle_points.extend(points.iter().map(point3));
                u.goal = GoalPath::Cycle { start, len: points.len() as u32, tolerance: *tolerance, group };
            }
        }
        u
    }

    /// The pair leaf of the neighbour collision between robots `i` and `j`.
    pub fn neighbour_pair(&self, i: u32, j: u32) -> Option<Pair> {
        neighbour_pair(self.neighbours.as_ref(), i, j)
    }

    /// Copy `b`'s pair leaf of the neighbour collision between robots `i` and `j`.
    pub fn neighbour_pair_of(&self, b: usize, i: u32, j: u32) -> Option<Pair> {
        neighbour_pair(self.neighbours_of(b), i, j)
    }

    /// The same layout with the neighbour collision listed as a pair leaf on every pair `i < j`
    /// (exact, since the tapered leaf is zero beyond its cutoff): what the search is compared
    /// with, in tests and `bench`.
    pub fn with_all_pairs(mut self) -> Self {
        if self.neighbours.is_none() {
            return self;
        }
        let n = self.robots as u32;
        let all = |nc: &Option<NeighbourCollision>| -> Vec<Pair> {
            let pairs = (0..n).flat_map(move |i| (i + 1..n).map(move |j| (i, j)));
            pairs.filter_map(|(i, j)| neighbour_pair(nc.as_ref(), i, j)).collect()
        };
        let listed = all(&self.neighbours);
        self.pairs.extend(listed);
        for copy in &mut self.copy_leaves {
            let listed = all(&copy.neighbours);
            copy.pairs.extend(listed);
            copy.neighbours = None;
        }
        self.neighbours = None;
        (self.offsets, self.entries) = csr(self.robots, &self.pairs, &self.unaries);
        self.groups = super::groups::formation_groups(self.robots, formation_edges(&self.pairs));
        self.factor_offsets = super::groups::factor_offsets(&self.groups, self.dim);
        self
    }

    /// Replaces the `B` states, checking their sizes and finiteness.
    pub fn set_states(&mut self, team: &Team, states: &[(DVector<f64>, DVector<f64>)]) -> Result<()> {
        if states.len() != self.batch {
            return Err(Error::Dimension { what: "batch of states".into(), expected: self.batch, got: states.len() });
        }
        self.positions.clear();
        self.velocities.clear();
        for (copy, (q, qd)) in states.iter().enumerate() {
            team.check_state(q, qd).map_err(|e| match e {
                Error::NonFinite { what } => Error::NonFinite { what: format!("{what} in batch copy {copy}") },
                other => other,
            })?;
            self.positions.extend(q.iter());
            self.velocities.extend(qd.iter());
        }
        Ok(())
    }

    /// The index of component `k` of robot `r` in copy `b` of a `[d][B][N]`
    /// structure-of-arrays buffer (the GPU's state layout; WGSL twin `soa()`).
    pub fn soa(&self, k: usize, b: usize, r: usize) -> usize {
        (k * self.batch + b) * self.robots + r
    }

    /// A `[B][N d]` buffer (copy after copy, each a flat team vector) as `[d][B][N]`.
    pub fn to_soa<T: Copy + Default>(&self, flat: &[T]) -> Vec<T> {
        let (d, n) = (self.dim, self.robots);
        let mut out = vec![T::default(); flat.len()];
        for (k, v) in flat.iter().enumerate() {
            let (b, r, c) = (k / (n * d), (k / d) % n, k % d);
            out[self.soa(c, b, r)] = *v;
        }
        out
    }

    /// A `[d][B][N]` buffer as `[B][N d]`.
    pub fn from_soa<T: Copy + Default>(&self, soa: &[T]) -> Vec<T> {
        let (d, n) = (self.dim, self.robots);
        (0..soa.len()).map(|k| soa[self.soa(k % d, k / (n * d), (k / d) % n)]).collect()
    }

    /// Copy `b` of a `[B][N d]` buffer as a flat team vector.
    pub fn copy_of(&self, flat: &[f64], b: usize) -> DVector<f64> {
        let len = self.dim * self.robots;
        DVector::from_column_slice(&flat[b * len..(b + 1) * len])
    }

    /// Whether some unary leaf has a cycling goal (without one, no goal ever advances).
    pub fn has_cycles(&self) -> bool {
        self.unaries.iter().any(|u| matches!(u.goal, GoalPath::Cycle { .. }))
    }

    /// Leaves per copy, `P + U` (pair leaves have slots; unary leaves are evaluated in the
    /// reduction).
    pub fn leaves_per_copy(&self) -> usize {
        self.pairs.len() + self.unaries.len()
    }

    /// The most leaves one robot's row of the root system sums (its widest CSR range).
    pub fn widest_row(&self) -> usize {
        self.offsets.windows(2).map(|w| (w[1] - w[0]) as usize).max().unwrap_or(0)
    }

    /// The relative rounding of the root system `M`, `f` evaluated in a scalar of machine
    /// epsilon `epsilon`: a row sums at most [`BatchLayout::widest_row`] pullbacks, whose
    /// rounding errors grow like the square root of their number (SPEC §4.2).
    pub fn evaluation_epsilon(&self, epsilon: f64) -> f64 {
        epsilon * (self.widest_row().max(1) as f64).sqrt()
    }
}

/// The pair leaf of neighbour collision `nc` between robots `i` and `j` (its own scale and
/// taper where the pairs take their robots' radii).
pub(crate) fn neighbour_pair(nc: Option<&NeighbourCollision>, i: u32, j: u32) -> Option<Pair> {
    nc.map(|nc| {
        let (scale, leaf) = nc.pair(i as usize, j as usize);
        Pair { i, j, scale, offset: 1.0, kind: PairKind::Collision(leaf) }
    })
}

/// Each robot's entries in the fixed order of the reduction: its pair-slot ends by pair index,
/// then its unary leaves by index.
fn csr(robots: usize, pairs: &[Pair], unaries: &[Unary]) -> (Vec<u32>, Vec<u32>) {
    let mut counts = vec![0u32; robots + 1];
    for leaf in pairs {
        counts[leaf.i as usize + 1] += 1;
        counts[leaf.j as usize + 1] += 1;
    }
    for leaf in unaries {
        counts[leaf.robot as usize + 1] += 1;
    }
    for r in 0..robots {
        counts[r + 1] += counts[r];
    }
    let offsets = counts.clone();
    let mut next = counts;
    let mut entries = vec![0u32; offsets[robots] as usize];
    let mut put = |robot: u32, entry: u32| {
        entries[next[robot as usize] as usize] = entry;
        next[robot as usize] += 1;
    };
    for (p, leaf) in pairs.iter().enumerate() {
        put(leaf.i, 2 * p as u32);
        put(leaf.j, 2 * p as u32 + 1);
    }
    for (u, leaf) in unaries.iter().enumerate() {
        put(leaf.robot, ENTRY_UNARY | u as u32);
    }
    (offsets, entries)
}

/// The robot pairs of the distance leaves among `pairs`: the formations' edges.
fn formation_edges(pairs: &[Pair]) -> impl Iterator<Item = (usize, usize)> + '_ {
    pairs
        .iter()
        .filter(|p| matches!(p.kind, PairKind::DistanceA(_) | PairKind::DistanceB(_)))
        .map(|p| (p.i as usize, p.j as usize))
}
