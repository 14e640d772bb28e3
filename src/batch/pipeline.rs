//! The batched evaluator on the GPU: buffers and pipelines created once for a layout and
//! reused for every evaluation and step; a run of many steps is one stream of dispatches with
//! no readback in between.

use super::layout::*;
use crate::error::{Error, Result};
use crate::gpu::{read_back, storage_buffer, uniform_buffer, Gpu};
use crate::sim::Integrator;

const COMMON: &str = include_str!("../../shaders/common.wgsl");

/// The stages' shaders in order, without the shared definitions.
pub const STAGES: [(&str, &str); 6] = [
    ("evaluate", include_str!("../../shaders/evaluate.wgsl")),
    ("reduce", include_str!("../../shaders/reduce.wgsl")),
    ("resolve", include_str!("../../shaders/resolve.wgsl")),
    ("integrate", include_str!("../../shaders/integrate.wgsl")),
    ("cg", include_str!("../../shaders/cg.wgsl")),
    ("metrics", include_str!("../../shaders/metrics.wgsl")),
];

/// The complete WGSL of stage `index`: the shared definitions, then the stage.
pub fn shader_source(index: usize) -> String {
    format!("{COMMON}\n{}", STAGES[index].1)
}

/// How many threads a kernel runs.
#[derive(Clone, Copy)]
enum Threads {
    Slots,
    Robots,
    Goals,
    /// One workgroup per batch copy.
    Copies,
}

/// One entry point with its bind group.
struct Kernel {
    pipeline: wgpu::ComputePipeline,
    bind_group: wgpu::BindGroup,
    threads: Threads,
}

/// The kernels of [`GpuBatch`], by name.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Pass {
    /// Stage 1.
    Evaluate,
    /// Stage 2.
    Reduce,
    /// Stage 3 (forest).
    Resolve,
    /// Semi-implicit Euler.
    Euler,
    /// Saves the step's start for RK4.
    Rk4Begin,
    /// RK4 after its first evaluation.
    Rk4K1,
    /// RK4 after its second evaluation.
    Rk4K2,
    /// RK4 after its third evaluation.
    Rk4K3,
    /// RK4 after its fourth evaluation.
    Rk4Finish,
    /// Which cycling goals have arrived.
    GoalsArrived,
    /// Cycling goals advance by group.
    GoalsAdvance,
    /// Centralized: conjugate gradients, one workgroup per copy.
    CgSolve,
    /// The run's metrics at the current state.
    Observe,
    /// The jerk of the accelerations at a step's start.
    ObserveJerk,
}

impl Pass {
    fn kernel(self) -> (usize, &'static str, Threads) {
        use Pass::*;
        match self {
            Evaluate => (0, "main", Threads::Slots),
            Reduce => (1, "main", Threads::Robots),
            Resolve => (2, "main", Threads::Robots),
            Euler => (3, "euler", Threads::Robots),
            Rk4Begin => (3, "rk4_begin", Threads::Robots),
            Rk4K1 => (3, "rk4_k1", Threads::Robots),
            Rk4K2 => (3, "rk4_k2", Threads::Robots),
            Rk4K3 => (3, "rk4_k3", Threads::Robots),
            Rk4Finish => (3, "rk4_finish", Threads::Robots),
            GoalsArrived => (3, "goals_arrived", Threads::Goals),
            GoalsAdvance => (3, "goals_advance", Threads::Goals),
            CgSolve => (4, "main", Threads::Copies),
            Observe => (5, "observe", Threads::Copies),
            ObserveJerk => (5, "observe_jerk", Threads::Robots),
        }
    }

    const ALL: [Pass; 14] = [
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
    ];

    /// Whether the pass belongs to an evaluation (stages 1–3) rather than to the integration.
    pub fn is_evaluation(self) -> bool {
        matches!(self, Pass::Evaluate | Pass::Reduce | Pass::Resolve | Pass::CgSolve)
    }

    /// The passes that resolve accelerations at the current state: the forest's per-robot
    /// solves, or the centralized system by conjugate gradients.
    pub fn evaluation(framework: crate::Framework) -> [Pass; 3] {
        match framework {
            crate::Framework::Decentralized => [Pass::Evaluate, Pass::Reduce, Pass::Resolve],
            crate::Framework::Centralized => [Pass::Evaluate, Pass::Reduce, Pass::CgSolve],
        }
    }

