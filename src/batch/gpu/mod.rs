//! The batched pipeline on the GPU: buffers and pipelines created once for a layout and
//! reused for every evaluation and step; a run of many steps is one stream of dispatches with
//! no readback in between. It computes in `f32` or, on adapters with float64, in `f64`
//! ([`Precision`]); its CPU twin is the CPU pipeline in the same scalar (`batch::cpu`).

mod precision;
mod search;
mod tables;

pub use precision::GpuReal;
pub use search::GpuSearch;
pub use tables::*;

use super::backend::{BatchBackend, CgReport, CopyReport, ROBOT_RMP, SLOT};
use super::layout::BatchLayout;
use super::params::{Clock, RunParams};
use super::schedule::Pass;
use crate::error::{Error, Result};
use crate::gpu::{read_back, storage_buffer, uniform_buffer, Gpu};
use crate::real::Precision;
use crate::sim::{Backend, Integrator};

use super::{shader_source, LANCZOS_ROUNDS, STAGES};

/// How many threads a kernel runs.
#[derive(Clone, Copy)]
enum Threads {
    Slots,
    Robots,
    Goals,
    /// One workgroup per batch copy.
    Copies,
    /// One thread per copy and preconditioner group.
    Groups,
    /// One workgroup per 64 robots of one copy (none spans two).
    RobotsByCopy,
    /// A segment of [`copy_lanes`] threads per copy, as many in a workgroup as fit.
    CopySegments,
    /// A segment of [`copy_lanes`] threads per copy, or per 64 robots of one.
    RobotSegments,
    /// The neighbour search's own grid.
    Grid([u32; 3]),
}

/// How often a kernel runs in its pass.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Repeat {
    Once,
    /// Once per slice of a centralized solve's rounds (`rounds` in cg.wgsl).
    Rounds,
    /// Once per correction of a refined solve.
    PerCorrection,
    /// Once per slice of rounds of each correction.
    RoundsPerCorrection,
}

/// One entry point with its bind group.
struct Kernel {
    pipeline: wgpu::ComputePipeline,
    bind_group: wgpu::BindGroup,
    /// Its stage in [`STAGES`] (none for the neighbour search's).
    stage: Option<usize>,
    threads: Threads,
    repeat: Repeat,
}

/// A shader module with its pipeline layout, its bind group layout and the bind group of its
/// buffers.
struct Stage {
    module: wgpu::ShaderModule,
    pipeline_layout: wgpu::PipelineLayout,
    bind_layout: wgpu::BindGroupLayout,
    group: wgpu::BindGroup,
}

/// How a float32 pipeline's centralized solve is refined (SPEC §4.1).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Refinement {
    /// Solved once in the pipeline's scalar (float64 pipelines; float32 where neither below
    /// is available).
    None,
    /// Answer and residual in float64 (adapters with `SHADER_F64`).
    Float64,
    /// Answer and residual in double-single, pairs of f32 (adapters without float64 whose
    /// arithmetic passes [`double_single_works`]).
    DoubleSingle,
}

/// Whether double-single arithmetic works on `gpu`: `two_sum` and `two_product` of
/// `shaders/wide_ds.wgsl` run on the adapter must give the exact rounding errors of f32 sums
/// and products (computed exactly in f64: a 24 by 24-bit product fits in 53 bits), and `wide_add`,
/// `wide_mul` and `wide_sqrt` must agree with f64 to 2⁻⁴⁴, over a spread of mantissas and
/// exponents. False where the driver reorders, fuses or simplifies what Knuth's and Dekker's
/// algorithms rely on in spite of `opaque` (llvmpipe reassociates plain sums: `(a + b) − a`
/// gives `b`).
pub fn double_single_works(gpu: &Gpu) -> Result<bool> {
    double_single_works_in(gpu, WIDE_DS)
}

/// The double-single scalar's WGSL (`shaders/wide_ds.wgsl`).
pub const WIDE_DS: &str = include_str!("../../../shaders/wide_ds.wgsl");

/// [`double_single_works`] for the double-single functions in `wide_ds` (the shipped ones are
/// [`WIDE_DS`]; tests pass broken variants to see the check refuse them).
pub fn double_single_works_in(gpu: &Gpu, wide_ds: &str) -> Result<bool> {
    let source = format!(
        "{}\n{}\n{}",
        <f32 as GpuReal>::PRELUDE,
        wide_ds,
        "@group(0) @binding(0) var<storage, read_write> v: array<f32>; // 14 per case, then 1
        fn runtime_one() -> f32 { return v[arrayLength(&v) - 1u]; }
        @compute @workgroup_size(1) fn main() {
            for (var k = 0u; k < arrayLength(&v) / 14u; k++) {
                let o = 14u * k;
                let a = vec2<f32>(v[o], v[o + 1u]);
                let b = vec2<f32>(v[o + 2u], v[o + 3u]);
                let p = two_product(a.x, b.x);
                let s = two_sum(a.x, b.x);
                let root = wide_sqrt(select(a, -a, a.x < 0.0));
                let results = array<vec2<f32>, 5>(p, s, wide_add(a, b), wide_mul(a, b), root);
                for (var j = 0u; j < 5u; j++) {
                    v[o + 4u + 2u * j] = results[j].x;
                    v[o + 5u + 2u * j] = results[j].y;
                }
            }
        }"
    );
    // Double-singles from a fixed linear congruential sequence: hi with exponents from 2⁻²⁰ to
    // 2²⁰, lo at most half an ulp of hi.
    let mut state = 0x2545_f491u32;
    let mut next = || {
        state = state.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
        let hi = (1.0 + (state >> 8) as f32 / (1u32 << 24) as f32) * 2f32.powi((state % 41) as i32 - 20);
        let hi = if state & 1 == 0 { hi } else { -hi };
        state = state.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
        (hi, hi * f32::EPSILON * 0.5 * ((state >> 8) as f32 / (1u32 << 24) as f32 - 0.5))
    };
    let cases: Vec<((f32, f32), (f32, f32))> = (0..256).map(|_| (next(), next())).collect();
    let mut input: Vec<f32> =
        cases.iter().flat_map(|&((a, a_lo), (b, b_lo))| [&[a, a_lo, b, b_lo][..], &[0.0; 10]].concat()).collect();
    input.push(1.0);
    let output = gpu.run_once(&source, &input)?;
    let wide = |hi: f32, lo: f32| hi as f64 + lo as f64;
    Ok(cases.iter().zip(output.chunks_exact(14)).all(|(&((a, a_lo), (b, b_lo)), got)| {
        let (p, s) = (a * b, a + b);
        let exact_product = got[4] == p && got[5] as f64 == a as f64 * b as f64 - p as f64;
        // The sum's error is `small − (s − big)`: `s − big` is exact in f64 (their exponents
        // are within one), and so is the difference, whose exact value is an f32.
        let (big, small) = if a.abs() >= b.abs() { (a, b) } else { (b, a) };
        let exact_sum = got[6] == s && got[7] as f64 == small as f64 - (s as f64 - big as f64);
        let (x, y) = (wide(a, a_lo), wide(b, b_lo));
        let close = |got: f64, want: f64, scale: f64| (got - want).abs() <= 2f64.powi(-44) * scale;
        let add = close(wide(got[8], got[9]), x + y, x.abs() + y.abs());
        let mul = close(wide(got[10], got[11]), x * y, (x * y).abs());
        let root = close(wide(got[12], got[13]), x.abs().sqrt(), x.abs().sqrt());
        exact_product && exact_sum && add && mul && root
    }))
}

