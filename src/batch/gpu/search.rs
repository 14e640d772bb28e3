//! The neighbour search on the GPU (`shaders/neighbours.wgsl`; CPU twin: `crate::neighbours`):
//! buffers and pipelines for `B` copies of `N` robots, lists of fixed capacity per robot. The
//! batched pipeline runs its kernels before each evaluation and observation, on its own
//! positions; [`GpuSearch::run`] runs one search on given positions (to test it on its own).

use bytemuck::{Pod, Zeroable};
use nalgebra::DVector;

use super::GpuReal;
use crate::batch::BatchLayout;
use crate::error::{Error, Result};
use crate::gpu::{read_back, storage_buffer, uniform_buffer, Gpu};
use crate::neighbours::{NeighbourLists, NeighbourSearch};

/// Buckets one `scan_blocks` workgroup scans (twin: `SCAN_BLOCK`).
const SCAN_BLOCK: usize = 1024;
/// Threads of a robot-wide or bucket-wide workgroup (twin: `WORKGROUP` in `common.wgsl`).
const WORKGROUP: usize = 64;

/// The search's constants (WGSL twin: `SearchParams`).
#[repr(C)]
#[derive(Debug, Clone, Copy)]
struct SearchParams<T> {
    robots: u32,
    batch: u32,
    dim: u32,
    table: u32,
    capacity: u32,
    blocks: u32,
    pad: [u32; 2],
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
    capacity: usize,
    positions: wgpu::Buffer,
    /// Each robot's neighbours, `[B][N][capacity]`, ascending.
    pub(super) lists: wgpu::Buffer,
    /// How many neighbours each robot has, `[B][N]` (the lists hold at most `capacity`).
    pub(super) found: wgpu::Buffer,
    /// Each robot's largest count beyond the capacity, `[B][N]`, sticky; 0 if none.
    overflow: wgpu::Buffer,
    /// Bytes of its buffers other than the positions.
    pub(super) bytes: usize,
    /// Its kernels in order with their workgroup grids.
    pub(super) kernels: Vec<(wgpu::ComputePipeline, wgpu::BindGroup, [u32; 3])>,
}

