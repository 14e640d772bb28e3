//! The scalar the leaf formulas are written in: `f64` for the exact reference and the fast CPU
//! backend, `f32` for the GPU and its CPU twin. Each formula is written once, generic over it.

/// A real scalar: `f32` or `f64`.
pub trait Real: nalgebra::RealField + Copy + Default + Send + Sync {
    /// `x` in this scalar (rounded for `f32`).
    fn of(x: f64) -> Self;
    /// `x` as `f64`.
    fn to_f64(self) -> f64;
    /// A `d×d` block is positive definite when every Cholesky pivot keeps more than this
    /// fraction of its diagonal entry. In `f32` cancellation cannot tell a pivot below 1e-6 of
    /// its diagonal from zero; in `f64` the rule is the exact one, a positive pivot.
    fn pivot_min() -> Self;
    /// The relative residual `|M a − f| / |f|` at which the centralized conjugate gradients stop
    /// in this scalar: `f32` carries about 7 digits, `f64` about 16.
    fn cg_tolerance() -> f64;
}

impl Real for f64 {
    fn of(x: f64) -> Self {
        x
    }
    fn to_f64(self) -> f64 {
        self
    }
    fn pivot_min() -> Self {
        0.0
    }
    fn cg_tolerance() -> f64 {
        1e-13
    }
}

impl Real for f32 {
    fn of(x: f64) -> Self {
        x as f32
    }
    fn to_f64(self) -> f64 {
        self as f64
    }
    fn pivot_min() -> Self {
        1e-6
    }
    fn cg_tolerance() -> f64 {
        1e-5
    }
}
