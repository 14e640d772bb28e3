//! The scalar the leaf formulas are written in: `f64` for the exact reference, the fast CPU
//! backend and float64 GPU pipelines, `f32` for float32 GPU pipelines and their CPU twin.
//! Each formula is written once, generic over it; [`Precision`] names the choice.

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
    /// Below this `x`, `e^x` rounds to zero in this scalar (under half its least subnormal:
    /// `e^{−745.13}` in `f64`, `e^{−103.97}` in `f32`), so a formula may skip the exponential
    /// there and keep its bits.
    const EXP_ROUNDS_TO_ZERO: f64;
    /// Beyond this `a`, `1 − e^{−a}` and `1 + e^{−a}` both round to 1 in this scalar
    /// (`e^{−a}` at most half an ulp below 1: `2⁻⁵⁴`, `a > 37.43` in `f64`; `2⁻²⁵`, `a > 17.33`
    /// in `f32`).
    const ONE_ABSORBS_EXP_BEYOND: f64;
    /// Which scalar it is.
    const PRECISION: Precision;
}

/// What the pair leaves' formulas are written in: a [`Real`], or a SIMD vector of them that
/// computes lane by lane ([`Wide`]). Every formula written over it uses only the operations
/// IEEE 754 rounds exactly (`+ − × ÷ √`, comparisons, `min`, `max`, lane selects) in a fixed
/// order, with no fused multiply-add, so each lane holds the very bits the scalar formula gives.
pub trait Lanes: nalgebra::SimdRealField<Element: Real> + Copy + Send + Sync {
    /// `x` in every lane (rounded for `f32`).
    #[inline(always)]
    fn lanes(x: f64) -> Self {
        Self::splat(<Self::Element as Real>::of(x))
    }
    /// `max(self, floor)` lane by lane (a scalar's own `max`, which compiles to no branch).
    fn at_least(self, floor: Self) -> Self;
    /// `min(self, ceiling)` lane by lane.
    fn at_most(self, ceiling: Self) -> Self;
}

impl<T: Real> Lanes for T {
    #[inline(always)]
    fn at_least(self, floor: Self) -> Self {
        self.max(floor)
    }
    #[inline(always)]
    fn at_most(self, ceiling: Self) -> Self {
        self.min(ceiling)
    }
}

/// Four `f64` lanes: the CPU pipeline's vector path.
pub type Wide = simba::simd::WideF64x4;

impl Lanes for Wide {
    #[inline(always)]
    fn at_least(self, floor: Self) -> Self {
        nalgebra::SimdPartialOrd::simd_max(self, floor)
    }
    #[inline(always)]
    fn at_most(self, ceiling: Self) -> Self {
        nalgebra::SimdPartialOrd::simd_min(self, ceiling)
    }
}

/// Which scalar the batched pipeline computes in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Precision {
    /// Float32: fast everywhere; on the GPU the centralized solve is refined in float64 (or
    /// double-single where the adapter has no float64 but computes it exactly), and trusted
    /// only within its error bound (SPEC §4.1, §4.2).
    F32,
    /// Float64 in every stage: the same accuracy class as the reference.
    F64,
}

impl std::fmt::Display for Precision {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Precision::F32 => "f32",
            Precision::F64 => "f64",
        })
    }
}

impl Real for f64 {
    const PRECISION: Precision = Precision::F64;
    const EXP_ROUNDS_TO_ZERO: f64 = -746.0;
    const ONE_ABSORBS_EXP_BEYOND: f64 = 38.0;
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
    const PRECISION: Precision = Precision::F32;
    const EXP_ROUNDS_TO_ZERO: f64 = -104.0;
    const ONE_ABSORBS_EXP_BEYOND: f64 = 18.0;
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
