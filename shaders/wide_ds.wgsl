// The refinement's wide scalar where the adapter has no float64: double-single, an unevaluated
// sum hi + lo of two f32 with |lo| ≤ ½ ulp(hi), about 48 bits (Dekker; Hida, Li and Bailey's
// QD library). Sums use Knuth's two-sum and products Dekker's split, both exact in IEEE f32
// arithmetic; but shader compilers may simplify algebraically (Mesa turns a − (s − (s − a))
// into 0), so every rounding term is multiplied by `runtime_one()`, a 1 the compiler cannot
// see (`params.one` in the stages). WGSL does not promise even that much, so the host runs
// these on the adapter against exact arithmetic before it uses them (`double_single_works`). Twin
// of wide_f64.wgsl.

alias wide = vec2<f32>;

// a + b = s + e exactly.
fn two_sum(a: f32, b: f32) -> vec2<f32> {
    let s = a + b;
    let v = (s - a) * runtime_one();
    return vec2<f32>(s, (a - (s - v)) + (b - v));
}

// a + b = s + e exactly, for |a| ≥ |b|.
fn quick_two_sum(a: f32, b: f32) -> vec2<f32> {
    let s = a + b;
    return vec2<f32>(s, b - (s - a) * runtime_one());
}

// a = hi + lo with 12-bit halves, whose products are exact in f32.
fn split(a: f32) -> vec2<f32> {
    let c = 4097.0 * a; // 2¹² + 1
    let hi = c - (c - a) * runtime_one();
    return vec2<f32>(hi, a - hi);
}

// a · b = p + e exactly.
fn two_product(a: f32, b: f32) -> vec2<f32> {
    let p = a * b;
    let x = split(a);
    let y = split(b);
    return vec2<f32>(p, ((x.x * y.x - p) + x.x * y.y + x.y * y.x) + x.y * y.y);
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
