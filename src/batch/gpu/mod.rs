//! The batched pipeline on the GPU: buffers and pipelines created once for a layout and
//! reused for every evaluation and step; a run of many steps is one stream of dispatches with
//! no readback in between. It computes in `f32` or, on adapters with float64, in `f64`
//! ([`Precision`]); its CPU twin is the CPU pipeline in the same scalar (`batch::cpu`).

mod buffers;
mod cg;
mod evaluate;
mod integrate;
mod kernels;
mod metrics;
mod neighbour_pairs;
mod precision;
mod readback;
mod reduce;
mod refinement;
mod resolve;
mod search;
mod spec;
mod stage;
mod tables;

pub use buffers::REFINEMENT_BYTES;
pub use precision::GpuReal;
pub use refinement::{double_single_works, double_single_works_in, Refinement, WIDE_DS};
pub use search::GpuSearch;
pub use spec::{Access, Buf};
pub use stage::{STAGES, STAGE_BINDINGS};
pub use tables::*;

use super::backend::{BatchBackend, CgReport, SLOT};
use super::layout::BatchLayout;
use super::params::{Clock, RunParams};
use super::report::Tallies;
use super::schedule::Pass;
use crate::error::{Error, Result};
use crate::gpu::Gpu;
use crate::real::Precision;
use crate::run::{Backend, Integrator};

use buffers::{rmp_entries, Buffers};
use kernels::{bind_group, grid, module, searches_before, Counts, Kernel, Module, KERNEL_PASSES};
use spec::{Repeat, Threads};
use stage::Stage;

/// The share of its room a copy's neighbour lists may fill before the room grows.
const ROOM_FILLED: f64 = 0.85;

/// Steps of a run between checks of the neighbour lists' room, counted from `configure` (so
/// the same whatever pieces the caller steps in): a gathering crowd's pairs grow by far less
/// than the room's headroom over ROOM_FILLED in that time (0.1 s at the crowd built-ins'
/// 0.005 s), where Monte Carlo's readbacks every 100 steps let `circle-swap` outgrow it.
const ROOM_CHECK: usize = 20;

/// Dispatches one submission holds at most (a run's steps are cut into submissions of at most
/// 64 steps, fewer where a step has many).
const DISPATCHES_PER_SUBMISSION: usize = 4096;

