//! The batched swarm layout: `B` independent copies of a team of `N` robots as
//! structure-of-arrays `f32` buffers, the leaf tables shared by all copies, and each robot's
//! CSR range of the slots its leaves write (the fixed order of the per-robot reduction).

use bytemuck::{Pod, Zeroable};
use nalgebra::DVector;

use crate::error::{Error, Result};
use crate::goal::Goal;
use crate::leaves::Energy;
use crate::team::{Framework, Subtask, Team};

/// Floats per slot: `f_a (3), f_b (3), μ_a, μ_b, λ, n (3)`. A slot's pullback into end `e`
/// is `f_e` and the metric block `μ_e n nᵀ + λ I`; a centralized pair also couples its two
/// robots by `−μ_a n nᵀ`.
pub const SLOT: usize = 12;

/// Floats per robot RMP after the reduction: `f (3)`, `M` as `xx, xy, xz, yy, yz, zz`, 3 unused.
pub const ROBOT_RMP: usize = 12;

/// Pair leaf kinds, as `PairLeaf::kind`.
pub const PAIR_COLLISION: u32 = 0;
/// Distance preservation RMPa.
pub const PAIR_DISTANCE_A: u32 = 1;
/// Distance preservation RMPb.
pub const PAIR_DISTANCE_B: u32 = 2;

/// Unary leaf kinds, as `UnaryLeaf::kind`.
pub const UNARY_GOAL_A: u32 = 0;
/// Goal attractor RMPb.
pub const UNARY_GOAL_B: u32 = 1;
/// Damper.
pub const UNARY_DAMPER: u32 = 2;
/// Static obstacle.
pub const UNARY_OBSTACLE: u32 = 3;

/// Goal kinds, as `UnaryLeaf::goal`.
pub const GOAL_FIXED: u32 = 0;
/// Circling goal.
pub const GOAL_CIRCLE: u32 = 1;
/// Cycling goal.
pub const GOAL_CYCLE: u32 = 2;

/// The relative residual `|M a − f| / |f|` at which the GPU's conjugate gradients stop: f32
/// carries about 7 digits, so 1e-5 is reached reliably on well-conditioned metrics.
pub const CG_TOLERANCE: f32 = 1e-5;

/// The most rounds of conjugate gradients a centralized solve may take (`2 d N` when smaller:
/// in exact arithmetic CG ends within the system's dimension).
pub const CG_MAX_ROUNDS: usize = 1000;

/// `UnaryLeaf::group` of a cycle that advances alone.
pub const NO_GROUP: u32 = u32::MAX;

/// A flag in a CSR entry: the entry is a unary slot, not a pair slot's end.
pub const ENTRY_UNARY: u32 = 1 << 31;

/// One pair leaf (WGSL twin: `PairLeaf` in `shaders/evaluate.wgsl`).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct PairLeaf {
    /// First robot.
    pub i: u32,
    /// Second robot.
    pub j: u32,
    /// `PAIR_*`.
    pub kind: u32,
    /// RMPb's energy: 0 linear, 1 squared.
    pub energy: u32,
    /// Map scale `s`.
    pub scale: f32,
    /// Map offset `o`.
    pub offset: f32,
    /// Metric `c` (distance leaves).
    pub c: f32,
    /// `α`.
    pub alpha: f32,
    /// `η`.
    pub eta: f32,
    /// `ε` (collision).
    pub epsilon: f32,
    /// Target length (RMPb).
    pub length: f32,
    /// Padding.
    pub pad: f32,
}