impl GpuSearch {
    /// A search for pairs closer than `cutoff` (widened as the CPU's is) among `batch` copies
    /// of `robots` robots in `R^dim`, with room for `capacity` neighbours per robot, in scalar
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
        let table = (2 * robots).next_power_of_two().max(SCAN_BLOCK);
        let blocks = table / SCAN_BLOCK;
        let limit = gpu.limits.max_storage_buffer_binding_size as usize;
        for (name, bytes) in [
            ("neighbour lists", batch * robots * capacity * 4),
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
        let params = SearchParams::<T> {
            robots: robots as u32,
            batch: batch as u32,
            dim: dim as u32,
            table: table as u32,
            capacity: capacity as u32,
            blocks: blocks as u32,
            pad: [0; 2],
            cell: T::of(geometry.cell()),
            radius2: T::of(radius * radius),
        };
        let device = &gpu.device;
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let zeros = |n: usize| vec![0u32; n.max(1)];
        let uniform = uniform_buffer(device, "search params", &params);
        let bucket = storage_buffer(device, "search bucket", &zeros(batch * robots));
        let counts = storage_buffer(device, "search counts", &zeros(batch * table));
        let starts = storage_buffer(device, "search starts", &zeros(batch * table));
        let block_sums = storage_buffer(device, "search block sums", &zeros(batch * blocks));
        let sorted = storage_buffer(device, "search sorted", &zeros(batch * robots));
        let lists = storage_buffer(device, "neighbour lists", &zeros(batch * robots * capacity));
        let found = storage_buffer(device, "neighbours found", &zeros(batch * robots));
        let overflow = storage_buffer(device, "neighbour overflow", &zeros(batch * robots));
        let source =
            format!("{}\n{}\n{}", T::PRELUDE, crate::batch::COMMON, include_str!("../../../shaders/neighbours.wgsl"));
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("neighbours"),
            source: wgpu::ShaderSource::Wgsl(source.into()),
        });
        let all = [&uniform, &positions, &bucket, &counts, &starts, &block_sums, &sorted, &lists, &found, &overflow];
        let bytes = [&bucket, &counts, &starts, &block_sums, &sorted, &lists, &found, &overflow]
            .iter()
            .map(|b| b.size() as usize)
            .sum();
        let max = gpu.limits.max_compute_workgroups_per_dimension.max(1) as usize;
        let groups = |threads: usize| {
            let (x, y) = super::grid(threads.div_ceil(WORKGROUP), max);
            [x as u32, y as u32, 1]
        };
        let entries = [
            ("clear", groups(batch * table)),
            ("keys", groups(batch * robots)),
            ("scan_blocks", [blocks as u32, batch as u32, 1]),
            ("scan_totals", [batch as u32, 1, 1]),
            ("scan_apply", groups(batch * table)),
            ("scatter", groups(batch * robots)),
            ("gather", groups(batch * robots)),
        ];
        let kernels = entries
            .iter()
            .map(|&(entry, dispatch)| {
                let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                    label: Some(entry),
                    layout: None,
                    module: &module,
                    entry_point: Some(entry),
                    compilation_options: Default::default(),
                    cache: None,
                });
                let layout = pipeline.get_bind_group_layout(0);
                // Auto layouts hold only the bindings an entry uses.
                let used: Vec<wgpu::BindGroupEntry> = all
                    .iter()
                    .enumerate()
                    .filter(|(binding, _)| binding_used(entry, *binding))
                    .map(|(binding, buffer)| wgpu::BindGroupEntry {
                        binding: binding as u32,
                        resource: buffer.as_entire_binding(),
                    })
                    .collect();
                let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some(entry),
                    layout: &layout,
                    entries: &used,
                });
                (pipeline, group, dispatch)
            })
            .collect();
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(Error::Gpu { message: format!("building the neighbour search: {e}") });
        }
        Ok(Self { robots, batch, capacity, positions, lists, found, overflow, bytes, kernels })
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
        let (n, k) = (self.robots, self.capacity);
        let found: Vec<u32> = read_back(&gpu.device, &gpu.queue, &self.found, self.batch * n)?;
        let lists: Vec<u32> = read_back(&gpu.device, &gpu.queue, &self.lists, self.batch * n * k)?;
        Ok((0..self.batch)
            .map(|b| {
                let mut out = NeighbourLists { offsets: vec![0], indices: Vec::new() };
                for i in 0..n {
                    let r = b * n + i;
                    out.indices.extend_from_slice(&lists[r * k..r * k + found[r] as usize]);
                    out.offsets.push(out.indices.len() as u32);
                }
                out
            })
            .collect())
    }

    /// An error naming the first robot that has had more neighbours than the capacity in some
    /// search so far, with its largest count.
    pub(super) fn check(&self, gpu: &Gpu) -> Result<()> {
        let overflow: Vec<u32> = read_back(&gpu.device, &gpu.queue, &self.overflow, self.batch * self.robots)?;
        match overflow.iter().position(|&c| c > 0) {
            None => Ok(()),
            Some(r) => Err(Error::Gpu {
                message: format!(
                    "robot {} of batch copy {} has {} neighbours within the cutoff, more than the GPU search's capacity of {}: use --backend cpu",
                    r % self.robots,
                    r / self.robots,
                    overflow[r],
                    self.capacity
                ),
            }),
        }
    }
}

/// Whether entry point `entry` of `neighbours.wgsl` uses binding `binding`.
fn binding_used(entry: &str, binding: usize) -> bool {
    let used: &[usize] = match entry {
        "clear" => &[0, 3],
        "keys" => &[0, 1, 2, 3],
        "scan_blocks" => &[0, 3, 4, 5],
        "scan_totals" => &[0, 5],
        "scan_apply" => &[0, 3, 4, 5],
        "scatter" => &[0, 2, 3, 6],
        _ => &[0, 1, 3, 4, 6, 7, 8, 9],
    };
    used.contains(&binding)
}

/// The fewest neighbours a list has room for.
const CAPACITY_MIN: usize = 64;

/// The list capacity for the neighbour collision of `layout`: room for twice the most
/// neighbours a robot has at the start, plus 16, at least [`CAPACITY_MIN`] and a multiple of 8,
/// but no more than lets every robot's list fit one binding of `limit` bytes. An error where
/// not even the start's lists fit.
pub(super) fn capacity(layout: &BatchLayout, limit: usize) -> Result<usize> {
    let Some(nc) = layout.neighbours else { return Ok(0) };
    let team = layout.robots * layout.dim;
    let most = layout
        .positions
        .chunks_exact(team.max(1))
        .map(|q| nc.lists(&DVector::from_column_slice(q), layout.dim).max())
        .max()
        .unwrap_or(0);
    let want = (2 * most + 16).max(CAPACITY_MIN).next_multiple_of(8);
    let fit = limit / (4 * layout.batch * layout.robots).max(1);
    if fit <= most {
        return Err(Error::Gpu {
            message: format!(
                "the GPU's neighbour lists for {} robots × {} copies with {most} neighbours per robot at the start need more than the adapter's largest storage binding ({limit} bytes): use a smaller batch or --backend cpu",
                layout.robots, layout.batch
            ),
        });
    }
    Ok(want.min(fit))
}
