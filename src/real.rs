//! The scalar the leaf formulas are written in: `f64` for the exact reference, `f32` for the
//! batched evaluator and its CPU twins. Each formula is written once, generic over it.

/// A real scalar: `f32` or `f64`.
pub trait Real: nalgebra::RealField + Copy {
    /// `x` in this scalar (rounded for `f32`).
    fn of(x: f64) -> Self;
}

impl Real for f64 {
    fn of(x: f64) -> Self {
        x
    }
}

impl Real for f32 {
    fn of(x: f64) -> Self {
        x as f32
    }
}