impl Refinement {
    /// The refinement's stage, if any.
    fn stage(self) -> Option<usize> {
        match self {
            Refinement::None => None,
            Refinement::Float64 => Some(CG_REFINE),
            Refinement::DoubleSingle => Some(CG_REFINE_DS),
        }
    }
}

/// The stage index, entry point, thread layout and repetition of each kernel of `pass`. A
/// centralized solve spans `begin`, repeated `rounds` and `end`; refined, `refine_begin`, then
/// per correction `correction_begin`, repeated `rounds` and `correction_end`, then
/// `refine_end`.
fn kernels_of(pass: Pass, refinement: Refinement) -> Vec<(usize, &'static str, Threads, Repeat)> {
    use Pass::*;
    let once = |stage, entry, threads| vec![(stage, entry, threads, Repeat::Once)];
    if let (CgSolve, Some(stage)) = (pass, refinement.stage()) {
        return vec![
            (stage, "factor", Threads::Groups, Repeat::Once),
            (stage, "refine_begin", Threads::Copies, Repeat::Once),
            (stage, "correction_begin", Threads::Copies, Repeat::PerCorrection),
            (stage, "rounds", Threads::Copies, Repeat::RoundsPerCorrection),
            (stage, "correction_end", Threads::Copies, Repeat::PerCorrection),
            (stage, "refine_end", Threads::Copies, Repeat::Once),
        ];
    }
    match pass {
        Evaluate => once(0, "main", Threads::Slots),
        Reduce => once(1, "main", Threads::Robots),
        Resolve => once(2, "main", Threads::Robots),
        Euler => once(3, "euler", Threads::Robots),
        Rk4Begin => once(3, "rk4_begin", Threads::Robots),
        Rk4K1 => once(3, "rk4_k1", Threads::Robots),
        Rk4K2 => once(3, "rk4_k2", Threads::Robots),
        Rk4K3 => once(3, "rk4_k3", Threads::Robots),
        Rk4Finish => once(3, "rk4_finish", Threads::Robots),
        GoalsArrived => once(3, "goals_arrived", Threads::Goals),
        GoalsAdvance => once(3, "goals_advance", Threads::Goals),
        CgSolve => vec![
            (4, "factor", Threads::Groups, Repeat::Once),
            (4, "begin", Threads::Copies, Repeat::Once),
            (4, "rounds", Threads::Copies, Repeat::Rounds),
            (4, "end", Threads::Copies, Repeat::Once),
        ],
        Observe => once(5, "observe", Threads::CopySegments),
        ObserveJerk => once(5, "observe_jerk", Threads::RobotSegments),
        Monitor => once(5, "monitor", Threads::CopySegments),
    }
}

/// An entry point of a stage with its threads.
type StageKernel = (&'static str, Threads);

/// The kernels of a neighbour collision around `pass`'s own: whether it needs the lists of
/// the current positions (the search runs first where the robots have moved since the last),
/// and the kernels of its stage ([`NEIGHBOUR_PAIRS`]) that run before `pass`'s.
fn neighbour_kernels_of(pass: Pass) -> (bool, &'static [StageKernel]) {
    match pass {
        Pass::Reduce => (true, &[]),
        Pass::Observe => (true, &[("observe_robots", Threads::RobotsByCopy)]),
        _ => (false, &[]),
    }
}

/// The share of its room a copy's neighbour lists may fill before the room grows.
const ROOM_FILLED: f64 = 0.85;

/// The centralized solve's stage.
const CG: usize = 4;
/// The stage that refines a float32 solve in float64.
const CG_REFINE: usize = 6;
/// The stage that refines a float32 solve in double-single.
const CG_REFINE_DS: usize = 7;
/// The neighbour collision's stage (`shaders/neighbour_pairs.wgsl`).
const NEIGHBOUR_PAIRS: usize = 8;

/// The passes in the order of [`GpuBatch`]'s kernels.
const KERNEL_PASSES: [Pass; 15] = [
    Pass::Evaluate,
    Pass::Reduce,
    Pass::Resolve,
    Pass::Euler,
    Pass::Rk4Begin,
    Pass::Rk4K1,
    Pass::Rk4K2,
    Pass::Rk4K3,
    Pass::Rk4Finish,
    Pass::GoalsArrived,
    Pass::GoalsAdvance,
    Pass::CgSolve,
    Pass::Observe,
    Pass::ObserveJerk,
    Pass::Monitor,
];

/// Bytes of a copy's refinement state (`Refinement` in `shaders/cg_refine.wgsl`: four wide
/// scalars of 8 bytes and four `u32`s; checked against naga in `tests/gpu.rs`).
pub const REFINEMENT_BYTES: usize = 48;

/// Dispatches one submission holds at most (a run's steps are cut into submissions of at most
/// 64 steps, fewer where a step has many).
const DISPATCHES_PER_SUBMISSION: usize = 4096;

/// How a shader binds a buffer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Access {
    /// `var<uniform>`.
    Uniform,
    /// `var<storage, read>`.
    Read,
    /// `var<storage, read_write>`.
    Write,
}

/// The centralized solve's bindings (cg.wgsl), then `extra` ones of its entry point.
macro_rules! cg_bindings {
    ($($extra:expr),*) => {
        &[
            ("params", Uniform),
            ("pairs", Read),
            ("offsets", Read),
            ("entries", Read),
            ("slots", Read),
            ("rmps", Read),
            ("accelerations", Write),
            ("vectors", Write),
            ("scalars", Write),
            ("singular", Write),
            ("coefficients", Write),
            ("grouping", Read),
            ("factors", Write),
            ("positions", Read),
            ("velocities", Read),
            ("lists", Read),
            ("list_starts", Read),
            $($extra),*
        ]
    };
}

/// Each stage's bindings (in [`STAGES`] order) by the WGSL variable's name, in `@binding`
/// order; a test checks them against the shaders with naga.
pub const STAGE_BINDINGS: [&[(&str, Access)]; 9] = {
    use Access::*;
    [
        &[
            ("params", Uniform),
            ("pairs", Read),
            ("positions", Read),
            ("velocities", Read),
            ("slots", Write),
            ("clock", Read),
            ("energies", Write),
        ],
        &[
            ("params", Uniform),
            ("offsets", Read),
            ("entries", Read),
            ("slots", Read),
            ("rmps", Write),
            ("clock", Read),
            ("pairs", Read),
            ("unaries", Read),
            ("unary_params", Read),
            ("cycle_points", Read),
            ("cycle_current", Read),
            ("knots", Read),
            ("positions", Read),
            ("velocities", Read),
            ("lists", Read),
            ("list_starts", Read),
            ("energies", Write),
            ("unary_centers", Read),
        ],
        &[("params", Uniform), ("rmps", Read), ("accelerations", Write), ("singular", Write)],
        &[
            ("params", Uniform),
            ("clock", Write),
            ("positions", Write),
            ("velocities", Write),
            ("accelerations", Read),
            ("start", Write),
            ("sums", Write),
            ("limited", Write),
            ("unaries", Read),
            ("cycle_points", Read),
            ("cycle_current", Write),
            ("arrived", Write),
            ("advances", Write),
            ("unary_params", Read),
            ("unary_centers", Read),
        ],
        cg_bindings!(),
        &[
            ("params", Uniform),
            ("clock", Read),
            ("pairs", Read),
            ("unaries", Read),
            ("positions", Read),
            ("accelerations", Read),
            ("run", Write),
            ("collided", Write),
            ("previous", Write),
            ("jerk", Write),
            ("energies", Read),
            ("monitors", Write),
            ("closest", Read),
            ("counted", Read),
            ("unary_params", Read),
            ("unary_centers", Read),
        ],
        cg_bindings!(("refined", Write), ("refinement", Write)),
        cg_bindings!(("refined", Write), ("refinement", Write)),
        &[
            ("params", Uniform),
            ("pairs", Read),
            ("positions", Read),
            ("velocities", Read),
            ("lists", Read),
            ("list_starts", Read),
            ("closest", Write),
            ("counted", Write),
            ("partners", Write),
        ],
    ]
};

