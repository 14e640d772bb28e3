//! Opening a GPU: adapter choice, device with the adapter's own limits and no optional feature.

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
}

fn instance() -> wgpu::Instance {
    wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env())
}

/// Every adapter wgpu sees on the backends `WGPU_BACKEND` allows.
pub fn adapters() -> Vec<wgpu::AdapterInfo> {
    pollster::block_on(instance().enumerate_adapters(wgpu::Backends::all().with_env()))
        .iter()
        .map(|a| a.get_info())
        .collect()
}

impl Gpu {
    /// Opens the adapter named by `WGPU_ADAPTER_NAME` (a case-insensitive substring of its
    /// name), or else the first discrete, integrated, virtual, then software adapter. No
    /// adapter, or none matching the name, is [`Error::NoAdapter`].
    pub fn new() -> Result<Self> {
        pollster::block_on(Self::open())
    }

    async fn open() -> Result<Self> {
        let instance = instance();
        let mut adapters = instance.enumerate_adapters(wgpu::Backends::all().with_env()).await;
        let names =
            |adapters: &[wgpu::Adapter]| adapters.iter().map(|a| a.get_info().name).collect::<Vec<_>>().join(", ");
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
        let descriptor =
            wgpu::DeviceDescriptor { label: Some("swarm-rmp"), required_limits: limits.clone(), ..Default::default() };
        let (device, queue) = adapter
            .request_device(&descriptor)
            .await
            .map_err(|e| Error::Gpu { message: format!("opening a device on {}: {e}", info.name) })?;
        Ok(Self { device, queue, info, limits })
    }

    /// `name (backend, device type)`, as reports give the adapter.
    pub fn describe(&self) -> String {
        format!("{} ({:?}, {:?})", self.info.name, self.info.backend, self.info.device_type)
    }
}
