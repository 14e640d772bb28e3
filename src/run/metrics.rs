//! Per-run metrics: closest approach, collisions, formation edge errors, goal errors, jerk and
//! the Lyapunov monitor of SPEC §6.

use std::collections::BTreeSet;

use nalgebra::DVector;

/// A robot is at its goal within this distance (metres).
pub const GOAL_REACHED: f64 = 0.05;

/// What the metrics watch: the team's size and the pairs, obstacles and edges that matter.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MetricSpec {
    /// Dimension `d`.
    pub dim: usize,
    /// Number of robots.
    pub robots: usize,
    /// Pairs `(i, j, d_S)` under collision avoidance.
    pub collision_pairs: Vec<(usize, usize, f64)>,
    /// Static obstacles `(robot, centre, radius)`.
    pub obstacles: Vec<(usize, DVector<f64>, f64)>,
    /// Formation edges `(i, j, d_ij)`.
    pub edges: Vec<(usize, usize, f64)>,
    /// Collision avoidance on every pair within a cutoff: its pairs are watched where a
    /// neighbour search finds them.
    pub neighbours: Option<crate::team::NeighbourCollision>,
}

impl MetricSpec {
    /// Whether any leaf avoids collisions, so that they are counted.
    pub fn has_collisions(&self) -> bool {
        !self.collision_pairs.is_empty() || !self.obstacles.is_empty() || self.neighbours.is_some()
    }
}

/// The metrics of one run, over every step (not only the kept samples).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Metrics {
    #[serde(skip)]
    spec: MetricSpec,
    #[serde(skip)]
    dt: f64,
    /// Steps taken.
    pub steps: usize,
    /// Smallest distance over the run between two robots that share a pair leaf (collision
    /// avoidance or a formation edge); `None` where no pair has one. Pairs without a leaf are
    /// not watched, so the cost stays linear in the leaves.
    pub min_pair_distance: Option<f64>,
    /// Number of distinct pairs (robot–robot under collision avoidance, or robot–obstacle) that
    /// came closer than their safety distance at some step (`None` without collision leaves).
    pub collisions: Option<usize>,
    /// Worst relative edge error `|ρ − d|/d` over edges and steps.
    pub max_edge_error: Option<f64>,
    /// Mean over steps of the worst relative edge error.
    pub mean_edge_error: Option<f64>,
    /// Worst relative edge error at the end.
    pub final_edge_error: Option<f64>,
    /// Largest distance of a goal robot from its goal at the end.
    pub final_goal_error: Option<f64>,
    /// The fraction of goal leaves whose robot is within [`GOAL_REACHED`] of its goal at the end.
    pub goals_reached: Option<f64>,
    /// The first kept state's time at which every goal leaf's robot was within
    /// [`GOAL_REACHED`] of its goal (`None`: never, or the goals cycle).
    pub time_to_goals: Option<f64>,
    /// `∫ Σ_i |ȧ_i|² dt`, from differences of the accelerations at the steps' starts.
    pub jerk_integral: f64,
    /// `V` at the start, where the Lyapunov monitor applies.
    pub lyapunov_initial: Option<f64>,
    /// `max_k (V_{k+1} − V_k)`, floored at 0, where the monitor applies.
    pub lyapunov_max_increase: Option<f64>,
    /// Whether a speed or acceleration limit clipped anything.
    pub limits_active: bool,
    /// How many times a cycling goal moved on to its next point (summed over goals).
    pub goal_advances: usize,
    /// Collision avoidance within a cutoff: the most pairs within it one robot had at an
    /// observed state.
    pub neighbours_max: Option<usize>,
    /// Collision avoidance within a cutoff: the mean pairs within it per robot, over robots and
    /// observed states.
    pub neighbours_mean: Option<f64>,
    /// Batched backends, centralized: the most conjugate-gradient rounds a solve took.
    pub cg_iterations_max: u32,
    /// Batched backends, centralized: the largest condition estimate `κ̂` of a solve (SPEC §4.2).
    pub cg_condition_max: f64,
    /// Batched backends, centralized: the largest error bound `κ̂ · max(|r|/|f|, ε)` of a solve.
    pub cg_error_bound_max: f64,
    /// Batched backends, centralized: the largest final relative residual of a solve (float64
    /// where refined).
    pub cg_residual_max: f64,
    #[serde(skip)]
    collided: BTreeSet<(usize, usize)>,
    #[serde(skip)]
    edge_error_sum: f64,
    #[serde(skip)]
    neighbour_total: usize,
    #[serde(skip)]
    states: usize,
    #[serde(skip)]
    last_lyapunov: Option<f64>,
    #[serde(skip)]
    last_acceleration: Option<DVector<f64>>,
}

