//! The GPU: one function that builds instance, adapter, device and queue, honouring
//! `WGPU_BACKEND` and `WGPU_ADAPTER_NAME`, and the helpers the batched stages share.

mod buffers;
mod context;

pub use buffers::{read_back, storage_buffer, uniform_buffer};
pub use context::{adapters, Gpu};

/// Mesa warns on every adapter query when `XDG_RUNTIME_DIR` is unset; a private directory of
/// our own silences that harmless warning.
pub fn quiet_mesa() {
    if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
        let dir = std::env::temp_dir().join(format!("swarm-rmp-runtime-{}", std::process::id()));
        if std::fs::create_dir_all(&dir).is_ok() {
            #[cfg(unix)]
            {
                use std::os::unix::fs::PermissionsExt;
                let _ = std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o700));
            }
            std::env::set_var("XDG_RUNTIME_DIR", &dir);
        }
    }
}
