//! A team of robots in `R^d` and its subtasks: the leaves of SPEC §3 attached to robots and
//! pairs, with the centralized (SPEC §4) and decentralized (SPEC §5) ways to resolve them.

mod baseline;
mod centralized;
mod forest;
mod kind;
mod look_ahead;
mod neighbourhood;
mod paper_tree;
mod sparse;
mod subtask;
pub(crate) mod unicycle;

pub use baseline::PotentialController;
pub(crate) use kind::hold;
pub use kind::{RobotKind, HELD};
pub use look_ahead::{LookAheadRobot, OwnRmp};
pub use neighbourhood::NeighbourCollision;
pub use subtask::Subtask;
pub use unicycle::{Driven, Unicycle};

use nalgebra::{DMatrix, DVector};

use crate::error::{ensure_finite, Error, Result};
use crate::goal::Goal;

/// Which RMPflow resolves the team's subtasks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Framework {
    /// One RMP-tree over the whole team, one coupled root solve (SPEC §4).
    Centralized,
    /// Partial RMPflow on an RMP-forest, one `d×d` solve per robot (SPEC §5).
    Decentralized,
}

impl std::fmt::Display for Framework {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Framework::Centralized => "centralized",
            Framework::Decentralized => "decentralized",
        })
    }
}

/// `N` double-integrator robots in `R^d` (d = 2 or 3) and the subtasks between them.
/// States are flat vectors `q = (x_0, x_1, …) ∈ R^{dN}`.
#[derive(Debug, Clone)]
pub struct Team {
    dim: usize,
    robots: usize,
    subtasks: Vec<Subtask>,
    /// Collision avoidance on every pair within a cutoff, its pairs found by a search.
    neighbour_collision: Option<NeighbourCollision>,
    /// Each robot's kind (all points unless set).
    kinds: Vec<RobotKind>,
}

/// A subtask's task-space state and map derivatives at one instant (the pushforward of the
/// stacked positions of its robots, SPEC §1).
#[derive(Debug, Clone)]
pub struct TaskPoint {
    /// `z`.
    pub z: DVector<f64>,
    /// `ż`.
    pub zd: DVector<f64>,
    /// `J`, `leaf_dim × (k d)` for the subtask's `k` robots in order.
    pub jacobian: DMatrix<f64>,
    /// `J̇ẋ` plus time terms.
    pub curvature: DVector<f64>,
}

impl Team {
    /// An empty team of `robots` robots in `R^dim`.
    pub fn new(dim: usize, robots: usize) -> Result<Self> {
        if !(2..=3).contains(&dim) {
            return Err(Error::Invalid {
                what: "team".into(),
                message: format!("dimension must be 2 or 3, got {dim}"),
            });
        }
        Ok(Self { dim, robots, subtasks: Vec::new(), neighbour_collision: None, kinds: vec![RobotKind::Point; robots] })
    }

    /// Adds a subtask, checking its robot indices and dimensions.
    pub fn push(&mut self, subtask: Subtask) -> Result<()> {
        let name = subtask.name();
        for &r in subtask.robots() {
            if r >= self.robots {
                return Err(Error::RobotIndex { what: name, index: r, robots: self.robots });
            }
        }
        if let [i, j] = subtask.robots() {
            if i == j {
                return Err(Error::Invalid { what: name, message: "a pair needs two different robots".into() });
            }
        }
        let map = subtask.task_map(self.dim);
        let expected = subtask.robots().len() * self.dim;
        if map.parent_dim() != expected {
            return Err(Error::Dimension { what: name, expected, got: map.parent_dim() });
        }
        if subtask.leaf().dim() != map.child_dim() {
            return Err(Error::Dimension {
                what: format!("leaf of {name}"),
                expected: map.child_dim(),
                got: subtask.leaf().dim(),
            });
        }
        self.subtasks.push(subtask);
        Ok(())
    }

    /// Sets each robot's kind; a kind that does not fit the team (a `ground` robot outside a
    /// 3-D team, a `unicycle` outside a 2-D one) or a list of the wrong length is refused.
    pub fn set_kinds(&mut self, kinds: Vec<RobotKind>) -> Result<()> {
        if kinds.len() != self.robots {
            return Err(Error::Dimension { what: "robot kinds".into(), expected: self.robots, got: kinds.len() });
        }
        if let Some(r) = kinds.iter().position(|k| k.held().is_some_and(|c| c >= self.dim)) {
            return Err(Error::Invalid {
                what: format!("robot {r}"),
                message: format!(
                    "a {} robot moves in the plane of a 3-D team at a fixed height; this team is {}-D",
                    kinds[r].name(),
                    self.dim
                ),
            });
        }
        for (r, k) in kinds.iter().enumerate() {
            for (key, x, zero) in k.parameters() {
                if !(x.is_finite() && (x > 0.0 || (zero && x == 0.0))) {
                    let least = if zero { "at least 0" } else { "above 0" };
                    return Err(Error::Invalid {
                        what: format!("robot {r}'s {key}"),
                        message: format!("a {} robot's {key} must be a finite number {least}, got {x}", k.name()),
                    });
                }
            }
            let Some(heading) = k.start_heading() else { continue };
            if !heading.is_finite() {
                return Err(Error::Invalid {
                    what: format!("robot {r}'s heading"),
                    message: format!("must be finite, got {heading}"),
                });
            }
            if self.dim != 2 {
                return Err(Error::Invalid {
                    what: format!("robot {r}"),
                    message: format!(
                        "a {} robot moves in the plane of a 2-D team; this team is {}-D",
                        k.name(),
                        self.dim
                    ),
                });
            }
        }
        self.kinds = kinds;
        Ok(())
    }

