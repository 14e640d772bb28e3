//! Plain data that crosses to the GPU: the `f32` leaf tables, constants and accumulators, each
//! `#[repr(C)]` beside its WGSL twin (sizes checked against naga in `tests/gpu.rs`), and their
//! conversion from the batched layout.

use bytemuck::{Pod, Zeroable};

use crate::batch::layout::{BatchLayout, GoalPath, Pair, PairKind, Unary, UnaryKind, NO_GROUP};
use crate::batch::params::RunParams;
use crate::leaves::Energy;
use crate::real::Real;
use crate::sim::Integrator;
use crate::team::Framework;

/// `PairLeaf::kind`: collision avoidance.
pub const PAIR_COLLISION: u32 = 0;
/// `PairLeaf::kind`: distance preservation RMPa.
pub const PAIR_DISTANCE_A: u32 = 1;
/// `PairLeaf::kind`: distance preservation RMPb.
pub const PAIR_DISTANCE_B: u32 = 2;

/// `UnaryLeaf::kind`: goal attractor RMPa.
pub const UNARY_GOAL_A: u32 = 0;
/// `UnaryLeaf::kind`: goal attractor RMPb.
pub const UNARY_GOAL_B: u32 = 1;
/// `UnaryLeaf::kind`: damper.
pub const UNARY_DAMPER: u32 = 2;
/// `UnaryLeaf::kind`: static obstacle.
pub const UNARY_OBSTACLE: u32 = 3;

/// `UnaryLeaf::goal`: a fixed goal (or none).
pub const GOAL_FIXED: u32 = 0;
/// `UnaryLeaf::goal`: a circling goal.
pub const GOAL_CIRCLE: u32 = 1;
/// `UnaryLeaf::goal`: a cycling goal.
pub const GOAL_CYCLE: u32 = 2;

/// `Params::framework`: centralized RMPflow.
pub const FRAMEWORK_CENTRALIZED: u32 = 0;
/// `Params::framework`: the RMP-forest.
pub const FRAMEWORK_DECENTRALIZED: u32 = 1;

/// `Params::integrator`: semi-implicit Euler.
pub const INTEGRATOR_EULER: u32 = 0;
/// `Params::integrator`: RK4.
pub const INTEGRATOR_RK4: u32 = 1;

/// One pair leaf (WGSL twin: `PairLeaf` in `shaders/common.wgsl`).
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

/// One unary leaf (WGSL twin: `UnaryLeaf` in `shaders/common.wgsl`).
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
    /// Goal RMPa: the first of its bump-integral knots (3 floats each).
    pub knots: u32,
    /// Goal RMPa: the number of knots.
    pub knot_count: u32,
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

/// The per-dispatch constants (WGSL twin: `Params` in `shaders/common.wgsl`).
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
    /// `FRAMEWORK_*`.
    pub framework: u32,
    /// `INTEGRATOR_*`.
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
    /// 1 when the Lyapunov monitor runs.
    pub monitor: u32,
    /// Centralized, float64 adapters: the most corrections per solve.
    pub refinements: u32,
    /// Padding.
    pub pad: u32,
}

/// A copy's Lyapunov monitor on the device (WGSL twin: `Monitor` in `shaders/metrics.wgsl`).
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, Pod, Zeroable)]
pub struct Monitor {
    /// `V` at the first monitored state.
    pub initial: f32,
    /// `V` at the last monitored state.
    pub last: f32,
    /// The largest rise of `V` between monitored states, floored at 0.
    pub max_increase: f32,
    /// States monitored.
    pub count: u32,
}

/// A copy's metrics accumulated on the device (WGSL twin: `RunMetrics` in `shaders/metrics.wgsl`).
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, Pod, Zeroable)]
pub struct RunMetrics {
    /// Closest approach over pair leaves.
    pub min_distance: f32,
    /// Worst relative edge error (negative: no edges).
    pub edge_max: f32,
    /// Sum over observations of the worst relative edge error.
    pub edge_sum: f32,
    /// The last observation's worst relative edge error.
    pub edge_final: f32,
    /// States observed.
    pub observations: u32,
    /// Padding.
    pub pad: [u32; 3],
}

/// Where a copy's conjugate gradients ended (WGSL twin: `CgScalars` in `shaders/common.wgsl`).
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, Pod, Zeroable)]
pub struct CgScalars {
    /// `rᵀ z`.
    pub rz: f32,
    /// `pᵀ q`.
    pub pq: f32,
    /// The last step length.
    pub alpha: f32,
    /// The last direction weight.
    pub beta: f32,
    /// `|r|²`.
    pub rr: f32,
    /// `|f|²`.
    pub ff: f32,
    /// Rounds until convergence (or all of them).
    pub iterations: u32,
    /// 1 once `|r| ≤ tolerance |f|`.
    pub converged: u32,
    /// This solve's Lanczos condition estimate (`f32::MAX`: infinite).
    pub condition: f32,
    /// This solve's robot with the largest acceleration.
    pub robot: u32,
    /// The largest error bound of a solve since `configure` (0: none yet).
    pub worst_bound: f32,
    /// That solve's `|r|/|f|`.
    pub worst_residual: f32,
    /// That solve's condition estimate.
    pub worst_condition: f32,
    /// That solve's robot with the largest acceleration.
    pub worst_robot: u32,
    /// 1 if that solve converged.
    pub worst_converged: u32,
    /// The most rounds a solve took since `configure`.
    pub rounds: u32,
}