/// One unary leaf (WGSL twin: `UnaryLeaf` in `shaders/evaluate.wgsl`).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct UnaryLeaf {
    /// The robot.
    pub robot: u32,
    /// `UNARY_*`.
    pub kind: u32,
    /// `GOAL_*`.
    pub goal: u32,
    /// First point of a cycle in the cycle-point table.
    pub cycle_start: u32,
    /// Number of points of a cycle.
    pub cycle_len: u32,
    /// Goals of one group advance together; [`NO_GROUP`] advances alone.
    pub group: u32,
    /// Padding.
    pub pad0: [u32; 2],
    /// `w_u` (goal RMPa).
    pub w_u: f32,
    /// `w_l` (goal RMPa).
    pub w_l: f32,
    /// `σ` (goal RMPa).
    pub sigma: f32,
    /// `β` (goal RMPa).
    pub beta: f32,
    /// `α`.
    pub alpha: f32,
    /// `η`.
    pub eta: f32,
    /// Metric `c` (goal RMPb, damper).
    pub c: f32,
    /// `ε` (obstacle).
    pub epsilon: f32,
    /// Target, circle centre or obstacle centre.
    pub center: [f32; 3],
    /// Circle or obstacle radius.
    pub radius: f32,
    /// Circle rate `ω`.
    pub omega: f32,
    /// Circle phase `φ`.
    pub phase: f32,
    /// Cycle tolerance.
    pub tolerance: f32,
    /// Padding.
    pub pad1: f32,
}

/// The per-dispatch constants (WGSL twin: `Params` in every shader).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct Params {
    /// `N`.
    pub robots: u32,
    /// `B`.
    pub batch: u32,
    /// `d`.
    pub dim: u32,
    /// Pair leaves per copy.
    pub pairs: u32,
    /// Unary leaves per copy.
    pub unaries: u32,
    /// 0 centralized, 1 decentralized.
    pub framework: u32,
    /// 0 semi-implicit Euler, 1 RK4.
    pub integrator: u32,
    /// Centralized: the relative residual at which conjugate gradients stop.
    pub cg_tolerance: f32,
    /// Time at step 0 (the time of a lone evaluation).
    pub time: f32,
    /// Time step.
    pub dt: f32,
    /// Largest speed of a robot; 0 for none.
    pub max_speed: f32,
    /// Largest acceleration of a robot; 0 for none.
    pub max_accel: f32,
    /// Centralized: the most rounds of conjugate gradients per solve.
    pub cg_max_rounds: u32,
    /// Padding.
    pub pad: [u32; 3],
}

/// Where the device is in its run (WGSL twin: `Clock` in `shaders/common.wgsl`).
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, Pod, Zeroable)]
pub struct Clock {
    /// Steps taken.
    pub step: u32,
    /// The RK4 stage's fraction of a step.
    pub fraction: f32,
}

/// A team laid out for the batched evaluator, with `B` states.
#[derive(Debug, Clone, PartialEq)]
pub struct BatchLayout {
    /// `d`.
    pub dim: usize,
    /// `N`.
    pub robots: usize,
    /// `B`.
    pub batch: usize,
    /// Pair leaves.
    pub pairs: Vec<PairLeaf>,
    /// Unary leaves.
    pub unaries: Vec<UnaryLeaf>,
    /// Points of all cycles, 3 floats each.
    pub cycle_points: Vec<f32>,
    /// Current point of each cycling goal, `[B][U]`.
    pub cycle_current: Vec<u32>,
    /// Robot `i`'s entries are `entries[offsets[i]..offsets[i + 1]]`.
    pub offsets: Vec<u32>,
    /// `2p + end` for a pair slot's end, `ENTRY_UNARY | u` for a unary slot.
    pub entries: Vec<u32>,
    /// Positions `[d][B][N]` (component-major structure of arrays).
    pub positions: Vec<f32>,
    /// Velocities `[d][B][N]`.
    pub velocities: Vec<f32>,
}

fn point3(v: &DVector<f64>) -> [f32; 3] {
    [0, 1, 2].map(|k| v.get(k).map_or(0.0, |x| *x as f32))
}

impl Params {
    /// The constants for evaluating `layout` at time `t` with `framework`.
    pub fn new(layout: &BatchLayout, framework: Framework, time: f64) -> Self {
        Self {
            robots: layout.robots as u32,
            batch: layout.batch as u32,
            dim: layout.dim as u32,
            pairs: layout.pairs.len() as u32,
            unaries: layout.unaries.len() as u32,
            framework: (framework == Framework::Decentralized) as u32,
            integrator: 0,
            cg_tolerance: CG_TOLERANCE,
            time: time as f32,
            dt: 0.0,
            max_speed: 0.0,
            max_accel: 0.0,
            cg_max_rounds: (2 * layout.dim * layout.robots).min(CG_MAX_ROUNDS) as u32,
            pad: [0; 3],
        }
    }
}

