//! The GPU pipeline's device buffers, each created once for a layout, found by the name a
//! shader binds them as.

use super::kernels::{robot_workgroups, Binding, Counts};
use super::precision::GpuReal;
use super::search::GpuSearch;
use super::spec::{Access, Buf};
use super::stage::{Stage, STAGE_BINDINGS};
use super::tables::*;
use super::Scope;
use crate::batch::backend::SLOT;
use crate::batch::layout::{BatchLayout, NO_HELD};
use crate::batch::params::{Clock, RunParams};
use crate::batch::LANCZOS_ROUNDS;
use crate::error::{Error, Result};
use crate::gpu::{storage_buffer, uniform_buffer, Gpu};

/// Bytes of a copy's refinement state (`Refinement` in `shaders/cg_refine.wgsl`: four wide
/// scalars of 8 bytes and four `u32`s; checked against naga in `tests/gpu.rs`).
pub const REFINEMENT_BYTES: usize = 48;

/// The device buffers of a layout, each created once, in groups by what they hold; a pipeline
/// that runs no RK4 or no centralized solve holds none of their groups. Sticky flags
/// (`singular`, `limited`, `collided`) are bit sets, a bit per robot or leaf, raised with
/// `atomicOr`.
pub(super) struct Buffers {
    pub(super) tables: Tables,
    pub(super) state: State,
    pub(super) goals: Goals,
    /// RK4's, for a pipeline that runs it.
    pub(super) rk4: Option<Rk4>,
    /// The centralized solve's, for a pipeline that runs it.
    pub(super) solve: Option<Solve>,
    pub(super) metrics: Metrics,
    /// The neighbour search, with a neighbour collision (without one, the stages are built
    /// with [`NO_LISTS`] and bind no lists).
    pub(super) search: Option<GpuSearch>,
}

/// The stand-in of the file that reads the neighbour lists, for a pipeline without a search.
pub(super) const NO_LISTS: &[(&str, &str)] = &[("neighbour_lists", "no_neighbour_lists")];

/// The layout's tables: its leaves, their CSR ranges and the bumps' knots (never written).
pub(super) struct Tables {
    pub(super) pairs: wgpu::Buffer,
    pub(super) unaries: wgpu::Buffer,
    pub(super) unary_params: wgpu::Buffer,
    pub(super) unary_centers: wgpu::Buffer,
    pub(super) cycle_points: wgpu::Buffer,
    pub(super) offsets: wgpu::Buffer,
    pub(super) entries: wgpu::Buffer,
    pub(super) knots: wgpu::Buffer,
    /// Each robot's held coordinate (`BatchLayout::held`).
    pub(super) held: wgpu::Buffer,
    /// Each robot's radius where the neighbour pairs take `r_i + r_j` (else one zero).
    pub(super) radii: wgpu::Buffer,
    /// Each robot's kind and its parameters (`kind_table`).
    pub(super) kinds: wgpu::Buffer,
}

/// The run's parameters and clock, the copies' states, and what each stage leaves for the
/// next: the slots, the robot RMPs, the accelerations, the leaves' energies and the flags.
pub(super) struct State {
    pub(super) params: wgpu::Buffer,
    pub(super) clock: wgpu::Buffer,
    pub(super) positions: wgpu::Buffer,
    pub(super) velocities: wgpu::Buffer,
    pub(super) slots: wgpu::Buffer,
    pub(super) rmps: wgpu::Buffer,
    pub(super) accelerations: wgpu::Buffer,
    pub(super) energies: wgpu::Buffer,
    pub(super) singular: wgpu::Buffer,
    pub(super) limited: wgpu::Buffer,
    /// Each robot's heading and commands `(θ, v, ω)`, per robot of each copy (three zeros
    /// where no robot has a heading).
    pub(super) headings: wgpu::Buffer,
}

/// Cycling goals: each one's current point, whether its robot arrived, its advances (a word
/// each where no goal cycles: the reduction reads the points of the goals that do).
pub(super) struct Goals {
    pub(super) cycle_current: wgpu::Buffer,
    pub(super) arrived: wgpu::Buffer,
    pub(super) advances: wgpu::Buffer,
}