/// The device buffers of a layout, each created once. Sticky flags (`singular`, `limited`,
/// `collided`) are bit sets, a bit per robot or leaf, raised with `atomicOr`.
struct Buffers {
    params: wgpu::Buffer,
    clock: wgpu::Buffer,
    pairs: wgpu::Buffer,
    unaries: wgpu::Buffer,
    unary_params: wgpu::Buffer,
    unary_centers: wgpu::Buffer,
    cycle_points: wgpu::Buffer,
    cycle_current: wgpu::Buffer,
    offsets: wgpu::Buffer,
    entries: wgpu::Buffer,
    positions: wgpu::Buffer,
    velocities: wgpu::Buffer,
    slots: wgpu::Buffer,
    rmps: wgpu::Buffer,
    accelerations: wgpu::Buffer,
    singular: wgpu::Buffer,
    start: wgpu::Buffer,
    sums: wgpu::Buffer,
    limited: wgpu::Buffer,
    arrived: wgpu::Buffer,
    advances: wgpu::Buffer,
    run: wgpu::Buffer,
    collided: wgpu::Buffer,
    previous: wgpu::Buffer,
    jerk: wgpu::Buffer,
    vectors: wgpu::Buffer,
    refined: wgpu::Buffer,
    refinement: wgpu::Buffer,
    scalars: wgpu::Buffer,
    coefficients: wgpu::Buffer,
    grouping: wgpu::Buffer,
    factors: wgpu::Buffer,
    knots: wgpu::Buffer,
    energies: wgpu::Buffer,
    monitors: wgpu::Buffer,
    /// The neighbour search, with a neighbour collision.
    search: Option<GpuSearch>,
    /// A word bound as the lists and list starts without a search (`named` gives the search's
    /// own with one).
    no_lists: wgpu::Buffer,
    /// Per copy and workgroup of 64 robots: the closest neighbour pair, and the most and total
    /// pairs within the cutoff, at the last observation.
    closest: wgpu::Buffer,
    counted: wgpu::Buffer,
    /// Per robot: the partners inside the safety distance so far (`PARTNERS` in
    /// `shaders/neighbour_pairs.wgsl`), and whether there were more.
    partners: wgpu::Buffer,
}

/// Which entries of a robot RMP's flat form ([`ROBOT_RMP`]: `f (3)`, then `M` as `xx, xy, xz,
/// yy, yz, zz`) the device keeps, in order, in `dim` dimensions: 2-D drops the third axis
/// (twin: `rmp_stride` in `shaders/common.wgsl`).
fn rmp_entries(dim: usize) -> &'static [usize] {
    match dim {
        2 => &[0, 1, 3, 4, 6],
        _ => &[0, 1, 2, 3, 4, 5, 6, 7, 8],
    }
}

/// Partners inside the safety distance a robot's record holds (twin: `PARTNERS` in
/// `shaders/neighbour_pairs.wgsl`).
const PARTNERS: usize = 4;
/// An empty partner entry.
const NO_PARTNER: u32 = u32::MAX;

impl Buffers {
    /// The buffers of `layout` for `run`, with neighbour lists of `capacity`; an error where the
    /// search's would not fit the adapter's bindings.
    fn new<T: GpuReal>(
        gpu: &Gpu,
        layout: &BatchLayout,
        run: &RunParams,
        capacity: usize,
        scope: Scope,
    ) -> Result<Self> {
        let device = &gpu.device;
        let (slot_count, robot_count) = (layout.batch * layout.pairs.len(), layout.batch * layout.robots);
        let leaf_count = layout.batch * layout.leaves_per_copy();
        // Goals that cycle have a point, an arrival flag and a count of advances; other goals
        // none (a word stands in for each buffer).
        let goal_count = cycling_goals(layout).max(1);
        let state = robot_count * layout.dim;
        // The centralized solve's state-sized vectors (none for a forest-only pipeline).
        let solved = if scope.centralized { state } else { 0 };
        // The centralized solve's preconditioner (none for a forest-only pipeline).
        let grouping =
            if scope.centralized { [&layout.groups[..], &layout.factor_offsets].concat() } else { Vec::new() };
        let factor_count =
            layout.batch * *layout.factor_offsets.last().unwrap_or(&0) as usize * scope.centralized as usize;
        // RK4's start and sums (none for an Euler-only pipeline).
        let staged = if scope.rk4 { state } else { 0 };
        // Each leaf table's pairs, then its neighbour collision's leaf, stored once.
        let copies = 0..layout.leaf_copies();
        let pairs: Vec<PairLeaf<T>> = copies
            .clone()
            .flat_map(|b| layout.pairs_of(b).iter().copied().chain(layout.neighbour_pair_of(b, 0, 0)))
            .map(|p| PairLeaf::from(&p))
            .collect();
        let neighbour_robots = if layout.neighbours.is_some() { robot_count } else { 0 };
        let workgroups = layout.batch * robot_workgroups(layout);
        let reals = |flat: &[f64]| flat.iter().map(|&v| T::of(v)).collect::<Vec<T>>();
        let positions = storage_buffer(device, "positions", &reals(&layout.to_soa(&layout.positions)));
        let search = match layout.neighbours {
            None => None,
            Some(nc) => Some(GpuSearch::on::<T>(
                gpu,
                positions.clone(),
                layout.dim,
                layout.robots,
                layout.batch,
                nc.cutoff(),
                capacity,
            )?),
        };
        let mut partners = vec![NO_PARTNER; neighbour_robots * (PARTNERS + 1)];
        partners.iter_mut().skip(PARTNERS).step_by(PARTNERS + 1).for_each(|more| *more = 0);
        let all_unaries: Vec<_> = copies.flat_map(|b| layout.unaries_of(b).iter().copied()).collect();
        let (unaries, unary_params, unary_centers) = unary_tables::<T>(&all_unaries, layout.dim);
        let cycle_points: Vec<T> = layout.cycle_points.iter().flat_map(|p| p.map(T::of)).collect();
        let zeros = |n: usize| vec![T::zero(); n];
        Ok(Self {
            params: uniform_buffer(device, "params", &Params::<T>::new(layout, run, capacity)),
            clock: storage_buffer(device, "clock", &[Clock::default()]),
            pairs: storage_buffer(device, "pair leaves", &pairs),
            unaries: storage_buffer(device, "unary leaves", &unaries),
            unary_params: storage_buffer(device, "unary parameters", &unary_params),
            unary_centers: storage_buffer(device, "unary centres", &unary_centers),
            cycle_points: storage_buffer(device, "cycle points", &cycle_points),
            cycle_current: storage_buffer(
                device,
                "cycle current",
                &layout.cycle_current[..goal_count.min(layout.cycle_current.len())],
            ),
            offsets: storage_buffer(device, "CSR offsets", &layout.offsets),
            entries: storage_buffer(device, "CSR entries", &layout.entries),
            positions,
            velocities: storage_buffer(device, "velocities", &reals(&layout.to_soa(&layout.velocities))),
            slots: storage_buffer(device, "leaf slots", &zeros(slot_count * SLOT)),
            rmps: storage_buffer(device, "robot RMPs", &zeros(robot_count * rmp_entries(layout.dim).len())),
            accelerations: storage_buffer(device, "accelerations", &zeros(state)),
            singular: storage_buffer(device, "singular flags", &vec![0u32; robot_count.div_ceil(32)]),
            start: storage_buffer(device, "RK4 start", &zeros(2 * staged)),
            sums: storage_buffer(device, "RK4 sums", &zeros(2 * staged)),
            limited: storage_buffer(device, "limit flags", &vec![0u32; robot_count.div_ceil(32)]),
            arrived: storage_buffer(device, "arrived flags", &vec![0u32; goal_count]),
            advances: storage_buffer(device, "goal advances", &vec![0u32; goal_count]),
            run: storage_buffer(device, "run metrics", &vec![RunMetrics::<T>::default(); layout.batch]),
            collided: storage_buffer(device, "collided flags", &vec![0u32; leaf_count.div_ceil(32)]),
            previous: storage_buffer(device, "previous accelerations", &zeros(state)),
            jerk: storage_buffer(device, "jerk", &zeros(workgroups)),
            vectors: storage_buffer(device, "CG vectors", &zeros(5 * solved)),
            // Either wide scalar (f64, or a pair of f32) takes 8 bytes.
            refined: storage_buffer(device, "refined answer and residual", &vec![0.0f64; 2 * solved]),
            refinement: storage_buffer(device, "refinement state", &vec![0u8; REFINEMENT_BYTES * layout.batch]),
            scalars: storage_buffer(device, "CG scalars", &vec![CgScalars::<T>::default(); layout.batch]),
            coefficients: storage_buffer(
                device,
                "Lanczos coefficients",
                &zeros(2 * LANCZOS_ROUNDS * layout.batch * scope.centralized as usize),
            ),
            grouping: storage_buffer(device, "preconditioner groups", &grouping),
            factors: storage_buffer(device, "preconditioner factors", &zeros(factor_count)),
            knots: storage_buffer(device, "bump knots", &reals(&layout.bump_knots)),
            energies: storage_buffer(device, "leaf energies", &zeros(slot_count + robot_count)),
            monitors: storage_buffer(device, "monitors", &vec![Monitor::<T>::default(); layout.batch]),
            no_lists: storage_buffer(device, "no neighbours", &[0u32]),
            search,
            closest: storage_buffer(device, "closest neighbours", &zeros(workgroups)),
            counted: storage_buffer(device, "neighbours counted", &vec![0u32; 2 * workgroups]),
            partners: storage_buffer(device, "collided partners", &partners),
        })
    }

