//! The neighbour search on the GPU (`shaders/neighbours.wgsl`; CPU twin: `crate::neighbours`):
//! buffers and pipelines for `B` copies of `N` robots, each copy's lists compacted into one
//! room, which the pipeline grows as the pairs grow (`room`). The batched pipeline runs its
//! kernels on its own positions before each evaluation and observation where the robots have
//! moved; [`GpuSearch::run`] runs one search on given positions (to test it on its own).

use crate::batch::shaders;
use bytemuck::{Pod, Zeroable};
use nalgebra::DVector;

use super::kernels::Binding;
use super::{Access, GpuReal};
use crate::batch::BatchLayout;
use crate::error::{Error, Result};
use crate::gpu::{read_back, storage_buffer, uniform_buffer, Gpu};
use crate::neighbours::{NeighbourLists, NeighbourSearch};

/// How the search's module binds its `k`-th buffer: the parameters, then the positions, then
/// what it writes.
fn bound_as(k: usize) -> Access {
    [Access::Uniform, Access::Read].get(k).copied().unwrap_or(Access::Write)
}

/// Buckets one `scan_blocks` workgroup scans (twin: `SCAN_BLOCK`).
const SCAN_BLOCK: usize = 1024;
/// Threads of a robot-wide or bucket-wide workgroup (twin: `WORKGROUP` in `common.wgsl`).
const WORKGROUP: usize = 64;

/// The search's constants (WGSL twin: `SearchParams`).
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub(super) struct SearchParams<T> {
    robots: u32,
    batch: u32,
    dim: u32,
    table: u32,
    capacity: u32,
    blocks: u32,
    robot_blocks: u32,
    pad: u32,
    cell: T,
    radius2: T,
}

// SAFETY: `#[repr(C)]` of eight `u32`s and two `T`s (f32 or f64): no padding.
unsafe impl<T: GpuReal> Zeroable for SearchParams<T> {}
unsafe impl<T: GpuReal> Pod for SearchParams<T> {}

/// The search's buffers and pipelines.
pub struct GpuSearch {
    robots: usize,
    batch: usize,
    /// The room of each copy's lists, in entries.
    pub(super) capacity: usize,
    /// Its constants (the scalars in f64, converted for the shader).
    params: SearchParams<f64>,
    uniform: wgpu::Buffer,
    positions: wgpu::Buffer,
    /// Per copy: its pairs at the last search, then, the first time its lists did not fit,
    /// its pairs and the robot whose list did not (`[B][3]`).
    totals: wgpu::Buffer,
    /// Its buffers in `@binding` order (the lists and list starts among them: [`GpuSearch::lists`],
    /// [`GpuSearch::list_starts`]), and their layout.
    bound: Vec<wgpu::Buffer>,
    bind_layout: wgpu::BindGroupLayout,
    /// Its kernels in order with their workgroup grids.
    pub(super) kernels: Vec<(wgpu::ComputePipeline, wgpu::BindGroup, [u32; 3])>,
}

impl GpuSearch {
    /// A search for pairs closer than `cutoff` (widened as the CPU's is) among `batch` copies
    /// of `robots` robots in `R^dim`, with room for `capacity` list entries per copy, in scalar
    /// `T`, on positions given to [`GpuSearch::run`]. A buffer beyond the adapter's largest
    /// storage binding is an error naming it.
    pub fn new<T: GpuReal>(
        gpu: &Gpu,
        dim: usize,
        robots: usize,
        batch: usize,
        cutoff: f64,
        capacity: usize,
    ) -> Result<Self> {
        let positions = storage_buffer(&gpu.device, "search positions", &vec![T::zero(); dim * batch * robots]);
        Self::on::<T>(gpu, positions, dim, robots, batch, cutoff, capacity)
    }

