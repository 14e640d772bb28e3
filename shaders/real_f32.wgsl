// The scalar every stage computes in, float32, with its limits and the elementary functions
// the stages call by these names (real_f64.wgsl is the float64 twin). Prepended to each
// stage, before common.wgsl.

alias real = f32;
const REAL_MAX: real = 3.4028235e38; // stands for infinity
const REAL_MIN_POSITIVE: real = 1.1754944e-38;
const REAL_EPSILON: real = 1.1920929e-7; // the spacing of reals at 1 (twin: f32::EPSILON)

// A block is positive definite when every Cholesky pivot keeps more than this fraction of its
// diagonal entry: below it, f32 cancellation (about 1e-7 relative) cannot tell the pivot from
// zero, as for a rank-one block μ n nᵀ or a robot without metric. Twin: Real::pivot_min.
const PIVOT_MIN: real = 1e-6;

// Whether x is neither infinite nor NaN (by its bits: no compiler may assume it away).
fn finite(x: real) -> bool {
    return (bitcast<u32>(x) & 0x7f800000u) != 0x7f800000u;
}

fn real_exp(x: real) -> real {
    return exp(x);
}

// ln(1 + y) for y in [0, 1].
fn real_log1p(y: real) -> real {
    return log(1.0 + y);
}

fn real_tanh(x: real) -> real {
    return tanh(x);
}

// (sin x, cos x).
fn real_sincos(x: real) -> vec2<real> {
    return vec2<real>(sin(x), cos(x));
}