    /// Whether some robot has a heading (a unicycle, a look-ahead robot: a run keeps headings
    /// and commands).
    pub fn has_headings(&self) -> bool {
        self.kinds.iter().any(|k| k.start_heading().is_some())
    }

    /// Each robot's kind.
    pub fn kinds(&self) -> &[RobotKind] {
        &self.kinds
    }

    /// Dimension `d` of the shared space.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Number of robots `N`.
    pub fn robots(&self) -> usize {
        self.robots
    }

    /// The listed subtasks in the order they were added (without the pairs of a
    /// [`NeighbourCollision`]: see [`Team::subtasks_at`]).
    pub fn subtasks(&self) -> &[Subtask] {
        &self.subtasks
    }

    /// Checks that `q` and `q̇` have length `dN` and are finite, naming the robot otherwise.
    pub fn check_state(&self, q: &DVector<f64>, qd: &DVector<f64>) -> Result<()> {
        for (what, v) in [("position", q), ("velocity", qd)] {
            if v.len() != self.dim * self.robots {
                return Err(Error::Dimension {
                    what: format!("team {what}"),
                    expected: self.dim * self.robots,
                    got: v.len(),
                });
            }
            for r in 0..self.robots {
                ensure_finite(v.rows(r * self.dim, self.dim).as_slice(), || format!("{what} of robot {r}"))?;
            }
        }
        Ok(())
    }

    /// Robot `r`'s block of a flat team vector.
    pub fn block(&self, v: &DVector<f64>, r: usize) -> DVector<f64> {
        v.rows(r * self.dim, self.dim).into_owned()
    }

    fn stacked(&self, subtask: &Subtask, v: &DVector<f64>) -> DVector<f64> {
        let robots = subtask.robots();
        DVector::from_iterator(
            robots.len() * self.dim,
            robots.iter().flat_map(|&r| v.rows(r * self.dim, self.dim).iter().copied().collect::<Vec<_>>()),
        )
    }

    /// The pushforward of a subtask's robots into its task space.
    pub fn task_point(&self, subtask: &Subtask, q: &DVector<f64>, qd: &DVector<f64>, t: f64) -> TaskPoint {
        Self::task_point_stacked(subtask, self.dim, &self.stacked(subtask, q), &self.stacked(subtask, qd), t)
    }

    /// The pushforward from the subtask's own stacked positions `x` and velocities `ẋ`.
    fn task_point_stacked(subtask: &Subtask, dim: usize, x: &DVector<f64>, xd: &DVector<f64>, t: f64) -> TaskPoint {
        let map = subtask.task_map(dim);
        TaskPoint {
            z: map.psi(x, t),
            zd: map.velocity(x, xd, t),
            jacobian: map.jacobian(x, t),
            curvature: map.curvature(x, xd, t),
        }
    }

    /// The acceleration of every robot resolved by `framework` at state `(q, q̇)`.
    pub fn resolve(&self, framework: Framework, q: &DVector<f64>, qd: &DVector<f64>, t: f64) -> Result<DVector<f64>> {
        self.resolve_with(framework, q, qd, &self.start_headings(), t)
    }

    /// [`Team::resolve`] with each robot's `(θ, v, ω)` in `headings` (empty where no robot has
    /// a heading): a look-ahead robot's own RMP at its heading and turn rate `ω` joins its
    /// point's (`docs/math.md` §4.5). [`Team::resolve`] takes the start headings, at rest.
    pub fn resolve_with(
        &self,
        framework: Framework,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        headings: &[[f64; 3]],
        t: f64,
    ) -> Result<DVector<f64>> {
        self.check_state(q, qd)?;
        match framework {
            Framework::Centralized => self.resolve_centralized(q, qd, headings, t),
            Framework::Decentralized => self.resolve_forest(q, qd, headings, t),
        }
    }