    /// The buffer a shader names `name`.
    fn named(&self, name: &str) -> &wgpu::Buffer {
        match name {
            "params" => &self.params,
            "clock" => &self.clock,
            "pairs" => &self.pairs,
            "unaries" => &self.unaries,
            "unary_params" => &self.unary_params,
            "unary_centers" => &self.unary_centers,
            "cycle_points" => &self.cycle_points,
            "cycle_current" => &self.cycle_current,
            "offsets" => &self.offsets,
            "entries" => &self.entries,
            "positions" => &self.positions,
            "velocities" => &self.velocities,
            "slots" => &self.slots,
            "rmps" => &self.rmps,
            "accelerations" => &self.accelerations,
            "singular" => &self.singular,
            "start" => &self.start,
            "sums" => &self.sums,
            "limited" => &self.limited,
            "arrived" => &self.arrived,
            "advances" => &self.advances,
            "run" => &self.run,
            "collided" => &self.collided,
            "previous" => &self.previous,
            "jerk" => &self.jerk,
            "vectors" => &self.vectors,
            "refined" => &self.refined,
            "refinement" => &self.refinement,
            "scalars" => &self.scalars,
            "coefficients" => &self.coefficients,
            "grouping" => &self.grouping,
            "factors" => &self.factors,
            "knots" => &self.knots,
            "energies" => &self.energies,
            "monitors" => &self.monitors,
            "lists" => self.search.as_ref().map_or(&self.no_lists, |s| s.lists()),
            "list_starts" => self.search.as_ref().map_or(&self.no_lists, |s| s.list_starts()),
            "closest" => &self.closest,
            "counted" => &self.counted,
            "partners" => &self.partners,
            other => unreachable!("no buffer is bound as `{other}`"),
        }
    }

    /// Stage `index`'s buffers in `@binding` order.
    fn bindings(&self, index: usize) -> Vec<(&wgpu::Buffer, Access)> {
        STAGE_BINDINGS[index].iter().map(|&(name, access)| (self.named(name), access)).collect()
    }

    /// The first bound buffer (by its shaders' name) larger than `limit` bytes, and its size.
    fn oversized(&self, limit: u64) -> Option<(&'static str, u64)> {
        let names = STAGE_BINDINGS.iter().flat_map(|s| s.iter()).filter(|(_, access)| *access != Access::Uniform);
        names.map(|&(name, _)| (name, self.named(name).size())).find(|&(_, bytes)| bytes > limit)
    }

    /// Bytes of every buffer, each counted once (the search's lists and counts among its own).
    fn bytes(&self) -> usize {
        let mut names: Vec<&str> = STAGE_BINDINGS.iter().flat_map(|s| s.iter().map(|(n, _)| *n)).collect();
        names.retain(|n| self.search.is_none() || !matches!(*n, "lists" | "list_starts"));
        names.sort_unstable();
        names.dedup();
        let search = self.search.as_ref().map_or(0, |s| s.bytes());
        names.iter().map(|n| self.named(n).size() as usize).sum::<usize>() + search
    }
}

impl Stage {
    /// The compute pipeline of entry point `entry`.
    fn pipeline(&self, device: &wgpu::Device, entry: &str) -> wgpu::ComputePipeline {
        device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some(entry),
            layout: Some(&self.pipeline_layout),
            module: &self.module,
            entry_point: Some(entry),
            compilation_options: Default::default(),
            cache: None,
        })
    }
}

/// One stage's shader module (in the scalar `T`) and layouts, with its bind group.
fn stage<T: GpuReal>(device: &wgpu::Device, index: usize, bindings: &[(&wgpu::Buffer, Access)]) -> Stage {
    module_with(device, STAGES[index].0, shader_source::<T>(index), bindings)
}

/// The bind group of `buffers` (in `@binding` order) for `layout`.
fn bind_group(
    device: &wgpu::Device,
    name: &str,
    layout: &wgpu::BindGroupLayout,
    buffers: &[&wgpu::Buffer],
) -> wgpu::BindGroup {
    let entries: Vec<wgpu::BindGroupEntry> = buffers
        .iter()
        .enumerate()
        .map(|(b, buffer)| wgpu::BindGroupEntry { binding: b as u32, resource: buffer.as_entire_binding() })
        .collect();
    device.create_bind_group(&wgpu::BindGroupDescriptor { label: Some(name), layout, entries: &entries })
}