/// The batched pipeline on a GPU in the scalar `T`, for one [`BatchLayout`].
pub struct GpuBatch<T> {
    gpu: Gpu,
    layout: BatchLayout,
    run: RunParams,
    buffers: Buffers,
    /// The stages built, in [`Stage::ALL`]'s order.
    stages: Vec<Option<Module>>,
    /// Each pass's kernels, in [`KERNEL_PASSES`] order.
    kernels: Vec<Vec<Kernel>>,
    /// The neighbour search's kernels (none without a neighbour collision).
    search_kernels: Vec<Kernel>,
    /// Whether the neighbour lists are those of the robots' current positions.
    searched: bool,
    /// What it can run (see [`GpuBatch::only`]).
    scope: Scope,
    /// Threads of each kind.
    counts: Counts,
    refinement: Refinement,
    /// Rounds one `rounds` dispatch runs ([`rounds_per_dispatch`], as `Params` has it).
    rounds_per_dispatch: usize,
    /// Steps since `configure` (for [`ROOM_CHECK`]).
    stepped: usize,
    scalar: std::marker::PhantomData<T>,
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
pub(super) struct Scope {
    /// The centralized solve (five state-sized vectors, the refinement's two, the preconditioner's
    /// groups and factors, the Lanczos coefficients, its kernels).
    centralized: bool,
    /// RK4 (the step's start and the stages' sums: four state-sized vectors).
    rk4: bool,
}

impl Scope {
    const ALL: Scope = Scope { centralized: true, rk4: true };
}

/// The refusal of a centralized run (or its solves' report) by a pipeline opened for the
/// RMP-forest only ([`GpuBatch::only`]).
pub(super) fn forest_only() -> Error {
    Error::Gpu { message: "this GPU pipeline was opened for the RMP-forest only".into() }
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

    /// The pipeline of `layout` with `refinement`, for what `scope` runs: its checks, buffers,
    /// stages and kernels.
    fn build(gpu: &Gpu, layout: BatchLayout, refinement: Refinement, scope: Scope) -> Result<Self> {
        Self::refuse_precision(gpu, refinement)?;
        let device = &gpu.device;
        let limit = Self::check_sizes(gpu, &layout, scope)?;
        let capacity = search::capacity(&layout, limit)?;
        let errors = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let run = RunParams::at(&layout, crate::Framework::Decentralized, 0.0);
        let buffers = Buffers::new::<T>(gpu, &layout, &run, capacity, scope)?;
        if let Some((name, bytes)) = buffers.oversized(limit as u64) {
            return Err(Error::Gpu {
                message: format!("the `{name}` buffer needs {bytes} bytes, more than the adapter's largest storage binding ({limit} bytes): use a smaller batch or swarm, or {}", crate::frontend::suggest("backend", "cpu")),
            });
        }
        let stages = Self::stages(device, &buffers, refinement, scope);
        let (kernels, search_kernels) = Self::kernels(device, &stages, &buffers);
        if let Some(e) = pollster::block_on(errors.pop()) {
            return Err(Error::Gpu { message: format!("building the batched evaluator: {e}") });
        }
        let counts = Counts::of(&layout);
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
            stepped: 0,
            scalar: std::marker::PhantomData,
        })
    }

    /// An error where the pipeline's scalar or its refinement is not on `gpu`.
    fn refuse_precision(gpu: &Gpu, refinement: Refinement) -> Result<()> {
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
        Ok(())
    }

    /// The adapter's largest storage binding, or an error naming the first of `layout`'s
    /// largest buffers that exceeds it.
    fn check_sizes(gpu: &Gpu, layout: &BatchLayout, scope: Scope) -> Result<usize> {
        let centralized = scope.centralized;
        let width = std::mem::size_of::<T>();
        let Counts { slots, robots, .. } = Counts::of(layout);
        let limit = gpu.limits.max_storage_buffer_binding_size as usize;
        for (name, bytes) in [
            ("leaf slots", slots * SLOT * width),
            ("robot RMPs", robots * rmp_entries(layout.dim).len() * width),
            ("RK4 start states", 2 * robots * layout.dim * width * scope.rk4 as usize),
            ("CG vectors", 5 * robots * layout.dim * width * centralized as usize),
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
        Ok(limit)
    }

    /// The stages `refinement` and `scope` use, built; `None` in the place of the others
    /// ([`Stage::built`]).
    fn stages(device: &wgpu::Device, buffers: &Buffers, refinement: Refinement, scope: Scope) -> Vec<Option<Module>> {
        let search = buffers.search.is_some();
        Stage::ALL
            .iter()
            .map(|&k| {
                k.built(scope, refinement, search)
                    .then(|| module::<T>(device, k, &buffers.bindings(k), buffers.stand_ins()))
            })
            .collect()
    }

    /// Each pass's kernels (in [`KERNEL_PASSES`] order): those of the built `stages`, in
    /// [`Stage::ALL`]'s order; and the neighbour search's.
    fn kernels(device: &wgpu::Device, stages: &[Option<Module>], buffers: &Buffers) -> (Vec<Vec<Kernel>>, Vec<Kernel>) {
        let kernels = KERNEL_PASSES
            .iter()
            .map(|&pass| {
                let built = Stage::ALL.iter().zip(stages).filter_map(|(&k, m)| m.as_ref().map(|m| (k, m)));
                let own = built
                    .flat_map(|(k, m)| k.spec().kernels.iter().filter(move |s| s.pass == pass).map(move |s| (k, m, s)));
                own.map(|(stage, built, spec)| Kernel {
                    pipeline: built.pipeline(device, spec.entry),
                    bind_group: built.group.clone(),
                    stage: Some(stage),
                    threads: spec.threads,
                    repeat: spec.repeat,
                })
                .collect()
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
        (kernels, search_kernels)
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
                let search = !searched && searches_before(p);
                let kernels = self.search_kernels.iter().filter(|_| search).chain(self.program(p));
                searched = (searched || search) && !p.moves_robots();
                for kernel in kernels {
                    let groups = self.counts.workgroups(kernel.threads, &self.layout);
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
        for (&k, built) in Stage::ALL.iter().zip(self.stages.iter_mut()) {
            let binds_lists = k.bindings().iter().any(|&(buffer, _)| buffer == Buf::Lists);
            if let (Some(built), true) = (built, binds_lists) {
                built.group = bind_group(&self.gpu.device, k.name(), &built.bind_layout, &self.buffers.bindings(k));
            }
        }
        for kernel in self.kernels.iter_mut().flatten() {
            if let Some(stage) = kernel.stage.and_then(|k| self.stages[k.index()].as_ref()) {
                kernel.bind_group = stage.group.clone();
            }
        }
        self.rounds_per_dispatch = rounds_per_dispatch(&self.layout, capacity) as usize;
        let params = Params::<T>::new(&self.layout, &self.run, capacity);
        self.gpu.queue.write_buffer(&self.buffers.state.params, 0, bytemuck::bytes_of(&params));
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
                Repeat::Rounds => program.extend(std::iter::repeat_n(&kernels[k], rounds)),
                Repeat::PerCorrection | Repeat::RoundsPerCorrection => {
                    // One correction: the run of kernels that repeat per correction.
                    let end = (k..kernels.len()).find(|&e| kernels[e].repeat == Repeat::Once).unwrap_or(kernels.len());
                    for _ in 0..self.run.refinements.max(1) {
                        for kernel in &kernels[k..end] {
                            let times = if kernel.repeat == Repeat::RoundsPerCorrection { rounds } else { 1 };
                            program.extend(std::iter::repeat_n(kernel, times));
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
            .map(|&p| self.program(p).len() + if searches_before(p) { self.search_kernels.len() } else { 0 })
            .sum()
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
            return Err(forest_only());
        }
        if run.integrator == Integrator::Rk4 && !self.scope.rk4 {
            return Err(Error::Gpu { message: "this GPU pipeline was opened for semi-implicit Euler only".into() });
        }
        self.run = *run;
        self.stepped = 0;
        self.gpu.queue.write_buffer(
            &self.buffers.state.params,
            0,
            bytemuck::bytes_of(&Params::<T>::new(&self.layout, run, self.capacity())),
        );
        // The worst solve is tracked from here.
        if let Some(solve) = &self.buffers.solve {
            let fresh = vec![CgScalars::<T>::default(); self.layout.batch];
            self.gpu.queue.write_buffer(&solve.scalars, 0, bytemuck::cast_slice(&fresh));
        }
        Ok(())
    }

    fn run_passes(&mut self, passes: &[Pass]) -> Result<()> {
        self.dispatch(passes);
        Ok(())
    }

    /// In submissions of at most 64 steps (fewer where a step takes many dispatches), with no
    /// readback but, with a neighbour search, a check of its lists' room every [`ROOM_CHECK`]
    /// steps of the run (an error where a copy's lists ran out of room).
    fn step(&mut self, steps: usize) -> Result<()> {
        let one = Pass::step(self.run.integrator, self.run.framework, self.run.monitor);
        let per_submission = (DISPATCHES_PER_SUBMISSION / self.dispatches_per_step().max(1)).clamp(1, 64);
        let searching = self.buffers.search.is_some();
        let mut left = steps;
        while left > 0 {
            let mut chunk = left.min(per_submission);
            if searching {
                chunk = chunk.min(ROOM_CHECK - self.stepped % ROOM_CHECK);
            }
            self.dispatch(&one.repeat(chunk));
            left -= chunk;
            self.stepped += chunk;
            if searching && self.stepped.is_multiple_of(ROOM_CHECK) {
                self.lists_fit()?;
            }
        }
        Ok(())
    }

    fn states(&mut self) -> Result<(Vec<f64>, Vec<f64>)> {
        let state = self.counts.robots * self.layout.dim;
        let x = self.read_f64(&self.buffers.state.positions, state)?;
        let v = self.read_f64(&self.buffers.state.velocities, state)?;
        Ok((self.layout.from_soa(&x), self.layout.from_soa(&v)))
    }

    fn headings(&mut self) -> Result<Vec<[f64; 3]>> {
        if self.layout.kinds.is_empty() {
            return Ok(Vec::new());
        }
        let headings = self.read_f64(&self.buffers.state.headings, 3 * self.counts.robots)?;
        Ok(headings.chunks_exact(3).map(|h| [h[0], h[1], h[2]]).collect())
    }

    fn set_states(&mut self, x: &[f64], v: &[f64]) -> Result<()> {
        self.write_reals(&self.buffers.state.positions, &self.layout.to_soa(x));
        self.write_reals(&self.buffers.state.velocities, &self.layout.to_soa(v));
        Ok(())
    }

    fn accelerations(&mut self) -> Result<Vec<f64>> {
        let a = self.read_f64(&self.buffers.state.accelerations, self.counts.robots * self.layout.dim)?;
        Ok(self.layout.from_soa(&a))
    }

    fn singular(&mut self) -> Result<Vec<bool>> {
        self.read_flags(&self.buffers.state.singular, self.counts.robots)
    }

    fn cg(&mut self) -> Result<Vec<CgReport>> {
        self.read_cg()
    }

    fn tallies(&mut self) -> Result<Tallies> {
        self.read_tallies()
    }

    /// An error where a copy's lists have run out of room; otherwise, where the last search
    /// filled more than `ROOM_FILLED` of it, the room grows to `search::grown` of those
    /// pairs (as far as a binding holds).
    fn lists_fit(&mut self) -> Result<()> {
        let Some(search) = &self.buffers.search else { return Ok(()) };
        let most = search.check(&self.gpu)?;
        let limit = self.gpu.limits.max_storage_buffer_binding_size as usize;
        let room = search::grown(most, &self.layout, limit);
        if most as f64 > ROOM_FILLED * self.capacity() as f64 && room > self.capacity() {
            self.grow_lists(room);
        }
        Ok(())
    }

    fn clock(&mut self) -> Result<Clock> {
        Ok(self.read::<Clock>(&self.buffers.state.clock, 1)?[0])
    }

    fn memory_bytes(&self) -> usize {
        self.buffers.bytes()
    }
}