    /// [`GpuSearch::new`] on `positions` (`[d][B][N]`, the pipeline's state layout), which the
    /// search only reads.
    pub(super) fn on<T: GpuReal>(
        gpu: &Gpu,
        positions: wgpu::Buffer,
        dim: usize,
        robots: usize,
        batch: usize,
        cutoff: f64,
        capacity: usize,
    ) -> Result<Self> {
        // About one bucket per robot: N rounded up to whole scan blocks.
        let table = robots.max(1).next_multiple_of(SCAN_BLOCK);
        let (blocks, robot_blocks) = (table / SCAN_BLOCK, (robots + 1).div_ceil(SCAN_BLOCK));
        let limit = gpu.limits.max_storage_buffer_binding_size as usize;
        for (name, bytes) in [
            ("neighbour lists", batch * capacity * 4),
            ("search buckets", batch * table * 4),
            ("positions", batch * robots * dim * std::mem::size_of::<T>()),
        ] {
            if bytes > limit {
                return Err(Error::Gpu {
                    message: format!("{name} need {bytes} bytes, more than the adapter's largest storage binding ({limit} bytes): use a smaller batch"),
                });
            }
        }
        // The CPU search's radius and cells, so both find the same pairs.
        let geometry = NeighbourSearch::new(cutoff);
        let radius = geometry.radius();
        let params = SearchParams::<f64> {
            robots: robots as u32,
            batch: batch as u32,
            dim: dim as u32,
            table: table as u32,
            capacity: capacity as u32,
            blocks: blocks as u32,
            robot_blocks: robot_blocks as u32,
            pad: 0,
            cell: geometry.cell(),
            radius2: radius * radius,
        };
        let device = &gpu.device;
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let zeros = |n: usize| vec![0u32; n.max(1)];
        let uniform = uniform_buffer(device, "search params", &in_scalar::<T>(params));
        let counts = storage_buffer(device, "search buckets", &zeros(batch * table));
        let block_sums = storage_buffer(device, "search block sums", &zeros(batch * (blocks + robot_blocks)));
        let sorted = storage_buffer(device, "search sorted", &zeros(batch * robots));
        let lists = storage_buffer(device, "neighbour lists", &zeros(batch * capacity));
        let list_starts = storage_buffer(device, "neighbour list starts", &zeros(batch * (robots + 1)));
        let totals = storage_buffer(device, "neighbour totals", &zeros(3 * batch));
        let source = shaders::complete(T::PRELUDE, &["neighbours"], &[]);
        let bound =
            vec![uniform.clone(), positions.clone(), counts, block_sums, sorted, lists, list_starts, totals.clone()];
        let bindings: Vec<Binding> = bound.iter().enumerate().map(|(k, b)| (k as u32, b, bound_as(k))).collect();
        let stage = super::kernels::module_with(device, "neighbours", source, &bindings);
        let max = gpu.limits.max_compute_workgroups_per_dimension.max(1) as usize;
        let groups = |threads: usize| {
            let (x, y) = super::kernels::grid(threads.div_ceil(WORKGROUP), max);
            [x as u32, y as u32, 1]
        };
        let entries = [
            ("clear", groups(batch * table)),
            ("keys", groups(batch * robots)),
            ("scan_blocks", [blocks as u32, batch as u32, 1]),
            ("scan_totals", [batch as u32, 1, 1]),
            ("scan_apply", groups(batch * table)),
            ("scatter", groups(batch * robots)),
            ("count_neighbours", groups(batch * robots)),
            ("scan_list_blocks", [robot_blocks as u32, batch as u32, 1]),
            ("scan_list_totals", [batch as u32, 1, 1]),
            ("scan_list_apply", groups(batch * (robots + 1))),
            ("fill_lists", groups(batch * robots)),
        ];
        let kernels = entries
            .iter()
            .map(|&(entry, dispatch)| (stage.pipeline(device, entry), stage.group.clone(), dispatch))
            .collect();
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(Error::Gpu { message: format!("building the neighbour search: {e}") });
        }
        Ok(Self {
            robots,
            batch,
            capacity,
            params,
            uniform,
            positions,
            totals,
            bound,
            bind_layout: stage.bind_layout,
            kernels,
        })
    }

    /// Each copy's lists, `[B][capacity]`: robot `i`'s neighbours, ascending, from its start.
    pub(super) fn lists(&self) -> &wgpu::Buffer {
        &self.bound[LISTS]
    }

    /// Where each robot's list starts in its copy's, then the copy's pairs, `[B][N + 1]`.
    pub(super) fn list_starts(&self) -> &wgpu::Buffer {
        &self.bound[LISTS + 1]
    }

    /// Bytes of its buffers other than the constants and positions.
    pub(super) fn bytes(&self) -> usize {
        self.bound[2..].iter().map(|b| b.size() as usize).sum()
    }

    /// Gives each copy's lists room for `capacity` entries: new (empty) lists, bound in place of
    /// the old ones; they fill at the next search.
    pub(super) fn grow<T: GpuReal>(&mut self, gpu: &Gpu, capacity: usize) {
        self.capacity = capacity;
        self.params.capacity = capacity as u32;
        gpu.queue.write_buffer(&self.uniform, 0, bytemuck::bytes_of(&in_scalar::<T>(self.params)));
        self.bound[LISTS] = storage_buffer(&gpu.device, "neighbour lists", &vec![0u32; self.batch * capacity]);
        let bindings: Vec<Binding> = self.bound.iter().enumerate().map(|(k, b)| (k as u32, b, bound_as(k))).collect();
        let group = super::kernels::bind_group(&gpu.device, "neighbours", &self.bind_layout, &bindings);
        self.kernels.iter_mut().for_each(|k| k.1 = group.clone());
    }

    /// Searches at `positions` (`[d][B][N]`, the pipeline's state layout) and returns each
    /// copy's lists; a robot with more neighbours than the capacity is an error naming it and
    /// its count.
    pub fn run<T: GpuReal>(&self, gpu: &Gpu, positions: &[T]) -> Result<Vec<NeighbourLists>> {
        gpu.queue.write_buffer(&self.positions, 0, bytemuck::cast_slice(positions));
        let mut encoder = gpu.device.create_command_encoder(&Default::default());
        {
            let mut pass = encoder.begin_compute_pass(&Default::default());
            for (pipeline, group, [x, y, z]) in &self.kernels {
                pass.set_pipeline(pipeline);
                pass.set_bind_group(0, group, &[]);
                pass.dispatch_workgroups(*x, *y, *z);
            }
        }
        gpu.queue.submit([encoder.finish()]);
        self.check(gpu)?;
        let (n, room) = (self.robots, self.capacity);
        let starts: Vec<u32> = read_back(&gpu.device, &gpu.queue, self.list_starts(), self.batch * (n + 1))?;
        let lists: Vec<u32> = read_back(&gpu.device, &gpu.queue, self.lists(), self.batch * room)?;
        Ok(starts
            .chunks_exact(n + 1)
            .zip(lists.chunks_exact(room.max(1)))
            .map(|(starts, lists)| NeighbourLists {
                offsets: starts.to_vec(),
                indices: lists[..starts[n] as usize].to_vec(),
            })
            .collect())
    }

    /// An error naming the first batch copy whose lists have not fitted their room in some
    /// search so far, the robot whose list did not, and the copy's pairs; otherwise the most
    /// pairs (counted from both ends) a copy had at the last search.
    pub(super) fn check(&self, gpu: &Gpu) -> Result<usize> {
        let totals: Vec<u32> = read_back(&gpu.device, &gpu.queue, &self.totals, 3 * self.batch)?;
        match totals.chunks_exact(3).position(|t| t[1] > 0) {
            None => Ok(totals.chunks_exact(3).map(|t| t[0] as usize).max().unwrap_or(0)),
            Some(b) => Err(Error::Gpu {
                message: format!(
                    "the neighbour lists of batch copy {b} ran out of room at robot {}: the copy has {} pairs within the cutoff (counted from both ends), more than the GPU lists' room for {} ({} per robot): use {}",
                    totals[3 * b + 2],
                    totals[3 * b + 1],
                    self.capacity,
                    self.capacity / self.robots.max(1),
                    crate::frontend::suggest("backend", "cpu")
                ),
            }),
        }
    }
}