/// The shader module `name` of WGSL `source`, with layouts and a bind group for `bindings` in
/// `@binding` order (every entry point of the module may use any of them).
fn module_with(device: &wgpu::Device, name: &str, source: String, bindings: &[(&wgpu::Buffer, Access)]) -> Stage {
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(name),
        source: wgpu::ShaderSource::Wgsl(source.into()),
    });
    let ty = |access: Access| match access {
        Access::Uniform => wgpu::BufferBindingType::Uniform,
        Access::Read => wgpu::BufferBindingType::Storage { read_only: true },
        Access::Write => wgpu::BufferBindingType::Storage { read_only: false },
    };
    let entries: Vec<wgpu::BindGroupLayoutEntry> = bindings
        .iter()
        .enumerate()
        .map(|(b, (_, access))| wgpu::BindGroupLayoutEntry {
            binding: b as u32,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::Buffer { ty: ty(*access), has_dynamic_offset: false, min_binding_size: None },
            count: None,
        })
        .collect();
    let bind_layout =
        device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor { label: Some(name), entries: &entries });
    let buffers: Vec<&wgpu::Buffer> = bindings.iter().map(|(buffer, _)| *buffer).collect();
    let group = bind_group(device, name, &bind_layout, &buffers);
    let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some(name),
        bind_group_layouts: &[Some(&bind_layout)],
        immediate_size: 0,
    });
    Stage { module, pipeline_layout, bind_layout, group }
}

/// The batched pipeline on a GPU in the scalar `T`, for one [`BatchLayout`].
pub struct GpuBatch<T> {
    gpu: Gpu,
    layout: BatchLayout,
    run: RunParams,
    buffers: Buffers,
    /// The stages built, in [`STAGES`] order.
    stages: Vec<Option<Stage>>,
    /// Each pass's kernels, in [`KERNEL_PASSES`] order.
    kernels: Vec<Vec<Kernel>>,
    /// The neighbour search's kernels (none without a neighbour collision).
    search_kernels: Vec<Kernel>,
    /// Whether the neighbour lists are those of the robots' current positions.
    searched: bool,
    /// What it can run (see [`GpuBatch::only`]).
    scope: Scope,
    /// Threads of each kind: slots, robots, cycling goals' unary leaves (all, or none without
    /// cycles), copies, copies × groups. A kernel with no threads is not dispatched.
    counts: [usize; 5],
    refinement: Refinement,
    /// Rounds one `rounds` dispatch runs ([`rounds_per_dispatch`], as `Params` has it).
    rounds_per_dispatch: usize,
    scalar: std::marker::PhantomData<T>,
}

/// `groups` workgroups as a grid of at most `max` per row (at least one).
fn grid(groups: usize, max: usize) -> (usize, usize) {
    let groups = groups.max(1);
    if groups <= max {
        (groups, 1)
    } else {
        (max, groups.div_ceil(max))
    }
}

/// The pairs `(i, j)`, `i < j`, of copy `b` (of `n` robots) that came inside the safety
/// distance, from each robot's record in `partners`; an error naming a robot that had more
/// partners than its record holds.
fn collided_partners(partners: &[u32], b: usize, n: usize) -> Result<Vec<(u32, u32)>> {
    let mut pairs = Vec::new();
    for (i, record) in partners.chunks_exact(PARTNERS + 1).skip(b * n).take(n).enumerate() {
        if record[PARTNERS] != 0 {
            return Err(Error::Gpu {
                message: format!(
                    "robot {i} of batch copy {b} came inside the safety distance of more than {PARTNERS} robots of higher index, more than the GPU backend records per robot: use {} to count its collisions",
                    crate::frontend::suggest("backend", "cpu")
                ),
            });
        }
        pairs.extend(record[..PARTNERS].iter().filter(|&&j| j != NO_PARTNER).map(|&j| (i as u32, j)));
    }
    pairs.sort_unstable();
    Ok(pairs)
}

/// Workgroups of 64 robots one copy of `layout` takes where no workgroup spans two copies
/// (twin: `robot_workgroups` in `shaders/common.wgsl`).
fn robot_workgroups(layout: &BatchLayout) -> usize {
    layout.robots.div_ceil(64)
}

/// The threads a copy's metrics take in a workgroup: its leaves or its robots, whichever are
/// more, rounded up to a power of two, at most 64 (twin: `copy_lanes` in shaders/common.wgsl).
fn copy_lanes(layout: &BatchLayout) -> usize {
    layout.leaves_per_copy().max(layout.robots).clamp(1, 64).next_power_of_two()
}

/// The unary leaves of all copies of `layout` whose goals cycle, as the goal kernels count
/// them: every unary leaf where some goal cycles, none otherwise.
fn cycling_goals(layout: &BatchLayout) -> usize {
    if layout.has_cycles() {
        layout.batch * layout.unaries.len()
    } else {
        0
    }
}

/// Opens the pipeline for `layout` in `precision` on `gpu`; float64 on an adapter without it
/// is an error that says so.
pub fn open(gpu: &Gpu, layout: BatchLayout, precision: Precision) -> Result<Box<dyn BatchBackend>> {
    Ok(match precision {
        Precision::F32 => Box::new(GpuBatch::<f32>::new(gpu, layout)?),
        Precision::F64 => Box::new(GpuBatch::<f64>::new(gpu, layout)?),
    })
}

/// [`open`] for runs of `framework` with `integrator` only ([`GpuBatch::only`]).
pub fn open_for(
    gpu: &Gpu,
    layout: BatchLayout,
    precision: Precision,
    framework: crate::Framework,
    integrator: Integrator,
) -> Result<Box<dyn BatchBackend>> {
    Ok(match precision {
        Precision::F32 => Box::new(GpuBatch::<f32>::only(gpu, layout, framework, integrator)?),
        Precision::F64 => Box::new(GpuBatch::<f64>::only(gpu, layout, framework, integrator)?),
    })
}

/// What a pipeline can run; it leaves out the buffers and kernels of the rest.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Scope {
    /// The centralized solve (five state-sized vectors, the refinement's two, the preconditioner's
    /// groups and factors, the Lanczos coefficients, its kernels).
    centralized: bool,
    /// RK4 (the step's start and the stages' sums: four state-sized vectors).
    rk4: bool,
}

impl Scope {
    const ALL: Scope = Scope { centralized: true, rk4: true };
}

impl<T: GpuReal> GpuBatch<T> {
    /// Creates the buffers, pipelines and bind groups for `layout`. A buffer larger than the
    /// adapter's largest storage binding is an error that names it; so is `T = f64` on an
    /// adapter without float64.
    pub fn new(gpu: &Gpu, layout: BatchLayout) -> Result<Self> {
        Self::with_refinement(gpu, layout, Self::refinement_on(gpu)?)
    }

    /// The refinement of a centralized solve in `T` on `gpu`: float64 where it has float64,
    /// else double-single where it works, else none.
    fn refinement_on(gpu: &Gpu) -> Result<Refinement> {
        Ok(match T::PRECISION {
            Precision::F64 => Refinement::None,
            Precision::F32 if gpu.f64 => Refinement::Float64,
            Precision::F32 if double_single_works(gpu)? => Refinement::DoubleSingle,
            Precision::F32 => Refinement::None,
        })
    }

