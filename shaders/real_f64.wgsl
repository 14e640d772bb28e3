// The scalar every stage computes in, float64 (on adapters with SHADER_F64), with its limits
// and the elementary functions of real_f32.wgsl. SPIR-V's GLSL.std.450 defines exp, log,
// tanh, sin and cos for 16- and 32-bit floats only, so these are computed here from +, ×,
// round and ldexp, to within a few units in the last place (tests/gpu_f64.rs checks them
// against Rust's). Prepended to each stage, before common.wgsl.

alias real = f64;
const REAL_MAX: real = 1.7976931348623157e308; // stands for infinity
const REAL_MIN_POSITIVE: real = 2.2250738585072014e-308;
const REAL_EPSILON: real = 2.220446049250313e-16; // the spacing of reals at 1 (twin: f64::EPSILON)

// In float64 a Cholesky pivot only has to be positive, as in the reference. Twin:
// Real::pivot_min.
const PIVOT_MIN: real = 0.0;

// Whether x is neither infinite nor NaN.
fn finite(x: real) -> bool {
    return x == x && abs(x) <= REAL_MAX;
}

const LN2_HI: real = 6.93147180369123816490e-1; // ln 2 to 32 bits, so that k · LN2_HI is exact
const LN2_LO: real = 1.90821492927058770002e-10; // ln 2 − LN2_HI
const INV_LN2: real = 1.4426950408889634;

// e^r − 1 for |r| ≤ ln 2 / 2, by its Taylor series to r¹⁴ (remainder below 1e-17 relative).
fn expm1_reduced(r: real) -> real {
    var p: real = 1.0 / 87178291200.0; // 1/14!
    p = p * r + 1.0 / 6227020800.0;
    p = p * r + 1.0 / 479001600.0;
    p = p * r + 1.0 / 39916800.0;
    p = p * r + 1.0 / 3628800.0;
    p = p * r + 1.0 / 362880.0;
    p = p * r + 1.0 / 40320.0;
    p = p * r + 1.0 / 5040.0;
    p = p * r + 1.0 / 720.0;
    p = p * r + 1.0 / 120.0;
    p = p * r + 1.0 / 24.0;
    p = p * r + 1.0 / 6.0;
    p = p * r + 0.5;
    p = p * r + 1.0;
    return p * r;
}

// e^x = 2^k e^r with x = k ln 2 + r.
fn real_exp(x: real) -> real {
    if !(x > -745.2) {
        return select(x, 0.0, x == x); // underflow (or NaN, kept)
    }
    if x > 709.7 {
        return REAL_MAX;
    }
    let k = round(x * INV_LN2);
    let r = (x - k * LN2_HI) - k * LN2_LO;
    return ldexp(1.0 + expm1_reduced(r), i32(k));
}

// e^x − 1 without the cancellation of real_exp(x) − 1 near 0.
fn real_expm1(x: real) -> real {
    let k = round(x * INV_LN2);
    let r = (x - k * LN2_HI) - k * LN2_LO;
    let q = expm1_reduced(r);
    if k == 0.0 {
        return q;
    }
    return ldexp(1.0 + q, i32(k)) - 1.0;
}

// ln(1 + y) for y in [0, 1]: the f32 logarithm refined by two Newton steps on e^u = 1 + y,
// each of which squares the relative error (1e-7, 1e-14, then rounding).
fn real_log1p(y: real) -> real {
    var u = real(log(1.0 + f32(y)));
    for (var k = 0; k < 2; k++) {
        // u ← u + (1 + y) e^(−u) − 1, written to keep its digits when u is small.
        let e = real_expm1(-u);
        u = u + (y + e + y * e);
    }
    return u;
}

fn real_tanh(x: real) -> real {
    let a = abs(x);
    if a > 19.1 {
        return sign(x); // e^(−2a) is below half an ulp of 1
    }
    let e = real_expm1(2.0 * a);
    return sign(x) * (e / (e + 2.0));
}

const PIO2_HI: real = 1.57079632673412561417e0; // π/2 to 33 bits
const PIO2_LO: real = 6.07710050650619224932e-11; // π/2 − PIO2_HI
const TWO_OVER_PI: real = 0.6366197723675814;

// (sin x, cos x): x = k π/2 + r with |r| ≤ π/4, the Taylor series of sin r to r¹⁷ and of
// cos r to r¹⁶ (remainders below 2e-18), then the quadrant k mod 4. Accurate for |x| up to
// about 1e6 (beyond it k π/2 loses digits), far beyond a circling goal's angle in a run.
fn real_sincos(x: real) -> vec2<real> {
    let k = round(x * TWO_OVER_PI);
    let r = (x - k * PIO2_HI) - k * PIO2_LO;
    let r2 = r * r;
    var s: real = -1.0 / 355687428096000.0; // −1/17!
    s = s * r2 + 1.0 / 1307674368000.0;
    s = s * r2 - 1.0 / 6227020800.0;
    s = s * r2 + 1.0 / 39916800.0;
    s = s * r2 - 1.0 / 362880.0;
    s = s * r2 + 1.0 / 5040.0;
    s = s * r2 - 1.0 / 120.0;
    s = s * r2 + 1.0 / 6.0;
    let sine = r - r * r2 * s;
    var c: real = 1.0 / 20922789888000.0; // 1/16!
    c = c * r2 - 1.0 / 87178291200.0;
    c = c * r2 + 1.0 / 479001600.0;
    c = c * r2 - 1.0 / 3628800.0;
    c = c * r2 + 1.0 / 40320.0;
    c = c * r2 - 1.0 / 720.0;
    c = c * r2 + 1.0 / 24.0;
    c = c * r2 - 0.5;
    let cosine = 1.0 + r2 * c;
    let q = i32(k - 4.0 * floor(k / 4.0));
    switch q {
        case 0: { return vec2<real>(sine, cosine); }
        case 1: { return vec2<real>(cosine, -sine); }
        case 2: { return vec2<real>(-sine, -cosine); }
        default: { return vec2<real>(-cosine, sine); }
    }
}