    /// Each look-ahead robot's own RMP on its point at `headings` (`docs/math.md` §4.5), with
    /// its robot index.
    pub(crate) fn own_rmps<'a>(
        &'a self,
        qd: &'a DVector<f64>,
        headings: &'a [[f64; 3]],
    ) -> impl Iterator<Item = (usize, OwnRmp<f64>)> + 'a {
        let robots = self.kinds.iter().enumerate().filter_map(|(r, k)| Some((r, k.look_ahead()?)));
        robots.filter(|_| !headings.is_empty()).map(move |(r, a)| {
            let [theta, _, omega] = headings[r];
            (r, a.own(theta, omega, [qd[2 * r], qd[2 * r + 1]]))
        })
    }

    /// Each robot's `(θ, v, ω)` at the start, where some robot has a heading (else empty).
    pub fn start_headings(&self) -> Vec<[f64; 3]> {
        unicycle::start_headings(&self.kinds)
    }

    /// The Lyapunov function of SPEC §6 for `framework` (meaningful for static goals), with
    /// the look-ahead robots' own leaves at [`Team::start_headings`].
    pub fn lyapunov(&self, framework: Framework, q: &DVector<f64>, qd: &DVector<f64>, t: f64) -> f64 {
        self.lyapunov_with(framework, q, qd, &self.start_headings(), t)
    }

    /// [`Team::lyapunov`] with the look-ahead robots' own leaves at `headings`: their kinetic
    /// energy joins `V` (they have no potential).
    pub fn lyapunov_with(
        &self,
        framework: Framework,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        headings: &[[f64; 3]],
        t: f64,
    ) -> f64 {
        let own: f64 = self.own_rmps(qd, headings).map(|(_, o)| o.kinetic).sum();
        own + match framework {
            Framework::Centralized => self.lyapunov_centralized(q, qd, t),
            Framework::Decentralized => self.lyapunov_forest(q, qd, t),
        }
    }

    /// Whether every goal is static, so that the Lyapunov monitor applies (SPEC §6).
    pub fn goals_static(&self) -> bool {
        self.subtasks.iter().filter_map(Subtask::goal).all(Goal::is_static)
    }

    /// Each goal robot's distance from its goal at time `t`, in subtask order.
    pub fn goal_errors(&self, q: &DVector<f64>, t: f64) -> Vec<f64> {
        self.subtasks
            .iter()
            .filter_map(|s| s.goal().map(|g| (self.block(q, s.robots()[0]) - g.position(t)).norm()))
            .collect()
    }

    /// Moves the `k`-th fixed goal target (in subtask order) by `offset(k)`, in the plane for a
    /// ground robot's.
    pub fn shift_fixed_goals(&mut self, mut offset: impl FnMut(usize) -> DVector<f64>) {
        let kinds = &self.kinds;
        let goals = self.subtasks.iter_mut().filter_map(|s| match s {
            Subtask::GoalA { goal: Goal::Fixed(p), robot, .. } | Subtask::GoalB { goal: Goal::Fixed(p), robot, .. } => {
                Some((p, kinds[*robot].held()))
            }
            _ => None,
        });
        for (k, (p, held)) in goals.enumerate() {
            let mut shift = offset(k);
            if let Some(c) = held {
                shift[c] = 0.0; // a ground robot's goal stays at its height
            }
            *p += shift;
        }
    }

    /// The current point of every one-robot subtask's cycle (0 where it has none), in subtask
    /// order: the unary leaves of the batched layout.
    pub fn unary_cycle_points(&self) -> Vec<u32> {
        let unary = self.subtasks.iter().filter(|s| s.robots().len() == 1);
        unary
            .map(|s| match s.goal() {
                Some(Goal::Cycle { current, .. }) => *current as u32,
                _ => 0,
            })
            .collect()
    }

    /// Sets the current points of the cycles from `current`, ordered as
    /// [`Team::unary_cycle_points`] gives them (as a device run left them).
    pub fn set_unary_cycle_points(&mut self, current: &[u32]) {
        let unary = self.subtasks.iter_mut().filter(|s| s.robots().len() == 1);
        for (s, &point) in unary.zip(current) {
            if let Some(Goal::Cycle { current, .. }) = s.goal_mut() {
                *current = point as usize;
            }
        }
    }

    /// Advances cycling goals (SPEC §7, two-teams): all goals of one group move to their next
    /// point together once every one of them is within its tolerance. Returns how many moved.
    pub fn advance_goals(&mut self, q: &DVector<f64>) -> usize {
        let arrived = |s: &Subtask| match (s.goal(), s.robots()) {
            (Some(goal @ Goal::Cycle { tolerance, .. }), [r]) => {
                Some((goal.position(0.0) - self.block(q, *r)).norm() <= *tolerance)
            }
            _ => None,
        };
        let mut groups: Vec<(Option<String>, usize, bool)> = Vec::new();
        for (k, s) in self.subtasks.iter().enumerate() {
            if let (Some(done), Some(Goal::Cycle { group, .. })) = (arrived(s), s.goal()) {
                match groups.iter_mut().find(|(g, _, _)| g.is_some() && g == group) {
                    Some(entry) => entry.2 &= done,
                    None => groups.push((group.clone(), k, done)),
                }
            }
        }
        let mut moved = 0;
        for (group, first, done) in groups {
            if !done {
                continue;
            }
            for (k, s) in self.subtasks.iter_mut().enumerate() {
                if let Some(Goal::Cycle { group: g, points, current, .. }) = s.goal_mut() {
                    if (group.is_some() && *g == group) || (group.is_none() && k == first) {
                        *current = (*current + 1) % points.len();
                        moved += 1;
                    }
                }
            }
        }
        moved
    }
}
