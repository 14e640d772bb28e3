//! The batched evaluator on the GPU: buffers and pipelines created once for a layout and
//! reused for every evaluation; each stage a dispatch of its shader, no readback in between.

use std::ops::Range;

use super::layout::*;
use crate::error::{Error, Result};
use crate::gpu::{read_back, storage_buffer, uniform_buffer, Gpu};

const COMMON: &str = include_str!("../../shaders/common.wgsl");

/// The stages in order, with their WGSL (without the shared definitions).
pub const STAGES: [(&str, &str); 3] = [
    ("evaluate", include_str!("../../shaders/evaluate.wgsl")),
    ("reduce", include_str!("../../shaders/reduce.wgsl")),
    ("resolve", include_str!("../../shaders/resolve.wgsl")),
];

/// The complete WGSL of stage `index`: the shared definitions, then the stage.
pub fn shader_source(index: usize) -> String {
    format!("{COMMON}\n{}", STAGES[index].1)
}

/// The GPU side of a [`BatchLayout`].
pub struct GpuBatch {
    params: wgpu::Buffer,
    slots: wgpu::Buffer,
    rmps: wgpu::Buffer,
    positions: wgpu::Buffer,
    velocities: wgpu::Buffer,
    accelerations: wgpu::Buffer,
    singular: wgpu::Buffer,
    pipelines: Vec<wgpu::ComputePipeline>,
    bind_groups: Vec<wgpu::BindGroup>,
    /// Threads of each stage.
    threads: [usize; 3],
    slot_floats: usize,
    robot_count: usize,
    state_floats: usize,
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
        let limit = gpu.limits.max_storage_buffer_binding_size as usize;
        for (name, bytes) in [
            ("leaf slots", slot_count * SLOT * 4),
            ("robot RMPs", robot_count * ROBOT_RMP * 4),
            ("positions", layout.positions.len() * 4),
        ] {
            if bytes > limit {
                return Err(Error::Gpu { message: format!("{name} need {bytes} bytes, more than the adapter's largest storage binding ({limit} bytes): use a smaller batch") });
            }
        }
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let params = uniform_buffer(device, "params", &Params::new(layout, crate::Framework::Decentralized, 0.0));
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
        let accelerations = storage_buffer(device, "accelerations", &vec![0.0f32; layout.positions.len()]);
        let singular = storage_buffer(device, "singular flags", &vec![0u32; robot_count]);
        let bindings: [Vec<&wgpu::Buffer>; 3] = [
            vec![&params, &pairs, &unaries, &cycle_points, &cycle_current, &positions, &velocities, &slots],
            vec![&params, &offsets, &entries, &slots, &rmps],
            vec![&params, &rmps, &accelerations, &singular],
        ];
        let mut pipelines = Vec::new();
        let mut bind_groups = Vec::new();
        for (index, (name, _)) in STAGES.iter().enumerate() {
            let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some(name),
                source: wgpu::ShaderSource::Wgsl(shader_source(index).into()),
            });
            let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some(name),
                layout: None,
                module: &module,
                entry_point: Some("main"),
                compilation_options: Default::default(),
                cache: None,
            });
            let entries: Vec<wgpu::BindGroupEntry> = bindings[index]
                .iter()
                .enumerate()
                .map(|(b, buffer)| wgpu::BindGroupEntry { binding: b as u32, resource: buffer.as_entire_binding() })
                .collect();
            bind_groups.push(device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some(name),
                layout: &pipeline.get_bind_group_layout(0),
                entries: &entries,
            }));
            pipelines.push(pipeline);
        }
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(gpu_error("building the batched evaluator", e));
        }
        Ok(Self {
            params,
            slots,
            rmps,
            positions,
            velocities,
            accelerations,
            singular,
            pipelines,
            bind_groups,
            threads: [slot_count, robot_count, robot_count],
            slot_floats: slot_count * SLOT,
            robot_count,
            state_floats: layout.positions.len(),
        })
    }

    /// Sets the framework and time of the next evaluation.
    pub fn set_params(&self, gpu: &Gpu, params: &Params) {
        gpu.queue.write_buffer(&self.params, 0, bytemuck::bytes_of(params));
    }

    /// Uploads the layout's positions and velocities.
    pub fn upload_states(&self, gpu: &Gpu, layout: &BatchLayout) {
        gpu.queue.write_buffer(&self.positions, 0, bytemuck::cast_slice(&layout.positions));
        gpu.queue.write_buffer(&self.velocities, 0, bytemuck::cast_slice(&layout.velocities));
    }

    /// Replaces the leaf slots (to run later stages on given input).
    pub fn write_slots(&self, gpu: &Gpu, slots: &[f32]) {
        gpu.queue.write_buffer(&self.slots, 0, bytemuck::cast_slice(slots));
    }

    /// Replaces the robot RMPs (to run the resolve stage on given input).
    pub fn write_rmps(&self, gpu: &Gpu, rmps: &[f32]) {
        gpu.queue.write_buffer(&self.rmps, 0, bytemuck::cast_slice(rmps));
    }

    /// Runs `stages` (indices into [`STAGES`]) back to back in one submission.
    pub fn run(&self, gpu: &Gpu, stages: Range<usize>) {
        let mut encoder =
            gpu.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("batched evaluator") });
        {
            let mut pass = encoder
                .begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("stages"), timestamp_writes: None });
            let max = gpu.limits.max_compute_workgroups_per_dimension.max(1) as usize;
            for s in stages {
                let groups = self.threads[s].div_ceil(64).max(1);
                let (x, y) = if groups <= max { (groups, 1) } else { (max, groups.div_ceil(max)) };
                pass.set_pipeline(&self.pipelines[s]);
                pass.set_bind_group(0, &self.bind_groups[s], &[]);
                pass.dispatch_workgroups(x as u32, y as u32, 1);
            }
        }
        gpu.queue.submit([encoder.finish()]);
    }

    /// The leaf slots.
    pub fn read_slots(&self, gpu: &Gpu) -> Result<Vec<f32>> {
        read_back(&gpu.device, &gpu.queue, &self.slots, self.slot_floats)
    }

    /// The robot RMPs.
    pub fn read_rmps(&self, gpu: &Gpu) -> Result<Vec<f32>> {
        read_back(&gpu.device, &gpu.queue, &self.rmps, self.robot_count * ROBOT_RMP)
    }

    /// The accelerations `[d][B][N]` and the singular-metric flags.
    pub fn read_accelerations(&self, gpu: &Gpu) -> Result<(Vec<f32>, Vec<u32>)> {
        Ok((
            read_back(&gpu.device, &gpu.queue, &self.accelerations, self.state_floats)?,
            read_back(&gpu.device, &gpu.queue, &self.singular, self.robot_count)?,
        ))
    }
}