/// RK4's step start and its stages' weighted sums (four state-sized vectors), and those of the
/// look-ahead robots' `(θ, ω)` (four reals per robot; four zeros where no robot is one).
pub(super) struct Rk4 {
    pub(super) start: wgpu::Buffer,
    pub(super) sums: wgpu::Buffer,
    pub(super) turns: wgpu::Buffer,
}

/// The centralized solve's vectors (five state-sized), the refinement's answer and residual
/// and state, each copy's scalars and Lanczos coefficients, the preconditioner's groups and
/// factors.
pub(super) struct Solve {
    pub(super) vectors: wgpu::Buffer,
    pub(super) refined: wgpu::Buffer,
    pub(super) refinement: wgpu::Buffer,
    pub(super) scalars: wgpu::Buffer,
    pub(super) coefficients: wgpu::Buffer,
    pub(super) grouping: wgpu::Buffer,
    pub(super) factors: wgpu::Buffer,
}

/// The run's metrics as they accumulate: per copy, its tallies and monitor; the leaves'
/// collision flags; the previous accelerations and the jerk; and, per copy and workgroup of
/// 64 robots, the closest neighbour pair and the most and total pairs within the cutoff at
/// the last observation, with each robot's partners inside the safety distance
/// (`PARTNERS` in `shaders/neighbour_pairs.wgsl`) and whether there were more.
pub(super) struct Metrics {
    pub(super) run: wgpu::Buffer,
    pub(super) monitors: wgpu::Buffer,
    pub(super) collided: wgpu::Buffer,
    pub(super) previous: wgpu::Buffer,
    pub(super) jerk: wgpu::Buffer,
    pub(super) closest: wgpu::Buffer,
    pub(super) counted: wgpu::Buffer,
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
        let state = State::new::<T>(device, layout, run, capacity);
        let search = match &layout.neighbours {
            None => None,
            Some(nc) => Some(GpuSearch::on::<T>(
                gpu,
                state.positions.clone(),
                layout.dim,
                layout.robots,
                layout.batch,
                nc.reach(),
                capacity,
            )?),
        };
        Ok(Self {
            tables: Tables::new::<T>(device, layout),
            state,
            goals: Goals::new(device, layout),
            rk4: scope.rk4.then(|| Rk4::new::<T>(device, layout)),
            solve: scope.centralized.then(|| Solve::new::<T>(device, layout)),
            metrics: Metrics::new::<T>(device, layout),
            search,
        })
    }

    /// The buffer `buffer`, in its group (none where the pipeline holds no such group).
    pub(super) fn named(&self, buffer: Buf) -> Option<&wgpu::Buffer> {
        use Buf::*;
        let (t, s, g, m) = (&self.tables, &self.state, &self.goals, &self.metrics);
        Some(match buffer {
            Pairs => &t.pairs,
            Unaries => &t.unaries,
            UnaryParams => &t.unary_params,
            UnaryCenters => &t.unary_centers,
            CyclePoints => &t.cycle_points,
            Offsets => &t.offsets,
            Entries => &t.entries,
            Knots => &t.knots,
            Held => &t.held,
            Radii => &t.radii,
            Kinds => &t.kinds,
            Headings => &s.headings,
            Params => &s.params,
            Clock => &s.clock,
            Positions => &s.positions,
            Velocities => &s.velocities,
            Slots => &s.slots,
            Rmps => &s.rmps,
            Accelerations => &s.accelerations,
            Energies => &s.energies,
            Singular => &s.singular,
            Limited => &s.limited,
            CycleCurrent => &g.cycle_current,
            Arrived => &g.arrived,
            Advances => &g.advances,
            Start => &self.rk4.as_ref()?.start,
            Sums => &self.rk4.as_ref()?.sums,
            Turns => &self.rk4.as_ref()?.turns,
            Vectors => &self.solve.as_ref()?.vectors,
            Refined => &self.solve.as_ref()?.refined,
            Refinement => &self.solve.as_ref()?.refinement,
            Scalars => &self.solve.as_ref()?.scalars,
            Coefficients => &self.solve.as_ref()?.coefficients,
            Grouping => &self.solve.as_ref()?.grouping,
            Factors => &self.solve.as_ref()?.factors,
            Run => &m.run,
            Monitors => &m.monitors,
            Collided => &m.collided,
            Previous => &m.previous,
            Jerk => &m.jerk,
            Closest => &m.closest,
            Counted => &m.counted,
            Partners => &m.partners,
            Lists => self.search.as_ref()?.lists(),
            ListStarts => self.search.as_ref()?.list_starts(),
        })
    }

    /// `stage`'s buffers with their `@binding` numbers: every one it declares, but for the
    /// neighbour lists without a search (its files' stand-in reads none, [`NO_LISTS`]); a
    /// stage is built only where its groups are.
    pub(super) fn bindings(&self, stage: Stage) -> Vec<Binding<'_>> {
        let unlisted = |b: &Buf| self.search.is_none() && matches!(b, Buf::Lists | Buf::ListStarts);
        let bound = stage.bindings().iter().enumerate().filter(|(_, (b, _))| !unlisted(b));
        let held = |(k, &(buffer, access)): (usize, &(Buf, Access))| {
            let held = self.named(buffer);
            (
                k as u32,
                held.unwrap_or_else(|| panic!("{} is built without its `{}`", stage.name(), buffer.name())),
                access,
            )
        };
        bound.map(held).collect()
    }

    /// The stand-ins of a stage's files for what the pipeline lacks ([`NO_LISTS`] without a
    /// search).
    pub(super) fn stand_ins(&self) -> &'static [(&'static str, &'static str)] {
        if self.search.is_none() {
            NO_LISTS
        } else {
            &[]
        }
    }

    /// Every buffer the stages bind, once each, with its name and how the first stage to bind
    /// it does.
    fn held(&self) -> Vec<(Buf, &wgpu::Buffer, Access)> {
        let mut held: Vec<(Buf, &wgpu::Buffer, Access)> = Vec::new();
        for &(b, access) in STAGE_BINDINGS.iter().flat_map(|s| s.iter()) {
            if let (Some(buffer), false) = (self.named(b), held.iter().any(|&(h, ..)| h == b)) {
                held.push((b, buffer, access));
            }
        }
        held
    }

    /// The first storage buffer larger than `limit` bytes, by its shaders' name, and its size.
    pub(super) fn oversized(&self, limit: u64) -> Option<(&'static str, u64)> {
        let storage = self.held().into_iter().filter(|&(.., access)| access != Access::Uniform);
        storage.map(|(b, buffer, _)| (b.name(), buffer.size())).find(|&(_, bytes)| bytes > limit)
    }

    /// Bytes of every buffer, each counted once (the search's lists among its own).
    pub(super) fn bytes(&self) -> usize {
        let search = self.search.as_ref().map_or(0, |s| s.bytes());
        let own = self.held().into_iter().filter(|(b, ..)| !matches!(b, Buf::Lists | Buf::ListStarts));
        own.map(|(_, buffer, _)| buffer.size() as usize).sum::<usize>() + search
    }
}

