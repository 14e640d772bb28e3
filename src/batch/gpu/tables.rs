//! Plain data that crosses to the GPU: the leaf tables, constants and accumulators in the
//! pipeline's scalar `T` (`f32` or `f64`), each `#[repr(C)]` beside its WGSL twin (sizes checked
//! against naga in `tests/gpu.rs` for both scalars), and their conversion from the batched
//! layout. Fields are ordered so that neither width leaves padding: the scalars of a struct
//! first where `u32`s follow them, and an even number of `u32`s.

use bytemuck::{Pod, Zeroable};

use crate::batch::layout::{BatchLayout, GoalPath, Pair, PairKind, Unary, UnaryKind, NO_GROUP};
use crate::batch::params::RunParams;
use crate::leaves::{Collision, Energy};

use super::GpuReal;
use crate::run::Integrator;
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
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairLeaf<T> {
    /// First robot.
    pub i: u32,
    /// Second robot.
    pub j: u32,
    /// `PAIR_*`.
    pub kind: u32,
    /// RMPb's energy: 0 linear, 1 squared.
    pub energy: u32,
    /// Map scale `s`.
    pub scale: T,
    /// Map offset `o`.
    pub offset: T,
    /// Metric `c` (distance leaves).
    pub c: T,
    /// `α`.
    pub alpha: T,
    /// `η`.
    pub eta: T,
    /// `ε` (collision).
    pub epsilon: T,
    /// The closing weight `γ` (collision).
    pub closing: T,
    /// The gyroscopic weight `κ` (collision; docs/math.md §3.2.3).
    pub gyroscopic: T,
    /// Target length (RMPb).
    pub length: T,
    /// Collision: `z` at the cutoff (SPEC §3.2.1).
    pub taper_end: T,
    /// Collision: the taper's width in `z`; 0 without a cutoff.
    pub taper_width: T,
    /// Collision: the gyroscopic force's anticipation horizon `T` (docs/math.md §3.2.4); 0:
    /// none.
    pub horizon: T,
    /// Collision: the anticipation's reach `R`, metres.
    pub reach: T,
    /// Collision: `z_Ω⁶` of its frequency bound (docs/math.md §3.2.5); 0: none.
    pub knee6: T,
}

/// One unary leaf's own part (WGSL twin: `UnaryEntry` in `shaders/common.wgsl`): its robot and
/// its parameters in the table of distinct ones. Its centre (target, circle centre or obstacle
/// centre) is in a table of its own, `d` scalars per leaf ([`unary_tables`]).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct UnaryEntry {
    /// The robot.
    pub robot: u32,
    /// Its [`UnaryParams`] in the parameter table.
    pub params: u32,
}

/// The parameters of unary leaves, stored once for every leaf that has them (WGSL twin:
/// `UnaryParams` in `shaders/common.wgsl`): a swarm's goals share a handful, however many
/// robots it has.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UnaryParams<T> {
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
    /// Padding.
    pub pad: u32,
    /// `w_u` (goal RMPa).
    pub w_u: T,
    /// `w_l` (goal RMPa).
    pub w_l: T,
    /// `σ` (goal RMPa).
    pub sigma: T,
    /// `β` (goal RMPa).
    pub beta: T,
    /// `α`.
    pub alpha: T,
    /// `η`.
    pub eta: T,
    /// Metric `c` (goal RMPb, damper).
    pub c: T,
    /// `ε` (obstacle).
    pub epsilon: T,
    /// The closing weight `γ` (obstacle).
    pub closing: T,
    /// Circle or obstacle radius.
    pub radius: T,
    /// Circle rate `ω`.
    pub omega: T,
    /// Circle phase `φ`.
    pub phase: T,
    /// Cycle tolerance.
    pub tolerance: T,
    /// Obstacle: `z` at the cutoff (SPEC §3.2.1).
    pub taper_end: T,
    /// Obstacle: the taper's width in `z`; 0 without a cutoff.
    pub taper_width: T,
}

