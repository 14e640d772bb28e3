//! How a float32 pipeline refines its centralized solve (SPEC §4.1): in float64, or in
//! double-single where the adapter's arithmetic passes a check.

use super::precision::GpuReal;
use crate::error::Result;
use crate::gpu::Gpu;

/// How a float32 pipeline's centralized solve is refined (SPEC §4.1).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Refinement {
    /// Solved once in the pipeline's scalar (float64 pipelines; float32 where neither below
    /// is available).
    None,
    /// Answer and residual in float64 (adapters with `SHADER_F64`).
    Float64,
    /// Answer and residual in double-single, pairs of f32 (adapters without float64 whose
    /// arithmetic passes [`double_single_works`]).
    DoubleSingle,
}

/// Whether double-single arithmetic works on `gpu`: `two_sum` and `two_product` of
/// `shaders/wide_ds.wgsl` run on the adapter must give the exact rounding errors of f32 sums
/// and products (computed exactly in f64: a 24 by 24-bit product fits in 53 bits), and `wide_add`,
/// `wide_mul` and `wide_sqrt` must agree with f64 to 2⁻⁴⁴, over a spread of mantissas and
/// exponents. False where the driver reorders, fuses or simplifies what Knuth's and Dekker's
/// algorithms rely on in spite of `opaque` (llvmpipe reassociates plain sums: `(a + b) − a`
/// gives `b`).
pub fn double_single_works(gpu: &Gpu) -> Result<bool> {
    double_single_works_in(gpu, WIDE_DS)
}

/// The double-single scalar's WGSL (`shaders/wide_ds.wgsl`).
pub const WIDE_DS: &str = include_str!("../../../shaders/wide_ds.wgsl");

/// [`double_single_works`] for the double-single functions in `wide_ds` (the shipped ones are
/// [`WIDE_DS`]; tests pass broken variants to see the check refuse them).
pub fn double_single_works_in(gpu: &Gpu, wide_ds: &str) -> Result<bool> {
    let source = format!(
        "{}\n{}\n{}",
        <f32 as GpuReal>::PRELUDE,
        wide_ds,
        "@group(0) @binding(0) var<storage, read_write> v: array<f32>; // 14 per case, then 1
        fn runtime_one() -> f32 { return v[arrayLength(&v) - 1u]; }
        @compute @workgroup_size(1) fn main() {
            for (var k = 0u; k < arrayLength(&v) / 14u; k++) {
                let o = 14u * k;
                let a = vec2<f32>(v[o], v[o + 1u]);
                let b = vec2<f32>(v[o + 2u], v[o + 3u]);
                let p = two_product(a.x, b.x);
                let s = two_sum(a.x, b.x);
                let root = wide_sqrt(select(a, -a, a.x < 0.0));
                let results = array<vec2<f32>, 5>(p, s, wide_add(a, b), wide_mul(a, b), root);
                for (var j = 0u; j < 5u; j++) {
                    v[o + 4u + 2u * j] = results[j].x;
                    v[o + 5u + 2u * j] = results[j].y;
                }
            }
        }"
    );
    // Double-singles from a fixed linear congruential sequence: hi with exponents from 2⁻²⁰ to
    // 2²⁰, lo at most half an ulp of hi.
    let mut state = 0x2545_f491u32;
    let mut next = || {
        state = state.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
        let hi = (1.0 + (state >> 8) as f32 / (1u32 << 24) as f32) * 2f32.powi((state % 41) as i32 - 20);
        let hi = if state & 1 == 0 { hi } else { -hi };
        state = state.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
        (hi, hi * f32::EPSILON * 0.5 * ((state >> 8) as f32 / (1u32 << 24) as f32 - 0.5))
    };
    let cases: Vec<((f32, f32), (f32, f32))> = (0..256).map(|_| (next(), next())).collect();
    let mut input: Vec<f32> =
        cases.iter().flat_map(|&((a, a_lo), (b, b_lo))| [&[a, a_lo, b, b_lo][..], &[0.0; 10]].concat()).collect();
    input.push(1.0);
    let output = gpu.run_once(&source, &input)?;
    let wide = |hi: f32, lo: f32| hi as f64 + lo as f64;
    Ok(cases.iter().zip(output.chunks_exact(14)).all(|(&((a, a_lo), (b, b_lo)), got)| {
        let (p, s) = (a * b, a + b);
        let exact_product = got[4] == p && got[5] as f64 == a as f64 * b as f64 - p as f64;
        // The sum's error is `small − (s − big)`: `s − big` is exact in f64 (their exponents
        // are within one), and so is the difference, whose exact value is an f32.
        let (big, small) = if a.abs() >= b.abs() { (a, b) } else { (b, a) };
        let exact_sum = got[6] == s && got[7] as f64 == small as f64 - (s as f64 - big as f64);
        let (x, y) = (wide(a, a_lo), wide(b, b_lo));
        let close = |got: f64, want: f64, scale: f64| (got - want).abs() <= 2f64.powi(-44) * scale;
        let add = close(wide(got[8], got[9]), x + y, x.abs() + y.abs());
        let mul = close(wide(got[10], got[11]), x * y, (x * y).abs());
        let root = close(wide(got[12], got[13]), x.abs().sqrt(), x.abs().sqrt());
        exact_product && exact_sum && add && mul && root
    }))
}