/// `flat` in the pipeline's scalar.
fn reals<T: GpuReal>(flat: &[f64]) -> Vec<T> {
    flat.iter().map(|&v| T::of(v)).collect()
}

/// A state-sized vector of zeros, `[d][B][N]`, `times` over.
fn states<T: GpuReal>(layout: &BatchLayout, times: usize) -> Vec<T> {
    vec![T::zero(); times * Counts::of(layout).robots * layout.dim]
}

impl Tables {
    fn new<T: GpuReal>(device: &wgpu::Device, layout: &BatchLayout) -> Self {
        // Each leaf table's pairs, then its neighbour collision's leaf, stored once.
        let copies = 0..layout.leaf_copies();
        let pairs: Vec<PairLeaf<T>> = copies
            .clone()
            .flat_map(|b| layout.pairs_of(b).iter().copied().chain(layout.neighbour_pair_of(b, 0, 0)))
            .map(|p| PairLeaf::from(&p))
            .collect();
        let all_unaries: Vec<_> = copies.flat_map(|b| layout.unaries_of(b).iter().copied()).collect();
        let (unaries, unary_params, unary_centers) = unary_tables::<T>(&all_unaries, layout.dim);
        let cycle_points: Vec<T> = layout.cycle_points.iter().flat_map(|p| p.map(T::of)).collect();
        Tables {
            pairs: storage_buffer(device, "pair leaves", &pairs),
            unaries: storage_buffer(device, "unary leaves", &unaries),
            unary_params: storage_buffer(device, "unary parameters", &unary_params),
            unary_centers: storage_buffer(device, "unary centres", &unary_centers),
            cycle_points: storage_buffer(device, "cycle points", &cycle_points),
            offsets: storage_buffer(device, "CSR offsets", &layout.offsets),
            entries: storage_buffer(device, "CSR entries", &layout.entries),
            knots: storage_buffer(device, "bump knots", &reals::<T>(&layout.bump_knots)),
            held: storage_buffer(device, "held coordinates", &held_table(layout)),
            radii: storage_buffer(device, "radii", &reals::<T>(&sized_radii(layout))),
            kinds: storage_buffer(device, "robot kinds", &reals::<T>(&kind_table(layout))),
        }
    }
}

