//! The GPU pipeline's kernels: how many threads each runs and how often (each stage's file
//! lists its own), the passes in the order the pipeline keeps their kernels, and the shader
//! modules, layouts and bind groups they run with.

use super::precision::GpuReal;
use super::spec::{Access, Repeat, Threads};
use super::stage::Stage;
use crate::batch::layout::BatchLayout;
use crate::batch::schedule::Pass;

/// One entry point with its bind group.
pub(super) struct Kernel {
    pub(super) pipeline: wgpu::ComputePipeline,
    pub(super) bind_group: wgpu::BindGroup,
    /// Its stage (none for the neighbour search's).
    pub(super) stage: Option<Stage>,
    pub(super) threads: Threads,
    pub(super) repeat: Repeat,
}

/// A shader module with its pipeline layout, its bind group layout and the bind group of its
/// buffers.
pub(super) struct Module {
    pub(super) module: wgpu::ShaderModule,
    pub(super) pipeline_layout: wgpu::PipelineLayout,
    pub(super) bind_layout: wgpu::BindGroupLayout,
    pub(super) group: wgpu::BindGroup,
}

/// Whether `pass` reads the neighbour lists of the current positions (where the robots have
/// moved since the last search, the search runs first).
pub(super) fn searches_before(pass: Pass) -> bool {
    matches!(pass, Pass::Reduce | Pass::Observe)
}

/// The passes in the order of [`GpuBatch`]'s kernels.
pub(super) const KERNEL_PASSES: [Pass; 15] = [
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

impl Module {
    /// The compute pipeline of entry point `entry`.
    pub(super) fn pipeline(&self, device: &wgpu::Device, entry: &str) -> wgpu::ComputePipeline {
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

/// A buffer bound at a `@binding` number, and how.
pub(super) type Binding<'a> = (u32, &'a wgpu::Buffer, Access);

/// One stage's shader module (in the scalar `T`, with `stand_ins` for files whose buffers the
/// pipeline lacks: [`crate::batch::shaders::assemble_with`]) and layouts, with its bind group.
pub(super) fn module<T: GpuReal>(
    device: &wgpu::Device,
    stage: Stage,
    bindings: &[Binding],
    stand_ins: &[(&str, &str)],
) -> Module {
    let source = crate::batch::shaders::complete(T::PRELUDE, stage.spec().files, stand_ins);
    module_with(device, stage.name(), source, bindings)
}

/// The bind group of `bindings` for `layout`.
pub(super) fn bind_group(
    device: &wgpu::Device,
    name: &str,
    layout: &wgpu::BindGroupLayout,
    bindings: &[Binding],
) -> wgpu::BindGroup {
    let entries: Vec<wgpu::BindGroupEntry> = bindings
        .iter()
        .map(|&(binding, buffer, _)| wgpu::BindGroupEntry { binding, resource: buffer.as_entire_binding() })
        .collect();
    device.create_bind_group(&wgpu::BindGroupDescriptor { label: Some(name), layout, entries: &entries })
}

/// The shader module `name` of WGSL `source`, with layouts and a bind group for `bindings`
/// (every entry point of the module may use any of them; those it declares but the pipeline
/// does not bind it must not use).
pub(super) fn module_with(device: &wgpu::Device, name: &str, source: String, bindings: &[Binding]) -> Module {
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
        .map(|&(binding, _, access)| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::Buffer { ty: ty(access), has_dynamic_offset: false, min_binding_size: None },
            count: None,
        })
        .collect();
    let bind_layout =
        device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor { label: Some(name), entries: &entries });
    let group = bind_group(device, name, &bind_layout, bindings);
    let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some(name),
        bind_group_layouts: &[Some(&bind_layout)],
        immediate_size: 0,
    });
    Module { module, pipeline_layout, bind_layout, group }
}

/// `groups` workgroups as a grid of at most `max` per row (at least one).
pub(super) fn grid(groups: usize, max: usize) -> (usize, usize) {
    let groups = groups.max(1);
    if groups <= max {
        (groups, 1)
    } else {
        (max, groups.div_ceil(max))
    }
}

/// How many threads of each kind a pipeline's kernels run over.
#[derive(Clone, Copy, Debug)]
pub(super) struct Counts {
    /// The pair slots of every copy.
    pub(super) slots: usize,
    /// The robots of every copy.
    pub(super) robots: usize,
    /// The unary leaves whose goals cycle ([`cycling_goals`]).
    pub(super) goals: usize,
    /// The batch copies.
    pub(super) copies: usize,
    /// The preconditioner groups of every copy.
    pub(super) groups: usize,
}

impl Counts {
    /// The counts of `layout`'s pipeline.
    pub(super) fn of(layout: &BatchLayout) -> Self {
        Self {
            slots: layout.batch * layout.pairs.len(),
            robots: layout.batch * layout.robots,
            goals: cycling_goals(layout),
            copies: layout.batch,
            groups: layout.batch * (layout.groups.len() - 1),
        }
    }

    /// The workgroups a kernel of `threads` dispatches (none: it is not dispatched).
    pub(super) fn workgroups(&self, threads: Threads, layout: &BatchLayout) -> usize {
        match threads {
            Threads::Slots => self.slots.div_ceil(64),
            Threads::Robots => self.robots.div_ceil(64),
            Threads::Goals => self.goals.div_ceil(64),
            Threads::Copies => self.copies,
            Threads::Groups => self.groups.div_ceil(64),
            Threads::RobotsByCopy => layout.batch * robot_workgroups(layout),
            Threads::CopySegments => layout.batch.div_ceil(64 / copy_lanes(layout)),
            Threads::RobotSegments => (layout.batch * robot_workgroups(layout)).div_ceil(64 / copy_lanes(layout)),
            Threads::Grid(_) => 1,
        }
    }
}

/// Workgroups of 64 robots one copy of `layout` takes where no workgroup spans two copies
/// (twin: `robot_workgroups` in `shaders/common.wgsl`).
pub(super) fn robot_workgroups(layout: &BatchLayout) -> usize {
    layout.robots.div_ceil(64)
}

/// The threads a copy's metrics take in a workgroup: its leaves or its robots, whichever are
/// more, rounded up to a power of two, at most 64 (twin: `copy_lanes` in shaders/common.wgsl).
pub(super) fn copy_lanes(layout: &BatchLayout) -> usize {
    layout.leaves_per_copy().max(layout.robots).clamp(1, 64).next_power_of_two()
}

/// The unary leaves of all copies of `layout` whose goals cycle, as the goal kernels count
/// them: every unary leaf where some goal cycles, none otherwise.
pub(super) fn cycling_goals(layout: &BatchLayout) -> usize {
    if layout.has_cycles() {
        layout.batch * layout.unaries.len()
    } else {
        0
    }
}