/// The per-dispatch constants (WGSL twin: `Params` in `shaders/common.wgsl`).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Params<T> {
    /// Centralized: the relative residual at which conjugate gradients stop.
    pub cg_tolerance: T,
    /// Time at step 0 (the time of a lone evaluation).
    pub time: T,
    /// Time step.
    pub dt: T,
    /// Largest speed of a robot; 0 for none.
    pub max_speed: T,
    /// Largest acceleration of a robot; 0 for none.
    pub max_accel: T,
    /// 1, which shader compilers cannot see, so that they cannot simplify away the rounding
    /// terms of double-single arithmetic (`shaders/wide_ds.wgsl`).
    pub one: T,
    /// The rounding of the evaluated root system, the error bound's `ε`
    /// ([`BatchLayout::evaluation_epsilon`]).
    pub epsilon: T,
    /// The neighbour collision's cutoff `r_c` in metres (0 without one).
    pub cutoff: T,
    /// The sensing noise's `σ` (`BatchLayout::sensing`), metres; 0 for none.
    pub sensing: T,
    /// Where the neighbour collision's pairs take their robots' radii (`NeighbourCollision::
    /// sizes`): the taper's width in metres; 0 otherwise.
    pub sized_taper: T,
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
    /// Centralized: the most rounds of conjugate gradients per solve.
    pub cg_max_rounds: u32,
    /// 1 when the Lyapunov monitor runs.
    pub monitor: u32,
    /// Centralized, float32 pipelines on float64 adapters: the most corrections per solve.
    pub refinements: u32,
    /// Centralized: the most rounds of conjugate gradients one dispatch runs
    /// ([`rounds_per_dispatch`]).
    pub cg_rounds_per_dispatch: u32,
    /// Centralized: the preconditioner's groups of robots (`BatchLayout::groups`).
    pub groups: u32,
    /// 1 with a neighbour collision, whose leaf follows the listed pairs in the pair table.
    pub neighbours: u32,
    /// The room of each copy's neighbour lists, in entries.
    pub capacity: u32,
    /// Leaf tables: 1 shared by every copy, or `B`, one per copy (`BatchLayout::copy_leaves`).
    pub leaf_copies: u32,
    /// The sensing noise's seed, low and high words.
    pub seed: [u32; 2],
    /// The rollout of copy 0 (the sensing noise's counter).
    pub first_rollout: u32,
}

/// A copy's Lyapunov monitor on the device (WGSL twin: `Monitor` in `shaders/metrics.wgsl`).
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Monitor<T> {
    /// `V` at the first monitored state.
    pub initial: T,
    /// `V` at the last monitored state.
    pub last: T,
    /// The largest rise of `V` between monitored states, floored at 0.
    pub max_increase: T,
    /// States monitored.
    pub count: u32,
    /// Padding.
    pub pad: u32,
}

/// A copy's metrics accumulated on the device (WGSL twin: `RunMetrics` in `shaders/metrics.wgsl`).
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RunMetrics<T> {
    /// Closest approach over pair leaves.
    pub min_distance: T,
    /// Worst relative edge error (negative: no edges).
    pub edge_max: T,
    /// Sum over observations of the worst relative edge error.
    pub edge_sum: T,
    /// The last observation's worst relative edge error.
    pub edge_final: T,
    /// States observed.
    pub observations: u32,
    /// The most pairs within the neighbour collision's cutoff one robot had.
    pub neighbours_most: u32,
    /// Pairs within the cutoff summed over robots and observations, as the low and high
    /// words of a 64-bit count.
    pub neighbours_total: [u32; 2],
    /// The step of the first observation with a pair inside its safety distance (`u32::MAX`:
    /// none yet).
    pub first_collision: u32,
    /// The step of the first observation at which every fixed or circling goal's robot was at
    /// its goal (`u32::MAX`: none yet).
    pub goals_reached: u32,
}

/// Where a copy's conjugate gradients ended (WGSL twin: `CgScalars` in `shaders/common.wgsl`).
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CgScalars<T> {
    /// `rᵀ z`.
    pub rz: T,
    /// `pᵀ q`.
    pub pq: T,
    /// The last step length.
    pub alpha: T,
    /// The last direction weight.
    pub beta: T,
    /// `|r|²`.
    pub rr: T,
    /// `|f|²`.
    pub ff: T,
    /// This solve's Lanczos condition estimate (`REAL_MAX`: infinite).
    pub condition: T,
    /// The largest error bound of a solve since `configure` (0: none yet).
    pub worst_bound: T,
    /// That solve's `|r|/|f|`.
    pub worst_residual: T,
    /// That solve's condition estimate.
    pub worst_condition: T,
    /// Rounds until convergence (or all of them).
    pub iterations: u32,
    /// 1 once `|r| ≤ tolerance |f|`.
    pub converged: u32,
    /// This solve's robot with the largest acceleration.
    pub robot: u32,
    /// That solve's robot with the largest acceleration.
    pub worst_robot: u32,
    /// 1 if that solve converged.
    pub worst_converged: u32,
    /// The most rounds a solve took since `configure`.
    pub rounds: u32,
}

