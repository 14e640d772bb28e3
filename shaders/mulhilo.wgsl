// The high and low words of the 64-bit product a b, from 16-bit halves (WGSL has no 64-bit
// integers).
fn mulhilo(a: u32, b: u32) -> vec2<u32> {
    let a_lo = a & 0xffffu;
    let a_hi = a >> 16u;
    let b_lo = b & 0xffffu;
    let b_hi = b >> 16u;
    let lh = a_lo * b_hi;
    let hl = a_hi * b_lo;
    let middle = ((a_lo * b_lo) >> 16u) + (lh & 0xffffu) + (hl & 0xffffu);
    return vec2<u32>(a_hi * b_hi + (lh >> 16u) + (hl >> 16u) + (middle >> 16u), a * b);
}