impl BatchLayout {
    /// Lays out `team` with one copy per `(q, q̇)` in `states`.
    pub fn new(team: &Team, states: &[(DVector<f64>, DVector<f64>)]) -> Result<Self> {
        let (dim, robots, batch) = (team.dim(), team.robots(), states.len());
        let mut pairs = Vec::new();
        let mut unaries = Vec::new();
        let mut cycle_points = Vec::new();
        let mut groups: Vec<String> = Vec::new();
        for subtask in team.subtasks() {
            let zero_pair = PairLeaf {
                i: 0,
                j: 0,
                kind: 0,
                energy: 0,
                scale: 1.0,
                offset: 0.0,
                c: 0.0,
                alpha: 0.0,
                eta: 0.0,
                epsilon: 0.0,
                length: 0.0,
                pad: 0.0,
            };
            let zero_unary = UnaryLeaf::zeroed();
            match subtask {
                Subtask::Collision { pair, safety_distance, leaf } => pairs.push(PairLeaf {
                    i: pair[0] as u32,
                    j: pair[1] as u32,
                    kind: PAIR_COLLISION,
                    scale: *safety_distance as f32,
                    offset: 1.0,
                    alpha: leaf.alpha as f32,
                    eta: leaf.eta as f32,
                    epsilon: leaf.epsilon as f32,
                    ..zero_pair
                }),
                Subtask::DistanceA { pair, length, leaf } => pairs.push(PairLeaf {
                    i: pair[0] as u32,
                    j: pair[1] as u32,
                    kind: PAIR_DISTANCE_A,
                    offset: *length as f32,
                    c: leaf.c as f32,
                    alpha: leaf.alpha as f32,
                    eta: leaf.eta as f32,
                    ..zero_pair
                }),
                Subtask::DistanceB { pair, leaf } => pairs.push(PairLeaf {
                    i: pair[0] as u32,
                    j: pair[1] as u32,
                    kind: PAIR_DISTANCE_B,
                    energy: (leaf.energy == Energy::Squared) as u32,
                    c: leaf.c as f32,
                    alpha: leaf.alpha as f32,
                    eta: leaf.eta as f32,
                    length: leaf.length as f32,
                    ..zero_pair
                }),
                Subtask::Obstacle { robot, center, radius, leaf } => unaries.push(UnaryLeaf {
                    robot: *robot as u32,
                    kind: UNARY_OBSTACLE,
                    alpha: leaf.alpha as f32,
                    eta: leaf.eta as f32,
                    epsilon: leaf.epsilon as f32,
                    center: point3(center),
                    radius: *radius as f32,
                    ..zero_unary
                }),
                Subtask::Damper { robot, leaf } => unaries.push(UnaryLeaf {
                    robot: *robot as u32,
                    kind: UNARY_DAMPER,
                    c: leaf.c as f32,
                    eta: leaf.eta as f32,
                    ..zero_unary
                }),
                Subtask::GoalA { robot, goal, leaf } => {
                    let mut u = UnaryLeaf {
                        robot: *robot as u32,
                        kind: UNARY_GOAL_A,
                        w_u: leaf.w_u as f32,
                        w_l: leaf.w_l as f32,
                        sigma: leaf.sigma as f32,
                        beta: leaf.beta as f32,
                        alpha: leaf.alpha as f32,
                        eta: leaf.eta as f32,
                        ..zero_unary
                    };
                    Self::set_goal(&mut u, goal, &mut cycle_points, &mut groups);
                    unaries.push(u);
                }
                Subtask::GoalB { robot, goal, leaf } => {
                    let mut u = UnaryLeaf {
                        robot: *robot as u32,
                        kind: UNARY_GOAL_B,
                        c: leaf.c as f32,
                        alpha: leaf.alpha as f32,
                        eta: leaf.eta as f32,
                        ..zero_unary
                    };
                    Self::set_goal(&mut u, goal, &mut cycle_points, &mut groups);
                    unaries.push(u);
                }
            }
        }
        // Unary leaves are the one-robot subtasks, in order; each has a current cycle point.
        let cycle_current = team.unary_cycle_points().repeat(batch);
        let (offsets, entries) = Self::csr(robots, &pairs, &unaries);
        let mut layout = Self {
            dim,
            robots,
            batch,
            pairs,
            unaries,
            cycle_points,
            cycle_current,
            offsets,
            entries,
            positions: Vec::new(),
            velocities: Vec::new(),
        };
        layout.set_states(team, states)?;
        Ok(layout)
    }

