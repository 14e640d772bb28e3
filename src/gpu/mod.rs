//! The GPU: one function that builds instance, adapter, device and queue, honouring
//! `WGPU_BACKEND` and `WGPU_ADAPTER_NAME`, and the helpers the batched stages share.

mod buffers;
mod context;

pub use buffers::{read_back, storage_buffer, uniform_buffer};
pub use context::{adapters, Gpu};
