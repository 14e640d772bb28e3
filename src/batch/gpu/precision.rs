//! The scalars a GPU pipeline computes in: `f32` everywhere, or `f64` on adapters with
//! `SHADER_F64`. Each stage's WGSL is written once over `alias real`; the scalar's prelude
//! (`shaders/real_f32.wgsl`, `shaders/real_f64.wgsl`) defines it, its limits and the
//! elementary functions the stages call.

use crate::real::Real;

/// A scalar the shaders can compute in.
pub trait GpuReal: Real + bytemuck::Pod {
    /// Its WGSL prelude.
    const PRELUDE: &'static str;
}

impl GpuReal for f32 {
    const PRELUDE: &'static str = include_str!("../../../shaders/real_f32.wgsl");
}

impl GpuReal for f64 {
    const PRELUDE: &'static str = include_str!("../../../shaders/real_f64.wgsl");
}