    fn set_goal(u: &mut UnaryLeaf, goal: &Goal, cycle_points: &mut Vec<f32>, groups: &mut Vec<String>) {
        u.group = NO_GROUP;
        match goal {
            Goal::Fixed(p) => (u.goal, u.center) = (GOAL_FIXED, point3(p)),
            Goal::Circle { center, radius, omega, phase } => {
                (u.goal, u.center, u.radius, u.omega, u.phase) =
                    (GOAL_CIRCLE, point3(center), *radius as f32, *omega as f32, *phase as f32)
            }
            Goal::Cycle { points, tolerance, group, .. } => {
                if let Some(name) = group {
                    u.group = groups.iter().position(|g| g == name).unwrap_or_else(|| {
                        groups.push(name.clone());
                        groups.len() - 1
                    }) as u32;
                }
                (u.goal, u.cycle_start, u.cycle_len, u.tolerance) =
                    (GOAL_CYCLE, (cycle_points.len() / 3) as u32, points.len() as u32, *tolerance as f32);
                cycle_points.extend(points.iter().flat_map(point3));
            }
        }
    }

    /// Each robot's entries in the fixed order of the reduction: its pair-slot ends by pair
    /// index, then its unary slots by index.
    fn csr(robots: usize, pairs: &[PairLeaf], unaries: &[UnaryLeaf]) -> (Vec<u32>, Vec<u32>) {
        let mut lists = vec![Vec::new(); robots];
        for (p, leaf) in pairs.iter().enumerate() {
            lists[leaf.i as usize].push(2 * p as u32);
            lists[leaf.j as usize].push(2 * p as u32 + 1);
        }
        for (u, leaf) in unaries.iter().enumerate() {
            lists[leaf.robot as usize].push(ENTRY_UNARY | u as u32);
        }
        let mut offsets = vec![0u32];
        for list in &lists {
            offsets.push(offsets.last().copied().unwrap_or(0) + list.len() as u32);
        }
        (offsets, lists.concat())
    }

    /// Replaces the `B` states, checking their sizes and finiteness.
    pub fn set_states(&mut self, team: &Team, states: &[(DVector<f64>, DVector<f64>)]) -> Result<()> {
        if states.len() != self.batch {
            return Err(Error::Dimension { what: "batch of states".into(), expected: self.batch, got: states.len() });
        }
        let (d, n, b) = (self.dim, self.robots, self.batch);
        self.positions = vec![0.0; d * b * n];
        self.velocities = vec![0.0; d * b * n];
        for (copy, (q, qd)) in states.iter().enumerate() {
            team.check_state(q, qd).map_err(|e| match e {
                Error::NonFinite { what } => Error::NonFinite { what: format!("{what} in batch copy {copy}") },
                other => other,
            })?;
            for r in 0..n {
                for k in 0..d {
                    self.positions[(k * b + copy) * n + r] = q[r * d + k] as f32;
                    self.velocities[(k * b + copy) * n + r] = qd[r * d + k] as f32;
                }
            }
        }
        Ok(())
    }

    /// Robot `r`'s position in copy `b`, as a `d`-vector.
    pub fn position(&self, b: usize, r: usize) -> DVector<f32> {
        DVector::from_fn(self.dim, |k, _| self.positions[(k * self.batch + b) * self.robots + r])
    }

    /// Robot `r`'s velocity in copy `b`.
    pub fn velocity(&self, b: usize, r: usize) -> DVector<f32> {
        DVector::from_fn(self.dim, |k, _| self.velocities[(k * self.batch + b) * self.robots + r])
    }
}