impl State {
    fn new<T: GpuReal>(device: &wgpu::Device, layout: &BatchLayout, run: &RunParams, capacity: usize) -> Self {
        let counts = Counts::of(layout);
        let zeros = |n: usize| vec![T::zero(); n];
        let flags = || vec![0u32; counts.robots.div_ceil(32)];
        State {
            params: uniform_buffer(device, "params", &Params::<T>::new(layout, run, capacity)),
            clock: storage_buffer(device, "clock", &[Clock::default()]),
            positions: storage_buffer(device, "positions", &reals::<T>(&layout.to_soa(&layout.positions))),
            velocities: storage_buffer(device, "velocities", &reals::<T>(&layout.to_soa(&layout.velocities))),
            slots: storage_buffer(device, "leaf slots", &zeros(counts.slots * SLOT)),
            rmps: storage_buffer(device, "robot RMPs", &zeros(counts.robots * rmp_entries(layout.dim).len())),
            accelerations: storage_buffer(device, "accelerations", &states::<T>(layout, 1)),
            energies: storage_buffer(device, "leaf energies", &zeros(counts.slots + counts.robots)),
            singular: storage_buffer(device, "singular flags", &flags()),
            limited: storage_buffer(device, "limit flags", &flags()),
            headings: storage_buffer(device, "headings", &reals::<T>(&start_headings(layout))),
        }
    }
}

impl Goals {
    fn new(device: &wgpu::Device, layout: &BatchLayout) -> Self {
        // Goals that cycle have a point, an arrival flag and a count of advances; other goals
        // none (a word stands in for each buffer).
        let goal_count = Counts::of(layout).goals.max(1);
        let points = &layout.cycle_current[..goal_count.min(layout.cycle_current.len())];
        Goals {
            cycle_current: storage_buffer(device, "cycle current", points),
            arrived: storage_buffer(device, "arrived flags", &vec![0u32; goal_count]),
            advances: storage_buffer(device, "goal advances", &vec![0u32; goal_count]),
        }
    }
}

impl Rk4 {
    fn new<T: GpuReal>(device: &wgpu::Device, layout: &BatchLayout) -> Self {
        Rk4 {
            start: storage_buffer(device, "RK4 start", &states::<T>(layout, 2)),
            sums: storage_buffer(device, "RK4 sums", &states::<T>(layout, 2)),
            turns: storage_buffer(device, "RK4 turns", &vec![T::zero(); turn_reals(layout)]),
        }
    }
}

impl Solve {
    fn new<T: GpuReal>(device: &wgpu::Device, layout: &BatchLayout) -> Self {
        let state = Counts::of(layout).robots * layout.dim;
        let factors = layout.batch * *layout.factor_offsets.last().unwrap_or(&0) as usize;
        Solve {
            vectors: storage_buffer(device, "CG vectors", &states::<T>(layout, 5)),
            // Either wide scalar (f64, or a pair of f32) takes 8 bytes.
            refined: storage_buffer(device, "refined answer and residual", &vec![0.0f64; 2 * state]),
            refinement: storage_buffer(device, "refinement state", &vec![0u8; REFINEMENT_BYTES * layout.batch]),
            scalars: storage_buffer(device, "CG scalars", &vec![CgScalars::<T>::default(); layout.batch]),
            coefficients: storage_buffer(
                device,
                "Lanczos coefficients",
                &vec![T::zero(); 2 * LANCZOS_ROUNDS * layout.batch],
            ),
            grouping: storage_buffer(
                device,
                "preconditioner groups",
                &[&layout.groups[..], &layout.factor_offsets].concat(),
            ),
            factors: storage_buffer(device, "preconditioner factors", &vec![T::zero(); factors]),
        }
    }
}