impl Params {
    /// The constants of `run` on `layout`.
    pub fn new(layout: &BatchLayout, run: &RunParams) -> Self {
        Self {
            robots: layout.robots as u32,
            batch: layout.batch as u32,
            dim: layout.dim as u32,
            pairs: layout.pairs.len() as u32,
            unaries: layout.unaries.len() as u32,
            framework: match run.framework {
                Framework::Centralized => FRAMEWORK_CENTRALIZED,
                Framework::Decentralized => FRAMEWORK_DECENTRALIZED,
            },
            integrator: match run.integrator {
                Integrator::Euler => INTEGRATOR_EULER,
                Integrator::Rk4 => INTEGRATOR_RK4,
            },
            cg_tolerance: run.cg_tolerance.unwrap_or_else(f32::cg_tolerance) as f32,
            time: run.time as f32,
            dt: run.dt as f32,
            max_speed: run.limits.max_speed.unwrap_or(0.0) as f32,
            max_accel: run.limits.max_accel.unwrap_or(0.0) as f32,
            cg_max_rounds: run.cg_max_rounds as u32,
            monitor: run.monitor as u32,
            refinements: run.refinements as u32,
            pad: 0,
        }
    }
}

impl From<&Pair> for PairLeaf {
    fn from(p: &Pair) -> Self {
        let base = PairLeaf { i: p.i, j: p.j, scale: p.scale as f32, offset: p.offset as f32, ..Zeroable::zeroed() };
        match p.kind {
            PairKind::Collision(c) => PairLeaf {
                kind: PAIR_COLLISION,
                alpha: c.alpha as f32,
                eta: c.eta as f32,
                epsilon: c.epsilon as f32,
                ..base
            },
            PairKind::DistanceA(a) => {
                PairLeaf { kind: PAIR_DISTANCE_A, c: a.c as f32, alpha: a.alpha as f32, eta: a.eta as f32, ..base }
            }
            PairKind::DistanceB(b) => PairLeaf {
                kind: PAIR_DISTANCE_B,
                energy: (b.energy == Energy::Squared) as u32,
                c: b.c as f32,
                alpha: b.alpha as f32,
                eta: b.eta as f32,
                length: b.length as f32,
                ..base
            },
        }
    }
}

impl From<&Unary> for UnaryLeaf {
    fn from(u: &Unary) -> Self {
        let mut leaf = UnaryLeaf {
            robot: u.robot,
            group: NO_GROUP,
            center: u.center.map(|c| c as f32),
            radius: u.radius as f32,
            ..Zeroable::zeroed()
        };
        match u.kind {
            UnaryKind::GoalA { leaf: g, knots, knot_count } => {
                (leaf.kind, leaf.w_u, leaf.w_l, leaf.sigma) =
                    (UNARY_GOAL_A, g.w_u as f32, g.w_l as f32, g.sigma as f32);
                (leaf.beta, leaf.alpha, leaf.eta) = (g.beta as f32, g.alpha as f32, g.eta as f32);
                // The layout counts floats, the shader knots of three floats each.
                (leaf.knots, leaf.knot_count) = (knots / 3, knot_count / 3);
            }
            UnaryKind::GoalB(g) => {
                (leaf.kind, leaf.c, leaf.alpha, leaf.eta) = (UNARY_GOAL_B, g.c as f32, g.alpha as f32, g.eta as f32)
            }
            UnaryKind::Damper(d) => (leaf.kind, leaf.c, leaf.eta) = (UNARY_DAMPER, d.c as f32, d.eta as f32),
            UnaryKind::Obstacle(c) => {
                (leaf.kind, leaf.alpha, leaf.eta, leaf.epsilon) =
                    (UNARY_OBSTACLE, c.alpha as f32, c.eta as f32, c.epsilon as f32)
            }
        }
        match u.goal {
            GoalPath::None | GoalPath::Fixed => leaf.goal = GOAL_FIXED,
            GoalPath::Circle { omega, phase } => {
                (leaf.goal, leaf.omega, leaf.phase) = (GOAL_CIRCLE, omega as f32, phase as f32)
            }
            GoalPath::Cycle { start, len, tolerance, group } => {
                (leaf.goal, leaf.cycle_start, leaf.cycle_len) = (GOAL_CYCLE, start, len);
                (leaf.tolerance, leaf.group) = (tolerance as f32, group);
            }
        }
        leaf
    }
}