/// `Pod` for both scalars (the only [`GpuReal`]s): with the field order above neither leaves
/// padding, which the assertions check (`T`s and `u32`s counted by hand).
macro_rules! plain {
    ($($name:ident: $reals:expr, $words:expr;)*) => {
        $(
            // SAFETY: `#[repr(C)]` of `u32`s and `T`s, with no padding for f32 or f64 (asserted
            // below), and GpuReal is implemented for those two only.
            unsafe impl<T: GpuReal> Zeroable for $name<T> {}
            unsafe impl<T: GpuReal> Pod for $name<T> {}
            const _: () = assert!(std::mem::size_of::<$name<f32>>() == 4 * ($reals + $words));
            const _: () = assert!(std::mem::size_of::<$name<f64>>() == 8 * $reals + 4 * $words);
        )*
    };
}

plain! {
    PairLeaf: 14, 4;
    UnaryParams: 15, 8;
    Params: 10, 18;
    Monitor: 3, 2;
    RunMetrics: 4, 6;
    CgScalars: 10, 6;
}

impl<T: GpuReal> Params<T> {
    /// The constants of `run` on `layout`, whose copies' neighbour lists have room for
    /// `capacity` entries.
    pub fn new(layout: &BatchLayout, run: &RunParams, capacity: usize) -> Self {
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
            cg_tolerance: T::of(run.cg_tolerance.unwrap_or_else(T::cg_tolerance)),
            time: T::of(run.time),
            dt: T::of(run.dt),
            max_speed: T::of(run.limits.max_speed.unwrap_or(0.0)),
            max_accel: T::of(run.limits.max_accel.unwrap_or(0.0)),
            one: T::one(),
            epsilon: T::of(layout.evaluation_epsilon(T::default_epsilon().to_f64())),
            cg_max_rounds: run.cg_max_rounds as u32,
            monitor: run.monitor as u32,
            refinements: run.refinements as u32,
            cg_rounds_per_dispatch: rounds_per_dispatch(layout, capacity),
            groups: (layout.groups.len() - 1) as u32,
            cutoff: T::of(layout.neighbours.as_ref().map_or(0.0, |nc| nc.cutoff())),
            neighbours: layout.neighbours.is_some() as u32,
            capacity: capacity as u32,
            leaf_copies: layout.leaf_copies() as u32,
            sensing: T::of(layout.sensing.map_or(0.0, |s| s.sigma)),
            sized_taper: T::of(layout.neighbours.as_ref().and_then(|nc| nc.sizes.as_ref()).map_or(0.0, |s| s.taper)),
            seed: layout.sensing.map_or([0, 0], |s| crate::random::key(s.seed)),
            first_rollout: layout.sensing.map_or(0, |s| s.first_rollout),
        }
    }
}

/// Loop trips one invocation of a `rounds` dispatch may spend: a quarter of the 65,535 after
/// which llvmpipe stops an invocation, so that the estimate below may be off by 4×.
const TRIPS_PER_DISPATCH: usize = 16_384;

/// The rounds of conjugate gradients one dispatch runs on `layout`, from the loop trips of a
/// round on one thread of a copy's workgroup: its robots (one in 64) times the largest CSR
/// range and its share of the copy's neighbour lists' room (`capacity`), its groups (one in 64) times the largest group's
/// triangular solves, plus the tree reductions; between 1 and 64.
pub fn rounds_per_dispatch(layout: &BatchLayout, capacity: usize) -> u32 {
    let groups = layout.groups.len() - 1;
    let widest_group = layout.groups.windows(2).map(|w| (w[1] - w[0]) as usize * layout.dim).max().unwrap_or(0);
    let trips = layout.robots.div_ceil(64) * (layout.widest_row() + capacity.div_ceil(layout.robots.max(1)) + 12)
        + groups.div_ceil(64) * widest_group * (widest_group + 2)
        + 64;
    (TRIPS_PER_DISPATCH / trips).clamp(1, 64) as u32
}

/// A collision leaf's cutoff as the shaders take it: `(end, width)` in `z`, width 0 for none.
fn taper<T: GpuReal>(c: &Collision) -> (T, T) {
    c.taper.map_or((T::zero(), T::zero()), |t| (T::of(t.end), T::of(t.width)))
}