impl Metrics {
    fn new<T: GpuReal>(device: &wgpu::Device, layout: &BatchLayout) -> Self {
        let counts = Counts::of(layout);
        let leaf_count = layout.batch * layout.leaves_per_copy();
        let workgroups = layout.batch * robot_workgroups(layout);
        let neighbour_robots = if layout.neighbours.is_some() { counts.robots } else { 0 };
        let mut partners = vec![NO_PARTNER; neighbour_robots * (PARTNERS + 1)];
        partners.iter_mut().skip(PARTNERS).step_by(PARTNERS + 1).for_each(|more| *more = 0);
        Metrics {
            run: storage_buffer(device, "run metrics", &vec![RunMetrics::<T>::default(); layout.batch]),
            monitors: storage_buffer(device, "monitors", &vec![Monitor::<T>::default(); layout.batch]),
            collided: storage_buffer(device, "collided flags", &vec![0u32; leaf_count.div_ceil(32)]),
            previous: storage_buffer(device, "previous accelerations", &states::<T>(layout, 1)),
            jerk: storage_buffer(device, "jerk", &vec![T::zero(); workgroups]),
            closest: storage_buffer(device, "closest neighbours", &vec![T::zero(); workgroups]),
            counted: storage_buffer(device, "neighbours counted", &vec![0u32; 3 * workgroups]),
            partners: storage_buffer(device, "collided partners", &partners),
        }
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

/// Each robot's radius where the neighbour collision's pairs take `r_i + r_j`, else one zero
/// (a binding is never empty).
fn sized_radii(layout: &BatchLayout) -> Vec<f64> {
    match layout.neighbours.as_ref().and_then(|nc| nc.sizes.as_ref()) {
        Some(sizes) => sizes.radii.to_vec(),
        None => vec![0.0],
    }
}

/// Each robot's kind and its parameters, [`KIND_ENTRY`] reals (`shaders/headed.wgsl`): a
/// unicycle's `(1, l, v_max, ω_max, 0, 0, 0, 0)`, a look-ahead robot's
/// `(2, l, c_a, η_a, c_h, η_h, 0, 0)`, zeros for another kind; one entry of zeros where no robot
/// has a heading.
fn kind_table(layout: &BatchLayout) -> Vec<f64> {
    if layout.kinds.is_empty() {
        return vec![0.0; KIND_ENTRY];
    }
    use crate::team::RobotKind;
    let entry = |k: &RobotKind| match *k {
        RobotKind::Unicycle(u) => [1.0, u.look_ahead, u.max_speed, u.max_turn, 0.0, 0.0, 0.0, 0.0],
        RobotKind::LookAhead(a) => {
            [2.0, a.look_ahead, a.axle_metric, a.axle_damping, a.turn_metric, a.turn_damping, 0.0, 0.0]
        }
        RobotKind::Point | RobotKind::Ground => [0.0; KIND_ENTRY],
    };
    layout.kinds.iter().flat_map(entry).collect()
}

/// The reals of RK4's `turns`: four per robot of each copy where some robot is a look-ahead
/// robot, else four.
fn turn_reals(layout: &BatchLayout) -> usize {
    match layout.kinds.iter().any(|k| k.look_ahead().is_some()) {
        true => 4 * layout.batch * layout.robots,
        false => 4,
    }
}

/// Each copy's robots' `(θ, v, ω)` at the start; three zeros where no robot has a heading.
pub(super) fn start_headings(layout: &BatchLayout) -> Vec<f64> {
    let one = layout.start_headings();
    match one.is_empty() {
        true => vec![0.0; 3],
        false => (0..layout.batch).flat_map(|_| one.iter().flatten().copied()).collect(),
    }
}

/// Reals per robot in the kind table (`KIND_ENTRY` in `shaders/headed.wgsl`).
const KIND_ENTRY: usize = 8;

/// Each robot's held coordinate, or one [`NO_HELD`] where no robot holds one (`held.wgsl`).
fn held_table(layout: &BatchLayout) -> Vec<u32> {
    match layout.held.iter().any(|&c| c != NO_HELD) {
        true => layout.held.clone(),
        false => vec![NO_HELD],
    }
}