    /// [`GpuBatch::new`] with the centralized solve refined as `refinement` says (float32
    /// pipelines only; float64 refinement only where the adapter has float64).
    pub fn with_refinement(gpu: &Gpu, layout: BatchLayout, refinement: Refinement) -> Result<Self> {
        Self::build(gpu, layout, refinement, Scope::ALL)
    }

    /// A pipeline for runs of `framework` with `integrator` only. The RMP-forest's leaves out
    /// the centralized solve's buffers (five state-sized vectors, the refinement's two, the
    /// preconditioner's tables) and kernels; semi-implicit Euler's leaves out RK4's start and
    /// sums (four state-sized vectors). It refuses other runs.
    pub fn only(gpu: &Gpu, layout: BatchLayout, framework: crate::Framework, integrator: Integrator) -> Result<Self> {
        let scope =
            Scope { centralized: framework == crate::Framework::Centralized, rk4: integrator == Integrator::Rk4 };
        let refinement = if scope.centralized { Self::refinement_on(gpu)? } else { Refinement::None };
        Self::build(gpu, layout, refinement, scope)
    }

    fn build(gpu: &Gpu, layout: BatchLayout, refinement: Refinement, scope: Scope) -> Result<Self> {
        let centralized = scope.centralized;
        let unsupported = match refinement {
            Refinement::None => false,
            Refinement::Float64 => T::PRECISION == Precision::F64 || !gpu.f64,
            Refinement::DoubleSingle => T::PRECISION == Precision::F64,
        };
        if unsupported {
            return Err(Error::Gpu {
                message: format!("a {} pipeline on {} cannot refine in {refinement:?}", T::PRECISION, gpu.info.name),
            });
        }
        if T::PRECISION == Precision::F64 && !gpu.f64 {
            return Err(Error::Gpu {
                message: format!(
                    "{} has no float64 in shaders (wgpu's SHADER_F64): use {}, or {} for float64",
                    gpu.info.name,
                    crate::frontend::suggest("precision", "f32"),
                    crate::frontend::suggest("backend", "cpu")
                ),
            });
        }
        let width = std::mem::size_of::<T>();
        let device = &gpu.device;
        let (slot_count, robot_count) = (layout.batch * layout.pairs.len(), layout.batch * layout.robots);
        let limit = gpu.limits.max_storage_buffer_binding_size as usize;
        for (name, bytes) in [
            ("leaf slots", slot_count * SLOT * width),
            ("robot RMPs", robot_count * rmp_entries(layout.dim).len() * width),
            ("RK4 start states", 2 * robot_count * layout.dim * width * scope.rk4 as usize),
            ("CG vectors", 5 * robot_count * layout.dim * width * centralized as usize),
            (
                "preconditioner factors",
                layout.batch * *layout.factor_offsets.last().unwrap_or(&0) as usize * width * centralized as usize,
            ),
        ] {
            if bytes > limit {
                return Err(Error::Gpu {
                    message: format!("{name} need {bytes} bytes, more than the adapter's largest storage binding ({limit} bytes): use a smaller batch"),
                });
            }
        }
        let capacity = search::capacity(&layout, limit)?;
        let errors = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let run = RunParams::at(&layout, crate::Framework::Decentralized, 0.0);
        let buffers = Buffers::new::<T>(gpu, &layout, &run, capacity, scope)?;
        if let Some((name, bytes)) = buffers.oversized(limit as u64) {
            return Err(Error::Gpu {
                message: format!("the `{name}` buffer needs {bytes} bytes, more than the adapter's largest storage binding ({limit} bytes): use a smaller batch or swarm, or {}", crate::frontend::suggest("backend", "cpu")),
            });
        }
        // Only the refinement in use is built (the float64 one would not compile elsewhere),
        // the centralized solve's stages only for centralized runs, and the neighbour
        // collision's stage only with one.
        let stages: Vec<_> = (0..STAGES.len())
            .map(|k| {
                let unused = ((k == CG_REFINE || k == CG_REFINE_DS) && refinement.stage() != Some(k))
                    || (matches!(k, CG | CG_REFINE | CG_REFINE_DS) && !centralized)
                    || (k == NEIGHBOUR_PAIRS && buffers.search.is_none());
                (!unused).then(|| stage::<T>(device, k, &buffers.bindings(k)))
            })
            .collect();
        let kernel = |index: usize, entry: &str, threads, repeat| {
            let stage = stages[index].as_ref().expect("the kernel's stage is built");
            let pipeline = stage.pipeline(device, entry);
            Kernel { pipeline, bind_group: stage.group.clone(), stage: Some(index), threads, repeat }
        };
        let kernels = KERNEL_PASSES
            .iter()
            .map(|&pass| {
                let own = kernels_of(pass, refinement)
                    .into_iter()
                    .filter(|_| centralized || pass != Pass::CgSolve)
                    .map(|(index, entry, threads, repeat)| kernel(index, entry, threads, repeat));
                if buffers.search.is_none() {
                    return own.collect();
                }
                let before = neighbour_kernels_of(pass).1;
                let before =
                    before.iter().map(|&(entry, threads)| kernel(NEIGHBOUR_PAIRS, entry, threads, Repeat::Once));
                before.chain(own).collect()
            })
            .collect();
        let search_kernels = buffers.search.iter().flat_map(|s| &s.kernels);
        let search_kernels = search_kernels
            .map(|(pipeline, bind_group, grid)| Kernel {
                pipeline: pipeline.clone(),
                bind_group: bind_group.clone(),
                stage: None,
                threads: Threads::Grid(*grid),
                repeat: Repeat::Once,
            })
            .collect();
        if let Some(e) = pollster::block_on(errors.pop()) {
            return Err(Error::Gpu { message: format!("building the batched evaluator: {e}") });
        }
        let groups = layout.batch * (layout.groups.len() - 1);
        let counts = [slot_count, robot_count, cycling_goals(&layout), layout.batch, groups];
        Ok(Self {
            gpu: gpu.clone(),
            rounds_per_dispatch: rounds_per_dispatch(&layout, capacity) as usize,
            layout,
            run,
            buffers,
            stages,
            kernels,
            search_kernels,
            searched: false,
            scope,
            counts,
            refinement,
            scalar: std::marker::PhantomData,
        })
    }

