//! Creating and reading back buffers.

use wgpu::util::DeviceExt;

use crate::error::{Error, Result};

/// A storage buffer holding `data`, readable and writable by shaders and copyable both ways.
pub fn storage_buffer<T: bytemuck::Pod>(device: &wgpu::Device, label: &str, data: &[T]) -> wgpu::Buffer {
    // wgpu rejects zero-sized bindings: an empty table gets one zeroed element.
    let bytes: Vec<u8> =
        if data.is_empty() { vec![0; std::mem::size_of::<T>().max(4)] } else { bytemuck::cast_slice(data).to_vec() };
    device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some(label),
        contents: &bytes,
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST,
    })
}

/// A uniform buffer holding `value`.
pub fn uniform_buffer<T: bytemuck::Pod>(device: &wgpu::Device, label: &str, value: &T) -> wgpu::Buffer {
    device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some(label),
        contents: bytemuck::bytes_of(value),
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
    })
}

/// Copies `len` elements of `buffer` back to the CPU, waiting for the GPU.
pub fn read_back<T: bytemuck::Pod>(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    buffer: &wgpu::Buffer,
    len: usize,
) -> Result<Vec<T>> {
    let size = (len * std::mem::size_of::<T>()) as u64;
    if size == 0 {
        return Ok(Vec::new());
    }
    let staging = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("read back"),
        size,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("read back") });
    encoder.copy_buffer_to_buffer(buffer, 0, &staging, 0, size);
    queue.submit([encoder.finish()]);
    let slice = staging.slice(..);
    let (sender, receiver) = std::sync::mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |r| {
        let _ = sender.send(r);
    });
    device
        .poll(wgpu::PollType::wait_indefinitely())
        .map_err(|e| Error::Gpu { message: format!("waiting for the GPU: {e}") })?;
    receiver
        .recv()
        .map_err(|e| Error::Gpu { message: format!("read back: {e}") })?
        .map_err(|e| Error::Gpu { message: format!("mapping a buffer: {e}") })?;
    let values = {
        let view =
            slice.get_mapped_range().map_err(|e| Error::Gpu { message: format!("reading a mapped buffer: {e}") })?;
        bytemuck::cast_slice(&view).to_vec()
    };
    staging.unmap();
    Ok(values)
}
