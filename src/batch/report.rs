//! What a backend accumulated over a run: each backend reads its own buffers back into one
//! form ([`Tallies`], every copy's), and each copy's [`CopyReport`] is assembled from it once,
//! for every backend.

use super::layout::BatchLayout;

/// What a backend accumulated for one copy over a run.
#[derive(Debug, Clone, PartialEq)]
pub struct CopyReport {
    /// Closest approach over pair leaves (`None` without pairs).
    pub min_distance: Option<f64>,
    /// Whether each leaf `[P + U]` ever came inside its safety distance.
    pub collided: Vec<bool>,
    /// The pairs `(i, j)`, `i < j`, of a neighbour collision that came inside its safety
    /// distance, ascending.
    pub neighbour_collisions: Vec<(u32, u32)>,
    /// A neighbour collision's pairs within the cutoff per robot: the most, and the mean over
    /// robots and observations.
    pub neighbours: Option<(u32, f64)>,
    /// Worst relative edge error (negative: no edges).
    pub edge_max: f64,
    /// Sum over observations of the worst relative edge error.
    pub edge_sum: f64,
    /// The last observation's worst relative edge error.
    pub edge_final: f64,
    /// States observed.
    pub observations: u32,
    /// `Σ_i ∫ |ȧ_i|² dt`.
    pub jerk: f64,
    /// Whether a limit clipped a robot.
    pub limited: bool,
    /// Advances of each unary leaf's cycle.
    pub advances: Vec<u32>,
    /// Current point of each unary leaf's cycle.
    pub cycles: Vec<u32>,
    /// `V` at the first monitored state.
    pub lyapunov_initial: Option<f64>,
    /// The largest rise of `V` between two monitored states, floored at 0.
    pub lyapunov_max_increase: Option<f64>,
    /// The step of the first observed state with a pair (or a robot and an obstacle) inside
    /// its safety distance.
    pub first_collision: Option<u32>,
    /// The step of the first observed state at which every fixed or circling goal's robot was
    /// within [`crate::sim::GOAL_REACHED`] of its goal (none without such goals).
    pub goals_reached: Option<u32>,
}

/// A copy's scalar tallies, decoded from the backend's own form (sentinels and split words).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CopyTally {
    /// The closest approach observed (3·10³⁸ or more, or infinite: none).
    pub min_distance: f64,
    /// Worst relative edge error (negative: no edges).
    pub edge_max: f64,
    /// Sum over observations of the worst relative edge error.
    pub edge_sum: f64,
    /// The last observation's worst relative edge error.
    pub edge_final: f64,
    /// States observed.
    pub observations: u32,
    /// A neighbour collision's most pairs within the cutoff of one robot.
    pub neighbours_most: u32,
    /// A neighbour collision's pairs within the cutoff, summed over robots and observations.
    pub neighbours_total: f64,
    /// The step of the first observed state inside a safety distance.
    pub first_collision: Option<u32>,
    /// The step of the first observed state with every goal reached.
    pub goals_reached: Option<u32>,
    /// `V` at the first monitored state.
    pub lyapunov_initial: Option<f64>,
    /// The largest rise of `V` between two monitored states.
    pub lyapunov_max_increase: Option<f64>,
}

/// What a backend accumulated over a run, for its `B` copies, each table copy-major.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Tallies {
    /// Each copy's scalars.
    pub copies: Vec<CopyTally>,
    /// Whether each leaf `[B][P + U]` ever came inside its safety distance.
    pub collided: Vec<bool>,
    /// Each copy's pairs of a neighbour collision that came inside its safety distance,
    /// ascending (none without one).
    pub neighbour_collisions: Vec<Vec<(u32, u32)>>,
    /// Whether the layout has a neighbour collision (so its counts mean something).
    pub neighbours: bool,
    /// Each copy's jerk in parts `[B][k]`, summed in order (a part per robot, or per
    /// workgroup of robots).
    pub jerk: Vec<f64>,
    /// Whether a limit clipped each robot `[B][N]`.
    pub limited: Vec<bool>,
    /// Advances of each unary leaf's cycle `[B][U]`.
    pub advances: Vec<u32>,
    /// Current point of each unary leaf's cycle `[B][U]`.
    pub cycles: Vec<u32>,
}

impl Tallies {
    /// Each copy's report on `layout`.
    pub fn reports(self, layout: &BatchLayout) -> Vec<CopyReport> {
        let (batch, n, u, leaves) = (layout.batch, layout.robots, layout.unaries.len(), layout.leaves_per_copy());
        let parts = self.jerk.len() / batch.max(1);
        let watched = !layout.pairs.is_empty() || self.neighbours;
        let mut neighbour_collisions = self.neighbour_collisions.into_iter();
        let slice = |b: usize, per: usize| b * per..(b + 1) * per;
        self.copies
            .iter()
            .enumerate()
            .map(|(b, m)| CopyReport {
                min_distance: (watched && m.observations > 0 && m.min_distance < 3.0e38).then_some(m.min_distance),
                collided: self.collided[slice(b, leaves)].to_vec(),
                neighbour_collisions: neighbour_collisions.next().unwrap_or_default(),
                neighbours: self
                    .neighbours
                    .then(|| (m.neighbours_most, m.neighbours_total / (m.observations.max(1) as usize * n) as f64)),
                edge_max: m.edge_max,
                edge_sum: m.edge_sum,
                edge_final: m.edge_final,
                observations: m.observations,
                jerk: self.jerk[slice(b, parts)].iter().sum(),
                limited: self.limited[slice(b, n)].iter().any(|&l| l),
                advances: self.advances[slice(b, u)].to_vec(),
                cycles: self.cycles[slice(b, u)].to_vec(),
                lyapunov_initial: m.lyapunov_initial,
                lyapunov_max_increase: m.lyapunov_max_increase,
                first_collision: m.first_collision,
                goals_reached: m.goals_reached,
            })
            .collect()
    }
}