    /// Dispatches `passes` back to back in one submission, each that needs the neighbour lists
    /// after a search where the robots have moved since the last.
    fn dispatch(&mut self, passes: &[Pass]) {
        let mut searched = self.searched;
        let mut encoder = self
            .gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("batched evaluator") });
        {
            let mut pass = encoder
                .begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("passes"), timestamp_writes: None });
            let max = self.gpu.limits.max_compute_workgroups_per_dimension.max(1) as usize;
            for &p in passes {
                let search = !searched && neighbour_kernels_of(p).0;
                let kernels = self.search_kernels.iter().filter(|_| search).chain(self.program(p));
                searched = (searched || search) && !p.moves_robots();
                for kernel in kernels {
                    let groups = match kernel.threads {
                        Threads::Slots => self.counts[0].div_ceil(64),
                        Threads::Robots => self.counts[1].div_ceil(64),
                        Threads::Goals => self.counts[2].div_ceil(64),
                        Threads::Copies => self.counts[3],
                        Threads::Groups => self.counts[4].div_ceil(64),
                        Threads::RobotsByCopy => self.layout.batch * robot_workgroups(&self.layout),
                        Threads::CopySegments => self.layout.batch.div_ceil(64 / copy_lanes(&self.layout)),
                        Threads::RobotSegments => {
                            (self.layout.batch * robot_workgroups(&self.layout)).div_ceil(64 / copy_lanes(&self.layout))
                        }
                        Threads::Grid(_) => 1,
                    };
                    if groups == 0 {
                        continue;
                    }
                    pass.set_pipeline(&kernel.pipeline);
                    pass.set_bind_group(0, &kernel.bind_group, &[]);
                    match kernel.threads {
                        Threads::Grid([x, y, z]) => pass.dispatch_workgroups(x, y, z),
                        _ => {
                            let (x, y) = grid(groups, max);
                            pass.dispatch_workgroups(x as u32, y as u32, 1);
                        }
                    }
                }
            }
        }
        self.gpu.queue.submit([encoder.finish()]);
        self.searched = searched;
    }

    /// The room of each copy's neighbour lists, in entries (0 without a neighbour collision).
    fn capacity(&self) -> usize {
        self.buffers.search.as_ref().map_or(0, |s| s.capacity)
    }

    /// Gives each copy's neighbour lists room for `capacity` entries, and binds the new lists
    /// wherever the old were; the next pass that needs them searches afresh.
    fn grow_lists(&mut self, capacity: usize) {
        let search = self.buffers.search.as_mut().expect("a neighbour search");
        search.grow::<T>(&self.gpu, capacity);
        let group = search.kernels[0].1.clone();
        self.search_kernels.iter_mut().for_each(|k| k.bind_group = group.clone());
        for (index, stage) in self.stages.iter_mut().enumerate() {
            let binds_lists = STAGE_BINDINGS[index].iter().any(|(name, _)| *name == "lists");
            if let (Some(stage), true) = (stage, binds_lists) {
                let buffers: Vec<&wgpu::Buffer> = self.buffers.bindings(index).into_iter().map(|(b, _)| b).collect();
                stage.group = bind_group(&self.gpu.device, STAGES[index].0, &stage.bind_layout, &buffers);
            }
        }
        for kernel in self.kernels.iter_mut().flatten() {
            if let Some(stage) = kernel.stage.and_then(|k| self.stages[k].as_ref()) {
                kernel.bind_group = stage.group.clone();
            }
        }
        self.rounds_per_dispatch = rounds_per_dispatch(&self.layout, capacity) as usize;
        let params = Params::<T>::new(&self.layout, &self.run, capacity);
        self.gpu.queue.write_buffer(&self.buffers.params, 0, bytemuck::bytes_of(&params));
        self.searched = false;
    }

    /// How many `rounds` dispatches a centralized solve takes: enough for its most rounds.
    fn round_dispatches(&self) -> usize {
        self.run.cg_max_rounds.div_ceil(self.rounds_per_dispatch).max(1)
    }

    /// The dispatches of `pass` in order: its kernels, the repeated ones as often as the run
    /// needs them.
    fn program(&self, pass: Pass) -> Vec<&Kernel> {
        let kernels = &self.kernels[KERNEL_PASSES.iter().position(|&q| q == pass).expect("every pass has a kernel")];
        let rounds = self.round_dispatches();
        let mut program = Vec::new();
        let mut k = 0;
        while k < kernels.len() {
            match kernels[k].repeat {
                Repeat::Once => program.push(&kernels[k]),
                Repeat::Rounds => program.extend(std::iter::repeat(&kernels[k]).take(rounds)),
                Repeat::PerCorrection | Repeat::RoundsPerCorrection => {
                    // One correction: the run of kernels that repeat per correction.
                    let end = (k..kernels.len()).find(|&e| kernels[e].repeat == Repeat::Once).unwrap_or(kernels.len());
                    for _ in 0..self.run.refinements.max(1) {
                        for kernel in &kernels[k..end] {
                            let times = if kernel.repeat == Repeat::RoundsPerCorrection { rounds } else { 1 };
                            program.extend(std::iter::repeat(kernel).take(times));
                        }
                    }
                    k = end;
                    continue;
                }
            }
            k += 1;
        }
        program
    }

    /// Dispatches of one step of the current run (at most: a search before each pass that
    /// needs one).
    fn dispatches_per_step(&self) -> usize {
        Pass::step(self.run.integrator, self.run.framework, self.run.monitor)
            .iter()
            .map(|&p| self.program(p).len() + if neighbour_kernels_of(p).0 { self.search_kernels.len() } else { 0 })
            .sum()
    }

    fn read<V: bytemuck::Pod>(&self, buffer: &wgpu::Buffer, len: usize) -> Result<Vec<V>> {
        read_back(&self.gpu.device, &self.gpu.queue, buffer, len)
    }

    /// The first `count` flags of a bit set (bit `k % 32` of word `k / 32` is flag `k`).
    fn read_flags(&self, buffer: &wgpu::Buffer, count: usize) -> Result<Vec<bool>> {
        let words: Vec<u32> = self.read(buffer, count.div_ceil(32))?;
        Ok((0..count).map(|k| words[k / 32] >> (k % 32) & 1 == 1).collect())
    }

    fn read_f64(&self, buffer: &wgpu::Buffer, len: usize) -> Result<Vec<f64>> {
        Ok(self.read::<T>(buffer, len)?.into_iter().map(T::to_f64).collect())
    }

    fn write_reals(&self, buffer: &wgpu::Buffer, values: &[f64]) {
        let values: Vec<T> = values.iter().map(|&v| T::of(v)).collect();
        self.gpu.queue.write_buffer(buffer, 0, bytemuck::cast_slice(&values));
    }
}

impl<T: GpuReal> BatchBackend for GpuBatch<T> {
    fn backend(&self) -> Backend {
        Backend::Gpu
    }

    fn describe(&self) -> String {
        let scalar = match (T::PRECISION, self.refinement) {
            (Precision::F64, _) => "float64",
            (Precision::F32, _) if !self.scope.centralized => "float32",
            (Precision::F32, Refinement::Float64) => "float32, float64 refinement",
            (Precision::F32, Refinement::DoubleSingle) => "float32, double-single refinement",
            (Precision::F32, Refinement::None) => "float32, no refinement",
        };
        self.gpu.describe(scalar)
    }

    fn precision(&self) -> Precision {
        T::PRECISION
    }

    fn layout(&self) -> &BatchLayout {
        &self.layout
    }

    fn configure(&mut self, run: &RunParams) -> Result<()> {
        if run.framework == crate::Framework::Centralized && !self.scope.centralized {
            return Err(Error::Gpu { message: "this GPU pipeline was opened for the RMP-forest only".into() });
        }
        if run.integrator == Integrator::Rk4 && !self.scope.rk4 {
            return Err(Error::Gpu { message: "this GPU pipeline was opened for semi-implicit Euler only".into() });
        }
        self.run = *run;
        self.gpu.queue.write_buffer(
            &self.buffers.params,
            0,
            bytemuck::bytes_of(&Params::<T>::new(&self.layout, run, self.capacity())),
        );
        // The worst solve is tracked from here.
        let fresh = vec![CgScalars::<T>::default(); self.layout.batch];
        self.gpu.queue.write_buffer(&self.buffers.scalars, 0, bytemuck::cast_slice(&fresh));
        Ok(())
    }

    fn run_passes(&mut self, passes: &[Pass]) -> Result<()> {
        self.dispatch(passes);
        Ok(())
    }