/// The binding of the lists among the search's buffers (the list starts follow them).
const LISTS: usize = 5;

/// The search's constants in scalar `T`.
fn in_scalar<T: GpuReal>(p: SearchParams<f64>) -> SearchParams<T> {
    let SearchParams { robots, batch, dim, table, capacity, blocks, robot_blocks, pad, cell, radius2 } = p;
    SearchParams {
        robots,
        batch,
        dim,
        table,
        capacity,
        blocks,
        robot_blocks,
        pad,
        cell: T::of(cell),
        radius2: T::of(radius2),
    }
}

/// List entries per robot of room beyond a quarter more than a copy's pairs.
const SLACK: usize = 2;

/// The room of each copy's lists for the neighbour collision of `layout`, in entries: a quarter
/// more than the most pairs (counted from both ends) a copy has at the start, plus [`SLACK`]
/// per robot, as far as one binding of `limit` bytes holds every copy's. The room is shared by the copy's
/// robots, so a crowd that packs some robots closer keeps within it as long as the swarm's mean
/// density does; the pipeline grows it as the pairs grow ([`room`]). An error where not even
/// the start's lists fit.
pub(super) fn capacity(layout: &BatchLayout, limit: usize) -> Result<usize> {
    let Some(nc) = &layout.neighbours else { return Ok(0) };
    let team = layout.robots * layout.dim;
    let most = layout
        .positions
        .chunks_exact(team.max(1))
        .map(|q| nc.lists(&DVector::from_column_slice(q), layout.dim).indices.len())
        .max()
        .unwrap_or(0);
    let room = room(most, layout, limit);
    if room <= most {
        return Err(Error::Gpu {
            message: format!(
                "the GPU's neighbour lists of {} copies of {} robots with {most} pairs at the start need more than the adapter's largest storage binding ({limit} bytes): use a smaller batch or {}",
                layout.batch,
                layout.robots,
                crate::frontend::suggest("backend", "cpu")
            ),
        });
    }
    Ok(room)
}

/// The room for copies of `layout` with at most `pairs` pairs: a quarter more plus [`SLACK`]
/// per robot, as far as one binding of `limit` bytes holds every copy's.
pub(super) fn room(pairs: usize, layout: &BatchLayout, limit: usize) -> usize {
    (pairs + pairs / 4 + SLACK * layout.robots).min(limit / (4 * layout.batch).max(1))
}

/// The room a copy's lists grow to once `pairs` fill most of it: twice the pairs plus
/// [`SLACK`] per robot, as far as one binding of `limit` bytes holds every copy's. A crowd
/// that has begun to gather goes on gathering, so it grows by more than the start's quarter
/// (a quarter let 40 robots of `circle-swap` outgrow the room between checks).
pub(super) fn grown(pairs: usize, layout: &BatchLayout, limit: usize) -> usize {
    (2 * pairs + SLACK * layout.robots).min(limit / (4 * layout.batch).max(1))
}
