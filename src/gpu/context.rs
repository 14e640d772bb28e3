//! Opening a GPU: adapter choice, device with the adapter's own limits and, where the adapter
//! has it, float64 in shaders (float64 pipelines and the float32 solve's refinement use it).

use crate::error::{Error, Result};

/// An opened GPU: the device and queue every stage takes, and what adapter they came from.
#[derive(Clone)]
pub struct Gpu {
    /// The device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    /// The adapter's name, backend and type.
    pub info: wgpu::AdapterInfo,
    /// The device's limits (the adapter's own).
    pub limits: wgpu::Limits,
    /// Whether shaders may compute in float64 (`wgpu::Features::SHADER_F64`).
    pub f64: bool,
}

fn instance() -> wgpu::Instance {
    wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env())
}

/// The backend names `WGPU_BACKEND` may list (wgpu's own spellings).
const BACKEND_NAMES: [&str; 10] = ["vulkan", "vk", "dx12", "d3d12", "metal", "mtl", "opengl", "gles", "gl", "webgpu"];

/// Checks `WGPU_BACKEND`: a comma-separated list of backend names; wgpu itself would only log
/// an unknown one and then find no adapter.
fn check_backend_env() -> Result<()> {
    let Ok(list) = std::env::var("WGPU_BACKEND") else { return Ok(()) };
    for name in list.to_lowercase().split(',').map(str::trim) {
        if !BACKEND_NAMES.contains(&name) {
            return Err(Error::Invalid {
                what: "WGPU_BACKEND".into(),
                message: format!(
                    "unknown backend `{name}` in {list:?}: use vulkan, metal, dx12 or gl (comma-separated)"
                ),
            });
        }
    }
    Ok(())
}

/// `name (backend)`, which tells apart one device seen through two APIs.
fn label(info: &wgpu::AdapterInfo) -> String {
    format!("{} ({:?})", info.name, info.backend)
}

/// Every adapter wgpu sees on the backends `WGPU_BACKEND` allows, narrowed to those
/// `WGPU_ADAPTER_NAME` matches when it is set, each with whether it has float64 in shaders.
pub fn adapters() -> Result<Vec<(wgpu::AdapterInfo, bool)>> {
    check_backend_env()?;
    let all: Vec<(wgpu::AdapterInfo, bool)> =
        pollster::block_on(instance().enumerate_adapters(wgpu::Backends::all().with_env()))
            .iter()
            .map(|a| (a.get_info(), a.features().contains(wgpu::Features::SHADER_F64)))
            .collect();
    Ok(match std::env::var("WGPU_ADAPTER_NAME") {
        Ok(wanted) => all.into_iter().filter(|(a, _)| a.name.to_lowercase().contains(&wanted.to_lowercase())).collect(),
        Err(_) => all,
    })
}

impl Gpu {
    /// Opens the adapter named by `WGPU_ADAPTER_NAME` (a case-insensitive substring of its
    /// name), or else the first discrete, integrated, virtual, then software adapter. No
    /// adapter, or none matching the name, is [`Error::NoAdapter`].
    pub fn new() -> Result<Self> {
        pollster::block_on(Self::open())
    }

    async fn open() -> Result<Self> {
        check_backend_env()?;
        let instance = instance();
        let mut adapters = instance.enumerate_adapters(wgpu::Backends::all().with_env()).await;
        let names =
            |adapters: &[wgpu::Adapter]| adapters.iter().map(|a| label(&a.get_info())).collect::<Vec<_>>().join(", ");
        let adapter = match std::env::var("WGPU_ADAPTER_NAME") {
            Ok(wanted) => {
                let found =
                    adapters.iter().position(|a| a.get_info().name.to_lowercase().contains(&wanted.to_lowercase()));
                match found {
                    Some(k) => adapters.swap_remove(k),
                    None => {
                        return Err(Error::NoAdapter {
                            message: format!(
                                "WGPU_ADAPTER_NAME={wanted:?} matches none of the adapters found ({})",
                                names(&adapters)
                            ),
                        })
                    }
                }
            }
            Err(_) => {
                use wgpu::DeviceType::*;
                let rank = |t: wgpu::DeviceType| match t {
                    DiscreteGpu => 0,
                    IntegratedGpu => 1,
                    VirtualGpu => 2,
                    Cpu => 3,
                    Other => 4,
                };
                // Among adapters of one type, native compute APIs before OpenGL.
                adapters.sort_by_key(|a| (rank(a.get_info().device_type), a.get_info().backend == wgpu::Backend::Gl));
                if adapters.is_empty() {
                    return Err(Error::NoAdapter { message: "wgpu found no adapter".into() });
                }
                adapters.swap_remove(0)
            }
        };
        let info = adapter.get_info();
        let limits = adapter.limits();
        let f64 = adapter.features().contains(wgpu::Features::SHADER_F64);
        let descriptor = wgpu::DeviceDescriptor {
            label: Some("swarm-rmp"),
            required_limits: limits.clone(),
            required_features: if f64 { wgpu::Features::SHADER_F64 } else { wgpu::Features::empty() },
            ..Default::default()
        };
        let (device, queue) = adapter
            .request_device(&descriptor)
            .await
            .map_err(|e| Error::Gpu { message: format!("opening a device on {}: {e}", info.name) })?;
        Ok(Self { device, queue, info, limits, f64 })
    }

    /// `name (backend, device type; detail)`, as reports give the adapter.
    pub fn describe(&self, detail: &str) -> String {
        format!("{} ({:?}, {:?}; {detail})", self.info.name, self.info.backend, self.info.device_type)
    }

    /// Runs `wgsl`'s entry point `main` once, one workgroup, on a read-write storage buffer
    /// `v` holding `values`, and returns the buffer afterwards.
    pub fn run_once<V: bytemuck::Pod>(&self, wgsl: &str, values: &[V]) -> Result<Vec<V>> {
        let device = &self.device;
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("check"),
            source: wgpu::ShaderSource::Wgsl(wgsl.into()),
        });
        let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some("check"),
            layout: None,
            module: &module,
            entry_point: Some("main"),
            compilation_options: Default::default(),
            cache: None,
        });
        let buffer = super::storage_buffer(device, "check", values);
        let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("check"),
            layout: &pipeline.get_bind_group_layout(0),
            entries: &[wgpu::BindGroupEntry { binding: 0, resource: buffer.as_entire_binding() }],
        });
        let mut encoder = device.create_command_encoder(&Default::default());
        {
            let mut pass = encoder.begin_compute_pass(&Default::default());
            pass.set_pipeline(&pipeline);
            pass.set_bind_group(0, &group, &[]);
            pass.dispatch_workgroups(1, 1, 1);
        }
        self.queue.submit([encoder.finish()]);
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(Error::Gpu { message: format!("running a check kernel: {e}") });
        }
        super::read_back(device, &self.queue, &buffer, values.len())
    }
}