impl<T: GpuReal> From<&Pair> for PairLeaf<T> {
    fn from(p: &Pair) -> Self {
        let base = PairLeaf { i: p.i, j: p.j, scale: T::of(p.scale), offset: T::of(p.offset), ..Zeroable::zeroed() };
        match p.kind {
            PairKind::Collision(c) => {
                let (taper_end, taper_width) = taper(&c);
                PairLeaf {
                    kind: PAIR_COLLISION,
                    alpha: T::of(c.alpha),
                    eta: T::of(c.eta),
                    epsilon: T::of(c.epsilon),
                    closing: T::of(c.closing),
                    gyroscopic: T::of(c.gyroscopic),
                    taper_end,
                    taper_width,
                    horizon: T::of(c.anticipation.map_or(0.0, |a| a.horizon)),
                    reach: T::of(c.anticipation.map_or(0.0, |a| a.reach)),
                    knee6: T::of(c.knee6()),
                    ..base
                }
            }
            PairKind::DistanceA(a) => {
                PairLeaf { kind: PAIR_DISTANCE_A, c: T::of(a.c), alpha: T::of(a.alpha), eta: T::of(a.eta), ..base }
            }
            PairKind::DistanceB(b) => PairLeaf {
                kind: PAIR_DISTANCE_B,
                energy: (b.energy == Energy::Squared) as u32,
                c: T::of(b.c),
                alpha: T::of(b.alpha),
                eta: T::of(b.eta),
                length: T::of(b.length),
                ..base
            },
        }
    }
}

/// The unary leaves of a layout in `dim` dimensions as the shaders take them: one entry per
/// leaf, the distinct parameter sets in order of first use, and each leaf's centre (`[U][d]`).
pub fn unary_tables<T: GpuReal>(unaries: &[Unary], dim: usize) -> (Vec<UnaryEntry>, Vec<UnaryParams<T>>, Vec<T>) {
    let mut table: Vec<UnaryParams<T>> = Vec::new();
    let mut index: std::collections::HashMap<Vec<u8>, u32> = std::collections::HashMap::new();
    let entries = unaries
        .iter()
        .map(|u| {
            let params = UnaryParams::from(u);
            let key = bytemuck::bytes_of(&params).to_vec();
            let params = *index.entry(key).or_insert_with(|| {
                table.push(params);
                table.len() as u32 - 1
            });
            UnaryEntry { robot: u.robot, params }
        })
        .collect();
    let centers = unaries.iter().flat_map(|u| u.center[..dim].iter().map(|&c| T::of(c))).collect();
    (entries, table, centers)
}

impl<T: GpuReal> From<&Unary> for UnaryParams<T> {
    fn from(u: &Unary) -> Self {
        let mut leaf = UnaryParams { group: NO_GROUP, radius: T::of(u.radius), ..Zeroable::zeroed() };
        match u.kind {
            UnaryKind::GoalA { leaf: g, knots, knot_count } => {
                (leaf.kind, leaf.w_u, leaf.w_l, leaf.sigma) =
                    (UNARY_GOAL_A, T::of(g.w_u), T::of(g.w_l), T::of(g.sigma));
                (leaf.beta, leaf.alpha, leaf.eta) = (T::of(g.beta), T::of(g.alpha), T::of(g.eta));
                // The layout counts floats, the shader knots of three floats each.
                (leaf.knots, leaf.knot_count) = (knots / 3, knot_count / 3);
            }
            UnaryKind::GoalB(g) => {
                (leaf.kind, leaf.c, leaf.alpha, leaf.eta) = (UNARY_GOAL_B, T::of(g.c), T::of(g.alpha), T::of(g.eta))
            }
            UnaryKind::Damper(d) => (leaf.kind, leaf.c, leaf.eta) = (UNARY_DAMPER, T::of(d.c), T::of(d.eta)),
            UnaryKind::Obstacle(c) => {
                (leaf.kind, leaf.alpha, leaf.eta, leaf.epsilon) =
                    (UNARY_OBSTACLE, T::of(c.alpha), T::of(c.eta), T::of(c.epsilon));
                (leaf.taper_end, leaf.taper_width) = taper(&c);
                leaf.closing = T::of(c.closing);
            }
        }
        match u.goal {
            GoalPath::None | GoalPath::Fixed => leaf.goal = GOAL_FIXED,
            GoalPath::Circle { omega, phase } => {
                (leaf.goal, leaf.omega, leaf.phase) = (GOAL_CIRCLE, T::of(omega), T::of(phase))
            }
            GoalPath::Cycle { start, len, tolerance, group } => {
                (leaf.goal, leaf.cycle_start, leaf.cycle_len) = (GOAL_CYCLE, start, len);
                (leaf.tolerance, leaf.group) = (T::of(tolerance), group);
            }
        }
        leaf
    }
}