    /// In submissions of at most 64 steps (fewer where a step takes many dispatches), with no
    /// readback.
    fn step(&mut self, steps: usize) -> Result<()> {
        let one = Pass::step(self.run.integrator, self.run.framework, self.run.monitor);
        let per_submission = (DISPATCHES_PER_SUBMISSION / self.dispatches_per_step().max(1)).clamp(1, 64);
        let mut left = steps;
        while left > 0 {
            let chunk = left.min(per_submission);
            self.dispatch(&one.repeat(chunk));
            left -= chunk;
        }
        Ok(())
    }

    fn states(&mut self) -> Result<(Vec<f64>, Vec<f64>)> {
        let state = self.counts[1] * self.layout.dim;
        let x = self.read_f64(&self.buffers.positions, state)?;
        let v = self.read_f64(&self.buffers.velocities, state)?;
        Ok((self.layout.from_soa(&x), self.layout.from_soa(&v)))
    }

    fn set_states(&mut self, x: &[f64], v: &[f64]) -> Result<()> {
        self.write_reals(&self.buffers.positions, &self.layout.to_soa(x));
        self.write_reals(&self.buffers.velocities, &self.layout.to_soa(v));
        Ok(())
    }

    fn accelerations(&mut self) -> Result<Vec<f64>> {
        let a = self.read_f64(&self.buffers.accelerations, self.counts[1] * self.layout.dim)?;
        Ok(self.layout.from_soa(&a))
    }

    fn singular(&mut self) -> Result<Vec<bool>> {
        self.read_flags(&self.buffers.singular, self.counts[1])
    }

    fn cg(&mut self) -> Result<Vec<CgReport>> {
        let scalars: Vec<CgScalars<T>> = self.read(&self.buffers.scalars, self.counts[3])?;
        let epsilon = self.layout.evaluation_epsilon(T::default_epsilon().to_f64());
        Ok(scalars
            .iter()
            .map(|s| {
                let infinite = |v: T| if v >= T::max_value().expect("a float") { f64::INFINITY } else { v.to_f64() };
                let converged = s.worst_converged != 0 || s.worst_bound == T::zero();
                let (residual, condition) = (s.worst_residual.to_f64(), infinite(s.worst_condition));
                CgReport::new(s.rounds, converged, residual, condition, s.worst_robot, epsilon)
            })
            .collect())
    }

    fn report(&mut self) -> Result<Vec<CopyReport>> {
        let run: Vec<RunMetrics<T>> = self.read(&self.buffers.run, self.counts[3])?;
        let leaves = self.layout.leaves_per_copy();
        let collided = self.read_flags(&self.buffers.collided, self.counts[3] * leaves)?;
        // The jerk per copy and workgroup of 64 robots.
        let groups = robot_workgroups(&self.layout);
        let jerk: Vec<T> = self.read(&self.buffers.jerk, self.counts[3] * groups)?;
        let limited = self.read_flags(&self.buffers.limited, self.counts[1])?;
        let (n, u) = (self.layout.robots, self.layout.unaries.len());
        let goals = |buffer| -> Result<Vec<u32>> {
            match self.counts[2] {
                0 => Ok(vec![0; self.counts[3] * u]),
                count => self.read(buffer, count),
            }
        };
        let (advances, cycles) = (goals(&self.buffers.advances)?, goals(&self.buffers.cycle_current)?);
        let monitors: Vec<Monitor<T>> = self.read(&self.buffers.monitors, self.counts[3])?;
        let neighbours = self.buffers.search.is_some();
        let partners: Vec<u32> =
            if neighbours { self.read(&self.buffers.partners, self.counts[1] * (PARTNERS + 1))? } else { Vec::new() };
        let watched = !self.layout.pairs.is_empty() || neighbours;
        run.iter()
            .enumerate()
            .map(|(b, m)| {
                let closest = m.min_distance.to_f64();
                let total = m.neighbours_total[0] as f64 + m.neighbours_total[1] as f64 * 2f64.powi(32);
                Ok(CopyReport {
                    min_distance: (watched && m.observations > 0 && closest < 3.0e38).then_some(closest),
                    collided: collided[b * leaves..(b + 1) * leaves].to_vec(),
                    neighbour_collisions: collided_partners(&partners, b, n)?,
                    neighbours: neighbours
                        .then(|| (m.neighbours_most, total / (m.observations.max(1) as usize * n) as f64)),
                    edge_max: m.edge_max.to_f64(),
                    edge_sum: m.edge_sum.to_f64(),
                    edge_final: m.edge_final.to_f64(),
                    observations: m.observations,
                    jerk: jerk[b * groups..(b + 1) * groups].iter().map(|&j| j.to_f64()).sum(),
                    limited: limited[b * n..(b + 1) * n].iter().any(|&l| l),
                    advances: advances[b * u..(b + 1) * u].to_vec(),
                    cycles: cycles[b * u..(b + 1) * u].to_vec(),
                    lyapunov_initial: (monitors[b].count > 0).then_some(monitors[b].initial.to_f64()),
                    lyapunov_max_increase: (monitors[b].count > 1).then_some(monitors[b].max_increase.to_f64()),
                    first_collision: (m.observations > 0 && m.first_collision != u32::MAX).then_some(m.first_collision),
                    goals_reached: (m.observations > 0 && m.goals_reached != u32::MAX).then_some(m.goals_reached),
                })
            })
            .collect()
    }

    /// An error where a copy's lists have run out of room; otherwise, where the last search
    /// filled more than `ROOM_FILLED` of it, the room grows to what `search::capacity`
    /// would give those pairs at the start (as far as a binding holds).
    fn lists_fit(&mut self) -> Result<()> {
        let Some(search) = &self.buffers.search else { return Ok(()) };
        let most = search.check(&self.gpu)?;
        let limit = self.gpu.limits.max_storage_buffer_binding_size as usize;
        let room = search::room(most, &self.layout, limit);
        if most as f64 > ROOM_FILLED * self.capacity() as f64 && room > self.capacity() {
            self.grow_lists(room);
        }
        Ok(())
    }

    fn clock(&mut self) -> Result<Clock> {
        Ok(self.read::<Clock>(&self.buffers.clock, 1)?[0])
    }

    fn slots(&mut self) -> Result<Vec<f64>> {
        self.read_f64(&self.buffers.slots, self.counts[0] * SLOT)
    }

    fn set_slots(&mut self, slots: &[f64]) -> Result<()> {
        self.write_reals(&self.buffers.slots, slots);
        Ok(())
    }

    fn rmps(&mut self) -> Result<Vec<f64>> {
        let entries = rmp_entries(self.layout.dim);
        let packed = self.read_f64(&self.buffers.rmps, self.counts[1] * entries.len())?;
        let mut flat = vec![0.0; self.counts[1] * ROBOT_RMP];
        for (robot, packed) in flat.chunks_exact_mut(ROBOT_RMP).zip(packed.chunks_exact(entries.len())) {
            entries.iter().zip(packed).for_each(|(&e, &v)| robot[e] = v);
        }
        Ok(flat)
    }

    fn set_rmps(&mut self, rmps: &[f64]) -> Result<()> {
        let entries = rmp_entries(self.layout.dim);
        let packed: Vec<f64> =
            rmps.chunks_exact(ROBOT_RMP).flat_map(|robot| entries.iter().map(|&e| robot[e])).collect();
        self.write_reals(&self.buffers.rmps, &packed);
        Ok(())
    }

    fn memory_bytes(&self) -> usize {
        self.buffers.bytes()
    }
}
