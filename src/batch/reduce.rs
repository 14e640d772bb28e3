//! Stage 2, the deterministic per-robot reduction (`shaders/reduce.wgsl`): robot `i` of copy
//! `b` sums `Jᵀ(f − M J̇ẋ)` and `JᵀMJ` over its CSR range in order. The CPU twin follows the
//! same order.

use super::layout::*;

/// The CPU twin of `shaders/reduce.wgsl`: `B N` robot RMPs of `ROBOT_RMP` floats.
pub fn reduce_cpu(layout: &BatchLayout, slots: &[f32]) -> Vec<f32> {
    let (b_count, n, p_count, u_count) = (layout.batch, layout.robots, layout.pairs.len(), layout.unaries.len());
    let mut rmps = vec![0.0; b_count * n * ROBOT_RMP];
    for b in 0..b_count {
        for i in 0..n {
            let mut f = [0.0f32; 3];
            let mut m = [0.0f32; 6];
            for &entry in &layout.entries[layout.offsets[i] as usize..layout.offsets[i + 1] as usize] {
                let (slot, end) = if entry & ENTRY_UNARY != 0 {
                    (b_count * p_count + b * u_count + (entry & !ENTRY_UNARY) as usize, 0)
                } else {
                    (b * p_count + entry as usize / 2, entry as usize % 2)
                };
                let s = &slots[slot * SLOT..(slot + 1) * SLOT];
                for c in 0..3 {
                    f[c] += s[3 * end + c];
                }
                let (mu, lambda, n) = (s[6 + end], s[8], [s[9], s[10], s[11]]);
                m[0] += mu * n[0] * n[0] + lambda;
                m[1] += mu * n[0] * n[1];
                m[2] += mu * n[0] * n[2];
                m[3] += mu * n[1] * n[1] + lambda;
                m[4] += mu * n[1] * n[2];
                m[5] += mu * n[2] * n[2] + lambda;
            }
            let o = (b * n + i) * ROBOT_RMP;
            rmps[o..o + 3].copy_from_slice(&f);
            rmps[o + 3..o + 9].copy_from_slice(&m);
        }
    }
    rmps
}
