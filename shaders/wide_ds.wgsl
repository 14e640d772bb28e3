// The refinement's wide scalar where the adapter has no float64: double-single, an unevaluated
// sum hi + lo of two f32 with |lo| ≤ ½ ulp(hi), about 48 bits (Dekker; Hida, Li and Bailey's
// QD library). Sums use Knuth's two-sum and products Dekker's split, both exact in IEEE f32
// arithmetic; but shader compilers may reassociate and simplify (llvmpipe computes
// (a + b) − a as b), so every intermediate the algorithms rely on passes through `opaque`,
// which the compiler cannot see through (`runtime_one()` is `params.one` in the stages). WGSL
// does not promise even that much, so the host runs these on the adapter against exact
// arithmetic before it uses them (`double_single_works`). Twin of wide_f64.wgsl.

alias wide = vec2<f32>;

// x, hidden from the compiler: XOR with the bits of a runtime 1 XOR those of 1.0 (zero, which
// it cannot know), so that no float rewrite (reassociation, cancellation, fusion) reaches
// through it.
fn opaque(x: f32) -> f32 {
    return bitcast<f32>(bitcast<u32>(x) ^ (bitcast<u32>(runtime_one()) ^ 0x3f800000u));
}

// a + b = s + e exactly.
fn two_sum(a: f32, b: f32) -> vec2<f32> {
    let s = opaque(a + b);
    let v = opaque(s - a);
    let t = opaque(a - (s - v));
    return vec2<f32>(s, t + (b - v));
}

// a + b = s + e exactly, for |a| ≥ |b|.
fn quick_two_sum(a: f32, b: f32) -> vec2<f32> {
    let s = opaque(a + b);
    return vec2<f32>(s, b - opaque(s - a));
}

// a = hi + lo with 12-bit halves, whose products are exact in f32.
fn split(a: f32) -> vec2<f32> {
    let c = opaque(4097.0 * a); // 2¹² + 1
    let hi = c - opaque(c - a);
    return vec2<f32>(hi, a - hi);
}

// a · b = p + e exactly, each partial sum of Dekker's kept in its order.
fn two_product(a: f32, b: f32) -> vec2<f32> {
    let p = opaque(a * b);
    let x = split(a);
    let y = split(b);
    let e = opaque(opaque(opaque(x.x * y.x - p) + x.x * y.y) + x.y * y.x);
    return vec2<f32>(p, e + x.y * y.y);
}

fn wide_of(x: real) -> wide {
    return vec2<f32>(f32(x), 0.0);
}

fn narrow(a: wide) -> real {
    return real(a.x + a.y);
}

fn wide_add(a: wide, b: wide) -> wide {
    let s = two_sum(a.x, b.x);
    let t = two_sum(a.y, b.y);
    let u = quick_two_sum(s.x, s.y + t.x);
    return quick_two_sum(u.x, u.y + t.y);
}

fn wide_sub(a: wide, b: wide) -> wide {
    return wide_add(a, -b);
}

fn wide_mul(a: wide, b: wide) -> wide {
    let p = two_product(a.x, b.x);
    return quick_two_sum(p.x, p.y + (a.x * b.y + a.y * b.x));
}

// √a by one Newton step from the f32 root: x + (a − x²)/(2x).
fn wide_sqrt(a: wide) -> wide {
    if a.x <= 0.0 {
        return vec2<f32>(0.0);
    }
    let x = sqrt(a.x);
    let residual = wide_sub(a, two_product(x, x));
    return quick_two_sum(x, (residual.x + residual.y) / (2.0 * x));
}