    /// The passes of one step with `integrator`, each evaluation being `evaluation`: the
    /// jerk after the first evaluation (the step's start), the metrics after the goals.
    pub fn step(integrator: Integrator, evaluation: &[Pass]) -> Vec<Pass> {
        let mut passes = Vec::new();
        match integrator {
            Integrator::Euler => {
                passes.extend(evaluation);
                passes.extend([Pass::ObserveJerk, Pass::Euler]);
            }
            Integrator::Rk4 => {
                passes.push(Pass::Rk4Begin);
                for after in [Pass::Rk4K1, Pass::Rk4K2, Pass::Rk4K3, Pass::Rk4Finish] {
                    passes.extend(evaluation);
                    if after == Pass::Rk4K1 {
                        passes.push(Pass::ObserveJerk);
                    }
                    passes.push(after);
                }
            }
        }
        passes.extend([Pass::GoalsArrived, Pass::GoalsAdvance, Pass::Observe]);
        passes
    }
}

/// How a shader binds a buffer.
#[derive(Clone, Copy)]
enum Access {
    Uniform,
    Read,
    Write,
}

/// The GPU side of a [`BatchLayout`].
pub struct GpuBatch {
    params: wgpu::Buffer,
    clock: wgpu::Buffer,
    slots: wgpu::Buffer,
    rmps: wgpu::Buffer,
    positions: wgpu::Buffer,
    velocities: wgpu::Buffer,
    accelerations: wgpu::Buffer,
    singular: wgpu::Buffer,
    limited: wgpu::Buffer,
    cycle_current: wgpu::Buffer,
    cg_scalars: wgpu::Buffer,
    advances: wgpu::Buffer,
    run_metrics: wgpu::Buffer,
    collided: wgpu::Buffer,
    jerk: wgpu::Buffer,
    kernels: Vec<Kernel>,
    counts: [usize; 4],
    state_floats: usize,
    params_now: std::cell::Cell<Params>,
}

/// A copy's metrics accumulated on the device (WGSL twin: `RunMetrics` in `shaders/metrics.wgsl`).
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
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

/// Where a copy's conjugate gradients ended (WGSL twin: `CgScalars` in `shaders/cg.wgsl`).
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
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

fn gpu_error(what: &str, e: impl std::fmt::Display) -> Error {
    Error::Gpu { message: format!("{what}: {e}") }
}

