// The refinement's wide scalar where the adapter has float64: f64 itself. Twin of
// wide_ds.wgsl, which defines the same functions on pairs of f32 (double-single).

alias wide = f64;

fn wide_of(x: real) -> wide {
    return wide(x);
}

fn narrow(a: wide) -> real {
    return real(a);
}

fn wide_add(a: wide, b: wide) -> wide {
    return a + b;
}

fn wide_sub(a: wide, b: wide) -> wide {
    return a - b;
}

fn wide_mul(a: wide, b: wide) -> wide {
    return a * b;
}

fn wide_sqrt(a: wide) -> wide {
    return sqrt(a);
}