impl Metrics {
    pub(crate) fn new(spec: MetricSpec, dt: f64) -> Self {
        Self {
            collisions: spec.has_collisions().then_some(0),
            spec,
            dt,
            steps: 0,
            min_pair_distance: None,
            max_edge_error: None,
            mean_edge_error: None,
            final_edge_error: None,
            final_goal_error: None,
            goals_reached: None,
            time_to_goals: None,
            jerk_integral: 0.0,
            lyapunov_initial: None,
            lyapunov_max_increase: None,
            limits_active: false,
            goal_advances: 0,
            neighbours_max: None,
            neighbours_mean: None,
            cg_iterations_max: 0,
            cg_condition_max: 0.0,
            cg_error_bound_max: 0.0,
            cg_residual_max: 0.0,
            collided: BTreeSet::new(),
            edge_error_sum: 0.0,
            neighbour_total: 0,
            states: 0,
            last_lyapunov: None,
            last_acceleration: None,
        }
    }

    fn distance(&self, q: &DVector<f64>, i: usize, j: usize) -> f64 {
        let d = self.spec.dim;
        (q.rows(i * d, d) - q.rows(j * d, d)).norm()
    }

    /// The worst relative edge error of state `q`.
    pub fn edge_error(spec: &MetricSpec, q: &DVector<f64>) -> Option<f64> {
        let d = spec.dim;
        spec.edges
            .iter()
            .map(|&(i, j, len)| ((q.rows(i * d, d) - q.rows(j * d, d)).norm() - len).abs() / len)
            .reduce(f64::max)
    }

    pub(crate) fn observe_state(&mut self, q: &DVector<f64>, lyapunov: Option<f64>) {
        let n = self.spec.robots;
        let linked = self
            .spec
            .collision_pairs
            .iter()
            .map(|&(i, j, _)| (i, j))
            .chain(self.spec.edges.iter().map(|&(i, j, _)| (i, j)));
        for (i, j) in linked {
            let rho = self.distance(q, i, j);
            self.min_pair_distance = Some(self.min_pair_distance.map_or(rho, |m| m.min(rho)));
        }
        let d = self.spec.dim;
        for &(i, j, ds) in &self.spec.collision_pairs {
            if self.distance(q, i, j) < ds {
                self.collided.insert((i.min(j), i.max(j)));
            }
        }
        if let Some(nc) = &self.spec.neighbours {
            let lists = nc.lists(q, d);
            let cutoff = nc.cutoff();
            for [i, j] in lists.pairs() {
                let rho = self.distance(q, i, j);
                if rho >= cutoff {
                    continue; // no leaf acts on it
                }
                self.min_pair_distance = Some(self.min_pair_distance.map_or(rho, |m| m.min(rho)));
                if rho < nc.pair(i, j).0 {
                    self.collided.insert((i, j));
                }
            }
            let counts = nc.counts_within(&lists, q, d);
            self.neighbours_max = Some(self.neighbours_max.unwrap_or(0).max(counts.iter().copied().max().unwrap_or(0)));
            self.neighbour_total += counts.iter().sum::<usize>();
        }
        for (k, (r, center, radius)) in self.spec.obstacles.iter().enumerate() {
            if (q.rows(r * d, d) - center).norm() < *radius {
                self.collided.insert((*r, n + k));
            }
        }
        if self.collisions.is_some() {
            self.collisions = Some(self.collided.len());
        }
        if let Some(e) = Self::edge_error(&self.spec, q) {
            self.max_edge_error = Some(self.max_edge_error.map_or(e, |m| m.max(e)));
            self.edge_error_sum += e;
            self.final_edge_error = Some(e);
        }
        self.states += 1;
        if let Some(v) = lyapunov {
            match self.last_lyapunov {
                None => self.lyapunov_initial = Some(v),
                Some(prev) => {
                    self.lyapunov_max_increase = Some(self.lyapunov_max_increase.unwrap_or(0.0).max(v - prev).max(0.0))
                }
            }
            self.last_lyapunov = Some(v);
        }
    }

    pub(crate) fn observe_step(&mut self, acceleration: &DVector<f64>, limited: bool) {
        if let Some(prev) = &self.last_acceleration {
            self.jerk_integral += (acceleration - prev).norm_squared() / self.dt;
        }
        self.last_acceleration = Some(acceleration.clone());
        self.limits_active |= limited;
        self.steps += 1;
    }

    pub(crate) fn finish(&mut self, goal_errors: &[f64]) {
        if !self.spec.edges.is_empty() {
            self.mean_edge_error = Some(self.edge_error_sum / self.states as f64);
        }
        self.final_goal_error = goal_errors.iter().copied().reduce(f64::max);
        let reached = goal_errors.iter().filter(|&&e| e <= GOAL_REACHED).count();
        self.goals_reached = (!goal_errors.is_empty()).then(|| reached as f64 / goal_errors.len() as f64);
        if self.spec.neighbours.is_some() {
            self.neighbours_mean = Some(self.neighbour_total as f64 / (self.states * self.spec.robots).max(1) as f64);
        }
    }
}