impl GpuBatch {
    /// Creates the buffers, pipelines and bind groups for `layout`. A buffer larger than the
    /// adapter's largest storage binding is an error that names it.
    pub fn new(gpu: &Gpu, layout: &BatchLayout) -> Result<Self> {
        let device = &gpu.device;
        let slot_count = layout.batch * (layout.pairs.len() + layout.unaries.len());
        let robot_count = layout.batch * layout.robots;
        let goal_count = layout.batch * layout.unaries.len();
        let state = layout.positions.len();
        let limit = gpu.limits.max_storage_buffer_binding_size as usize;
        for (name, bytes) in [
            ("leaf slots", slot_count * SLOT * 4),
            ("robot RMPs", robot_count * ROBOT_RMP * 4),
            ("RK4 start states", 2 * state * 4),
        ] {
            if bytes > limit {
                return Err(Error::Gpu {
                    message: format!("{name} need {bytes} bytes, more than the adapter's largest storage binding ({limit} bytes): use a smaller batch"),
                });
            }
        }
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let params = uniform_buffer(device, "params", &Params::new(layout, crate::Framework::Decentralized, 0.0));
        let clock = storage_buffer(device, "clock", &[Clock::default()]);
        let pairs = storage_buffer(device, "pair leaves", &layout.pairs);
        let unaries = storage_buffer(device, "unary leaves", &layout.unaries);
        let cycle_points = storage_buffer(device, "cycle points", &layout.cycle_points);
        let cycle_current = storage_buffer(device, "cycle current", &layout.cycle_current);
        let offsets = storage_buffer(device, "CSR offsets", &layout.offsets);
        let entries = storage_buffer(device, "CSR entries", &layout.entries);
        let positions = storage_buffer(device, "positions", &layout.positions);
        let velocities = storage_buffer(device, "velocities", &layout.velocities);
        let slots = storage_buffer(device, "leaf slots", &vec![0.0f32; slot_count * SLOT]);
        let rmps = storage_buffer(device, "robot RMPs", &vec![0.0f32; robot_count * ROBOT_RMP]);
        let accelerations = storage_buffer(device, "accelerations", &vec![0.0f32; state]);
        let singular = storage_buffer(device, "singular flags", &vec![0u32; robot_count]);
        let start = storage_buffer(device, "RK4 start", &vec![0.0f32; 2 * state]);
        let sums = storage_buffer(device, "RK4 sums", &vec![0.0f32; 2 * state]);
        let limited = storage_buffer(device, "limit flags", &vec![0u32; robot_count]);
        let arrived = storage_buffer(device, "arrived flags", &vec![0u32; goal_count]);
        let advances = storage_buffer(device, "goal advances", &vec![0u32; goal_count]);
        let run_metrics = storage_buffer(device, "run metrics", &vec![RunMetrics::default(); layout.batch]);
        let collided = storage_buffer(device, "collided flags", &vec![0u32; slot_count]);
        let previous = storage_buffer(device, "previous accelerations", &vec![0.0f32; state]);
        let jerk = storage_buffer(device, "jerk", &vec![0.0f32; robot_count]);
        let cg_vectors = storage_buffer(device, "CG vectors", &vec![0.0f32; 4 * state]);
        let cg_scalars = storage_buffer(device, "CG scalars", &vec![CgScalars::default(); layout.batch]);
        use Access::*;
        let bindings: [Vec<(&wgpu::Buffer, Access)>; 6] = [
            vec![
                (&params, Uniform),
                (&pairs, Read),
                (&unaries, Read),
                (&cycle_points, Read),
                (&cycle_current, Read),
                (&positions, Read),
                (&velocities, Read),
                (&slots, Write),
                (&clock, Read),
            ],
            vec![(&params, Uniform), (&offsets, Read), (&entries, Read), (&slots, Read), (&rmps, Write)],
            vec![(&params, Uniform), (&rmps, Read), (&accelerations, Write), (&singular, Write)],
            vec![
                (&params, Uniform),
                (&clock, Write),
                (&positions, Write),
                (&velocities, Write),
                (&accelerations, Read),
                (&start, Write),
                (&sums, Write),
                (&limited, Write),
                (&unaries, Read),
                (&cycle_points, Read),
                (&cycle_current, Write),
                (&arrived, Write),
                (&advances, Write),
            ],
            vec![
                (&params, Uniform),
                (&pairs, Read),
                (&offsets, Read),
                (&entries, Read),
                (&slots, Read),
                (&rmps, Read),
                (&accelerations, Write),
                (&cg_vectors, Write),
                (&cg_scalars, Write),
                (&singular, Write),
            ],
            vec![
                (&params, Uniform),
                (&clock, Read),
                (&pairs, Read),
                (&unaries, Read),
                (&positions, Read),
                (&accelerations, Read),
                (&run_metrics, Write),
                (&collided, Write),
                (&previous, Write),
                (&jerk, Write),
            ],
        ];
        let mut modules = Vec::new();
        let mut layouts = Vec::new();
        let mut groups = Vec::new();
        for (index, (name, _)) in STAGES.iter().enumerate() {
            modules.push(device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some(name),
                source: wgpu::ShaderSource::Wgsl(shader_source(index).into()),
            }));
            let entries: Vec<wgpu::BindGroupLayoutEntry> = bindings[index]
                .iter()
                .enumerate()
                .map(|(b, (_, access))| wgpu::BindGroupLayoutEntry {
                    binding: b as u32,
                    visibility: wgpu::ShaderStages::COMPUTE,
                    ty: wgpu::BindingType::Buffer {
                        ty: match access {
                            Uniform => wgpu::BufferBindingType::Uniform,
                            Read => wgpu::BufferBindingType::Storage { read_only: true },
                            Write => wgpu::BufferBindingType::Storage { read_only: false },
                        },
                        has_dynamic_offset: false,
                        min_binding_size: None,
                    },
                    count: None,
                })
                .collect();
            let bind_layout = device
                .create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor { label: Some(name), entries: &entries });
            let bind_entries: Vec<wgpu::BindGroupEntry> = bindings[index]
                .iter()
                .enumerate()
                .map(|(b, (buffer, _))| wgpu::BindGroupEntry {
                    binding: b as u32,
                    resource: buffer.as_entire_binding(),
                })
                .collect();
            groups.push(device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some(name),
                layout: &bind_layout,
                entries: &bind_entries,
            }));
            layouts.push(device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some(name),
                bind_group_layouts: &[Some(&bind_layout)],
                immediate_size: 0,
            }));
        }
        let kernels = Pass::ALL
            .iter()
            .map(|pass| {
                let (index, entry, threads) = pass.kernel();
                let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                    label: Some(entry),
                    layout: Some(&layouts[index]),
                    module: &modules[index],
                    entry_point: Some(entry),
                    compilation_options: Default::default(),
                    cache: None,
                });
                Kernel { pipeline, bind_group: groups[index].clone(), threads }
            })
            .collect();
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(gpu_error("building the batched evaluator", e));
        }
        Ok(Self {
            params,
            clock,
            slots,
            rmps,
            positions,
            velocities,
            accelerations,
            singular,
            limited,
            cycle_current,
            cg_scalars,
            advances,
            run_metrics,
            collided,
            jerk,
            kernels,
            counts: [slot_count, robot_count, goal_count, layout.batch],
            state_floats: state,
            params_now: std::cell::Cell::new(Params::new(layout, crate::Framework::Decentralized, 0.0)),
        })
    }

    /// Sets the constants of the next passes (framework, time, integrator, limits).
    pub fn set_params(&self, gpu: &Gpu, params: &Params) {
        gpu.queue.write_buffer(&self.params, 0, bytemuck::bytes_of(params));
        self.params_now.set(*params);
    }

    /// The passes of one evaluation with the framework of the last [`GpuBatch::set_params`].
    pub fn evaluation(&self) -> Vec<Pass> {
        let framework = if self.params_now.get().framework == 1 {
            crate::Framework::Decentralized
        } else {
            crate::Framework::Centralized
        };
        Pass::evaluation(framework).to_vec()
    }

    /// Uploads the layout's positions, velocities and cycle points, and resets the clock.
    pub fn upload_states(&self, gpu: &Gpu, layout: &BatchLayout) {
        gpu.queue.write_buffer(&self.positions, 0, bytemuck::cast_slice(&layout.positions));
        gpu.queue.write_buffer(&self.velocities, 0, bytemuck::cast_slice(&layout.velocities));
        gpu.queue.write_buffer(&self.cycle_current, 0, bytemuck::cast_slice(&layout.cycle_current));
        gpu.queue.write_buffer(&self.clock, 0, bytemuck::bytes_of(&Clock::default()));
    }

    /// Replaces the leaf slots (to run later stages on given input).
    pub fn write_slots(&self, gpu: &Gpu, slots: &[f32]) {
        gpu.queue.write_buffer(&self.slots, 0, bytemuck::cast_slice(slots));
    }

    /// Replaces the robot RMPs (to run the resolve stage on given input).
    pub fn write_rmps(&self, gpu: &Gpu, rmps: &[f32]) {
        gpu.queue.write_buffer(&self.rmps, 0, bytemuck::cast_slice(rmps));
    }

    /// Runs `passes` back to back in one submission.
    pub fn run(&self, gpu: &Gpu, passes: &[Pass]) {
        let mut encoder =
            gpu.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("batched evaluator") });
        {
            let mut pass = encoder
                .begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("passes"), timestamp_writes: None });
            let max = gpu.limits.max_compute_workgroups_per_dimension.max(1) as usize;
            for p in passes {
                let kernel = &self.kernels[Pass::ALL.iter().position(|q| q == p).expect("every pass has a kernel")];
                pass.set_pipeline(&kernel.pipeline);
                pass.set_bind_group(0, &kernel.bind_group, &[]);
                let groups = match kernel.threads {
                    Threads::Slots => self.counts[0].div_ceil(64),
                    Threads::Robots => self.counts[1].div_ceil(64),
                    Threads::Goals => self.counts[2].div_ceil(64),
                    Threads::Copies => self.counts[3],
                };
                let (x, y) = grid(groups, max);
                pass.dispatch_workgroups(x as u32, y as u32, 1);
            }
        }
        gpu.queue.submit([encoder.finish()]);
    }

    /// Runs one evaluation: accelerations at the current state.
    pub fn evaluate(&self, gpu: &Gpu) {
        self.run(gpu, &self.evaluation());
    }

    /// Runs `steps` steps with `integrator`, in submissions of at most 64 steps.
    pub fn step(&self, gpu: &Gpu, integrator: Integrator, steps: usize) {
        let one = Pass::step(integrator, &self.evaluation());
        for chunk in (0..steps).collect::<Vec<_>>().chunks(64) {
            self.run(gpu, &one.repeat(chunk.len()));
        }
    }

    /// The leaf slots.
    pub fn read_slots(&self, gpu: &Gpu) -> Result<Vec<f32>> {
        read_back(&gpu.device, &gpu.queue, &self.slots, self.counts[0] * SLOT)
    }

    /// The robot RMPs.
    pub fn read_rmps(&self, gpu: &Gpu) -> Result<Vec<f32>> {
        read_back(&gpu.device, &gpu.queue, &self.rmps, self.counts[1] * ROBOT_RMP)
    }

    /// The accelerations `[d][B][N]` and the singular-metric flags (sticky over a run).
    pub fn read_accelerations(&self, gpu: &Gpu) -> Result<(Vec<f32>, Vec<u32>)> {
        Ok((
            read_back(&gpu.device, &gpu.queue, &self.accelerations, self.state_floats)?,
            read_back(&gpu.device, &gpu.queue, &self.singular, self.counts[1])?,
        ))
    }

    /// Positions and velocities `[d][B][N]`.
    pub fn read_states(&self, gpu: &Gpu) -> Result<(Vec<f32>, Vec<f32>)> {
        Ok((
            read_back(&gpu.device, &gpu.queue, &self.positions, self.state_floats)?,
            read_back(&gpu.device, &gpu.queue, &self.velocities, self.state_floats)?,
        ))
    }

    /// The metrics accumulated so far: per copy, the collided flags `[B][P + U]`, and the jerk
    /// sums per robot.
    pub fn read_metrics(&self, gpu: &Gpu) -> Result<(Vec<RunMetrics>, Vec<u32>, Vec<f32>)> {
        Ok((
            read_back(&gpu.device, &gpu.queue, &self.run_metrics, self.counts[3])?,
            read_back(&gpu.device, &gpu.queue, &self.collided, self.counts[0])?,
            read_back(&gpu.device, &gpu.queue, &self.jerk, self.counts[1])?,
        ))
    }

    /// How many times each cycling goal `[B][U]` has advanced.
    pub fn read_advances(&self, gpu: &Gpu) -> Result<Vec<u32>> {
        read_back(&gpu.device, &gpu.queue, &self.advances, self.counts[2])
    }

    /// Where each copy's last conjugate-gradient solve ended.
    pub fn read_cg(&self, gpu: &Gpu) -> Result<Vec<CgScalars>> {
        read_back(&gpu.device, &gpu.queue, &self.cg_scalars, self.counts[3])
    }

    /// The limit flags (one per robot, sticky), the cycle points' indices and the clock.
    pub fn read_run_state(&self, gpu: &Gpu) -> Result<(Vec<u32>, Vec<u32>, Clock)> {
        let clock: Vec<Clock> = read_back(&gpu.device, &gpu.queue, &self.clock, 1)?;
        Ok((
            read_back(&gpu.device, &gpu.queue, &self.limited, self.counts[1])?,
            read_back(&gpu.device, &gpu.queue, &self.cycle_current, self.counts[2])?,
            clock[0],
        ))
    }
}
