//! The GPU pipeline's device buffers, each created once for a layout, found by the name a
//! shader binds them as.

use super::bindings::{Access, Stage, STAGE_BINDINGS};
use super::kernels::{cycling_goals, robot_workgroups};
use super::precision::GpuReal;
use super::search::GpuSearch;
use super::tables::*;
use super::Scope;
use crate::batch::backend::SLOT;
use crate::batch::layout::BatchLayout;
use crate::batch::params::{Clock, RunParams};
use crate::batch::LANCZOS_ROUNDS;
use crate::error::{Error, Result};
use crate::gpu::{storage_buffer, uniform_buffer, Gpu};

/// Bytes of a copy's refinement state (`Refinement` in `shaders/cg_refine.wgsl`: four wide
/// scalars of 8 bytes and four `u32`s; checked against naga in `tests/gpu.rs`).
pub const REFINEMENT_BYTES: usize = 48;

/// The device buffers of a layout, each created once. Sticky flags (`singular`, `limited`,
/// `collided`) are bit sets, a bit per robot or leaf, raised with `atomicOr`.
pub(super) struct Buffers {
    pub(super) params: wgpu::Buffer,
    pub(super) clock: wgpu::Buffer,
    pub(super) pairs: wgpu::Buffer,
    pub(super) unaries: wgpu::Buffer,
    pub(super) unary_params: wgpu::Buffer,
    pub(super) unary_centers: wgpu::Buffer,
    pub(super) cycle_points: wgpu::Buffer,
    pub(super) cycle_current: wgpu::Buffer,
    pub(super) offsets: wgpu::Buffer,
    pub(super) entries: wgpu::Buffer,
    pub(super) positions: wgpu::Buffer,
    pub(super) velocities: wgpu::Buffer,
    pub(super) slots: wgpu::Buffer,
    pub(super) rmps: wgpu::Buffer,
    pub(super) accelerations: wgpu::Buffer,
    pub(super) singular: wgpu::Buffer,
    pub(super) start: wgpu::Buffer,
    pub(super) sums: wgpu::Buffer,
    pub(super) limited: wgpu::Buffer,
    pub(super) arrived: wgpu::Buffer,
    pub(super) advances: wgpu::Buffer,
    pub(super) run: wgpu::Buffer,
    pub(super) collided: wgpu::Buffer,
    pub(super) previous: wgpu::Buffer,
    pub(super) jerk: wgpu::Buffer,
    pub(super) vectors: wgpu::Buffer,
    pub(super) refined: wgpu::Buffer,
    pub(super) refinement: wgpu::Buffer,
    pub(super) scalars: wgpu::Buffer,
    pub(super) coefficients: wgpu::Buffer,
    pub(super) grouping: wgpu::Buffer,
    pub(super) factors: wgpu::Buffer,
    pub(super) knots: wgpu::Buffer,
    pub(super) energies: wgpu::Buffer,
    pub(super) monitors: wgpu::Buffer,
    /// The neighbour search, with a neighbour collision.
    pub(super) search: Option<GpuSearch>,
    /// A word bound as the lists and list starts without a search (`named` gives the search's
    /// own with one).
    pub(super) no_lists: wgpu::Buffer,
    /// Per copy and workgroup of 64 robots: the closest neighbour pair, and the most and total
    /// pairs within the cutoff, at the last observation.
    pub(super) closest: wgpu::Buffer,
    pub(super) counted: wgpu::Buffer,
    /// Per robot: the partners inside the safety distance so far (`PARTNERS` in
    /// `shaders/neighbour_pairs.wgsl`), and whether there were more.
    pub(super) partners: wgpu::Buffer,
}

/// Which entries of a robot RMP's flat form ([`ROBOT_RMP`]: `f (3)`, then `M` as `xx, xy, xz,
/// yy, yz, zz`) the device keeps, in order, in `dim` dimensions: 2-D drops the third axis
/// (twin: `rmp_stride` in `shaders/common.wgsl`).
pub(super) fn rmp_entries(dim: usize) -> &'static [usize] {
    match dim {
        2 => &[0, 1, 3, 4, 6],
        _ => &[0, 1, 2, 3, 4, 5, 6, 7, 8],
    }
}

/// Partners inside the safety distance a robot's record holds (twin: `PARTNERS` in
/// `shaders/neighbour_pairs.wgsl`).
pub(super) const PARTNERS: usize = 4;
/// An empty partner entry.
pub(super) const NO_PARTNER: u32 = u32::MAX;

impl Buffers {
    /// The buffers of `layout` for `run`, with neighbour lists of `capacity`; an error where the
    /// search's would not fit the adapter's bindings.
    pub(super) fn new<T: GpuReal>(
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
    pub(super) fn named(&self, name: &str) -> &wgpu::Buffer {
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

    /// `stage`'s buffers in `@binding` order.
    pub(super) fn bindings(&self, stage: Stage) -> Vec<(&wgpu::Buffer, Access)> {
        stage.bindings().iter().map(|&(name, access)| (self.named(name), access)).collect()
    }

    /// The first bound buffer (by its shaders' name) larger than `limit` bytes, and its size.
    pub(super) fn oversized(&self, limit: u64) -> Option<(&'static str, u64)> {
        let names = STAGE_BINDINGS.iter().flat_map(|s| s.iter()).filter(|(_, access)| *access != Access::Uniform);
        names.map(|&(name, _)| (name, self.named(name).size())).find(|&(_, bytes)| bytes > limit)
    }

    /// Bytes of every buffer, each counted once (the search's lists and counts among its own).
    pub(super) fn bytes(&self) -> usize {
        let mut names: Vec<&str> = STAGE_BINDINGS.iter().flat_map(|s| s.iter().map(|(n, _)| *n)).collect();
        names.retain(|n| self.search.is_none() || !matches!(*n, "lists" | "list_starts"));
        names.sort_unstable();
        names.dedup();
        let search = self.search.as_ref().map_or(0, |s| s.bytes());
        names.iter().map(|n| self.named(n).size() as usize).sum::<usize>() + search
    }
}

/// The pairs `(i, j)`, `i < j`, of copy `b` (of `n` robots) that came inside the safety
/// distance, from each robot's record in `partners`; an error naming a robot that had more
/// partners than its record holds.
pub(super) fn collided_partners(partners: &[u32], b: usize, n: usize) -> Result<Vec<(u32, u32)>> {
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
